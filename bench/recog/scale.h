// iom-recog-bench --scale: the recognizer at 10^4..10^6 key views on one
// machine (issue 18, docs/recognition.md#scale). Views are real COIL keys
// (real ORB feature counts and sizes) under synthetic global descriptors;
// per size: RSS, ingest rate, the save, start to ready from the saved index
// (decode of every stored blob + AddView + replay, as iomd's start) and
// without it (the background graph build), and recall latency p50/p99.
#ifndef IOM_BENCH_RECOG_SCALE_H_
#define IOM_BENCH_RECOG_SCALE_H_

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bench/recog/dataset.h"
#include "server/recog/recognizer.h"

namespace iom::recog::bench {

struct ScaleOptions {
  std::vector<size_t> sizes = {10'000, 100'000, 1'000'000};
  int recall_samples = 100;
  std::string dir;  // where the index is saved; default: a temp dir
  RecognizerConfig config;
  // With --compact-views (gallery.h): the full-key cache.
  size_t view_cache_bytes = size_t{256} << 20;
};

struct ScaleRow {
  size_t views = 0;
  double rss_mb = 0;         // process RSS growth holding the views
  double rss_saved_mb = 0;   // the same after the start from the save
  double index_mb = 0;       // Recognizer::IndexMemoryBytes
  double ingest_per_s = 0;   // AddView of the last 10% of the views
  double rebuild_s = 0;      // start without a saved index: adds + graph
  double rebuild_cpu_s = 0;  // the same, CPU time of the process
  double graph_build_s = 0;  // of which the background graph build
  double save_s = 0;         // SaveIndex
  double ready_saved_s = 0;  // start with the saved index
  double ready_saved_cpu_s = 0;
  double load_file_s = 0;  // of which LoadIndex (reading the files)
  double recall_p50_ms = 0, recall_p99_ms = 0;
  bool skipped = false;  // would not fit in memory
  std::string note;
};

std::vector<ScaleRow> RunScale(const Coil& coil, const ScaleOptions& o);
// The markdown table on stdout, and the rows under "scale" in `json`.
void PrintScale(const std::vector<ScaleRow>& rows, nlohmann::json* json);

}  // namespace iom::recog::bench

#endif  // IOM_BENCH_RECOG_SCALE_H_
