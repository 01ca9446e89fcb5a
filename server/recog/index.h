// DescriptorIndex: nearest neighbours by inner product over unit vectors.
//
// Small stores are scanned exactly (one Eigen matrix-vector product over a
// dense float matrix, so results are exact and deterministic). Once the
// index holds `hnsw_min_size` vectors it also builds an hnswlib graph and
// answers from it (approximate, sub-millisecond at 10^6); below half that
// size it drops the graph again. The dense matrix is always kept: it is the
// source the graph is rebuilt from when deletions pile up.
//
// Ownership: owns copies of all vectors. Thread-safety: Search (const) may
// run concurrently with other Search calls; Add/Remove need exclusive
// access (Recognizer holds a std::shared_mutex around it).
#ifndef IOM_SERVER_RECOG_INDEX_H_
#define IOM_SERVER_RECOG_INDEX_H_

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <utility>
#include <vector>

#include "proto/status.h"

namespace iom::recog {

struct IndexConfig {
  int dim = 0;
  size_t hnsw_min_size = 50'000;  // switch exact scan -> hnswlib here
  int hnsw_m = 16;
  int hnsw_ef_construction = 64;
  int hnsw_ef_search = 64;
  uint64_t seed = 42;
};

struct Neighbour {
  uint64_t label;
  float similarity;  // inner product
};

class DescriptorIndex {
 public:
  explicit DescriptorIndex(const IndexConfig& config);
  ~DescriptorIndex();
  DescriptorIndex(const DescriptorIndex&) = delete;
  DescriptorIndex& operator=(const DescriptorIndex&) = delete;

  // Inserts or replaces the vector of `label`. kInvalidArgument on a
  // dimension mismatch or non-finite values; kResourceExhausted when the
  // graph cannot grow.
  Status Add(uint64_t label, std::span<const float> vector);
  // False when `label` is not present.
  bool Remove(uint64_t label);
  // Up to k neighbours, most similar first. Empty on a dimension mismatch.
  std::vector<Neighbour> Search(std::span<const float> query, size_t k) const;

  size_t size() const;
  int dim() const;
  bool using_hnsw() const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace iom::recog

#endif  // IOM_SERVER_RECOG_INDEX_H_
