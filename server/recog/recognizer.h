// Recognizer: instance recognition for recall and encounters.
//
// Given a camera frame, Prepare gates and decodes it, looks for a QR code
// (an explicit key) and computes the built-in key view (see key_view.h).
// Recognize compares a key view with the stored ones in three steps:
//   1. shortlist the `shortlist_size` most similar stored views by global
//      descriptor (exact Eigen scan, hnswlib past `hnsw_min_views`), plus
//      as many by shared local features (vote_index.h);
//   2. verify each with local-feature matching and a homography
//      (USAC MAGSAC++), counting inliers;
//   3. fuse global similarity g and inliers n into one calibrated score
//      p = 1 / (1 + exp(-(bias + w_global*g + w_inliers*ln(1+n) +
//      w_area*ln(a + floor)))), a the inliers' share of the frame, take the
//      best view per instance, and call a hit when the best instance's p
//      reaches `accept_threshold`. Otherwise it is a miss (unknown object):
//      an unknown recalled as a known instance costs more than a miss.
// The weights and the threshold are calibrated on real photographs by
// bench/recog (docs/recognition.md gives the figures and how to rerun).
//
// No HTTP, no storage: the daemon persists EncodeKeyView blobs and
// key_view_jpeg and calls AddView for each at start.
//
// Thread-safety: all methods may be called concurrently. Recognize and
// IsNovelView take a shared lock only while shortlisting and copy
// reference-counted views out, so verification runs unlocked; AddView and
// RemoveInstance take the exclusive lock briefly. A Recognize racing a
// RemoveInstance may still name the instance being removed.
#ifndef IOM_SERVER_RECOG_RECOGNIZER_H_
#define IOM_SERVER_RECOG_RECOGNIZER_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "proto/frame.h"
#include "proto/status.h"
#include "server/recog/image.h"
#include "server/recog/key_view.h"
#include "server/recog/view_cache.h"

namespace iom::recog {

// The decision (server/recog/decision.h):
//  - pair score of one instance, used to rank: u = bias + w_global*g +
//    w_hue*h + w_inliers*ln(1+n) + w_area*ln(a + area_floor), g the colour
//    intersection, h the hue-marginal intersection (tolerates lighting), n
//    the distinct verified inliers (Candidate), a their area;
//  - confidence that the best instance is the query's: sigma(accept_bias +
//    accept_pair*u1 + accept_margin*(g1 - g2) + accept_hue_margin*(h1 - h2)
//    + accept_rival*ln(1+n2)), judged against the strongest other
//    instance on each kind of evidence (g2, h2 at least runner_up_floor),
//    so the same colour is weaker evidence in a crowded part of the store;
//  - and two rules (below) that accept on one kind of evidence alone.
// Defaults: maximum-likelihood fits on COIL photographs
// (../shared/data/coil-dev), threshold chosen with objects held out
// (iom-recog-bench --calibrate; docs/recognition.md).
struct ScoreModel {
  double bias = -0.368;
  double w_global = 4.961;
  double w_hue = 3.405;
  double w_inliers = 1.246;
  // Inliers confined to a small patch (a keypad, a logo, floor tiles many
  // objects share) are weaker evidence: the term is ln(area + area_floor)
  // with area the inliers' bounding box over the frame.
  double w_area = 0.865;
  double area_floor = 0.005;
  double accept_bias = -1.728;
  double accept_pair = 0.941;
  double accept_margin = 2.452;
  double accept_hue_margin = -0.828;
  double accept_rival = 0.003;
  // Colour similarity of an unrelated object (median over unrelated COIL
  // pairs): the runner-up when the store holds fewer than two instances.
  double runner_up_floor = 0.3;
  // Besides confidence >= accept_threshold, two kinds of evidence are
  // decisive on their own (a hit when either holds), each judged against
  // the strongest rival instance on the same kind of evidence:
  //  - verified: the best instance has at least verified_inliers
  //    *distinct* inliers (Candidate::distinct_inliers: structure that
  //    other instances match as well, such as a font or a keypad shared by
  //    a product line, does not count) and every other instance fewer than
  //    half its inliers (a look-alike that verifies as well is not told
  //    apart);
  //  - appearance, for small, weakly textured or turned objects that never
  //    verify: colour g1 >= colour_min, g1 - g2 >= colour_margin over the
  //    most similar other instance, and no other instance verified.
  // 0 disables a rule (verified_inliers) / colour_min > 1 disables it.
  // Without the distinct count, the verified rule accepted unknown
  // rendered instances in the simulator on shared text and scene structure
  // (iom-recog-bench --sim: 4 of 80); with it, none (docs/recognition.md).
  int verified_inliers = 15;
  double colour_min = 0.85;
  double colour_margin = 0.05;
  // The appearance rule with a second cue: a lower colour floor
  // shape_colour_min (same margin, nothing verified) when the edge
  // orientations agree too: shape similarity >= shape_min and more than
  // shape_margin above every other instance's (colour look-alikes differ
  // in shape). > 1 disables; off by default: held out it accepted unknown
  // objects (docs/recognition.md, "a second appearance cue").
  double shape_colour_min = 2.0;
  double shape_min = 1.0;
  double shape_margin = 0.0;
};

// The frame vocabulary of proto/frame.h: whether Prepare looks for a QR
// code, and the part of the frame the object occupies (the key is computed
// on it, the rest of the frame is at most context).
using QrMode = ::iom::QrMode;
using ::iom::ParseQrMode;
using ::iom::QrModeName;
using Region = ::iom::FrameRegion;
using RegionBox = ::iom::FrameRegion::Box;

struct RecognizerConfig {
  KeyConfig key;
  ImageLimits limits;
  ScoreModel score;
  // Whether Prepare computes the edge-orientation cue (KeyView::shape,
  // shape_cue.h) the second-cue rule of ScoreModel needs. Off: measured,
  // not shipped (docs/recognition.md, "a second appearance cue").
  bool shape_cue = false;
  // Hit when the confidence of the best instance reaches this: the single
  // source of the default (the daemon's --accept-threshold and the memory
  // layer take it from here). Chosen with objects held out so that at most
  // 1% of unknown queries are accepted (docs/recognition.md).
  double accept_threshold = 0.95;
  int shortlist_size = 16;  // per list (colour, shared features)
  // Verification budget of one recall over all its frames (~1.1 ms each):
  // bounds p99. Once one verification is decisive (decisive_inliers
  // inliers), only verify_after_decisive more are run, for look-alikes.
  int max_verifications = 32;
  int decisive_inliers = 40;
  int verify_after_decisive = 3;
  // Frames fused in one recall; more are ignored.
  int max_frames = 8;
  int max_candidates = 5;  // runners-up reported
  size_t hnsw_min_views = 50'000;
  // IsNovelView: at most this many key views per instance, and a view whose
  // fused score against an existing view of the instance reaches
  // novelty_threshold adds nothing (0.9999: about 90 shared inliers at
  // similar colour, i.e. nearly the same viewpoint).
  int max_views_per_instance = 8;
  double novelty_threshold = 0.9999;
  // Verification.
  double match_ratio = 0.8;
  double reproj_threshold_px = 6.0;
  // Optional CNN embedder (ONNX via cv::dnn). Empty: built-in key only.
  // With a model, the global term is
  // (1 - embedding_weight) * colour + embedding_weight * cnn cosine.
  std::string onnx_model_path;
  int onnx_input_size = 224;
  double embedding_weight = 0.5;
  QrMode qr_mode = QrMode::kAuto;  // deployment default
  // key_view_jpeg: longest side and quality.
  int key_view_jpeg_max_side = 640;
  int key_view_jpeg_quality = 85;
  uint64_t seed = 42;  // hnswlib level generator
  // Memory budget of the recognition index in bytes (IndexMemoryBytes);
  // 0: none. Past it AddView refuses new views (docs/recognition.md#scale).
  size_t max_index_bytes = 0;
};

struct PrepareOptions {
  bool key_view_jpeg = true;  // recall does not need it; skip the encode
  std::optional<QrMode> qr = std::nullopt;  // this request's; unset: qr_mode
  // Where the object is; unset: the whole frame. A region outside the
  // frame, empty, or a mask that is not a PNG of the frame's size is
  // kInvalidArgument naming "region.box" or "region.mask".
  std::optional<Region> region = std::nullopt;
};

// What Prepare did, for tests, logs and the latency benchmark.
struct PrepareTrace {
  bool qr_scanned = false;  // the finder-pattern scan ran
  int qr_decodes = 0;       // decoder runs (each 5-200 ms)
  int decode_scale = 1;     // the frame was decoded at 1/decode_scale
  // CPU time of the calling thread per stage.
  double decode_ms = 0, qr_ms = 0, key_ms = 0, jpeg_ms = 0;
};

struct PreparedImage {
  ImageInfo info;                         // of the frame as sent
  std::optional<std::string> qr_payload;  // a decoded QR code in the frame
  KeyView key;
  // The frame (with a region: the region's bounding box, what the key
  // describes), longest side <= key_view_jpeg_max_side, or empty.
  std::string key_view_jpeg;
  PrepareTrace trace;
};

// DecideKeyView's answer for a new key view of an instance.
struct KeyViewDecision {
  enum class Action { kAdd, kReplace, kSkip };
  Action action = Action::kSkip;
  int64_t replace_view_id = 0;  // kReplace: the stored view that goes
  double nearest = 0;           // score against the most similar stored view
  std::string reason;           // for logs
};

struct Candidate {
  int64_t instance_id = 0;
  double score = 0;  // calibrated fused score in [0, 1]
  // The evidence behind the score, from the instance's best view.
  double global_similarity = 0;
  int inliers = 0;
  double inlier_area = 0;  // share of the frame the inliers span
  // Inliers whose query keypoint matches this instance clearly better than
  // any other verified instance (Lowe's ratio test across the gallery):
  // structure many instances share (a font, a keypad, floor tiles) is
  // evidence for none of them.
  int distinct_inliers = 0;
  // Lighting-tolerant colour similarity (chromatic hue marginals).
  double hue_similarity = 0;
  // Inliers of the best plausible homography, also below the verified
  // floor (VerifyConfig::min_inliers): weak geometric support.
  int weak_inliers = 0;
  // Share of the stored view's object the best verification's inliers
  // span (LocalMatch::coverage).
  double coverage = 0;
  // Edge-orientation similarity (shape_cue.h), 0 when a view has no cue.
  double shape_similarity = 0;
};

struct Recognition {
  bool hit = false;
  std::optional<int64_t> instance_id;  // set on a hit
  double confidence = 0;               // best candidate's score
  std::vector<Candidate> candidates;   // best first, at most max_candidates
  std::string reason;                  // why hit or miss, for logs and users
};

class Recognizer {
 public:
  // kInvalidArgument for inconsistent settings; kNotFound /
  // kInvalidArgument when onnx_model_path is set but unusable.
  static StatusOr<std::unique_ptr<Recognizer>> Create(
      const RecognizerConfig& config);
  ~Recognizer();
  Recognizer(const Recognizer&) = delete;
  Recognizer& operator=(const Recognizer&) = delete;

  // Gate, decode (once, at 1/2, 1/4 or 1/8 when the frame or region is
  // much larger than the key needs), QR as options.qr (else qr_mode) says,
  // key on options.region. Image errors as InspectImage; region errors are
  // kInvalidArgument starting "region.box:", "region.mask:" or "region:".
  StatusOr<PreparedImage> Prepare(std::string_view image_bytes,
                                  const PrepareOptions& options = {}) const;

  // Adds (or, same view_id, replaces) a key view of an instance.
  // kFailedPrecondition when the key was made with another key format
  // (local kind, descriptor size, embedder): recompute it with Prepare;
  // kConflict when view_id already belongs to another instance;
  // kStorageFull when a new view would take the index past
  // max_index_bytes (a replacement is always allowed).
  Status AddView(int64_t instance_id, int64_t view_id, const KeyView& key);
  // Forgets every view of the instance; no-op when unknown.
  void RemoveInstance(int64_t instance_id);

  Recognition Recognize(const KeyView& query) const;
  // A recall from several frames of one approach (up to max_frames): the
  // evidence is fused per instance (mean colour similarity over the frames,
  // the best verification of any frame) before the decision.
  Recognition Recognize(std::span<const KeyView> queries) const;
  // True when the instance has fewer than max_views_per_instance views and
  // none of them is as similar as novelty_threshold to `key`. Superseded
  // by DecideKeyView, which also replaces views at the cap.
  bool IsNovelView(int64_t instance_id, const KeyView& key) const;
  // Whether to keep a new key view of an instance, over the whole
  // encounter (policy in key_view_policy.h and docs/recognition.md): kSkip
  // a near duplicate of a stored view (novelty_threshold); kAdd under
  // max_views_per_instance; at the cap, kReplace the most redundant stored
  // view (the one whose nearest sibling is most similar, never the first)
  // or kSkip when the new view is itself the most redundant. On kReplace,
  // RemoveView(replace_view_id) then AddView the new one (or AddView under
  // replace_view_id). kFailedPrecondition for a key of another format.
  // Costs one verification per stored view, plus the siblings' pairs at
  // the cap (28 at 8 views, ~1 ms each).
  StatusOr<KeyViewDecision> DecideKeyView(int64_t instance_id,
                                          const KeyView& key) const;
  // Forgets one key view; no-op when unknown.
  void RemoveView(int64_t view_id);

  size_t instance_count() const;
  size_t view_count() const;
  const RecognizerConfig& config() const;

  // Fast start (docs/recognition.md#scale). The saved index is a cache of
  // the store: SaveIndex writes the global (and embedding) ANN index to
  // "<path>.global" ("<path>.embedding") tagged with the store's key-view
  // change sequence. LoadIndex, before any AddView, loads it; AddView of a
  // view the file already holds (same view id, same vector) then skips the
  // graph insert, other views are inserted as usual, and FinishIndexLoad
  // forgets the loaded views no AddView named (deleted after the save), so
  // the store's changes since the save are all replayed and none is lost.
  // With compact views (SetViewLoader) the save also holds the views and
  // the vote tables ("<path>.views"), and LoadIndex restores them; then
  // HoldsStoredView stands for AddView of every view unchanged since.
  // LoadIndex errors: kNotFound (no save), kDataLoss (torn or corrupt),
  // kFailedPrecondition (another format, a save newer than the store, or
  // views already added); the index is then empty and AddView rebuilds it.
  Status LoadIndex(const std::string& path, uint64_t store_seq);
  // Returns the number of loaded views dropped.
  size_t FinishIndexLoad();
  // Without a usable save: DeferIndexGraph before the views are added
  // keeps the indexes on the exact scan (exact answers, slower past
  // hnsw_min_views); BuildIndexGraph, on a background thread, then builds
  // the hnswlib graphs off the lock while recognition goes on, and
  // installs them. index_complete() is false in between.
  void DeferIndexGraph();
  Status BuildIndexGraph();
  bool index_complete() const;
  // Takes the shared lock for the save (AddView waits meanwhile).
  Status SaveIndex(const std::string& path, uint64_t store_seq) const;
  // Bytes held by the stored views and the indexes (an estimate from the
  // container sizes); the budget max_index_bytes is judged against it less
  // the empty indexes' fixed part (the vote tables' bucket arrays).
  size_t IndexMemoryBytes() const;
  // kStorageFull when one more view would take the index past
  // max_index_bytes (counted in views_refused): callers refuse a request
  // that would add a key view before they store anything.
  Status CheckIndexBudget() const;
  // AddView and CheckIndexBudget refusals since start.
  uint64_t views_refused() const;

  // Compact key views (view_cache.h, docs/recognition.md#scale). Call before
  // the first AddView: from then on AddView keeps in memory only what the
  // shortlists need, and Recognize, DecideKeyView and IsNovelView fetch the
  // full keys of the views they verify through `loader`, keeping the most
  // recently used within `cache_bytes`. A view the loader cannot give is
  // left out of that recall (Recognition::reason says so, counted in
  // view_load_failures); DecideKeyView returns the error.
  void SetViewLoader(KeyViewLoader loader, size_t cache_bytes);
  uint64_t view_load_failures() const;
  // Compact mode, between LoadIndex and FinishIndexLoad: true when the
  // loaded save holds view `view_id` of `instance_id` with the blob whose
  // KeyViewBlobCrc is `blob_crc` (unchanged since the save). The view then
  // counts as replayed, no AddView needed (nor a decode of the blob): the
  // saved file holds the compact views and the vote tables, so a start
  // decodes only the views that changed since the save. False otherwise
  // (AddView it as usual).
  bool HoldsStoredView(int64_t instance_id, int64_t view_id, uint32_t blob_crc);
  // How many views HoldsStoredView took from the save.
  size_t views_unchanged_since_save() const;
  // Bytes of full keys in the cache (not in IndexMemoryBytes: bounded by
  // cache_bytes).
  size_t ViewCacheBytes() const;

 private:
  class Impl;
  explicit Recognizer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace iom::recog

#endif  // IOM_SERVER_RECOG_RECOGNIZER_H_
