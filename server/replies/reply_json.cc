#include "server/replies/reply_json.h"

#include "server/replies/view_json.h"

namespace iom::replies {

using json = nlohmann::json;

namespace {

template <typename T>
json OrNull(const std::optional<T>& value) {
  return value ? json(*value) : json(nullptr);
}

}  // namespace

json RecallReplyJson(const memory::RecallReply& r) {
  json out = {{"recall_id", r.recall_id},
              {"task", r.task},
              {"hit", r.hit},
              {"instance_id", OrNull(r.instance_id)},
              {"procedure", r.procedure},
              {"kind", store::ToString(r.kind)},
              {"confidence", r.confidence},
              {"candidates", CandidatesJson(r.candidates)},
              {"key_source", r.key_source},
              {"frames", r.frames},
              {"ambiguous", r.ambiguous},
              {"reason", r.reason}};
  if (!r.verifier.is_null()) out["verifier"] = r.verifier;
  return out;
}

json EncounterReplyJson(const memory::EncounterReply& r) {
  if (r.replayed) {
    return {{"encounter_id", r.encounter_id},
            {"instance_id", OrNull(r.instance_id)},
            {"distillation", store::ToString(r.distillation)},
            {"procedure", OrNull(r.procedure)},
            {"detail", r.detail},
            {"replayed", true}};
  }
  json out = {{"encounter_id", r.encounter_id},
              {"instance_id", OrNull(r.instance_id)},
              {"created_instance", r.created_instance},
              {"resolved_by", r.resolved_by},
              {"distillation", store::ToString(r.distillation)},
              {"procedure", OrNull(r.procedure)},
              {"detail", r.detail},
              {"key_view_added", r.key_view_added},
              {"key_views_pending", r.key_views_pending},
              {"self_correction", nullptr},
              {"ambiguous", r.ambiguous}};
  if (r.self_correction) {
    out["self_correction"] = {{"previous", r.self_correction->previous},
                              {"replaced", r.self_correction->replaced},
                              {"reason", r.self_correction->reason}};
  }
  return out;
}

}  // namespace iom::replies
