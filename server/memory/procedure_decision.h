// What an encounter's distillation does to an instance's stored procedure:
// the meta-memory of docs/design.md#self-correction as a pure function.
//
// Given the current record, the memory's procedure the encounter ran (if it
// ran one the memory gave it; judged instead of the stored one, which for
// persisting tasks may differ), and the distilled K̂ with the optimal set κ of
// the revealed state, decide:
//   - no record yet                     → store K̂ (first revelation)
//   - the stored/ran procedure ∈ κ      → keep it (the encounter agrees)
//   - contradicted, below threshold     → replace by K̂, count the
//                                         contradiction (self-correction)
//   - contradicted, threshold reached   → keep, mark the key ambiguous
//                                         (perceptual aliasing) and report
//   - ambiguous already                 → keep, count
// Persisted state (`state`) is always written through.
#ifndef IOM_SERVER_MEMORY_PROCEDURE_DECISION_H_
#define IOM_SERVER_MEMORY_PROCEDURE_DECISION_H_

#include <optional>
#include <string>
#include <vector>

#include "proto/task.h"
#include "server/store/records.h"
#include "server/store/txn.h"

namespace iom::memory {

struct DistilledProcedure {
  Procedure procedure;             // K̂
  std::vector<Procedure> optimal;  // κ(revealed state); {K̂} for the VLM
  store::ProcedureSource source = store::ProcedureSource::kRule;
  std::string model;
  std::string reason;  // the distiller's
  std::string state;   // persisted world state JSON, may be empty
};

struct ProcedureDecision {
  enum class Kind { kKeep, kSet, kFlagsOnly };
  Kind kind = Kind::kKeep;
  store::ProcedureChange change;  // for kSet
  store::ProcedureFlags flags;    // for kSet (applied after) and kFlagsOnly
  bool self_correction = false;
  bool marked_ambiguous = false;
  std::optional<Procedure> previous;
  std::string reason;  // for people: why this decision
};

ProcedureDecision DecideProcedure(
    const std::string& task,
    const std::optional<store::ProcedureRecord>& current,
    const std::optional<Procedure>& ran, const DistilledProcedure& distilled,
    int ambiguity_threshold, int64_t encounter_id);

// Reads the current record inside `txn`, decides, and writes the decision.
StatusOr<ProcedureDecision> ApplyDistilled(
    store::WriteTxn& txn, const std::string& task, int64_t instance_id,
    const std::optional<Procedure>& ran, const DistilledProcedure& distilled,
    int ambiguity_threshold, int64_t encounter_id);

}  // namespace iom::memory

#endif  // IOM_SERVER_MEMORY_PROCEDURE_DECISION_H_
