// EncounterFlow: one POST /v1/encounters, from validation to the reply
// (docs/design.md#encounter). What the answer needs (the first frame's key when the
// instance is not named otherwise, distillation) happens before the single
// write transaction, so the 201 is sent only after everything it reports is
// committed. The other frames are keyed after the answer: the same
// transaction queues a durable "key_views" job for them (key_view_job.cc).
//
// Thread-safety: one flow per request; the service it borrows is shared.
#ifndef IOM_SERVER_MEMORY_ENCOUNTER_FLOW_H_
#define IOM_SERVER_MEMORY_ENCOUNTER_FLOW_H_

#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "server/distill/distiller.h"
#include "server/memory/frames.h"
#include "server/memory/memory_service.h"
#include "server/memory/procedure_decision.h"

namespace iom::memory {

class EncounterFlow {
 public:
  EncounterFlow(MemoryService& service, const EncounterRequest& request)
      : s_(service), req_(request) {}
  StatusOr<MemoryService::EncounterReply> Run();

 private:
  FrameRef FirstFrameRef() const;
  FrameRef FrameRefAt(size_t i) const;
  Status Validate();
  StatusOr<std::optional<MemoryService::EncounterReply>> Replay();
  Status PrepareFirstFrame();
  Status ResolveByIds();
  Status ResolveInstance();
  Status ResolveByExplicitKeys();
  Status LoadCurrentProcedure();
  void Distil();
  // Whether the first frame becomes a key view now, and which frames are
  // left for the key_views job.
  void PlanKeyViews();
  Status Commit();
  Status WriteEncounter(store::WriteTxn& txn);
  Status WriteInstanceAndKeys(store::WriteTxn& txn);
  Status WriteProcedure(store::WriteTxn& txn);
  void AfterCommit();
  nlohmann::json Reply() const;

  MemoryService& s_;
  const EncounterRequest& req_;
  std::shared_ptr<const Task> task_;
  std::optional<recog::PreparedImage> first_;  // keyed before the answer
  bool add_first_view_ = false;
  std::string first_view_jpeg_;
  std::vector<int64_t> deferred_frames_;  // stored frame indexes for the job
  std::unique_lock<std::mutex> view_lock_;
  std::optional<int64_t> instance_id_;  // an existing instance, if resolved
  std::string resolved_by_ = "new";
  bool created_instance_ = false;
  std::optional<store::ProcedureRecord> current_;
  std::optional<Procedure> ran_;  // the memory's procedure the robot ran
  std::vector<WorldState> start_candidates_;
  distill::DistillPlan plan_;
  std::optional<ProcedureDecision> decision_;
  std::optional<int64_t> key_view_id_;
  int64_t encounter_id_ = 0;
  store::DistillationState distillation_ = store::DistillationState::kSkipped;
};

}  // namespace iom::memory

#endif  // IOM_SERVER_MEMORY_ENCOUNTER_FLOW_H_
