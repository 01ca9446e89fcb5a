// EncounterFlow: one POST /v1/encounters, from validation to the reply
// (docs/design.md#encounter). Everything slow (image decoding, recognition,
// distillation) happens before the single write transaction, so the 201 is
// sent only after everything it reports is committed.
//
// Thread-safety: one flow per request; the service it borrows is shared.
#ifndef IOM_SERVER_MEMORY_ENCOUNTER_FLOW_H_
#define IOM_SERVER_MEMORY_ENCOUNTER_FLOW_H_

#include <memory>
#include <optional>
#include <string>

#include "server/distill/distiller.h"
#include "server/memory/memory_service.h"
#include "server/memory/procedure_decision.h"

namespace iom::memory {

class EncounterFlow {
 public:
  EncounterFlow(MemoryService& service, const EncounterRequest& request)
      : s_(service), req_(request) {}
  StatusOr<MemoryService::EncounterReply> Run();

 private:
  Status Validate();
  StatusOr<std::optional<MemoryService::EncounterReply>> Replay();
  Status PrepareFirstFrame();
  Status ResolveInstance();
  Status ResolveByExplicitKeys();
  void Distil();
  Status Commit();
  Status WriteInstanceAndKeys(store::WriteTxn& txn);
  Status WriteProcedure(store::WriteTxn& txn);
  void AfterCommit();
  nlohmann::json Reply() const;

  MemoryService& s_;
  const EncounterRequest& req_;
  std::shared_ptr<const Task> task_;
  std::optional<recog::PreparedImage> first_;
  std::optional<int64_t> instance_id_;  // an existing instance, if resolved
  std::string resolved_by_ = "new";
  bool created_instance_ = false;
  std::optional<store::ProcedureRecord> current_;
  std::optional<Sequence> ran_;  // the memory's procedure the robot ran
  std::vector<WorldState> start_candidates_;
  distill::DistillPlan plan_;
  std::optional<ProcedureDecision> decision_;
  std::optional<int64_t> key_view_id_;
  int64_t encounter_id_ = 0;
  store::DistillationState distillation_ = store::DistillationState::kSkipped;
};

}  // namespace iom::memory

#endif  // IOM_SERVER_MEMORY_ENCOUNTER_FLOW_H_
