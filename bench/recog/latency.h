// Latency of key computation, recall and index search (one thread).
#ifndef IOM_BENCH_RECOG_LATENCY_H_
#define IOM_BENCH_RECOG_LATENCY_H_

#include <random>
#include <string>
#include <vector>

#include "bench/recog/dataset.h"
#include "server/recog/recognizer.h"

namespace iom::recog::bench {

struct LatencyRow {
  std::string what;  // "key 640x480 jpeg", "recall", "index search", ...
  size_t stored = 0;
  std::string index;  // "exact" / "hnsw"
  int samples = 0;
  double p50_ms = 0, p99_ms = 0;
  double extra = -1;  // row-specific: build seconds, recall@10
  std::string extra_name;
};

struct LatencyOptions {
  std::vector<size_t> recall_sizes = {1000, 10000, 100000};
  size_t index_size = 1000000;
  int samples = 200;
  RecognizerConfig config;
};

std::vector<LatencyRow> RunLatency(const Coil& coil, const LatencyOptions& o);

// A sparse non-negative unit vector, like a colour histogram of a few
// dominant colours, so similarities spread as on real keys (the latency and
// scale benchmarks' synthetic global vectors).
std::vector<float> SyntheticGlobal(int dim, std::mt19937_64& rng);

}  // namespace iom::recog::bench

#endif  // IOM_BENCH_RECOG_LATENCY_H_
