// MemoryService: the instance-keyed procedure memory ℳ behind iomd's REST
// API (docs/design.md#flows). It owns the flows, not the parts:
//   Recall        image → key → shortlist → verify → hit (K̂) or miss (probe)
//   PostEncounter store durably, resolve the instance, distil, self-correct
// and the inspection and administration queries. HTTP and JSON are not its
// business: it takes parsed requests; the flows (RecallFlow, EncounterFlow,
// the job handlers) get a FlowDeps from it and answer typed replies
// (replies.h), the queries typed views (views.h); server/replies renders
// both for server/api and server/mcp.
//
// JSON left in server/memory is only the format of documents it stores and
// reads back, never a reply: the encounter body kept as the robot posted it
// (encounter_commit.cc writes it, key_view_job.cc and distill_job.cc read
// it), the instance belief state (instance_state.cc), a procedure's text in
// history and audit rows (procedure_decision.cc, distill_job.cc), a
// registered task's definition (proto's Task::ToJson/FromJsonText), the
// recall evidence (recall_log.h), and the VLM verifier's report, which the
// recall reply carries as the same document the evidence keeps (replies.h).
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
#include <optional>
#include <string>

#include "proto/api.h"
#include "proto/clock.h"
#include "proto/status.h"
#include "server/distill/distiller.h"
#include "server/jobs/job_runner.h"
#include "server/memory/flow_deps.h"
#include "server/memory/key_view_gate.h"
#include "server/memory/memory_config.h"
#include "server/memory/replies.h"
#include "server/memory/task_catalog.h"
#include "server/memory/views.h"
#include "server/recog/recognizer.h"
#include "server/store/store.h"

namespace iom::vlm {
class VlmClient;
}

namespace iom::memory {

// RecallVerifier, MemoryConfig: server/memory/memory_config.h.

// MemoryStats, kKeyViewsJob: server/memory/flow_deps.h; KeyViewDecision:
// server/memory/key_view_gate.h.

class MemoryService {
 public:
  MemoryService(store::Store* store, recog::Recognizer* recognizer,
                TaskCatalog* catalog, const Clock* clock, MemoryConfig config,
                vlm::VlmClient* vlm);
  ~MemoryService();

  // At start: registered tasks from the store into the catalog, every stored
  // key view into the recognizer.
  Status Load();

  StatusOr<RecallReply> Recall(const RecallRequest& request);

  using EncounterReply = memory::EncounterReply;  // server/memory/replies.h
  StatusOr<EncounterReply> PostEncounter(const EncounterRequest& request);
  StatusOr<EncounterView> GetEncounter(int64_t id);

  StatusOr<InstanceList> ListInstances(
      const std::optional<std::string>& task, int limit,
      const std::optional<std::string>& cursor);
  // ListInstances narrowed to labels containing `label` (case-insensitive).
  StatusOr<InstanceList> SearchInstances(
      const std::optional<std::string>& task,
      const std::optional<std::string>& label, int limit,
      const std::optional<std::string>& cursor);
  StatusOr<InstanceView> GetInstance(int64_t id);
  StatusOr<std::string> GetInstanceImage(int64_t id);
  StatusOr<HistoryPage> GetHistory(int64_t id,
                                   const std::optional<std::string>& task);
  // The stored procedure after the override.
  StatusOr<store::ProcedureRecord> OverrideProcedure(
      int64_t id, const std::string& task, const Procedure& procedure);
  Status DeleteInstance(int64_t id);

  // The operator's views (inspect.cc; docs/api.md, docs/ui.md).
  // Sets or (nullopt) clears the label; returns GetInstance's view.
  StatusOr<InstanceView> SetLabel(int64_t id,
                                  const std::optional<std::string>& label);
  // The instance's key views, oldest first, without their images.
  StatusOr<KeyViewPage> ListKeyViews(int64_t id);
  // The JPEG of key view `view_id` of instance `id`; kNotFound if the view
  // is not the instance's or has no image.
  StatusOr<std::string> GetKeyViewImage(int64_t id, int64_t view_id);
  // Recent recalls, newest first; `cursor` is a previous next_cursor.
  StatusOr<store::RecallPage> ListRecalls(
      std::optional<bool> hit, std::optional<int64_t> instance_id, int limit,
      const std::optional<std::string>& cursor);
  StatusOr<store::RecallLogEntry> GetRecall(int64_t id);
  // Job queue, store, recognition index, VLM client and memory counters.
  StatusOr<DaemonOverview> Overview();

  TaskList ListTasks() const;
  StatusOr<std::shared_ptr<const Task>> GetTask(const std::string& name) const;
  // Registers a task parsed by proto's task parser (Task::FromJson);
  // `name` must be the task's name. Returns the registered task.
  StatusOr<std::shared_ptr<const Task>> PutTask(const std::string& name,
                                                Task task);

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
  // What the flows borrow (recall.cc, encounter_flow.cc, distill_job.cc,
  // key_view_job.cc), in place of friend access.
  FlowDeps deps();

  StatusOr<std::shared_ptr<const Task>> FindTask(const std::string& name) const;

  store::Store* store_;
  recog::Recognizer* recognizer_;
  TaskCatalog* catalog_;
  const Clock* clock_;
  MemoryConfig config_;
  vlm::VlmClient* vlm_;
  std::unique_ptr<distill::VlmDistiller> vlm_distiller_;
  std::function<void()> job_notifier_;
  std::function<void()> key_view_notifier_;
  KeyViewGate key_views_;
  MemoryStats stats_;
};

}  // namespace iom::memory

#endif  // IOM_SERVER_MEMORY_MEMORY_SERVICE_H_
