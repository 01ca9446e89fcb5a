#include "server/memory/views.h"

#include <ctime>

namespace iom::memory {

using json = nlohmann::json;

std::string IsoTime(int64_t unix_ms) {
  const std::time_t seconds = static_cast<std::time_t>(unix_ms / 1000);
  std::tm tm{};
  gmtime_r(&seconds, &tm);
  char buf[40];
  const size_t n = std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%S", &tm);
  char out[48];
  std::snprintf(out, sizeof(out), "%.*s.%03dZ", static_cast<int>(n), buf,
                static_cast<int>(unix_ms % 1000));
  return out;
}

json ProcedureJson(const store::ProcedureRecord& r) {
  json out = {{"procedure", r.procedure},
              {"source", store::ToString(r.source)},
              {"version", r.version},
              {"updated_at", IsoTime(r.updated_at)},
              {"contradictions", r.contradictions},
              {"ambiguous", r.ambiguous}};
  if (!r.model.empty()) out["model"] = r.model;
  if (!r.state.empty()) {
    json state = json::parse(r.state, nullptr, false);
    if (!state.is_discarded()) out["state"] = state;
  }
  return out;
}

json HistoryJson(const store::HistoryRecord& r) {
  json out = {
      {"version", r.version},
      {"task", r.task},
      {"procedure", r.procedure},
      {"previous", r.previous ? json(*r.previous) : json(nullptr)},
      {"source", store::ToString(r.source)},
      {"reason", r.reason},
      {"encounter_id", r.encounter_id ? json(*r.encounter_id) : json(nullptr)},
      {"created_at", IsoTime(r.created_at)}};
  if (!r.model.empty()) out["model"] = r.model;
  return out;
}

json EncounterJson(const store::EncounterRecord& r,
                   const std::optional<store::JobRecord>& job) {
  json body = json::parse(r.body, nullptr, false);
  if (body.is_discarded()) body = json::object();
  json out = {
      {"encounter_id", r.id},
      {"task", r.task},
      {"robot_id", r.robot_id},
      {"recall_id", r.recall_id ? json(*r.recall_id) : json(nullptr)},
      {"instance_id", r.instance_id ? json(*r.instance_id) : json(nullptr)},
      {"operations", body.value("operations", json::array())},
      {"success", body.value("success", false)},
      {"conditioned_on", body.value("conditioned_on", json(nullptr))},
      {"frame_count", r.frame_count},
      {"distillation", store::ToString(r.distillation)},
      {"procedure", r.procedure ? json(*r.procedure) : json(nullptr)},
      {"detail", r.detail},
      {"created_at", IsoTime(r.created_at)},
      {"updated_at", IsoTime(r.updated_at)}};
  if (r.idempotency_key) out["idempotency_key"] = *r.idempotency_key;
  if (body.contains("actions")) out["action_count"] = body["actions"].size();
  if (job) {
    out["job"] = {{"id", job->id},
                  {"state", store::ToString(job->state)},
                  {"attempts", job->attempts},
                  {"next_run_at", IsoTime(job->next_run_at)},
                  {"last_error", job->last_error}};
  }
  return out;
}

json CandidatesJson(const std::vector<store::RecallCandidate>& candidates) {
  json out = json::array();
  for (const auto& c : candidates) {
    out.push_back({{"instance_id", c.instance_id}, {"score", c.score}});
  }
  return out;
}

}  // namespace iom::memory
