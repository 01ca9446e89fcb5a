#include "server/replies/view_json.h"

#include <cstdio>
#include <ctime>

namespace iom::replies {

using json = nlohmann::json;

namespace {

template <typename T>
json OrNull(const std::optional<T>& value) {
  return value ? json(*value) : json(nullptr);
}

json CursorJson(const std::optional<int64_t>& next) {
  return next ? json(std::to_string(*next)) : json(nullptr);
}

json JobJson(const store::JobRecord& job) {
  return {{"id", job.id},
          {"state", store::ToString(job.state)},
          {"attempts", job.attempts},
          {"next_run_at", IsoTime(job.next_run_at)},
          {"last_error", job.last_error}};
}

json HistoryJson(const store::HistoryRecord& r) {
  json out = {{"version", r.version},
              {"task", r.task},
              {"procedure", r.procedure},
              {"previous", OrNull(r.previous)},
              {"source", store::ToString(r.source)},
              {"reason", r.reason},
              {"encounter_id", OrNull(r.encounter_id)},
              {"created_at", IsoTime(r.created_at)}};
  if (!r.model.empty()) out["model"] = r.model;
  return out;
}

json InstanceSummaryJson(const memory::InstanceSummary& s) {
  json procedures = json::object();
  json sources = json::object();
  bool ambiguous = false;
  for (const store::ProcedureRecord& p : s.procedures) {
    procedures[p.task] = p.procedure;
    sources[p.task] = store::ToString(p.source);
    ambiguous = ambiguous || p.ambiguous;
  }
  return {{"instance_id", s.instance.id},
          {"label", OrNull(s.instance.label)},
          {"created_at", IsoTime(s.instance.created_at)},
          {"updated_at", IsoTime(s.instance.updated_at)},
          {"procedures", procedures},
          {"sources", sources},
          {"encounters", s.encounters},
          {"ambiguous", ambiguous}};
}

json VlmJson(const memory::VlmOverview& v) {
  if (!v.configured) return {{"configured", false}};
  json failures = json::object();
  for (const auto& [kind, n] : v.failures) failures[kind] = n;
  return {{"configured", true},       {"model", v.model},
          {"breaker", v.breaker},     {"breaker_opened", v.breaker_opened},
          {"calls", v.calls},         {"successes", v.successes},
          {"attempts", v.attempts},   {"retries", v.retries},
          {"in_flight", v.in_flight}, {"waiting", v.waiting},
          {"failures", failures}};
}

json CountersJson(const memory::CounterSnapshot& s) {
  return {{"recall_hits", s.recall_hits},
          {"recall_misses", s.recall_misses},
          {"recall_vlm_fallbacks", s.recall_vlm_fallbacks},
          {"encounters", s.encounters},
          {"instances_created", s.instances_created},
          {"key_views_added", s.key_views_added},
          {"distill_done", s.distill_done},
          {"distill_pending", s.distill_pending},
          {"distill_failed", s.distill_failed},
          {"self_corrections", s.self_corrections},
          {"ambiguous_marked", s.ambiguous_marked}};
}

}  // namespace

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

json CandidatesJson(const std::vector<store::RecallCandidate>& candidates) {
  json out = json::array();
  for (const auto& c : candidates) {
    out.push_back({{"instance_id", c.instance_id}, {"score", c.score}});
  }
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
    // The instance's belief state, a JSON document the memory stores.
    json state = json::parse(r.state, nullptr, false);
    if (!state.is_discarded()) out["state"] = state;
  }
  return out;
}

json EncounterViewJson(const memory::EncounterView& view) {
  const store::EncounterRecord& r = view.record;
  // The robot's report as stored; its fields are shown, not re-validated.
  json body = json::parse(r.body, nullptr, false);
  if (body.is_discarded()) body = json::object();
  json out = {{"encounter_id", r.id},
              {"task", r.task},
              {"robot_id", r.robot_id},
              {"recall_id", OrNull(r.recall_id)},
              {"instance_id", OrNull(r.instance_id)},
              {"operations", body.value("operations", json::array())},
              {"success", body.value("success", false)},
              {"conditioned_on", body.value("conditioned_on", json(nullptr))},
              {"frame_count", r.frame_count},
              {"distillation", store::ToString(r.distillation)},
              {"procedure", OrNull(r.procedure)},
              {"detail", r.detail},
              {"created_at", IsoTime(r.created_at)},
              {"updated_at", IsoTime(r.updated_at)}};
  if (r.idempotency_key) out["idempotency_key"] = *r.idempotency_key;
  if (body.contains("actions")) out["action_count"] = body["actions"].size();
  if (view.distill_job) out["job"] = JobJson(*view.distill_job);
  if (const auto& views = view.key_view_job) {
    out["key_view_job"] = {{"id", views->id},
                           {"state", store::ToString(views->state)},
                           {"attempts", views->attempts}};
  }
  return out;
}

json InstanceListJson(const memory::InstanceList& page) {
  json data = json::array();
  for (const memory::InstanceSummary& s : page.data) {
    data.push_back(InstanceSummaryJson(s));
  }
  return {{"data", data}, {"next_cursor", CursorJson(page.next_cursor)}};
}

json InstanceViewJson(const memory::InstanceView& v) {
  json procedures = json::object();
  bool ambiguous = false;
  for (const memory::ProcedureView& p : v.procedures) {
    json view = ProcedureJson(p.record);
    if (p.recalled) view["recalled"] = *p.recalled;
    procedures[p.record.task] = view;
    ambiguous = ambiguous || p.record.ambiguous;
  }
  json explicit_keys = json::array();
  for (const auto& k : v.explicit_keys) {
    explicit_keys.push_back({{"kind", k.kind}, {"value", k.value}});
  }
  return {{"instance_id", v.instance.id},
          {"label", OrNull(v.instance.label)},
          {"created_at", IsoTime(v.instance.created_at)},
          {"updated_at", IsoTime(v.instance.updated_at)},
          {"procedures", procedures},
          {"encounters", v.encounters},
          {"recent_encounters", v.recent_encounters},
          {"key_views", v.key_views},
          {"explicit_keys", explicit_keys},
          {"ambiguous", ambiguous}};
}

json HistoryPageJson(const memory::HistoryPage& page) {
  json data = json::array();
  for (const auto& row : page.data) data.push_back(HistoryJson(row));
  return {{"instance_id", page.instance_id}, {"data", data}};
}

json KeyViewPageJson(const memory::KeyViewPage& page) {
  json data = json::array();
  for (const store::KeyViewRecord& v : page.data) {
    data.push_back({{"key_view_id", v.id},
                    {"encounter_id", OrNull(v.encounter_id)},
                    {"frame_index", OrNull(v.frame_index)},
                    {"created_at", IsoTime(v.created_at)}});
  }
  return {{"instance_id", page.instance_id}, {"data", data}};
}

json RecallLogJson(const store::RecallLogEntry& entry) {
  const store::RecallRecord& r = entry.recall;
  // Stored by this daemon; a damaged document is shown as absent evidence
  // rather than failing the whole listing.
  json evidence = json::parse(r.evidence, nullptr, false);
  if (!evidence.is_object()) evidence = json::object();
  json candidates = CandidatesJson(r.candidates);
  // Older recalls have scores only; newer ones the evidence per candidate.
  if (evidence.contains("candidates") && evidence["candidates"].is_array()) {
    candidates = evidence["candidates"];
    evidence.erase("candidates");
  }
  return {{"recall_id", r.id},
          {"task", r.task},
          {"robot_id", r.robot_id},
          {"hit", r.hit},
          {"kind", store::ToString(r.kind)},
          {"instance_id", OrNull(r.instance_id)},
          {"procedure", r.procedure},
          {"confidence", r.confidence},
          {"reason", r.detail},
          {"candidates", candidates},
          {"evidence", evidence},
          {"encounter_id", OrNull(entry.encounter_id)},
          {"resolved_instance_id", OrNull(entry.resolved_instance_id)},
          {"created_at", IsoTime(r.created_at)}};
}

json RecallPageJson(const store::RecallPage& page) {
  json data = json::array();
  for (const store::RecallLogEntry& e : page.recalls) {
    data.push_back(RecallLogJson(e));
  }
  return {{"data", data}, {"next_cursor", CursorJson(page.next_cursor)}};
}

json OverviewJson(const memory::DaemonOverview& o) {
  json jobs = json::object();
  for (const auto& [state, n] : o.jobs) jobs[state] = n;
  return {{"jobs", jobs},
          {"store",
           {{"bytes", o.store_bytes}, {"schema_version", o.schema_version}}},
          {"instances_indexed", o.instances_indexed},
          {"tasks", o.tasks},
          {"vlm", VlmJson(o.vlm)},
          {"counters", CountersJson(o.counters)}};
}

json TaskListJson(const memory::TaskList& tasks) {
  json data = json::array();
  for (const memory::TaskCatalog::Entry& e : tasks) {
    data.push_back({{"name", e.task->name()},
                    {"instruction", e.task->instruction()},
                    {"origin", memory::OriginName(e.origin)},
                    {"procedures", e.task->procedures()},
                    {"probes", e.task->probes()},
                    {"hidden_states", e.task->hidden_states().size()}});
  }
  return {{"data", data}};
}

json TaskJson(const Task& task) {
  json out = task.ToJson();
  json states = json::array();
  for (const WorldState& s : task.hidden_states()) {
    states.push_back(
        {{"state", task.DescribeState(s)}, {"optimal", task.optimal_for(s)}});
  }
  out["hidden_states"] = states;
  return out;
}

}  // namespace iom::replies
