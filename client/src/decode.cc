// Answer decoding: the daemon's JSON bodies (docs/api.md) to client structs;
// an encounter's operations by proto's codec (proto/encounter_codec.h).
#include <nlohmann/json.hpp>

#include "client/src/codec.h"
#include "proto/encounter_codec.h"

namespace iom::client::internal {
namespace {

using json = nlohmann::json;

// The member `key`, or null (which iterates as empty) when absent; a
// reference, so range-for over it never dangles.
const json& Member(const json& j, const char* key) {
  static const json kNull;
  auto it = j.find(key);
  return it == j.end() ? kNull : *it;
}

std::optional<int64_t> OptInt(const json& j, const char* key) {
  auto it = j.find(key);
  if (it == j.end() || it->is_null()) return std::nullopt;
  return it->get<int64_t>();
}

std::optional<std::string> OptString(const json& j, const char* key) {
  auto it = j.find(key);
  if (it == j.end() || it->is_null()) return std::nullopt;
  return it->get<std::string>();
}

std::optional<Procedure> OptProcedure(const json& j, const char* key) {
  auto it = j.find(key);
  if (it == j.end() || it->is_null()) return std::nullopt;
  return it->get<Procedure>();
}

std::string String(const json& j, const char* key) {
  return OptString(j, key).value_or("");
}

bool Bool(const json& j, const char* key) {
  auto it = j.find(key);
  return it != j.end() && !it->is_null() && it->get<bool>();
}

// Parses `body` as a JSON object and fills a T with `fill`; a missing or
// mistyped field (nlohmann throws) becomes an invalid_response Error.
template <typename T, typename Fill>
Result<T> Decode(const std::string& body, const char* what, Fill fill) {
  Error e;
  e.code = "invalid_response";
  const json j = json::parse(body, nullptr, false);
  if (!j.is_object()) {
    e.message = std::string(what) + ": the answer is not a JSON object";
    return e;
  }
  try {
    T out;
    fill(j, out);
    out.raw_json = body;
    return out;
  } catch (const json::exception& ex) {
    e.message = std::string(what) + ": " + ex.what();
    return e;
  }
}

void FillStoredProcedure(const json& j, StoredProcedure& p) {
  p.procedure = j.at("procedure").get<Procedure>();
  p.source = String(j, "source");
  p.version = OptInt(j, "version").value_or(0);
  p.updated_at = String(j, "updated_at");
  p.contradictions = OptInt(j, "contradictions").value_or(0);
  p.ambiguous = Bool(j, "ambiguous");
  p.model = OptString(j, "model");
  p.recalled = OptProcedure(j, "recalled");
  if (j.contains("state")) p.state_json = j["state"].dump();
  p.raw_json = j.dump();
}

void FillHistoryEntry(const json& j, HistoryEntry& h) {
  h.version = OptInt(j, "version").value_or(0);
  h.task = String(j, "task");
  h.procedure = j.at("procedure").get<Procedure>();
  h.previous = OptProcedure(j, "previous");
  h.source = String(j, "source");
  h.reason = String(j, "reason");
  h.encounter_id = OptInt(j, "encounter_id");
  h.model = OptString(j, "model");
  h.created_at = String(j, "created_at");
}

void FillTaskSummary(const json& j, TaskSummary& t) {
  t.name = j.at("name").get<std::string>();
  t.instruction = String(j, "instruction");
  t.origin = String(j, "origin");
  t.procedures = j.value("procedures", std::vector<Procedure>());
  t.probes = j.value("probes", std::vector<Procedure>());
  t.hidden_states = OptInt(j, "hidden_states").value_or(0);
}

}  // namespace

Result<RecallResult> DecodeRecallResult(const std::string& body) {
  return Decode<RecallResult>(body, "recall", [](const json& j, auto& r) {
    r.recall_id = j.at("recall_id").get<int64_t>();
    r.task = String(j, "task");
    r.hit = j.at("hit").get<bool>();
    r.instance_id = OptInt(j, "instance_id");
    r.procedure = j.at("procedure").get<Procedure>();
    r.kind = j.at("kind").get<std::string>();
    r.confidence = j.value("confidence", 0.0);
    for (const json& c : Member(j, "candidates")) {
      r.candidates.push_back(
          {c.at("instance_id").get<int64_t>(), c.value("score", 0.0)});
    }
    r.key_source = String(j, "key_source");
    r.ambiguous = Bool(j, "ambiguous");
    r.reason = String(j, "reason");
  });
}

Result<EncounterResult> DecodeEncounterResult(const std::string& body) {
  return Decode<EncounterResult>(body, "encounter", [](const json& j, auto& r) {
    r.encounter_id = j.at("encounter_id").get<int64_t>();
    r.instance_id = OptInt(j, "instance_id");
    r.created_instance = Bool(j, "created_instance");
    r.resolved_by = String(j, "resolved_by");
    r.distillation = j.at("distillation").get<std::string>();
    r.procedure = OptProcedure(j, "procedure");
    r.detail = String(j, "detail");
    r.key_view_added = Bool(j, "key_view_added");
    r.key_views_pending = OptInt(j, "key_views_pending").value_or(0);
    if (auto sc = j.find("self_correction"); sc != j.end() && sc->is_object()) {
      r.self_correction =
          SelfCorrection{sc->value("previous", Procedure()),
                         Bool(*sc, "replaced"), String(*sc, "reason")};
    }
    r.ambiguous = Bool(j, "ambiguous");
    r.replayed = Bool(j, "replayed");
  });
}

Result<Encounter> DecodeEncounter(const std::string& body) {
  return Decode<Encounter>(body, "encounter", [](const json& j, auto& e) {
    e.encounter_id = j.at("encounter_id").get<int64_t>();
    e.task = String(j, "task");
    e.robot_id = String(j, "robot_id");
    e.recall_id = OptInt(j, "recall_id");
    e.instance_id = OptInt(j, "instance_id");
    e.operations = codec::DecodeOperations(Member(j, "operations"));
    e.success = Bool(j, "success");
    e.conditioned_on = OptProcedure(j, "conditioned_on");
    e.frame_count = OptInt(j, "frame_count").value_or(0);
    e.action_count = OptInt(j, "action_count");
    e.distillation = j.at("distillation").get<std::string>();
    e.procedure = OptProcedure(j, "procedure");
    e.detail = String(j, "detail");
    e.idempotency_key = OptString(j, "idempotency_key");
    if (auto job = j.find("job"); job != j.end() && job->is_object()) {
      e.job =
          DistillJob{job->at("id").get<int64_t>(), String(*job, "state"),
                     OptInt(*job, "attempts").value_or(0),
                     String(*job, "next_run_at"), String(*job, "last_error")};
    }
    e.created_at = String(j, "created_at");
    e.updated_at = String(j, "updated_at");
  });
}

Result<InstancePage> DecodeInstancePage(const std::string& body) {
  return Decode<InstancePage>(body, "instances", [](const json& j, auto& p) {
    for (const json& row : j.at("data")) {
      InstanceSummary s;
      s.instance_id = row.at("instance_id").get<int64_t>();
      s.label = OptString(row, "label");
      s.created_at = String(row, "created_at");
      s.updated_at = String(row, "updated_at");
      s.procedures =
          row.value("procedures", std::map<std::string, Procedure>());
      p.data.push_back(std::move(s));
    }
    p.next_cursor = OptString(j, "next_cursor");
  });
}

Result<Instance> DecodeInstance(const std::string& body) {
  return Decode<Instance>(body, "instance", [](const json& j, auto& i) {
    i.instance_id = j.at("instance_id").get<int64_t>();
    i.label = OptString(j, "label");
    i.created_at = String(j, "created_at");
    i.updated_at = String(j, "updated_at");
    for (const auto& [task, view] : Member(j, "procedures").items()) {
      FillStoredProcedure(view, i.procedures[task]);
    }
    i.encounters = OptInt(j, "encounters").value_or(0);
    i.recent_encounters = j.value("recent_encounters", std::vector<int64_t>());
    i.key_views = OptInt(j, "key_views").value_or(0);
    for (const json& k : Member(j, "explicit_keys")) {
      i.explicit_keys.push_back({String(k, "kind"), String(k, "value")});
    }
    i.ambiguous = Bool(j, "ambiguous");
  });
}

Result<History> DecodeHistory(const std::string& body) {
  return Decode<History>(body, "history", [](const json& j, auto& h) {
    h.instance_id = j.at("instance_id").get<int64_t>();
    for (const json& row : j.at("data")) {
      FillHistoryEntry(row, h.data.emplace_back());
    }
  });
}

Result<StoredProcedure> DecodeStoredProcedure(const std::string& body) {
  return Decode<StoredProcedure>(body, "procedure", FillStoredProcedure);
}

Result<TaskList> DecodeTaskList(const std::string& body) {
  return Decode<TaskList>(body, "tasks", [](const json& j, auto& l) {
    for (const json& row : j.at("data")) {
      FillTaskSummary(row, l.data.emplace_back());
    }
  });
}

Result<TaskDocument> DecodeTaskDocument(const std::string& body) {
  return Decode<TaskDocument>(body, "task", [](const json& j, auto& t) {
    t.name = j.at("name").get<std::string>();
    t.instruction = String(j, "instruction");
    t.procedures = j.value("procedures", std::vector<Procedure>());
    t.probes = j.value("probes", std::vector<Procedure>());
  });
}

Result<ProbeStatus> DecodeProbeStatus(const std::string& body) {
  return Decode<ProbeStatus>(body, "probe", [](const json& j, auto& p) {
    p.status = j.at("status").get<std::string>();
  });
}

Result<VersionInfo> DecodeVersionInfo(const std::string& body) {
  return Decode<VersionInfo>(body, "version", [](const json& j, auto& v) {
    v.iomd = j.at("iomd").get<std::string>();
    v.api = String(j, "api");
    v.schema_version = OptInt(j, "schema_version").value_or(0);
    v.tasks = OptInt(j, "tasks").value_or(0);
    v.vlm = String(j, "vlm");
  });
}

Result<BackupResult> DecodeBackupResult(const std::string& body) {
  return Decode<BackupResult>(body, "backup", [](const json& j, auto& b) {
    b.path = j.at("path").get<std::string>();
    b.bytes = OptInt(j, "bytes").value_or(0);
  });
}

}  // namespace iom::client::internal
