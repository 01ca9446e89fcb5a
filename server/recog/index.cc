#include "server/recog/index.h"

#include <hnswlib.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <unordered_map>

namespace iom::recog {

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
    if (graph_ != nullptr) return AddToGraph(label, v.data());
    if (labels_.size() >= config_.hnsw_min_size) return BuildGraph();
    return Status::Ok();
  }

  bool Remove(uint64_t label) {
    auto it = slot_of_.find(label);
    if (it == slot_of_.end()) return false;
    const size_t slot = it->second, last = labels_.size() - 1;
    if (slot != last) {
      data_.col(slot) = data_.col(last);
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

  size_t size() const { return labels_.size(); }
  int dim() const { return config_.dim; }
  bool using_hnsw() const { return graph_ != nullptr; }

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

  Status BuildGraph() {
    try {
      auto g = std::make_unique<hnswlib::HierarchicalNSW<float>>(
          &space_, labels_.size() * 2, config_.hnsw_m,
          config_.hnsw_ef_construction, config_.seed);
      g->setEf(config_.hnsw_ef_search);
      for (size_t i = 0; i < labels_.size(); ++i) {
        g->addPoint(data_.col(i).data(), labels_[i]);
      }
      graph_ = std::move(g);
      deleted_ = 0;
    } catch (const std::exception& e) {
      return Status(
          StatusCode::kResourceExhausted,
          std::string("index: building the graph failed: ") + e.what());
    }
    return Status::Ok();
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
      graph_.reset();
    } else if (deleted_ > labels_.size() / 2) {
      graph_.reset();
      if (!BuildGraph().ok()) graph_.reset();  // exact scan still answers
    }
  }

  IndexConfig config_;
  hnswlib::InnerProductSpace space_;
  Eigen::MatrixXf data_;  // dim × capacity, column i = labels_[i]
  std::vector<uint64_t> labels_;
  std::unordered_map<uint64_t, size_t> slot_of_;
  std::unique_ptr<hnswlib::HierarchicalNSW<float>> graph_;
  size_t deleted_ = 0;
};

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
size_t DescriptorIndex::size() const { return impl_->size(); }
int DescriptorIndex::dim() const { return impl_->dim(); }
bool DescriptorIndex::using_hnsw() const { return impl_->using_hnsw(); }

}  // namespace iom::recog
