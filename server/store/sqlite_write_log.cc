// SqliteWriteTxn: encounters, recalls and jobs.
#include <nlohmann/json.hpp>
#include <utility>

#include "server/store/codec.h"
#include "server/store/sqlite_txn.h"

namespace iom::store {
namespace {

using sqlite::Statement;

Status CheckEncounterExists(sqlite::Db& db, int64_t id) {
  IOM_ASSIGN_OR_RETURN(
      Statement st,
      db.Prepare("SELECT 1 FROM encounters WHERE id = ?1", "check encounter"));
  st.BindInt(1, id);
  IOM_ASSIGN_OR_RETURN(bool row, st.Step());
  if (row) return Status::Ok();
  return NotFound("encounter " + std::to_string(id) + " not found");
}

Status InsertFrames(sqlite::Db& db, int64_t encounter_id,
                    const std::vector<std::string>& frames) {
  IOM_ASSIGN_OR_RETURN(
      Statement st,
      db.Prepare("INSERT INTO encounter_frames (encounter_id, idx, image) "
                 "VALUES (?1, ?2, ?3)",
                 "insert encounter frame"));
  for (size_t i = 0; i < frames.size(); ++i) {
    st.Reset();
    st.BindInt(1, encounter_id);
    st.BindInt(2, static_cast<int64_t>(i));
    st.BindBlob(3, frames[i]);
    IOM_RETURN_IF_ERROR(st.Run());
  }
  return Status::Ok();
}

// Binds `kinds` as a JSON array for "kind IN (SELECT value FROM
// json_each(?))", or NULL (any kind) when empty: one statement text, so the
// statement cache holds it once whatever the kinds.
void BindKinds(Statement& st, int index,
               const std::vector<std::string>& kinds) {
  if (kinds.empty()) {
    st.BindNull(index);
    return;
  }
  st.BindText(index, nlohmann::json(kinds).dump());
}

}  // namespace

StatusOr<int64_t> SqliteWriteTxn::InsertEncounter(
    const EncounterRecord& e, const std::vector<std::string>& frames) {
  if (e.task.empty()) return InvalidArgument("store: encounter has no task");
  if (e.idempotency_key) {
    IOM_ASSIGN_OR_RETURN(std::optional<EncounterRecord> existing,
                         FindEncounterByIdempotencyKey(*e.idempotency_key));
    if (existing) {
      return Conflict("store: idempotency key '" + *e.idempotency_key +
                      "' already used by encounter " +
                      std::to_string(existing->id));
    }
  }
  if (e.instance_id) IOM_RETURN_IF_ERROR(GetInstance(*e.instance_id).status());
  IOM_ASSIGN_OR_RETURN(
      Statement st,
      db_.Prepare("INSERT INTO encounters (idempotency_key, task, robot_id, "
                  "recall_id, instance_id, body, distillation, procedure, "
                  "detail, frame_count, created_at, updated_at) VALUES "
                  "(?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?11)",
                  "insert encounter"));
  st.BindOptText(1, e.idempotency_key);
  st.BindText(2, e.task);
  st.BindText(3, e.robot_id);
  st.BindOptInt(4, e.recall_id);
  st.BindOptInt(5, e.instance_id);
  st.BindText(6, e.body);
  st.BindText(7, ToString(e.distillation));
  if (e.procedure) {
    st.BindText(8, internal::EncodeProcedure(*e.procedure));
  } else {
    st.BindNull(8);
  }
  st.BindText(9, e.detail);
  st.BindInt(10, static_cast<int64_t>(frames.size()));
  st.BindInt(11, clock_.NowMs());
  IOM_RETURN_IF_ERROR(st.Run());
  const int64_t id = db_.LastInsertRowId();
  IOM_RETURN_IF_ERROR(InsertFrames(db_, id, frames));
  return id;
}

Status SqliteWriteTxn::UpdateEncounterDistillation(
    int64_t id, DistillationState state,
    const std::optional<Procedure>& procedure, std::string_view detail) {
  IOM_ASSIGN_OR_RETURN(
      Statement st,
      db_.Prepare("UPDATE encounters SET distillation = ?2, procedure = ?3, "
                  "detail = ?4, updated_at = ?5 WHERE id = ?1",
                  "update encounter distillation"));
  st.BindInt(1, id);
  st.BindText(2, ToString(state));
  if (procedure) {
    st.BindText(3, internal::EncodeProcedure(*procedure));
  } else {
    st.BindNull(3);
  }
  st.BindText(4, detail);
  st.BindInt(5, clock_.NowMs());
  IOM_RETURN_IF_ERROR(st.Run());
  return ExpectOneChange("encounter", id);
}

Status SqliteWriteTxn::SetEncounterInstance(
    int64_t id, std::optional<int64_t> instance_id) {
  if (instance_id) IOM_RETURN_IF_ERROR(GetInstance(*instance_id).status());
  IOM_ASSIGN_OR_RETURN(
      Statement st,
      db_.Prepare("UPDATE encounters SET instance_id = ?2, updated_at = ?3 "
                  "WHERE id = ?1",
                  "set encounter instance"));
  st.BindInt(1, id);
  st.BindOptInt(2, instance_id);
  st.BindInt(3, clock_.NowMs());
  IOM_RETURN_IF_ERROR(st.Run());
  return ExpectOneChange("encounter", id);
}

StatusOr<int64_t> SqliteWriteTxn::InsertRecall(const RecallRecord& r) {
  if (r.task.empty()) return InvalidArgument("store: recall has no task");
  IOM_ASSIGN_OR_RETURN(
      Statement st,
      db_.Prepare("INSERT INTO recalls (task, robot_id, instance_id, hit, "
                  "kind, procedure, confidence, candidates, detail, "
                  "created_at, evidence) "
                  "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11)",
                  "insert recall"));
  st.BindText(1, r.task);
  st.BindText(2, r.robot_id);
  st.BindOptInt(3, r.instance_id);
  st.BindInt(4, r.hit ? 1 : 0);
  st.BindText(5, ToString(r.kind));
  st.BindText(6, internal::EncodeProcedure(r.procedure));
  st.BindDouble(7, r.confidence);
  st.BindText(8, internal::EncodeCandidates(r.candidates));
  st.BindText(9, r.detail);
  st.BindInt(10, clock_.NowMs());
  st.BindText(11, r.evidence.empty() ? "{}" : r.evidence);
  IOM_RETURN_IF_ERROR(st.Run());
  return db_.LastInsertRowId();
}

StatusOr<int64_t> SqliteWriteTxn::EnqueueJob(std::string_view kind,
                                             int64_t encounter_id,
                                             int64_t run_at) {
  if (kind.empty()) return InvalidArgument("store: job kind is empty");
  IOM_RETURN_IF_ERROR(CheckEncounterExists(db_, encounter_id));
  IOM_ASSIGN_OR_RETURN(
      Statement st,
      db_.Prepare("INSERT INTO jobs (kind, encounter_id, state, attempts, "
                  "next_run_at, created_at, updated_at) "
                  "VALUES (?1, ?2, 'queued', 0, ?3, ?4, ?4)",
                  "enqueue job"));
  st.BindText(1, kind);
  st.BindInt(2, encounter_id);
  st.BindInt(3, run_at);
  st.BindInt(4, clock_.NowMs());
  IOM_RETURN_IF_ERROR(st.Run());
  return db_.LastInsertRowId();
}

StatusOr<std::optional<JobRecord>> SqliteWriteTxn::ClaimNextJob(
    int64_t now, const std::vector<std::string>& kinds) {
  int64_t id = 0;
  {
    IOM_ASSIGN_OR_RETURN(
        Statement st,
        db_.Prepare("SELECT id FROM jobs WHERE state = 'queued' AND "
                    "next_run_at <= ?1 AND (?2 IS NULL OR kind IN "
                    "(SELECT value FROM json_each(?2))) "
                    "ORDER BY next_run_at, id LIMIT 1",
                    "find next job"));
    st.BindInt(1, now);
    BindKinds(st, 2, kinds);
    IOM_ASSIGN_OR_RETURN(bool row, st.Step());
    if (!row) return std::optional<JobRecord>();
    id = st.Int(0);
  }
  IOM_ASSIGN_OR_RETURN(
      Statement st,
      db_.Prepare("UPDATE jobs SET state = 'running', attempts = attempts + 1, "
                  "updated_at = ?2 WHERE id = ?1",
                  "claim job"));
  st.BindInt(1, id);
  st.BindInt(2, clock_.NowMs());
  IOM_RETURN_IF_ERROR(st.Run());
  IOM_ASSIGN_OR_RETURN(JobRecord job, GetJob(id));
  return std::optional<JobRecord>(std::move(job));
}

Status SqliteWriteTxn::FinishJob(int64_t id, JobState state,
                                 std::string_view error) {
  if (state != JobState::kDone && state != JobState::kFailed) {
    return InvalidArgument("store: a job finishes as done or failed, not " +
                           std::string(ToString(state)));
  }
  IOM_ASSIGN_OR_RETURN(
      Statement st, db_.Prepare("UPDATE jobs SET state = ?2, last_error = ?3, "
                                "updated_at = ?4 WHERE id = ?1",
                                "finish job"));
  st.BindInt(1, id);
  st.BindText(2, ToString(state));
  st.BindText(3, error);
  st.BindInt(4, clock_.NowMs());
  IOM_RETURN_IF_ERROR(st.Run());
  return ExpectOneChange("job", id);
}

Status SqliteWriteTxn::RescheduleJob(int64_t id, int64_t next_run_at,
                                     std::string_view error) {
  IOM_ASSIGN_OR_RETURN(
      Statement st,
      db_.Prepare("UPDATE jobs SET state = 'queued', next_run_at = ?2, "
                  "last_error = ?3, updated_at = ?4 WHERE id = ?1",
                  "reschedule job"));
  st.BindInt(1, id);
  st.BindInt(2, next_run_at);
  st.BindText(3, error);
  st.BindInt(4, clock_.NowMs());
  IOM_RETURN_IF_ERROR(st.Run());
  return ExpectOneChange("job", id);
}

Status SqliteWriteTxn::SetJobProgress(int64_t id, int64_t progress) {
  IOM_ASSIGN_OR_RETURN(
      Statement st,
      db_.Prepare(
          "UPDATE jobs SET progress = ?2, updated_at = ?3 WHERE id = ?1",
          "set job progress"));
  st.BindInt(1, id);
  st.BindInt(2, progress);
  st.BindInt(3, clock_.NowMs());
  IOM_RETURN_IF_ERROR(st.Run());
  return ExpectOneChange("job", id);
}

StatusOr<int64_t> SqliteWriteTxn::RequeueRunningJobs(
    const std::vector<std::string>& kinds) {
  IOM_ASSIGN_OR_RETURN(
      Statement st,
      db_.Prepare("UPDATE jobs SET state = 'queued', updated_at = ?1 "
                  "WHERE state = 'running' AND (?2 IS NULL OR kind IN "
                  "(SELECT value FROM json_each(?2)))",
                  "requeue running jobs"));
  st.BindInt(1, clock_.NowMs());
  BindKinds(st, 2, kinds);
  IOM_RETURN_IF_ERROR(st.Run());
  return db_.Changes();
}

}  // namespace iom::store
