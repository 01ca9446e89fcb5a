#include "server/memory/procedure_decision.h"

#include <algorithm>
#include <nlohmann/json.hpp>

namespace iom::memory {
namespace {

bool Contains(const std::vector<Procedure>& set, const Procedure& seq) {
  return std::find(set.begin(), set.end(), seq) != set.end();
}

std::string Text(const Procedure& seq) { return nlohmann::json(seq).dump(); }

store::ProcedureChange Change(const std::string& task,
                              const DistilledProcedure& d, std::string reason,
                              int64_t encounter_id) {
  store::ProcedureChange change;
  change.task = task;
  change.procedure = d.procedure;
  change.source = d.source;
  change.model = d.model;
  change.reason = std::move(reason);
  change.encounter_id = encounter_id;
  change.state = d.state;
  return change;
}

}  // namespace

ProcedureDecision DecideProcedure(
    const std::string& task,
    const std::optional<store::ProcedureRecord>& current,
    const std::optional<Procedure>& ran, const DistilledProcedure& distilled,
    int ambiguity_threshold, int64_t encounter_id) {
  ProcedureDecision out;
  const std::string enc = "encounter " + std::to_string(encounter_id);
  if (!current) {
    out.kind = ProcedureDecision::Kind::kSet;
    out.reason = "first revelation (" + enc + "): " + distilled.reason;
    out.change = Change(task, distilled, out.reason, encounter_id);
    out.flags.state = distilled.state;
    return out;
  }
  out.flags = {current->contradictions, current->ambiguous, distilled.state};
  const Procedure& judged = ran.value_or(current->procedure);
  if (Contains(distilled.optimal, judged)) {
    out.kind = ProcedureDecision::Kind::kFlagsOnly;
    out.reason = enc + " agrees with the stored procedure";
    return out;
  }
  // The revealed state contradicts what the memory recalled (retries were
  // needed or an op proved redundant).
  ++out.flags.contradictions;
  out.previous = current->procedure;
  const std::string what =
      enc + " contradicted " + Text(judged) + " (" + distilled.reason + ")";
  if (current->procedure == distilled.procedure) {
    out.kind = ProcedureDecision::Kind::kFlagsOnly;
    out.reason = what + "; stored procedure already matches";
    return out;
  }
  if (current->ambiguous || out.flags.contradictions >= ambiguity_threshold) {
    out.kind = ProcedureDecision::Kind::kFlagsOnly;
    out.marked_ambiguous = !current->ambiguous;
    out.flags.ambiguous = true;
    out.reason = what + "; key marked ambiguous after " +
                 std::to_string(out.flags.contradictions) +
                 " contradictions, procedure kept";
    return out;
  }
  out.kind = ProcedureDecision::Kind::kSet;
  out.self_correction = true;
  out.reason = "self-correction: " + what;
  out.change = Change(task, distilled, out.reason, encounter_id);
  return out;
}

StatusOr<ProcedureDecision> ApplyDistilled(
    store::WriteTxn& txn, const std::string& task, int64_t instance_id,
    const std::optional<Procedure>& ran, const DistilledProcedure& distilled,
    int ambiguity_threshold, int64_t encounter_id) {
  IOM_ASSIGN_OR_RETURN(std::optional<store::ProcedureRecord> current,
                       txn.GetProcedure(instance_id, task));
  ProcedureDecision decision = DecideProcedure(
      task, current, ran, distilled, ambiguity_threshold, encounter_id);
  if (decision.kind == ProcedureDecision::Kind::kSet) {
    IOM_RETURN_IF_ERROR(
        txn.SetProcedure(instance_id, decision.change).status());
  }
  if (decision.kind != ProcedureDecision::Kind::kKeep) {
    IOM_RETURN_IF_ERROR(
        txn.UpdateProcedureFlags(instance_id, task, decision.flags));
  }
  return decision;
}

}  // namespace iom::memory
