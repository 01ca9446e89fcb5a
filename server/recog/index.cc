#include "server/recog/index.h"

#include <hnswlib.h>

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <unordered_map>

#include "server/recog/index_codec.h"
#include "server/recog/index_file.h"

namespace iom::recog {

// A copy of the vectors and the graph built from them off the lock.
class DescriptorIndex::PendingGraph {
 public:
  IndexConfig config;
  std::vector<uint64_t> labels;
  Eigen::MatrixXf data;  // dim × labels.size()
  std::unique_ptr<hnswlib::InnerProductSpace> space;
  std::unique_ptr<hnswlib::HierarchicalNSW<float>> graph;
  Status status;
};

class DescriptorIndex::Impl {
 public:
  explicit Impl(const IndexConfig& c) : config_(c), space_(c.dim) {}

  Status Add(uint64_t label, std::span<const float> v) {
    if (static_cast<int>(v.size()) != config_.dim) {
      return InvalidArgument("index: vector has " + std::to_string(v.size()) +
                             " dims, expected " + std::to_string(config_.dim));
    }
    for (float x : v) {
      if (!std::isfinite(x)) return InvalidArgument("index: non-finite value");
    }
    if (graph_ != nullptr) {
      IOM_RETURN_IF_ERROR(AddToGraph(label, v.data()));
      if (slot_of_.try_emplace(label, labels_.size()).second) {
        labels_.push_back(label);
      }
      return Status::Ok();
    }
    auto [it, inserted] = slot_of_.try_emplace(label, labels_.size());
    if (inserted) {
      labels_.push_back(label);
      if (static_cast<Eigen::Index>(labels_.size()) > data_.cols()) {
        data_.conservativeResize(config_.dim,
                                 std::max<Eigen::Index>(64, data_.cols() * 2));
      }
    }
    data_.col(it->second) =
        Eigen::Map<const Eigen::VectorXf>(v.data(), v.size());
    if (labels_.size() >= config_.hnsw_min_size && !deferred_) {
      return BuildGraph();
    }
    return Status::Ok();
  }

  void DeferGraph() { deferred_ = true; }
  bool graph_deferred() const { return deferred_; }

  std::shared_ptr<PendingGraph> StartGraphBuild() const {
    if (graph_ != nullptr || labels_.size() < config_.hnsw_min_size) {
      return nullptr;
    }
    auto b = std::make_shared<PendingGraph>();
    b->config = config_;
    b->labels = labels_;
    b->data = data_.leftCols(static_cast<Eigen::Index>(labels_.size()));
    return b;
  }

  Status FinishGraphBuild(PendingGraph* b) {
    deferred_ = false;
    if (graph_ != nullptr) return Status::Ok();  // loaded meanwhile
    if (b == nullptr || b->graph == nullptr) {
      if (b != nullptr && !b->status.ok()) return b->status;
      if (labels_.size() >= config_.hnsw_min_size) return BuildGraph();
      return Status::Ok();
    }
    hnswlib::HierarchicalNSW<float>& g = *b->graph;
    size_t marked = 0;
    try {
      for (uint64_t label : b->labels) {
        if (slot_of_.count(label) == 0) {
          g.markDelete(label);
          ++marked;
        }
      }
      for (size_t i = 0; i < labels_.size(); ++i) {
        const float* v = data_.col(static_cast<Eigen::Index>(i)).data();
        auto it = g.label_lookup_.find(labels_[i]);
        if (it != g.label_lookup_.end() &&
            std::equal(v, v + config_.dim,
                       reinterpret_cast<const float*>(
                           g.getDataByInternalId(it->second)))) {
          continue;  // unchanged since the copy
        }
        if (g.cur_element_count >= g.max_elements_) {
          g.resizeIndex(g.max_elements_ * 2);
        }
        g.addPoint(v, labels_[i]);
      }
    } catch (const std::exception& e) {
      return Status(StatusCode::kResourceExhausted,
                    std::string("index: graph catch-up failed: ") + e.what());
    }
    graph_space_ = std::move(b->space);
    graph_ = std::move(b->graph);
    data_.resize(0, 0);
    deleted_ = marked;
    return Status::Ok();
  }

  bool Remove(uint64_t label) {
    auto it = slot_of_.find(label);
    if (it == slot_of_.end()) return false;
    const size_t slot = it->second, last = labels_.size() - 1;
    if (slot != last) {
      if (graph_ == nullptr) data_.col(slot) = data_.col(last);
      labels_[slot] = labels_[last];
      slot_of_[labels_[slot]] = slot;
    }
    labels_.pop_back();
    slot_of_.erase(it);
    if (graph_ != nullptr) RemoveFromGraph(label);
    return true;
  }

  std::vector<Neighbour> Search(std::span<const float> q, size_t k) const {
    if (static_cast<int>(q.size()) != config_.dim || k == 0) return {};
    return graph_ != nullptr ? SearchGraph(q, k) : SearchExact(q, k);
  }

  bool Holds(uint64_t label, std::span<const float> v) const {
    auto it = slot_of_.find(label);
    if (it == slot_of_.end() || static_cast<int>(v.size()) != config_.dim) {
      return false;
    }
    if (graph_ == nullptr) {
      return std::equal(v.begin(), v.end(), data_.col(it->second).data());
    }
    try {
      const std::vector<float> stored = graph_->getDataByLabel<float>(label);
      return std::equal(v.begin(), v.end(), stored.begin(), stored.end());
    } catch (const std::exception&) {
      return false;  // marked deleted
    }
  }

  std::vector<uint64_t> Labels() const { return labels_; }
  const IndexConfig& config() const { return config_; }
  size_t size() const { return labels_.size(); }
  int dim() const { return config_.dim; }
  bool using_hnsw() const { return graph_ != nullptr; }

  size_t MemoryBytes() const {
    // unordered_map: a node (key, value, next pointer, cached hash) plus a
    // bucket pointer per entry.
    size_t bytes = labels_.capacity() * sizeof(uint64_t) +
                   slot_of_.size() * (4 * sizeof(uint64_t) + sizeof(void*));
    bytes += static_cast<size_t>(data_.size()) * sizeof(float);
    if (graph_ != nullptr) {
      bytes += graph_->max_elements_ * graph_->size_data_per_element_ +
               graph_->cur_element_count *
                   (graph_->size_links_per_element_ / 2 + 64);
    }
    return bytes;
  }

  Status Save(const std::string& path, uint64_t tag) const;
  Status Load(const std::string& path, uint64_t* tag);

 private:
  std::vector<Neighbour> SearchExact(std::span<const float> q, size_t k) const {
    const Eigen::Index n = static_cast<Eigen::Index>(labels_.size());
    if (n == 0) return {};  // data_ has no rows yet: the product is invalid
    const Eigen::VectorXf scores =
        data_.leftCols(n).transpose() *
        Eigen::Map<const Eigen::VectorXf>(q.data(), q.size());
    std::vector<Neighbour> all(n);
    for (Eigen::Index i = 0; i < n; ++i) all[i] = {labels_[i], scores[i]};
    // Ties broken by label so that results do not depend on insert order.
    auto better = [](const Neighbour& a, const Neighbour& b) {
      return a.similarity != b.similarity ? a.similarity > b.similarity
                                          : a.label < b.label;
    };
    k = std::min<size_t>(k, all.size());
    std::partial_sort(all.begin(), all.begin() + k, all.end(), better);
    all.resize(k);
    return all;
  }

  std::vector<Neighbour> SearchGraph(std::span<const float> q, size_t k) const {
    auto heap = graph_->searchKnn(q.data(), std::min(k, labels_.size()));
    std::vector<Neighbour> out(heap.size());
    // The heap pops the farthest first; InnerProductSpace distance = 1 - ip.
    for (size_t i = heap.size(); i-- > 0; heap.pop()) {
      out[i] = {heap.top().second, 1.0f - heap.top().first};
    }
    return out;
  }

  // The vector of labels_[i], from the dense matrix or the graph.
  std::vector<float> VectorAt(size_t i) const {
    if (graph_ == nullptr) {
      const float* p = data_.col(static_cast<Eigen::Index>(i)).data();
      return std::vector<float>(p, p + config_.dim);
    }
    return graph_->getDataByLabel<float>(labels_[i]);
  }

  // Builds a fresh graph from the live vectors; once it holds them the
  // dense matrix is freed: one copy of each vector, in the graph.
  Status BuildGraph() {
    try {
      auto g = std::make_unique<hnswlib::HierarchicalNSW<float>>(
          &space_, labels_.size() * 2, config_.hnsw_m,
          config_.hnsw_ef_construction, config_.seed);
      g->setEf(config_.hnsw_ef_search);
      for (size_t i = 0; i < labels_.size(); ++i) {
        g->addPoint(VectorAt(i).data(), labels_[i]);
      }
      graph_ = std::move(g);
      data_.resize(0, 0);
      deleted_ = 0;
    } catch (const std::exception& e) {
      return Status(
          StatusCode::kResourceExhausted,
          std::string("index: building the graph failed: ") + e.what());
    }
    return Status::Ok();
  }

  // Back to the exact scan: the dense matrix from the graph's vectors.
  void DropGraph() {
    Eigen::MatrixXf dense(config_.dim,
                          std::max<Eigen::Index>(64, labels_.size()));
    for (size_t i = 0; i < labels_.size(); ++i) {
      const std::vector<float> v = VectorAt(i);
      dense.col(static_cast<Eigen::Index>(i)) =
          Eigen::Map<const Eigen::VectorXf>(v.data(), config_.dim);
    }
    data_ = std::move(dense);
    graph_.reset();
    deleted_ = 0;
  }

  Status AddToGraph(uint64_t label, const float* v) {
    try {
      if (graph_->cur_element_count >= graph_->max_elements_) {
        graph_->resizeIndex(graph_->max_elements_ * 2);
      }
      graph_->addPoint(v, label);  // replaces and un-deletes an old label
    } catch (const std::exception& e) {
      return Status(StatusCode::kResourceExhausted,
                    std::string("index: graph insert failed: ") + e.what());
    }
    return Status::Ok();
  }

  // Deleted graph nodes keep their memory and slow searches down; rebuild
  // when they outnumber half the live ones, drop the graph when the store
  // shrank well below the switch-over size.
  void RemoveFromGraph(uint64_t label) {
    try {
      graph_->markDelete(label);
      ++deleted_;
    } catch (const std::exception&) {
      // Not in the graph: nothing to mark.
    }
    if (labels_.size() < config_.hnsw_min_size / 2) {
      DropGraph();
    } else if (deleted_ > labels_.size() / 2) {
      // The old graph answers until the new one is complete.
      (void)BuildGraph();
    }
  }

  IndexConfig config_;
  hnswlib::InnerProductSpace space_;
  // The space of a graph built by RunGraphBuild (it must outlive graph_).
  std::unique_ptr<hnswlib::InnerProductSpace> graph_space_;
  bool deferred_ = false;
  Eigen::MatrixXf data_;  // exact mode: dim × capacity, column i = labels_[i]
  std::vector<uint64_t> labels_;
  std::unordered_map<uint64_t, size_t> slot_of_;
  std::unique_ptr<hnswlib::HierarchicalNSW<float>> graph_;
  size_t deleted_ = 0;
};

// Layout of the file at `path` (index_codec.h) and, with a graph, the
// hnswlib saveIndex file it names. The graph file gets a new name per save
// and the meta file is replaced last, atomically: a crash mid-save leaves
// the previous pair intact.
Status DescriptorIndex::Impl::Save(const std::string& path,
                                   uint64_t tag) const {
  IndexMeta meta;
  meta.dim = static_cast<uint32_t>(config_.dim);
  meta.tag = tag;
  meta.labels = labels_;
  if (graph_ == nullptr) {
    meta.vectors.assign(data_.data(),
                        data_.data() + labels_.size() * config_.dim);
  } else {
    const auto now = std::chrono::steady_clock::now().time_since_epoch();
    meta.graph_file = std::filesystem::path(path).filename().string() + "." +
                      std::to_string(tag) + "-" + std::to_string(now.count()) +
                      ".hnsw";
    const std::string dir = std::filesystem::path(path).parent_path();
    const std::string graph_path =
        (dir.empty() ? "" : dir + "/") + meta.graph_file;
    try {
      graph_->saveIndex(graph_path + ".tmp");
    } catch (const std::exception& e) {
      return Internal(std::string("index: saving the graph failed: ") +
                      e.what());
    }
    IOM_ASSIGN_OR_RETURN(index_file::FileSum sum,
                         index_file::Checksum(graph_path + ".tmp"));
    meta.graph_size = sum.size;
    meta.graph_crc = sum.crc;
    IOM_RETURN_IF_ERROR(index_file::Commit(graph_path + ".tmp", graph_path));
  }
  IOM_RETURN_IF_ERROR(index_file::WriteAtomic(path, EncodeIndexMeta(meta)));
  index_file::RemoveSiblings(path, meta.graph_file);
  return Status::Ok();
}

Status DescriptorIndex::Impl::Load(const std::string& path, uint64_t* tag) {
  IOM_ASSIGN_OR_RETURN(std::string bytes, index_file::ReadAll(path));
  IOM_ASSIGN_OR_RETURN(IndexMeta meta, DecodeIndexMeta(bytes));
  if (static_cast<int>(meta.dim) != config_.dim) {
    return FailedPrecondition("index file " + path + " has " +
                              std::to_string(meta.dim) + " dims, expected " +
                              std::to_string(config_.dim));
  }
  std::unique_ptr<hnswlib::HierarchicalNSW<float>> graph;
  if (!meta.graph_file.empty()) {
    const std::string dir = std::filesystem::path(path).parent_path();
    const std::string graph_path =
        (dir.empty() ? "" : dir + "/") + meta.graph_file;
    IOM_ASSIGN_OR_RETURN(index_file::FileSum sum,
                         index_file::Checksum(graph_path));
    if (sum.size != meta.graph_size || sum.crc != meta.graph_crc) {
      return Status(StatusCode::kDataLoss,
                    "index file " + graph_path + ": size or CRC mismatch");
    }
    try {
      graph = std::make_unique<hnswlib::HierarchicalNSW<float>>(
          &space_, graph_path, false, meta.labels.size() * 2);
      graph->setEf(config_.hnsw_ef_search);
    } catch (const std::exception& e) {
      return Status(StatusCode::kDataLoss,
                    "index file " + graph_path + ": " + e.what());
    }
    if (graph->cur_element_count < meta.labels.size()) {
      return Status(StatusCode::kDataLoss,
                    "index file " + graph_path + ": fewer nodes than labels");
    }
  }
  labels_ = std::move(meta.labels);
  slot_of_.clear();
  for (size_t i = 0; i < labels_.size(); ++i) slot_of_[labels_[i]] = i;
  data_.resize(0, 0);
  if (graph == nullptr) {
    data_ = Eigen::Map<const Eigen::MatrixXf>(
        meta.vectors.data(), config_.dim,
        static_cast<Eigen::Index>(labels_.size()));
  }
  graph_ = std::move(graph);
  deleted_ = graph_ != nullptr ? graph_->cur_element_count - labels_.size() : 0;
  *tag = meta.tag;
  return Status::Ok();
}

DescriptorIndex::DescriptorIndex(const IndexConfig& config)
    : impl_(std::make_unique<Impl>(config)) {}
DescriptorIndex::~DescriptorIndex() = default;
Status DescriptorIndex::Add(uint64_t label, std::span<const float> vector) {
  return impl_->Add(label, vector);
}
bool DescriptorIndex::Remove(uint64_t label) { return impl_->Remove(label); }
std::vector<Neighbour> DescriptorIndex::Search(std::span<const float> query,
                                               size_t k) const {
  return impl_->Search(query, k);
}
bool DescriptorIndex::Holds(uint64_t label,
                            std::span<const float> vector) const {
  return impl_->Holds(label, vector);
}
void DescriptorIndex::DeferGraph() { impl_->DeferGraph(); }
bool DescriptorIndex::graph_deferred() const { return impl_->graph_deferred(); }
std::shared_ptr<DescriptorIndex::PendingGraph>
DescriptorIndex::StartGraphBuild() const {
  return impl_->StartGraphBuild();
}
void DescriptorIndex::RunGraphBuild(PendingGraph& b) {
  try {
    b.space = std::make_unique<hnswlib::InnerProductSpace>(b.config.dim);
    auto g = std::make_unique<hnswlib::HierarchicalNSW<float>>(
        b.space.get(), b.labels.size() * 2, b.config.hnsw_m,
        b.config.hnsw_ef_construction, b.config.seed);
    g->setEf(b.config.hnsw_ef_search);
    for (size_t i = 0; i < b.labels.size(); ++i) {
      g->addPoint(b.data.col(static_cast<Eigen::Index>(i)).data(), b.labels[i]);
    }
    b.graph = std::move(g);
  } catch (const std::exception& e) {
    b.status =
        Status(StatusCode::kResourceExhausted,
               std::string("index: building the graph failed: ") + e.what());
  }
  b.data.resize(0, 0);  // the copy is not needed any more
}
Status DescriptorIndex::FinishGraphBuild(PendingGraph* build) {
  return impl_->FinishGraphBuild(build);
}
void DescriptorIndex::Clear() {
  impl_ = std::make_unique<Impl>(impl_->config());
}
std::vector<uint64_t> DescriptorIndex::Labels() const {
  return impl_->Labels();
}
size_t DescriptorIndex::size() const { return impl_->size(); }
int DescriptorIndex::dim() const { return impl_->dim(); }
bool DescriptorIndex::using_hnsw() const { return impl_->using_hnsw(); }
size_t DescriptorIndex::MemoryBytes() const { return impl_->MemoryBytes(); }
Status DescriptorIndex::Save(const std::string& path, uint64_t tag) const {
  return impl_->Save(path, tag);
}
Status DescriptorIndex::Load(const std::string& path, uint64_t* tag) {
  // Loaded into a fresh Impl, swapped in only when complete: a failed load
  // leaves the index as it was.
  auto fresh = std::make_unique<Impl>(impl_->config());
  IOM_RETURN_IF_ERROR(fresh->Load(path, tag));
  impl_ = std::move(fresh);
  return Status::Ok();
}

}  // namespace iom::recog
