// DescriptorIndex: nearest neighbours by inner product over unit vectors.
//
// Small stores are scanned exactly (one Eigen matrix-vector product over a
// dense float matrix, so results are exact and deterministic). Once the
// index holds `hnsw_min_size` vectors it also builds an hnswlib graph and
// answers from it (approximate, sub-millisecond at 10^6); below half that
// size it drops the graph again. Each vector is held once: in the dense
// matrix below the switch-over, in the graph above it (the graph is rebuilt
// from its own vectors when deletions pile up).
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
#include <string>
#include <utility>
#include <vector>

#include "proto/status.h"

namespace iom::recog {

// Defaults, with why:
// Below 50,000 vectors one exact Eigen scan (50,000 x 216 floats, a few ms)
// is cheaper than keeping a graph, and exact; above, the scan grows
// linearly while the graph stays sub-millisecond.
inline constexpr size_t kHnswMinSize = 50'000;
// M = 16 links per node: the middle of hnswlib's recommended 12-48 for
// vectors of a few hundred dimensions, at 2 x 16 x 4 bytes of level-0
// links per vector (iom-recog-bench --scale measures its recall).
inline constexpr int kHnswM = 16;
// efConstruction = efSearch = 64: four times the shortlist of 16, enough
// that the shortlist rarely misses a true neighbour; larger values slow
// builds and searches.
inline constexpr int kHnswEfConstruction = 64;
inline constexpr int kHnswEfSearch = 64;

struct IndexConfig {
  int dim = 0;
  size_t hnsw_min_size = kHnswMinSize;  // switch exact scan -> hnswlib here
  int hnsw_m = kHnswM;
  int hnsw_ef_construction = kHnswEfConstruction;
  int hnsw_ef_search = kHnswEfSearch;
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

  // True when `label` is present with exactly `vector` (a loaded index
  // already holds the view: nothing to add).
  bool Holds(uint64_t label, std::span<const float> vector) const;
  // Forgets every vector (and the graph).
  void Clear();
  // Every label present, in no particular order.
  std::vector<uint64_t> Labels() const;

  size_t size() const;
  int dim() const;
  bool using_hnsw() const;
  // Bytes held: vectors, graph links, label maps (an estimate of the heap,
  // from the container sizes; iom-recog-bench --scale measures RSS).
  size_t MemoryBytes() const;

  // Background graph build, for a fast start without a saved index: while
  // deferred, Add never builds the graph (the exact scan answers, slower
  // but exact). Then, with the owner's lock as marked:
  //   auto b = index.StartGraphBuild();   // shared: copies the vectors
  //   b->Run();                           // unlocked: the slow part
  //   index.FinishGraphBuild(*b);         // exclusive: installs the graph
  // FinishGraphBuild brings the graph up to date with the Adds and Removes
  // made meanwhile (a comparison of every vector, ~O(n·dim)) and ends the
  // deferral. StartGraphBuild returns nullptr when no graph is needed
  // (below hnsw_min_size, or one exists); the deferral then ends too at
  // FinishGraphBuild(nullptr).
  class PendingGraph;
  void DeferGraph();
  bool graph_deferred() const;
  std::shared_ptr<PendingGraph> StartGraphBuild() const;
  static void RunGraphBuild(PendingGraph& build);
  Status FinishGraphBuild(PendingGraph* build);

  // Writes the index beside `path` so that it loads again with Load:
  // `path` holds the labels (and, below the switch-over, the vectors) with
  // `tag` and a CRC-32; with a graph, hnswlib's saveIndex file
  // "<path>.<tag>-<n>.hnsw" named and checksummed in it. Files of older
  // saves are removed. A crash mid-save leaves the previous save loadable
  // (see index_file.h). Needs shared access like Search.
  Status Save(const std::string& path, uint64_t tag) const;
  // Replaces the contents with the save at `path`, sets `*tag`. kNotFound
  // when there is none, kDataLoss when a file is torn or corrupt (size,
  // CRC, hnswlib's own checks), kFailedPrecondition for another dimension
  // or file version; the index is unchanged on error. Exclusive access.
  Status Load(const std::string& path, uint64_t* tag);

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace iom::recog

#endif  // IOM_SERVER_RECOG_INDEX_H_
