// EncounterReport → JSON, the output of `iom-robot run`.
#include <nlohmann/json.hpp>

#include "robot/encounter_runner.h"

namespace iom::robot {
namespace {

const char* SourceName(policy::ProcedureOrigin source) {
  switch (source) {
    case policy::ProcedureOrigin::kRecalled:
      return "recalled";
    case policy::ProcedureOrigin::kOracle:
      return "oracle";
    case policy::ProcedureOrigin::kRandom:
      return "random";
    case policy::ProcedureOrigin::kProbe:
      break;
  }
  return "probe";
}

nlohmann::json RecallJson(const client::RecallResult& r) {
  nlohmann::json out = {{"recall_id", r.recall_id},
                        {"hit", r.hit},
                        {"kind", r.kind},
                        {"confidence", r.confidence},
                        {"key_source", r.key_source},
                        {"ambiguous", r.ambiguous},
                        {"procedure", r.procedure}};
  out["instance_id"] = r.instance_id ? nlohmann::json(*r.instance_id) : nullptr;
  return out;
}

nlohmann::json PostedJson(const client::EncounterResult& r) {
  nlohmann::json out = {{"encounter_id", r.encounter_id},
                        {"created_instance", r.created_instance},
                        {"resolved_by", r.resolved_by},
                        {"distillation", r.distillation},
                        {"detail", r.detail},
                        {"replayed", r.replayed}};
  out["instance_id"] = r.instance_id ? nlohmann::json(*r.instance_id) : nullptr;
  out["procedure"] = r.procedure ? nlohmann::json(*r.procedure) : nullptr;
  out["self_correction"] = nullptr;
  if (r.self_correction) {
    out["self_correction"] = {{"previous", r.self_correction->previous},
                              {"replaced", r.self_correction->replaced},
                              {"reason", r.self_correction->reason}};
  }
  return out;
}

}  // namespace

nlohmann::json ReportJson(const EncounterReport& report) {
  nlohmann::json ops = nlohmann::json::array();
  for (const ExecutedOp& op : report.operations) {
    ops.push_back({{"op", op.op}, {"outcome", OutcomeName(op.outcome)}});
  }
  nlohmann::json out = {{"task", report.task},
                        {"task_origin", report.task_origin},
                        {"idempotency_key", report.idempotency_key},
                        {"procedure", report.procedure},
                        {"source", SourceName(report.source)},
                        {"operations", ops},
                        {"goal_reached", report.goal_reached},
                        {"timed_out", report.timed_out},
                        {"deviated", report.deviated},
                        {"aborted", report.aborted},
                        {"frames", report.frames},
                        {"delivery", DeliveryName(report.delivery)},
                        {"recall_error", report.recall_error},
                        {"post_error", report.post_error}};
  out["recall"] = report.recall ? RecallJson(*report.recall) : nullptr;
  out["encounter"] = report.posted ? PostedJson(*report.posted) : nullptr;
  return out;
}

}  // namespace iom::robot
