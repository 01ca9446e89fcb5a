// Record types of the IOM store: one struct per table row, in plain C++
// types, as read from and written to server/store. Ids are the SQLite
// rowids (int64_t); timestamps are milliseconds since the Unix epoch; a
// nullable column is a std::optional; JSON documents the store does not
// interpret (task definitions, encounter bodies, persisted state) are
// strings; byte strings (descriptors, images) are std::string.
//
// Thread-safety: value types.
#ifndef IOM_SERVER_STORE_RECORDS_H_
#define IOM_SERVER_STORE_RECORDS_H_

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "proto/procedure.h"
#include "proto/status.h"

namespace iom::store {

// Procedure (op names in execution order): proto/procedure.h.

// Who produced a procedure.
enum class ProcedureSource { kRule, kVlm, kManual };
// Where an encounter's distillation stands.
enum class DistillationState { kDone, kPending, kFailed, kSkipped };
// What a recall answered with.
enum class RecallKind { kRecalled, kProbe };
enum class JobState { kQueued, kRunning, kDone, kFailed };

// Names as stored and as used on the wire: "rule", "vlm", "manual";
// "done", "pending", "failed", "skipped"; "recalled", "probe";
// "queued", "running", "done", "failed".
std::string_view ToString(ProcedureSource source);
std::string_view ToString(DistillationState state);
std::string_view ToString(RecallKind kind);
std::string_view ToString(JobState state);
// kInvalidArgument for an unknown name.
StatusOr<ProcedureSource> ParseProcedureSource(std::string_view name);
StatusOr<DistillationState> ParseDistillationState(std::string_view name);
StatusOr<RecallKind> ParseRecallKind(std::string_view name);
StatusOr<JobState> ParseJobState(std::string_view name);

struct TaskRecord {
  std::string name;
  std::string json;  // the task definition (schema/tasks/<name>.json)
  int64_t updated_at = 0;
};

struct InstanceRecord {
  int64_t id = 0;
  std::optional<std::string> label;
  int64_t created_at = 0;
  int64_t updated_at = 0;  // bumped by AddKeyView, AddExplicitKey, SetProcedure
};

struct InstanceQuery {
  // Only instances with a procedure or an encounter for this task.
  std::optional<std::string> task = std::nullopt;
  // Only instances whose label contains this text (case-insensitive ASCII).
  std::optional<std::string> label_contains = std::nullopt;
  int limit = 100;       // clamped to [1, 1000]
  int64_t after_id = 0;  // cursor: the previous page's next_cursor
};

struct InstancePage {
  std::vector<InstanceRecord> instances;  // ascending id
  std::optional<int64_t> next_cursor;     // absent on the last page
};

// An appearance key view. The JPEG is fetched separately
// (ReadTxn::GetKeyViewJpeg) to keep listings small.
struct KeyViewRecord {
  int64_t id = 0;
  int64_t instance_id = 0;
  std::string descriptor;
  std::optional<int64_t> encounter_id;  // the encounter it was taken from
  int64_t created_at = 0;
  // Which of the encounter's stored frames (0: its first) the view was
  // computed from; absent when unknown.
  std::optional<int64_t> frame_index;
};

// A client object_key or a QR/fiducial payload naming an instance.
struct ExplicitKeyRecord {
  std::string kind;  // e.g. "object_key", "qr"
  std::string value;
  int64_t instance_id = 0;
  int64_t created_at = 0;
};

// The current procedure of an instance for a task.
struct ProcedureRecord {
  int64_t instance_id = 0;
  std::string task;
  Procedure procedure;
  ProcedureSource source = ProcedureSource::kRule;
  std::string model;    // the VLM that produced it, or ""
  int64_t version = 0;  // 1 for the first, +1 per SetProcedure
  int64_t updated_at = 0;
  int64_t contradictions = 0;  // encounters that contradicted it
  bool ambiguous = false;      // perceptual aliasing suspected
  std::string state;           // persisted world state (JSON) or ""
};

// A new procedure for (instance, task), as passed to SetProcedure.
struct ProcedureChange {
  std::string task;
  Procedure procedure;
  ProcedureSource source = ProcedureSource::kRule;
  std::string model;
  std::string reason;  // why it changed, kept in the history
  std::optional<int64_t> encounter_id;
  std::string state;
};

// The counters and state that change without a new procedure version.
struct ProcedureFlags {
  int64_t contradictions = 0;
  bool ambiguous = false;
  std::string state = "";
};

// One procedure change; `previous` is absent for version 1.
struct HistoryRecord {
  int64_t id = 0;
  int64_t instance_id = 0;
  std::string task;
  int64_t version = 0;
  Procedure procedure;
  std::optional<Procedure> previous;
  ProcedureSource source = ProcedureSource::kRule;
  std::string model;
  std::string reason;
  std::optional<int64_t> encounter_id;
  int64_t created_at = 0;
};

struct EncounterRecord {
  int64_t id = 0;
  std::optional<std::string> idempotency_key;
  std::string task;
  std::string robot_id;
  std::optional<int64_t> recall_id;
  std::optional<int64_t> instance_id;  // NULL until resolved, or deleted
  std::string body;                    // the posted JSON without images
  DistillationState distillation = DistillationState::kPending;
  std::optional<Procedure> procedure;  // the distilled procedure, if any
  std::string detail;                  // reason or error of distillation
  int64_t frame_count = 0;             // set by InsertEncounter
  int64_t created_at = 0;
  int64_t updated_at = 0;
};

struct RecallCandidate {
  int64_t instance_id = 0;
  double score = 0;
};

struct RecallRecord {
  int64_t id = 0;
  std::string task;
  std::string robot_id;
  std::optional<int64_t> instance_id;  // the hit; kept if deleted later
  bool hit = false;
  RecallKind kind = RecallKind::kProbe;
  Procedure procedure;
  double confidence = 0;
  std::vector<RecallCandidate> candidates;
  std::string detail;
  int64_t created_at = 0;
  // What the recall saw (key source, per-candidate evidence, verifier), a
  // JSON object the store does not interpret; "{}" when not recorded.
  std::string evidence = "{}";
};

// A recall as listed: the record and what the encounter that followed it
// (the first posted with its recall_id) resolved to.
struct RecallLogEntry {
  RecallRecord recall;
  std::optional<int64_t> encounter_id;
  std::optional<int64_t> resolved_instance_id;  // NULL if unresolved/deleted
};

struct RecallQuery {
  int limit = 50;         // clamped to [1, 1000]
  int64_t before_id = 0;  // cursor: the previous page's next_cursor; 0 = newest
  std::optional<bool> hit = std::nullopt;  // only hits or only misses
  std::optional<int64_t> instance_id = std::nullopt;  // answered or resolved
};

struct RecallPage {
  std::vector<RecallLogEntry> recalls;  // newest first
  std::optional<int64_t> next_cursor;   // absent on the last page
};

struct JobRecord {
  int64_t id = 0;
  std::string kind;  // e.g. "distill"
  int64_t encounter_id = 0;
  JobState state = JobState::kQueued;
  int64_t attempts = 0;  // claims so far
  int64_t next_run_at = 0;
  std::string last_error;
  int64_t created_at = 0;
  int64_t updated_at = 0;
  // How far the job has come (its handler's meaning: for "key_views", the
  // next frame to look at), kept across a crash.
  int64_t progress = 0;
};

}  // namespace iom::store

#endif  // IOM_SERVER_STORE_RECORDS_H_
