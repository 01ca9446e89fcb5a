// SqliteReadTxn: encounters, recalls and jobs.
#include <algorithm>
#include <utility>

#include "server/store/codec.h"
#include "server/store/sqlite_txn.h"

namespace iom::store {
namespace {

using sqlite::Statement;

#define IOM_ENCOUNTER_COLUMNS                                           \
  "id, idempotency_key, task, robot_id, recall_id, instance_id, body, " \
  "distillation, procedure, detail, frame_count, created_at, updated_at"
#define IOM_JOB_COLUMNS                                                \
  "id, kind, encounter_id, state, attempts, next_run_at, last_error, " \
  "created_at, updated_at, progress"

StatusOr<EncounterRecord> EncounterFromRow(const Statement& st) {
  EncounterRecord r;
  r.id = st.Int(0);
  r.idempotency_key = st.OptText(1);
  r.task = st.Text(2);
  r.robot_id = st.Text(3);
  r.recall_id = st.OptInt(4);
  r.instance_id = st.OptInt(5);
  r.body = st.Text(6);
  IOM_ASSIGN_OR_RETURN(r.distillation,
                       internal::StoredDistillation(st.TextView(7)));
  if (!st.IsNull(8)) {
    IOM_ASSIGN_OR_RETURN(r.procedure,
                         internal::DecodeProcedure(st.TextView(8)));
  }
  r.detail = st.Text(9);
  r.frame_count = st.Int(10);
  r.created_at = st.Int(11);
  r.updated_at = st.Int(12);
  return r;
}

StatusOr<JobRecord> JobFromRow(const Statement& st) {
  JobRecord r;
  r.id = st.Int(0);
  r.kind = st.Text(1);
  r.encounter_id = st.Int(2);
  IOM_ASSIGN_OR_RETURN(r.state, internal::StoredJobState(st.TextView(3)));
  r.attempts = st.Int(4);
  r.next_run_at = st.Int(5);
  r.last_error = st.Text(6);
  r.created_at = st.Int(7);
  r.updated_at = st.Int(8);
  r.progress = st.Int(9);
  return r;
}

// Steps `st` once; the decoded row, or an empty optional when there is none.
template <typename T>
StatusOr<std::optional<T>> OptionalRow(
    Statement& st, StatusOr<T> (*decode)(const Statement&)) {
  IOM_ASSIGN_OR_RETURN(bool row, st.Step());
  if (!row) return std::optional<T>();
  IOM_ASSIGN_OR_RETURN(T record, decode(st));
  return std::optional<T>(std::move(record));
}

Status Missing(std::string_view what, int64_t id) {
  return NotFound(std::string(what) + " " + std::to_string(id) + " not found");
}

}  // namespace

StatusOr<EncounterRecord> SqliteReadTxn::GetEncounter(int64_t id) {
  IOM_ASSIGN_OR_RETURN(Statement st,
                       db_.Prepare("SELECT " IOM_ENCOUNTER_COLUMNS
                                   " FROM encounters WHERE id = ?1",
                                   "get encounter"));
  st.BindInt(1, id);
  IOM_ASSIGN_OR_RETURN(std::optional<EncounterRecord> record,
                       OptionalRow(st, EncounterFromRow));
  if (!record) return Missing("encounter", id);
  return std::move(*record);
}

StatusOr<std::optional<EncounterRecord>>
SqliteReadTxn::FindEncounterByIdempotencyKey(std::string_view key) {
  IOM_ASSIGN_OR_RETURN(
      Statement st, db_.Prepare("SELECT " IOM_ENCOUNTER_COLUMNS
                                " FROM encounters WHERE idempotency_key = ?1",
                                "find encounter by idempotency key"));
  st.BindText(1, key);
  return OptionalRow(st, EncounterFromRow);
}

StatusOr<std::vector<EncounterRecord>> SqliteReadTxn::ListEncounters(
    int64_t instance_id, int limit) {
  IOM_ASSIGN_OR_RETURN(Statement st,
                       db_.Prepare("SELECT " IOM_ENCOUNTER_COLUMNS
                                   " FROM encounters WHERE instance_id = ?1 "
                                   "ORDER BY id DESC LIMIT ?2",
                                   "list encounters"));
  st.BindInt(1, instance_id);
  st.BindInt(2, std::max(limit, 0));
  std::vector<EncounterRecord> encounters;
  for (;;) {
    IOM_ASSIGN_OR_RETURN(std::optional<EncounterRecord> record,
                         OptionalRow(st, EncounterFromRow));
    if (!record) return encounters;
    encounters.push_back(std::move(*record));
  }
}

StatusOr<std::vector<std::string>> SqliteReadTxn::GetEncounterFrames(
    int64_t encounter_id) {
  IOM_ASSIGN_OR_RETURN(Statement st,
                       db_.Prepare("SELECT image FROM encounter_frames "
                                   "WHERE encounter_id = ?1 ORDER BY idx",
                                   "get encounter frames"));
  st.BindInt(1, encounter_id);
  std::vector<std::string> frames;
  for (;;) {
    IOM_ASSIGN_OR_RETURN(bool row, st.Step());
    if (!row) return frames;
    frames.push_back(st.Blob(0));
  }
}

StatusOr<RecallRecord> SqliteReadTxn::GetRecall(int64_t id) {
  IOM_ASSIGN_OR_RETURN(RecallLogEntry entry, GetRecallLogEntry(id));
  return std::move(entry.recall);
}

StatusOr<JobRecord> SqliteReadTxn::GetJob(int64_t id) {
  IOM_ASSIGN_OR_RETURN(Statement st, db_.Prepare("SELECT " IOM_JOB_COLUMNS
                                                 " FROM jobs WHERE id = ?1",
                                                 "get job"));
  st.BindInt(1, id);
  IOM_ASSIGN_OR_RETURN(std::optional<JobRecord> record,
                       OptionalRow(st, JobFromRow));
  if (!record) return Missing("job", id);
  return std::move(*record);
}

StatusOr<std::optional<JobRecord>> SqliteReadTxn::FindJobForEncounter(
    int64_t encounter_id, std::optional<std::string_view> kind) {
  IOM_ASSIGN_OR_RETURN(Statement st,
                       db_.Prepare("SELECT " IOM_JOB_COLUMNS
                                   " FROM jobs WHERE encounter_id = ?1 "
                                   "AND (?2 IS NULL OR kind = ?2) "
                                   "ORDER BY id DESC LIMIT 1",
                                   "find job for encounter"));
  st.BindInt(1, encounter_id);
  if (kind) {
    st.BindText(2, *kind);
  } else {
    st.BindNull(2);
  }
  return OptionalRow(st, JobFromRow);
}

StatusOr<int64_t> SqliteReadTxn::CountJobs(JobState state) {
  IOM_ASSIGN_OR_RETURN(
      Statement st,
      db_.Prepare("SELECT count(*) FROM jobs WHERE state = ?1", "count jobs"));
  st.BindText(1, ToString(state));
  IOM_ASSIGN_OR_RETURN(bool row, st.Step());
  return row ? st.Int(0) : 0;
}

}  // namespace iom::store
