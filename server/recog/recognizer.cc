#include "server/recog/recognizer.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <shared_mutex>
#include <unordered_map>

#include "server/recog/cv_image.h"
#include "server/recog/decision.h"
#include "server/recog/embedder.h"
#include "server/recog/evidence.h"
#include "server/recog/features.h"
#include "server/recog/index.h"
#include "server/recog/key_view_policy.h"
#include "server/recog/prepare.h"
#include "server/recog/verify.h"
#include "server/recog/vote_index.h"

namespace iom::recog {
namespace {

struct StoredView {
  int64_t instance_id;
  int64_t view_id;
  KeyView key;
};
using ViewPtr = std::shared_ptr<const StoredView>;

double Dot(const std::vector<float>& a, const std::vector<float>& b) {
  if (a.size() != b.size()) return 0;
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += double{a[i]} * b[i];
  return s;
}

// Histogram intersection (Swain & Ballard) of the colour histograms behind
// two global descriptors: entries are sqrt(h / sum h), so h = v^2. It
// tolerates clutter better than the cosine the index ranks by, because
// background colours found in only one frame cost nothing beyond their mass.
double Intersection(const std::vector<float>& a, const std::vector<float>& b) {
  if (a.size() != b.size()) return 0;
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    s += std::min(double{a[i]} * a[i], double{b[i]} * b[i]);
  }
  return s;
}

// Heap bytes of one stored key (vectors, keypoints, descriptors) plus the
// StoredView, its shared_ptr control block and the three map entries.
size_t ViewBytes(const KeyView& k) {
  constexpr size_t kOverhead = sizeof(StoredView) + 3 * 48;
  return (k.global.capacity() + k.embedding.capacity()) * sizeof(float) +
         k.keypoints.capacity() * sizeof(Keypoint) + k.descriptors.capacity() +
         k.shape.capacity() + k.embedder_id.capacity() + kOverhead;
}

std::string Fixed(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3f", v);
  return buf;
}

// Score (novelty and key-view choice) stays on the scale novelty_threshold
// was set on (0.9999: about 90 shared inliers at similar colour), whatever
// the recall decision's calibration: the pair model fitted on rendered
// views before the decision was recalibrated on photographs.
const ScoreModel& NoveltyScale() {
  static const ScoreModel m{
      .bias = -7.601, .w_global = 4.175, .w_hue = 0, .w_inliers = 2.985,
      .w_area = 0.853};
  return m;
}

Status CheckConfig(const RecognizerConfig& c) {
  if (c.shortlist_size < 1 || c.max_candidates < 1 ||
      c.max_views_per_instance < 1 || c.max_verifications < 1 ||
      c.max_frames < 1 || c.verify_after_decisive < 0) {
    return InvalidArgument(
        "recognizer: shortlist_size, max_candidates, max_views_per_instance, "
        "max_verifications and max_frames must be >= 1, "
        "verify_after_decisive >= 0");
  }
  if (!(c.accept_threshold >= 0 && c.accept_threshold <= 1) ||
      !(c.embedding_weight >= 0 && c.embedding_weight <= 1)) {
    return InvalidArgument(
        "recognizer: accept_threshold and embedding_weight must be in [0,1]");
  }
  if (c.key.max_features < 1 || c.key.work_max_side < 32 ||
      c.key.work_min_side < 1 || c.key.work_min_side > c.key.work_max_side) {
    return InvalidArgument("recognizer: bad key feature settings");
  }
  return Status::Ok();
}

}  // namespace

class Recognizer::Impl {
 public:
  Impl(const RecognizerConfig& c, std::unique_ptr<OnnxEmbedder> embedder)
      : config_(c),
        embedder_(std::move(embedder)),
        global_index_(IndexConfig{.dim = kGlobalDims,
                                  .hnsw_min_size = c.hnsw_min_views,
                                  .seed = c.seed}) {
    if (c.key.local_kind == LocalFeatureKind::kOrb) {
      vote_index_ = std::make_unique<VoteIndex>(VoteIndexConfig{
          .descriptor_bytes = DescriptorBytes(LocalFeatureKind::kOrb),
          .tables = kVoteTables,
          .bits = kVoteBits,
          .max_per_view = kVoteMaxPerView,
          .seed = c.seed});
    }
    verify_.ratio = c.match_ratio;
    verify_.reproj_threshold = c.reproj_threshold_px;
    evidence_ = EvidenceConfig{.verify = verify_,
                               .max_verifications = c.max_verifications,
                               .decisive_inliers = c.decisive_inliers,
                               .verify_after_decisive =
                                   c.verify_after_decisive};
    if (embedder_ != nullptr) {
      embedding_index_ = std::make_unique<DescriptorIndex>(
          IndexConfig{.dim = embedder_->dim(),
                      .hnsw_min_size = c.hnsw_min_views,
                      .seed = c.seed});
    }
  }

  StatusOr<PreparedImage> Prepare(std::string_view bytes,
                                  const PrepareOptions& options) const;
  Status AddView(int64_t instance_id, int64_t view_id, const KeyView& key);
  void RemoveInstance(int64_t instance_id);
  Recognition Recognize(std::span<const KeyView> queries) const;
  bool IsNovelView(int64_t instance_id, const KeyView& key) const;
  StatusOr<KeyViewDecision> DecideKeyView(int64_t instance_id,
                                          const KeyView& key) const;
  void RemoveView(int64_t view_id);

  size_t instance_count() const {
    std::shared_lock lock(mu_);
    return views_of_instance_.size();
  }
  size_t view_count() const {
    std::shared_lock lock(mu_);
    return views_.size();
  }
  const RecognizerConfig& config() const { return config_; }

  Status LoadIndex(const std::string& path, uint64_t store_seq);
  size_t FinishIndexLoad();
  Status SaveIndex(const std::string& path, uint64_t store_seq) const;
  size_t IndexMemoryBytes() const {
    std::shared_lock lock(mu_);
    return MemoryBytesLocked();
  }
  uint64_t views_refused() const { return views_refused_.load(); }
  Status CheckIndexBudget() const {
    std::shared_lock lock(mu_);
    return CheckBudgetLocked(nullptr);
  }
  void DeferIndexGraph() {
    std::unique_lock lock(mu_);
    global_index_.DeferGraph();
    if (embedding_index_ != nullptr) embedding_index_->DeferGraph();
  }
  Status BuildIndexGraph();
  bool index_complete() const {
    std::shared_lock lock(mu_);
    return !loading_ && !global_index_.graph_deferred();
  }

 private:
  size_t MemoryBytesLocked() const;
  Status CheckBudgetLocked(const KeyView* key) const;
  Status CheckKeyFormat(const KeyView& key) const;
  std::vector<ViewPtr> Shortlist(const KeyView& query) const;
  double Global(const KeyView& query, const KeyView& view) const;
  Candidate Score(const KeyView& query, const StoredView& view) const;
  void RemoveViewLocked(uint64_t handle);

  const RecognizerConfig config_;
  const std::unique_ptr<OnnxEmbedder> embedder_;
  VerifyConfig verify_;
  EvidenceConfig evidence_;

  mutable std::shared_mutex mu_;
  // Guarded by mu_. Views are addressed by a handle, the label in the
  // indexes: the view id as uint64, so that a saved index (LoadIndex) names
  // the same views after a restart.
  DescriptorIndex global_index_;
  std::unique_ptr<DescriptorIndex> embedding_index_;
  std::unique_ptr<VoteIndex> vote_index_;  // ORB keys only
  std::unordered_map<uint64_t, ViewPtr> views_;
  std::unordered_map<int64_t, uint64_t> handle_of_view_;
  std::unordered_map<int64_t, std::vector<uint64_t>> views_of_instance_;
  size_t view_bytes_ = 0;  // keys of views_, see ViewBytes
  // Between LoadIndex and FinishIndexLoad: AddView skips views the loaded
  // indexes already hold.
  bool loading_ = false;
  mutable std::atomic<uint64_t> views_refused_{0};
};

StatusOr<PreparedImage> Recognizer::Impl::Prepare(
    std::string_view bytes, const PrepareOptions& options) const {
  return PrepareFrame(bytes, options, config_, embedder_.get());
}

Status Recognizer::Impl::CheckKeyFormat(const KeyView& key) const {
  if (key.global.size() != static_cast<size_t>(kGlobalDims)) {
    return FailedPrecondition("key view has a global descriptor of " +
                              std::to_string(key.global.size()) +
                              " dims, this build uses " +
                              std::to_string(kGlobalDims));
  }
  if (key.local_kind != config_.key.local_kind ||
      key.descriptors.size() !=
          key.keypoints.size() * DescriptorBytes(key.local_kind)) {
    return FailedPrecondition(
        "key view has " + std::string(LocalFeatureKindName(key.local_kind)) +
        " local features, the recognizer uses " +
        std::string(LocalFeatureKindName(config_.key.local_kind)));
  }
  if (embedder_ != nullptr &&
      (key.embedder_id != embedder_->id() ||
       static_cast<int>(key.embedding.size()) != embedder_->dim())) {
    return FailedPrecondition("key view embedding is not from model " +
                              embedder_->id());
  }
  return Status::Ok();
}

Status Recognizer::Impl::AddView(int64_t instance_id, int64_t view_id,
                                 const KeyView& key) {
  IOM_RETURN_IF_ERROR(CheckKeyFormat(key));
  auto view =
      std::make_shared<StoredView>(StoredView{instance_id, view_id, key});
  if (embedder_ == nullptr) view->key.embedding.clear();
  std::unique_lock lock(mu_);
  if (auto it = handle_of_view_.find(view_id); it != handle_of_view_.end()) {
    if (views_.at(it->second)->instance_id != instance_id) {
      return Conflict("key view " + std::to_string(view_id) +
                      " belongs to another instance");
    }
    RemoveViewLocked(it->second);
  } else {
    IOM_RETURN_IF_ERROR(CheckBudgetLocked(&view->key));
  }
  const uint64_t handle = static_cast<uint64_t>(view_id);
  if (!(loading_ && global_index_.Holds(handle, view->key.global))) {
    IOM_RETURN_IF_ERROR(global_index_.Add(handle, view->key.global));
  }
  if (embedding_index_ != nullptr &&
      !(loading_ && embedding_index_->Holds(handle, view->key.embedding))) {
    Status s = embedding_index_->Add(handle, view->key.embedding);
    if (!s.ok()) {
      global_index_.Remove(handle);
      return s;
    }
  }
  if (vote_index_ != nullptr) {
    vote_index_->Add(handle, view->key.descriptors.data(),
                     view->key.keypoints.size());
  }
  view_bytes_ += ViewBytes(view->key);
  views_.emplace(handle, std::move(view));
  handle_of_view_[view_id] = handle;
  views_of_instance_[instance_id].push_back(handle);
  return Status::Ok();
}

void Recognizer::Impl::RemoveViewLocked(uint64_t handle) {
  auto it = views_.find(handle);
  if (it == views_.end()) return;
  const ViewPtr view = it->second;
  view_bytes_ -= ViewBytes(view->key);
  views_.erase(it);
  handle_of_view_.erase(view->view_id);
  global_index_.Remove(handle);
  if (embedding_index_ != nullptr) embedding_index_->Remove(handle);
  if (vote_index_ != nullptr) vote_index_->Remove(handle);
  auto inst = views_of_instance_.find(view->instance_id);
  if (inst == views_of_instance_.end()) return;
  std::erase(inst->second, handle);
  if (inst->second.empty()) views_of_instance_.erase(inst);
}

void Recognizer::Impl::RemoveInstance(int64_t instance_id) {
  std::unique_lock lock(mu_);
  auto it = views_of_instance_.find(instance_id);
  if (it == views_of_instance_.end()) return;
  const std::vector<uint64_t> handles = it->second;
  for (uint64_t h : handles) RemoveViewLocked(h);
}

// The colour list, the embedding list and the shared-feature list,
// interleaved so that a verification budget spent in order samples each
// list's most promising views first; duplicates dropped.
std::vector<ViewPtr> Recognizer::Impl::Shortlist(const KeyView& query) const {
  std::shared_lock lock(mu_);
  const size_t k = static_cast<size_t>(config_.shortlist_size);
  std::vector<std::vector<uint64_t>> lists(1);
  for (const Neighbour& n : global_index_.Search(query.global, k)) {
    lists[0].push_back(n.label);
  }
  if (embedding_index_ != nullptr && !query.embedding.empty()) {
    // The CNN and the colour descriptor fail differently: verify both lists.
    lists.emplace_back();
    for (const Neighbour& n : embedding_index_->Search(query.embedding, k)) {
      lists.back().push_back(n.label);
    }
  }
  if (vote_index_ != nullptr && !query.keypoints.empty()) {
    lists.push_back(vote_index_->Search(query.descriptors.data(),
                                        query.keypoints.size(), k));
  }
  std::vector<ViewPtr> out;
  for (size_t rank = 0; rank < k; ++rank) {
    for (const std::vector<uint64_t>& list : lists) {
      if (rank >= list.size()) continue;
      auto it = views_.find(list[rank]);
      if (it == views_.end()) continue;
      if (std::find(out.begin(), out.end(), it->second) == out.end()) {
        out.push_back(it->second);
      }
    }
  }
  return out;
}

double Recognizer::Impl::Global(const KeyView& query,
                                const KeyView& view) const {
  double g = Intersection(query.global, view.global);
  if (embedder_ != nullptr && query.embedder_id == view.embedder_id) {
    g = (1 - config_.embedding_weight) * g +
        config_.embedding_weight * Dot(query.embedding, view.embedding);
  }
  return g;
}

Candidate Recognizer::Impl::Score(const KeyView& query,
                                  const StoredView& view) const {
  const LocalMatch m = VerifyLocal(query, view.key, verify_);
  Candidate c{view.instance_id, 0, Global(query, view.key), m.inliers,
              m.inlier_area};
  c.distinct_inliers = m.inliers;  // one view: no gallery to share with
  c.score = 1.0 / (1.0 + std::exp(-PairLogit(NoveltyScale(), c)));
  return c;
}

Recognition Recognizer::Impl::Recognize(
    std::span<const KeyView> queries) const {
  Recognition r;
  if (queries.size() > static_cast<size_t>(config_.max_frames)) {
    queries = queries.first(config_.max_frames);
  }
  // Shortlisted views stay alive through these pointers while verification
  // runs unlocked.
  std::vector<std::vector<ViewPtr>> held;
  std::vector<std::vector<ViewRef>> lists;
  for (const KeyView& q : queries) {
    held.push_back(Shortlist(q));
    lists.emplace_back();
    for (const ViewPtr& v : held.back()) {
      lists.back().push_back(ViewRef{v->instance_id, &v->key});
    }
  }
  r.candidates = GatherEvidence(
      queries, lists,
      [this](const KeyView& q, const KeyView& v) { return Global(q, v); },
      evidence_);
  if (r.candidates.empty()) {
    r.reason = "no stored key views";
    return r;
  }
  r.confidence = DecideBest(config_.score, &r.candidates);
  r.hit = Accept(config_.score, r.candidates, r.confidence,
                 config_.accept_threshold);
  if (r.candidates.size() > static_cast<size_t>(config_.max_candidates)) {
    r.candidates.resize(config_.max_candidates);
  }
  const Candidate& top = r.candidates.front();
  if (r.hit) r.instance_id = top.instance_id;
  r.reason = std::string(r.hit ? "hit" : "miss") + ": best instance " +
             std::to_string(top.instance_id) + " confidence " +
             Fixed(r.confidence) + " (threshold " +
             Fixed(config_.accept_threshold) + "; global " +
             Fixed(top.global_similarity) + ", " + std::to_string(top.inliers) +
             " inliers, " + std::to_string(queries.size()) + " frame(s))";
  return r;
}

bool Recognizer::Impl::IsNovelView(int64_t instance_id,
                                   const KeyView& key) const {
  std::vector<ViewPtr> views;
  {
    std::shared_lock lock(mu_);
    auto it = views_of_instance_.find(instance_id);
    if (it != views_of_instance_.end()) {
      if (it->second.size() >=
          static_cast<size_t>(config_.max_views_per_instance)) {
        return false;
      }
      for (uint64_t h : it->second) views.push_back(views_.at(h));
    }
  }
  for (const ViewPtr& v : views) {
    if (Score(key, *v).score >= config_.novelty_threshold) return false;
  }
  return CheckKeyFormat(key).ok();
}

// Scores the new view against each stored view of the instance, and the
// stored views against each other when the cap makes one of them go.
StatusOr<KeyViewDecision> Recognizer::Impl::DecideKeyView(
    int64_t instance_id, const KeyView& key) const {
  IOM_RETURN_IF_ERROR(CheckKeyFormat(key));
  std::vector<ViewPtr> views;
  {
    std::shared_lock lock(mu_);
    auto it = views_of_instance_.find(instance_id);
    if (it != views_of_instance_.end()) {
      for (uint64_t h : it->second) views.push_back(views_.at(h));
    }
  }
  std::vector<StoredViewSimilarity> sims(views.size());
  for (size_t i = 0; i < views.size(); ++i) {
    sims[i].view_id = views[i]->view_id;
    sims[i].to_new = Score(key, *views[i]).score;
  }
  const int cap = config_.max_views_per_instance;
  if (NeedsSiblings(sims, cap, config_.novelty_threshold)) {
    for (size_t i = 0; i < views.size(); ++i) {
      for (size_t j = i + 1; j < views.size(); ++j) {
        const double s = Score(views[i]->key, *views[j]).score;
        for (size_t k : {i, j}) {
          sims[k].nearest_sibling = std::max(sims[k].nearest_sibling, s);
          sims[k].mean_sibling += s / static_cast<double>(views.size() - 1);
        }
      }
    }
  }
  return ChooseKeyView(sims, cap, config_.novelty_threshold);
}

void Recognizer::Impl::RemoveView(int64_t view_id) {
  std::unique_lock lock(mu_);
  auto it = handle_of_view_.find(view_id);
  if (it != handle_of_view_.end()) RemoveViewLocked(it->second);
}

size_t Recognizer::Impl::MemoryBytesLocked() const {
  size_t bytes = view_bytes_ + global_index_.MemoryBytes();
  if (embedding_index_ != nullptr) bytes += embedding_index_->MemoryBytes();
  if (vote_index_ != nullptr) bytes += vote_index_->MemoryBytes();
  return bytes;
}

// Refuses rather than evicts: which views a robot can do without is not the
// recognizer's call (docs/recognition.md#scale).
Status Recognizer::Impl::CheckBudgetLocked(const KeyView* key) const {
  if (config_.max_index_bytes == 0) return Status::Ok();
  const size_t used = MemoryBytesLocked();
  // The view's key plus its share of the indexes, as the average view.
  const size_t per_view = views_.empty()
                              ? (key != nullptr ? ViewBytes(*key) : 0)
                              : (used + views_.size() - 1) / views_.size();
  if (used + per_view <= config_.max_index_bytes) return Status::Ok();
  views_refused_.fetch_add(1);
  return Status(
      StatusCode::kStorageFull,
      "recognition index memory budget reached: " + std::to_string(used >> 20) +
          " MiB of " + std::to_string(config_.max_index_bytes >> 20) +
          " MiB in " + std::to_string(views_.size()) +
          " key views; delete instances or raise "
          "--max-index-memory-mb");
}

Status Recognizer::Impl::LoadIndex(const std::string& path,
                                   uint64_t store_seq) {
  std::unique_lock lock(mu_);
  if (!views_.empty()) {
    return FailedPrecondition("recognizer: LoadIndex after AddView");
  }
  uint64_t tag = 0;
  Status s = global_index_.Load(path + ".global", &tag);
  if (s.ok() && tag > store_seq) {
    s = FailedPrecondition("saved index is newer than the store (change seq " +
                           std::to_string(tag) + " > " +
                           std::to_string(store_seq) +
                           "): a store restored from a backup");
  }
  if (s.ok() && embedding_index_ != nullptr) {
    uint64_t embedding_tag = 0;
    s = embedding_index_->Load(path + ".embedding", &embedding_tag);
    if (s.ok() && embedding_tag != tag) {
      s = Status(StatusCode::kDataLoss,
                 "saved embedding index is from another save");
    }
  }
  if (!s.ok()) {
    // Back to empty indexes: AddView rebuilds them.
    global_index_.Clear();
    if (embedding_index_ != nullptr) embedding_index_->Clear();
    return s;
  }
  loading_ = true;
  return Status::Ok();
}

size_t Recognizer::Impl::FinishIndexLoad() {
  std::unique_lock lock(mu_);
  loading_ = false;
  size_t dropped = 0;
  for (uint64_t label : global_index_.Labels()) {
    if (views_.count(label) == 0) dropped += global_index_.Remove(label);
  }
  if (embedding_index_ != nullptr) {
    for (uint64_t label : embedding_index_->Labels()) {
      if (views_.count(label) == 0) embedding_index_->Remove(label);
    }
  }
  return dropped;
}

Status Recognizer::Impl::BuildIndexGraph() {
  std::vector<DescriptorIndex*> indexes{&global_index_};
  if (embedding_index_ != nullptr) indexes.push_back(embedding_index_.get());
  Status result = Status::Ok();
  for (DescriptorIndex* index : indexes) {
    std::shared_ptr<DescriptorIndex::PendingGraph> build;
    {
      std::shared_lock lock(mu_);
      build = index->StartGraphBuild();
    }
    if (build != nullptr) DescriptorIndex::RunGraphBuild(*build);
    std::unique_lock lock(mu_);
    Status s = index->FinishGraphBuild(build.get());
    if (result.ok()) result = s;
  }
  return result;
}

Status Recognizer::Impl::SaveIndex(const std::string& path,
                                   uint64_t store_seq) const {
  std::shared_lock lock(mu_);
  if (loading_) return FailedPrecondition("recognizer: index still loading");
  IOM_RETURN_IF_ERROR(global_index_.Save(path + ".global", store_seq));
  if (embedding_index_ != nullptr) {
    IOM_RETURN_IF_ERROR(embedding_index_->Save(path + ".embedding", store_seq));
  }
  return Status::Ok();
}

StatusOr<std::unique_ptr<Recognizer>> Recognizer::Create(
    const RecognizerConfig& config) {
  IOM_RETURN_IF_ERROR(CheckConfig(config));
  std::unique_ptr<OnnxEmbedder> embedder;
  if (!config.onnx_model_path.empty()) {
    EmbedderConfig ec;
    ec.model_path = config.onnx_model_path;
    ec.input_size = config.onnx_input_size;
    IOM_ASSIGN_OR_RETURN(embedder, OnnxEmbedder::Load(ec));
  }
  return std::unique_ptr<Recognizer>(
      new Recognizer(std::make_unique<Impl>(config, std::move(embedder))));
}

Recognizer::Recognizer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Recognizer::~Recognizer() = default;
StatusOr<PreparedImage> Recognizer::Prepare(
    std::string_view image_bytes, const PrepareOptions& options) const {
  return impl_->Prepare(image_bytes, options);
}
Status Recognizer::AddView(int64_t instance_id, int64_t view_id,
                           const KeyView& key) {
  return impl_->AddView(instance_id, view_id, key);
}
void Recognizer::RemoveInstance(int64_t instance_id) {
  impl_->RemoveInstance(instance_id);
}
Recognition Recognizer::Recognize(const KeyView& query) const {
  return impl_->Recognize(std::span<const KeyView>(&query, 1));
}
Recognition Recognizer::Recognize(std::span<const KeyView> queries) const {
  return impl_->Recognize(queries);
}
bool Recognizer::IsNovelView(int64_t instance_id, const KeyView& key) const {
  return impl_->IsNovelView(instance_id, key);
}
StatusOr<KeyViewDecision> Recognizer::DecideKeyView(int64_t instance_id,
                                                    const KeyView& key) const {
  return impl_->DecideKeyView(instance_id, key);
}
void Recognizer::RemoveView(int64_t view_id) { impl_->RemoveView(view_id); }
Status Recognizer::LoadIndex(const std::string& path, uint64_t store_seq) {
  return impl_->LoadIndex(path, store_seq);
}
size_t Recognizer::FinishIndexLoad() { return impl_->FinishIndexLoad(); }
void Recognizer::DeferIndexGraph() { impl_->DeferIndexGraph(); }
Status Recognizer::BuildIndexGraph() { return impl_->BuildIndexGraph(); }
bool Recognizer::index_complete() const { return impl_->index_complete(); }
Status Recognizer::SaveIndex(const std::string& path,
                             uint64_t store_seq) const {
  return impl_->SaveIndex(path, store_seq);
}
size_t Recognizer::IndexMemoryBytes() const {
  return impl_->IndexMemoryBytes();
}
uint64_t Recognizer::views_refused() const { return impl_->views_refused(); }
Status Recognizer::CheckIndexBudget() const {
  return impl_->CheckIndexBudget();
}
size_t Recognizer::instance_count() const { return impl_->instance_count(); }
size_t Recognizer::view_count() const { return impl_->view_count(); }
const RecognizerConfig& Recognizer::config() const { return impl_->config(); }

}  // namespace iom::recog
