#include "server/recog/recognizer.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <shared_mutex>
#include <unordered_map>
#include <unordered_set>

#include "server/recog/cv_image.h"
#include "server/recog/decision.h"
#include "server/recog/embedder.h"
#include "server/recog/evidence.h"
#include "server/recog/features.h"
#include "server/recog/index.h"
#include "server/recog/index_file.h"
#include "server/recog/key_view_policy.h"
#include "server/recog/prepare.h"
#include "server/recog/verify.h"
#include "server/recog/view_cache.h"
#include "server/recog/view_state.h"
#include "server/recog/vote_index.h"

namespace iom::recog {
namespace {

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
  static const ScoreModel m{.bias = -7.601,
                            .w_global = 4.175,
                            .w_hue = 0,
                            .w_inliers = 2.985,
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
    evidence_ =
        EvidenceConfig{.verify = verify_,
                       .max_verifications = c.max_verifications,
                       .decisive_inliers = c.decisive_inliers,
                       .verify_after_decisive = c.verify_after_decisive};
    if (embedder_ != nullptr) {
      embedding_index_ = std::make_unique<DescriptorIndex>(
          IndexConfig{.dim = embedder_->dim(),
                      .hnsw_min_size = c.hnsw_min_views,
                      .seed = c.seed});
    }
    empty_bytes_ = MemoryBytesLocked();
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
  bool HoldsStoredView(int64_t instance_id, int64_t view_id, uint32_t crc) {
    std::unique_lock lock(mu_);
    auto it = views_.find(static_cast<uint64_t>(view_id));
    if (!loading_ || it == views_.end() ||
        it->second->instance_id != instance_id || it->second->blob_crc != crc) {
      return false;
    }
    unseen_.erase(it->first);
    ++unchanged_;
    return true;
  }
  size_t views_unchanged_since_save() const {
    std::shared_lock lock(mu_);
    return unchanged_;
  }
  void SetViewLoader(KeyViewLoader loader, size_t cache_bytes) {
    std::unique_lock lock(mu_);
    loader_ = std::move(loader);
    cache_ = std::make_unique<ViewCache>(cache_bytes);
  }
  uint64_t view_load_failures() const { return load_failures_.load(); }
  size_t ViewCacheBytes() const {
    return cache_ == nullptr ? 0 : cache_->bytes();
  }

 private:
  size_t MemoryBytesLocked() const;
  Status CheckBudgetLocked(const KeyView* key,
                           const KeyView& full = KeyView{}) const;
  Status CheckKeyFormat(const KeyView& key) const;
  std::vector<ViewPtr> Shortlist(const KeyView& query) const;
  double Global(const KeyView& query, const KeyView& view) const;
  Candidate Score(const KeyView& query, const StoredView& view) const;
  void RemoveViewLocked(uint64_t handle);
  Status Resolve(std::vector<ViewPtr>* views) const;
  Status LoadViewState(const std::string& path, uint64_t tag);
  Status SaveViewState(const std::string& path, uint64_t tag) const;
  std::vector<ViewPtr> ViewsOfInstance(int64_t instance_id) const;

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
  size_t empty_bytes_ = 0;  // MemoryBytesLocked() with no view
  // Compact mode (SetViewLoader): views_ holds compact views, full keys come
  // from cache_ or loader_. Set before the first AddView.
  KeyViewLoader loader_;
  std::unique_ptr<ViewCache> cache_;
  // Compact views loaded from a save that no AddView or HoldsStoredView has
  // named yet; FinishIndexLoad drops them (deleted since the save).
  std::unordered_set<uint64_t> unseen_;
  size_t unchanged_ = 0;  // HoldsStoredView answers true
  mutable std::atomic<uint64_t> load_failures_{0};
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
  // Compact mode (loader_ is set before any AddView): the indexes take what
  // they need from the full key, which then waits in the cache (a new view
  // is often verified soon). The blob's CRC tells a saved compact index
  // whether the store still holds this key (HoldsStoredView).
  const ViewPtr stored = loader_ ? std::make_shared<StoredView>(StoredView{
                                       instance_id, view_id, KeyView{},
                                       KeyViewBlobCrc(EncodeKeyView(key))})
                                 : ViewPtr(view);
  std::unique_lock lock(mu_);
  if (loading_) unseen_.erase(static_cast<uint64_t>(view_id));
  if (auto it = handle_of_view_.find(view_id); it != handle_of_view_.end()) {
    if (views_.at(it->second)->instance_id != instance_id) {
      return Conflict("key view " + std::to_string(view_id) +
                      " belongs to another instance");
    }
    RemoveViewLocked(it->second);
  } else {
    IOM_RETURN_IF_ERROR(CheckBudgetLocked(&stored->key, view->key));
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
  view_bytes_ += ViewBytes(stored->key);
  views_.emplace(handle, stored);
  if (cache_ != nullptr) cache_->Put(handle, view);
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
  if (cache_ != nullptr) cache_->Erase(handle);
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

std::vector<ViewPtr> Recognizer::Impl::ViewsOfInstance(
    int64_t instance_id) const {
  std::vector<ViewPtr> views;
  std::shared_lock lock(mu_);
  auto it = views_of_instance_.find(instance_id);
  if (it != views_of_instance_.end()) {
    for (uint64_t h : it->second) views.push_back(views_.at(h));
  }
  return views;
}

// Compact mode: replaces the compact views in *views by full ones, from the
// cache or one loader call per instance. A view that cannot be loaded is
// left out and counted; the first error is returned, the rest of the list
// stays usable. A loaded key is cached only while the compact view it was
// asked for is still the stored one (a replacement racing the load must not
// leave the old key in the cache).
Status Recognizer::Impl::Resolve(std::vector<ViewPtr>* views) const {
  if (!loader_) return Status::Ok();
  Status first = Status::Ok();
  std::unordered_map<int64_t, std::vector<size_t>> missing;  // by instance
  for (size_t i = 0; i < views->size(); ++i) {
    ViewPtr full = cache_->Find(static_cast<uint64_t>((*views)[i]->view_id));
    if (full != nullptr) {
      (*views)[i] = std::move(full);
    } else {
      missing[(*views)[i]->instance_id].push_back(i);
    }
  }
  std::vector<bool> drop(views->size(), false);
  for (const auto& [instance, positions] : missing) {
    StatusOr<std::vector<LoadedKeyView>> loaded = loader_(instance);
    std::unordered_map<int64_t, ViewPtr> by_id;
    if (loaded.ok()) {
      for (LoadedKeyView& l : *loaded) {
        if (!CheckKeyFormat(l.key).ok()) continue;
        if (embedder_ == nullptr) l.key.embedding.clear();
        by_id[l.view_id] = std::make_shared<StoredView>(
            StoredView{instance, l.view_id, std::move(l.key)});
      }
    }
    std::shared_lock lock(mu_);
    for (size_t p : positions) {
      const ViewPtr compact = (*views)[p];
      auto found = by_id.find(compact->view_id);
      if (found == by_id.end()) {
        drop[p] = true;
        if (first.ok()) {
          first = Status(
              loaded.ok() ? StatusCode::kNotFound : loaded.status().code(),
              "loading key view " + std::to_string(compact->view_id) +
                  " of instance " + std::to_string(instance) + ": " +
                  (loaded.ok() ? std::string("not in the store")
                               : loaded.status().message()));
        }
        continue;
      }
      (*views)[p] = found->second;
      auto now = views_.find(static_cast<uint64_t>(compact->view_id));
      if (now != views_.end() && now->second == compact) {
        cache_->Put(static_cast<uint64_t>(compact->view_id), found->second);
      }
    }
  }
  size_t kept = 0;
  for (size_t i = 0; i < views->size(); ++i) {
    if (!drop[i]) (*views)[kept++] = std::move((*views)[i]);
  }
  load_failures_.fetch_add(views->size() - kept);
  views->resize(kept);
  return first;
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
  Status load = Status::Ok();
  for (const KeyView& q : queries) {
    held.push_back(Shortlist(q));
    if (Status s = Resolve(&held.back()); load.ok()) load = s;
    lists.emplace_back();
    for (const ViewPtr& v : held.back()) {
      lists.back().push_back(ViewRef{v->instance_id, &v->key});
    }
  }
  r.candidates = GatherEvidence(
      queries, lists,
      [this](const KeyView& q, const KeyView& v) { return Global(q, v); },
      evidence_);
  // Compact mode: views the store could not give are left out; the reason
  // says so (a recall still answers from the others).
  const std::string load_note =
      load.ok() ? ""
                : "; some shortlisted key views left out: " + load.ToString();
  if (r.candidates.empty()) {
    r.reason = "no stored key views" + load_note;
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
  r.reason =
      std::string(r.hit ? "hit" : "miss") + ": best instance " +
      std::to_string(top.instance_id) + " confidence " + Fixed(r.confidence) +
      " (threshold " + Fixed(config_.accept_threshold) + "; global " +
      Fixed(top.global_similarity) + ", " + std::to_string(top.inliers) +
      " inliers, " + std::to_string(queries.size()) + " frame(s))" + load_note;
  return r;
}

bool Recognizer::Impl::IsNovelView(int64_t instance_id,
                                   const KeyView& key) const {
  std::vector<ViewPtr> views = ViewsOfInstance(instance_id);
  if (views.size() >= static_cast<size_t>(config_.max_views_per_instance)) {
    return false;
  }
  // A view that cannot be compared is not taken as novel.
  if (!Resolve(&views).ok()) return false;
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
  std::vector<ViewPtr> views = ViewsOfInstance(instance_id);
  IOM_RETURN_IF_ERROR(Resolve(&views));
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
Status Recognizer::Impl::CheckBudgetLocked(const KeyView* key,
                                           const KeyView& full) const {
  if (config_.max_index_bytes == 0) return Status::Ok();
  // What the views take: the empty indexes' fixed part (the vote tables'
  // bucket arrays, ~6 MB) is not the views', and the key cache is bounded
  // by its own budget.
  const size_t memory = MemoryBytesLocked();
  const size_t used = memory - std::min(memory, empty_bytes_);
  // What one more view adds: with its key, what the key takes (the stored
  // part, its vectors in the indexes, its vote entries); without, the
  // average view's.
  const size_t n = views_.size();
  size_t per_view = n == 0 ? 0 : used / n;
  if (key != nullptr) {
    const size_t votes =
        vote_index_ == nullptr
            ? 0
            : std::min<size_t>(full.keypoints.size(), kVoteMaxPerView) *
                  kVoteTables * sizeof(uint32_t);
    per_view = ViewBytes(*key) + votes +
               (full.global.size() + full.embedding.size()) * sizeof(float);
  }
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
  if (s.ok() && loader_) s = LoadViewState(path + ".views", tag);
  if (!s.ok()) {
    // Back to empty indexes: AddView rebuilds them.
    global_index_.Clear();
    if (embedding_index_ != nullptr) embedding_index_->Clear();
    return s;
  }
  loading_ = true;
  return Status::Ok();
}

// Compact mode: the views and vote tables as saved, so that a start
// decodes only the blobs that changed since (HoldsStoredView).
Status Recognizer::Impl::LoadViewState(const std::string& path, uint64_t tag) {
  IOM_ASSIGN_OR_RETURN(std::string bytes, index_file::ReadAll(path));
  IOM_ASSIGN_OR_RETURN(ViewState state, DecodeViewState(bytes));
  if (state.tag != tag || state.views.size() != global_index_.size()) {
    return Status(StatusCode::kDataLoss,
                  "saved index views are from another save");
  }
  if (vote_index_ != nullptr) {
    IOM_RETURN_IF_ERROR(vote_index_->Decode(state.votes));
  }
  for (const SavedView& v : state.views) {
    auto view = std::make_shared<StoredView>(StoredView{
        v.instance_id, static_cast<int64_t>(v.view_id), KeyView{}, v.blob_crc});
    view_bytes_ += ViewBytes(view->key);
    views_.emplace(v.view_id, std::move(view));
    handle_of_view_[static_cast<int64_t>(v.view_id)] = v.view_id;
    views_of_instance_[v.instance_id].push_back(v.view_id);
    unseen_.insert(v.view_id);
  }
  return Status::Ok();
}

Status Recognizer::Impl::SaveViewState(const std::string& path,
                                       uint64_t tag) const {
  ViewState state;
  state.tag = tag;
  state.views.reserve(views_.size());
  for (const auto& [handle, view] : views_) {
    state.views.push_back({handle, view->instance_id, view->blob_crc});
  }
  if (vote_index_ != nullptr) state.votes = vote_index_->Encode();
  return index_file::WriteAtomic(path, EncodeViewState(state));
}

size_t Recognizer::Impl::FinishIndexLoad() {
  std::unique_lock lock(mu_);
  loading_ = false;
  size_t dropped = unseen_.size();
  for (uint64_t handle : unseen_) RemoveViewLocked(handle);
  unseen_.clear();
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
  if (loader_) IOM_RETURN_IF_ERROR(SaveViewState(path + ".views", store_seq));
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
void Recognizer::SetViewLoader(KeyViewLoader loader, size_t cache_bytes) {
  impl_->SetViewLoader(std::move(loader), cache_bytes);
}
size_t Recognizer::views_unchanged_since_save() const {
  return impl_->views_unchanged_since_save();
}
bool Recognizer::HoldsStoredView(int64_t instance_id, int64_t view_id,
                                 uint32_t blob_crc) {
  return impl_->HoldsStoredView(instance_id, view_id, blob_crc);
}
uint64_t Recognizer::view_load_failures() const {
  return impl_->view_load_failures();
}
size_t Recognizer::ViewCacheBytes() const { return impl_->ViewCacheBytes(); }
Status Recognizer::CheckIndexBudget() const {
  return impl_->CheckIndexBudget();
}
size_t Recognizer::instance_count() const { return impl_->instance_count(); }
size_t Recognizer::view_count() const { return impl_->view_count(); }
const RecognizerConfig& Recognizer::config() const { return impl_->config(); }

}  // namespace iom::recog
