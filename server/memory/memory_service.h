// MemoryService: the instance-keyed procedure memory ℳ behind iomd's REST
// API (docs/design.md#flows). It owns the flows, not the parts:
//   Recall        image → key → shortlist → verify → hit (K̂) or miss (probe)
//   PostEncounter store durably, resolve the instance, distil, self-correct
// and the inspection and administration queries. HTTP is not its business:
// it takes parsed requests and returns JSON bodies or a Status.
//
// Ownership: borrows the store, recognizer, catalog, clock and (optional)
// VLM client; all must outlive the service.
// Thread-safety: every method may be called concurrently.
#ifndef IOM_SERVER_MEMORY_MEMORY_SERVICE_H_
#define IOM_SERVER_MEMORY_MEMORY_SERVICE_H_

#include <array>
#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "proto/api.h"
#include "proto/clock.h"
#include "proto/status.h"
#include "server/distill/distiller.h"
#include "server/jobs/job_runner.h"
#include "server/memory/task_catalog.h"
#include "server/recog/recognizer.h"
#include "server/store/store.h"

namespace iom::vlm {
class VlmClient;
}

namespace iom::memory {

enum class RecallVerifier { kNone, kVlm };
StatusOr<RecallVerifier> ParseRecallVerifier(std::string_view name);

struct MemoryConfig {
  RequestLimits request_limits;
  // Add an encounter's frames as more key views of its instance when they
  // carry new information (recognition improves with use). The first frame
  // is keyed before the answer when the answer needs it; the others by a
  // "key_views" job after it.
  bool add_key_views = true;
  // Contradictions of one stored procedure before its key is reported
  // ambiguous (perceptual aliasing) instead of being flipped again.
  int ambiguity_threshold = 2;
  distill::VlmMode vlm_distill = distill::VlmMode::kFallback;
  RecallVerifier recall_verifier = RecallVerifier::kNone;
  int64_t recall_vlm_deadline_ms = 1500;
  int64_t distill_vlm_deadline_ms = 60'000;
  // Recall with the VLM verifier: fused = (1-w)*appearance + w*[VLM chose].
  double vlm_recall_weight = 0.5;
  double accept_threshold = 0.5;  // for the fused score
};

// Counters for /metrics; monotonic.
struct MemoryStats {
  std::atomic<int64_t> recall_hits{0};
  std::atomic<int64_t> recall_misses{0};
  std::atomic<int64_t> recall_explicit_key{0};
  std::atomic<int64_t> recall_vlm_fallbacks{0};
  std::atomic<int64_t> encounters{0};
  std::atomic<int64_t> encounters_replayed{0};
  std::atomic<int64_t> instances_created{0};
  std::atomic<int64_t> key_views_added{0};
  std::atomic<int64_t> key_views_replaced{0};
  std::atomic<int64_t> key_view_frames_queued{0};
  std::atomic<int64_t> key_view_frames_skipped{0};
  std::atomic<int64_t> distill_done{0};
  std::atomic<int64_t> distill_pending{0};
  std::atomic<int64_t> distill_skipped{0};
  std::atomic<int64_t> distill_failed{0};
  std::atomic<int64_t> self_corrections{0};
  std::atomic<int64_t> ambiguous_marked{0};
  std::atomic<int64_t> vlm_rule_disagreements{0};
};

// The durable job that keys an encounter's frames after the answer.
inline constexpr char kKeyViewsJob[] = "key_views";

// What to do with a candidate key view of an instance.
struct KeyViewDecision {
  enum Action { kAdd, kReplace, kSkip };
  Action action = kSkip;
  int64_t replace_view_id = 0;  // for kReplace
};

class MemoryService {
 public:
  MemoryService(store::Store* store, recog::Recognizer* recognizer,
                TaskCatalog* catalog, const Clock* clock, MemoryConfig config,
                vlm::VlmClient* vlm);
  ~MemoryService();

  // At start: registered tasks from the store into the catalog, every stored
  // key view into the recognizer.
  Status Load();

  StatusOr<nlohmann::json> Recall(const RecallRequest& request);

  struct EncounterReply {
    nlohmann::json body;
    bool created = true;  // false: an idempotent replay of an earlier post
  };
  StatusOr<EncounterReply> PostEncounter(const EncounterRequest& request);
  StatusOr<nlohmann::json> GetEncounter(int64_t id);

  StatusOr<nlohmann::json> ListInstances(
      const std::optional<std::string>& task, int limit,
      const std::optional<std::string>& cursor);
  // ListInstances narrowed to labels containing `label` (case-insensitive).
  StatusOr<nlohmann::json> SearchInstances(
      const std::optional<std::string>& task,
      const std::optional<std::string>& label, int limit,
      const std::optional<std::string>& cursor);
  StatusOr<nlohmann::json> GetInstance(int64_t id);
  StatusOr<std::string> GetInstanceImage(int64_t id);
  StatusOr<nlohmann::json> GetHistory(int64_t id,
                                      const std::optional<std::string>& task);
  StatusOr<nlohmann::json> OverrideProcedure(int64_t id,
                                             const std::string& task,
                                             const Procedure& procedure);
  Status DeleteInstance(int64_t id);

  // The operator's views (inspect.cc; docs/api.md, docs/ui.md).
  // Sets or (nullopt) clears the label; returns GetInstance's body.
  StatusOr<nlohmann::json> SetLabel(int64_t id,
                                    const std::optional<std::string>& label);
  // The instance's key views, oldest first, without their images.
  StatusOr<nlohmann::json> ListKeyViews(int64_t id);
  // The JPEG of key view `view_id` of instance `id`; kNotFound if the view
  // is not the instance's or has no image.
  StatusOr<std::string> GetKeyViewImage(int64_t id, int64_t view_id);
  // Recent recalls, newest first; `cursor` is a previous next_cursor.
  StatusOr<nlohmann::json> ListRecalls(
      std::optional<bool> hit, std::optional<int64_t> instance_id, int limit,
      const std::optional<std::string>& cursor);
  StatusOr<nlohmann::json> GetRecall(int64_t id);
  // Job queue, store, recognition index, VLM client and memory counters.
  StatusOr<nlohmann::json> Overview();

  nlohmann::json ListTasks() const;
  StatusOr<nlohmann::json> GetTask(const std::string& name) const;
  // Validates and registers a task; `name` must match the body's name.
  StatusOr<nlohmann::json> PutTask(const std::string& name,
                                   const nlohmann::json& body);

  // The handler for "distill" jobs (the VLM distiller); nullptr without VLM.
  std::unique_ptr<jobs::JobHandler> MakeDistillJobHandler();
  // Called after an encounter queued a job.
  void SetJobNotifier(std::function<void()> notify) {
    job_notifier_ = std::move(notify);
  }
  // The handler for "key_views" jobs: an encounter's frames keyed after the
  // answer.
  std::unique_ptr<jobs::JobHandler> MakeKeyViewJobHandler();
  void SetKeyViewNotifier(std::function<void()> notify) {
    key_view_notifier_ = std::move(notify);
  }

  const MemoryStats& stats() const { return stats_; }
  bool vlm_available() const { return vlm_ != nullptr; }

 private:
  friend class EncounterFlow;
  friend class DistillJobHandler;
  friend class KeyViewJobHandler;
  struct RecallKey;

  // Whether `key` should become a view of the instance, and in place of
  // which. Call under LockKeyViews(instance_id).
  KeyViewDecision DecideKeyView(int64_t instance_id,
                                const recog::KeyView& key) const;
  // Serialises decide-write-index of one instance's key views.
  std::unique_lock<std::mutex> LockKeyViews(int64_t instance_id);
  // The stored image of a key view: the frame (with a region, the region's
  // bounding box), longest side at most key_view_jpeg_max_side.
  StatusOr<std::string> KeyViewJpeg(
      std::string_view frame, const std::optional<FrameRegion>& region) const;

  StatusOr<std::shared_ptr<const Task>> FindTask(const std::string& name) const;
  StatusOr<RecallKey> IdentifyForRecall(const RecallRequest& request,
                                        const Task& task);
  StatusOr<std::vector<recog::KeyView>> PrepareRecallFrames(
      const RecallRequest& request, std::optional<std::string>* qr_payload);
  recog::Recognition RecognizeFrames(
      const std::vector<recog::KeyView>& keys) const;
  void VerifyWithVlm(const RecallRequest& request, const Task& task,
                     RecallKey& key);

  store::Store* store_;
  recog::Recognizer* recognizer_;
  TaskCatalog* catalog_;
  const Clock* clock_;
  MemoryConfig config_;
  vlm::VlmClient* vlm_;
  std::unique_ptr<distill::VlmDistiller> vlm_distiller_;
  std::function<void()> job_notifier_;
  std::function<void()> key_view_notifier_;
  std::array<std::mutex, 64> key_view_locks_;  // striped by instance id
  MemoryStats stats_;
};

}  // namespace iom::memory

#endif  // IOM_SERVER_MEMORY_MEMORY_SERVICE_H_
