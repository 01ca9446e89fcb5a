// PgReadTxn: encounters, recalls (with the recall log) and jobs.
#include <algorithm>
#include <utility>

#include "server/store/codec.h"
#include "server/store/pg/txn.h"

namespace iom::store::pg {
namespace {

namespace codec = ::iom::store::internal;

#define IOM_PG_ENCOUNTER_COLUMNS                                        \
  "id, idempotency_key, task, robot_id, recall_id, instance_id, body, " \
  "distillation, procedure, detail, frame_count, created_at, updated_at"
// The first encounter posted with the recall's id, and its instance.
#define IOM_PG_RECALL_LOG_SELECT                                      \
  "SELECT r.id, r.task, r.robot_id, r.instance_id, r.hit, r.kind, "   \
  "r.procedure, r.confidence, r.candidates, r.detail, r.created_at, " \
  "r.evidence, e.id, e.instance_id FROM recalls r "                   \
  "LEFT JOIN encounters e ON e.id = (SELECT min(id) FROM encounters " \
  "                                  WHERE recall_id = r.id) "

StatusOr<EncounterRecord> EncounterFromRow(const Result& r, int i) {
  EncounterRecord e;
  e.id = r.Int(i, 0);
  e.idempotency_key = r.OptText(i, 1);
  e.task = r.Text(i, 2);
  e.robot_id = r.Text(i, 3);
  e.recall_id = r.OptInt(i, 4);
  e.instance_id = r.OptInt(i, 5);
  e.body = r.Text(i, 6);
  IOM_ASSIGN_OR_RETURN(e.distillation,
                       codec::StoredDistillation(r.TextView(i, 7)));
  if (!r.IsNull(i, 8)) {
    IOM_ASSIGN_OR_RETURN(e.procedure, codec::DecodeProcedure(r.TextView(i, 8)));
  }
  e.detail = r.Text(i, 9);
  e.frame_count = r.Int(i, 10);
  e.created_at = r.Int(i, 11);
  e.updated_at = r.Int(i, 12);
  return e;
}

StatusOr<RecallLogEntry> EntryFromRow(const Result& r, int i) {
  RecallLogEntry entry;
  RecallRecord& c = entry.recall;
  c.id = r.Int(i, 0);
  c.task = r.Text(i, 1);
  c.robot_id = r.Text(i, 2);
  c.instance_id = r.OptInt(i, 3);
  c.hit = r.Int(i, 4) != 0;
  IOM_ASSIGN_OR_RETURN(c.kind, codec::StoredRecallKind(r.TextView(i, 5)));
  IOM_ASSIGN_OR_RETURN(c.procedure, codec::DecodeProcedure(r.TextView(i, 6)));
  c.confidence = r.Double(i, 7);
  IOM_ASSIGN_OR_RETURN(c.candidates, codec::DecodeCandidates(r.TextView(i, 8)));
  c.detail = r.Text(i, 9);
  c.created_at = r.Int(i, 10);
  c.evidence = r.Text(i, 11);
  entry.encounter_id = r.OptInt(i, 12);
  entry.resolved_instance_id = r.OptInt(i, 13);
  return entry;
}

Status Missing(std::string_view what, int64_t id) {
  return NotFound(std::string(what) + " " + std::to_string(id) + " not found");
}

}  // namespace

// Shared with write_log.cc (ClaimNextJob returns the claimed row).
StatusOr<JobRecord> internal::JobFromRow(const Result& r, int i) {
  JobRecord j;
  j.id = r.Int(i, 0);
  j.kind = r.Text(i, 1);
  j.encounter_id = r.Int(i, 2);
  IOM_ASSIGN_OR_RETURN(j.state, codec::StoredJobState(r.TextView(i, 3)));
  j.attempts = r.Int(i, 4);
  j.next_run_at = r.Int(i, 5);
  j.last_error = r.Text(i, 6);
  j.created_at = r.Int(i, 7);
  j.updated_at = r.Int(i, 8);
  j.progress = r.Int(i, 9);
  return j;
}

StatusOr<EncounterRecord> PgReadTxn::GetEncounter(int64_t id) {
  IOM_ASSIGN_OR_RETURN(Result r, Query("SELECT " IOM_PG_ENCOUNTER_COLUMNS
                                       " FROM encounters WHERE id = $1::bigint",
                                       {Param::Int(id)}, "get encounter"));
  if (r.rows() == 0) return Missing("encounter", id);
  return EncounterFromRow(r, 0);
}

StatusOr<std::optional<EncounterRecord>>
PgReadTxn::FindEncounterByIdempotencyKey(std::string_view key) {
  IOM_ASSIGN_OR_RETURN(
      Result r, Query("SELECT " IOM_PG_ENCOUNTER_COLUMNS
                      " FROM encounters WHERE idempotency_key = $1::text",
                      {Param::Text(key)}, "find encounter by idempotency key"));
  if (r.rows() == 0) return std::optional<EncounterRecord>();
  IOM_ASSIGN_OR_RETURN(EncounterRecord e, EncounterFromRow(r, 0));
  return std::optional<EncounterRecord>(std::move(e));
}

StatusOr<std::vector<EncounterRecord>> PgReadTxn::ListEncounters(
    int64_t instance_id, int limit) {
  IOM_ASSIGN_OR_RETURN(
      Result r, Query("SELECT " IOM_PG_ENCOUNTER_COLUMNS
                      " FROM encounters WHERE instance_id = $1::bigint "
                      "ORDER BY id DESC LIMIT $2::bigint",
                      {Param::Int(instance_id), Param::Int(std::max(limit, 0))},
                      "list encounters"));
  std::vector<EncounterRecord> encounters;
  for (int i = 0; i < r.rows(); ++i) {
    IOM_ASSIGN_OR_RETURN(EncounterRecord e, EncounterFromRow(r, i));
    encounters.push_back(std::move(e));
  }
  return encounters;
}

StatusOr<std::vector<std::string>> PgReadTxn::GetEncounterFrames(
    int64_t encounter_id) {
  IOM_ASSIGN_OR_RETURN(
      Result r, Query("SELECT image FROM encounter_frames "
                      "WHERE encounter_id = $1::bigint ORDER BY idx",
                      {Param::Int(encounter_id)}, "get encounter frames"));
  std::vector<std::string> frames;
  for (int i = 0; i < r.rows(); ++i) frames.emplace_back(r.BytesView(i, 0));
  return frames;
}

StatusOr<RecallRecord> PgReadTxn::GetRecall(int64_t id) {
  IOM_ASSIGN_OR_RETURN(RecallLogEntry entry, GetRecallLogEntry(id));
  return std::move(entry.recall);
}

StatusOr<RecallLogEntry> PgReadTxn::GetRecallLogEntry(int64_t id) {
  IOM_ASSIGN_OR_RETURN(Result r,
                       Query(IOM_PG_RECALL_LOG_SELECT "WHERE r.id = $1::bigint",
                             {Param::Int(id)}, "get recall"));
  if (r.rows() == 0) return Missing("recall", id);
  return EntryFromRow(r, 0);
}

StatusOr<RecallPage> PgReadTxn::ListRecalls(const RecallQuery& query) {
  const int limit = std::clamp(query.limit, 1, 1000);
  std::optional<int64_t> hit;
  if (query.hit) hit = *query.hit ? 1 : 0;
  IOM_ASSIGN_OR_RETURN(
      Result r, Query(IOM_PG_RECALL_LOG_SELECT
                      "WHERE ($1::bigint = 0 OR r.id < $1::bigint) "
                      "AND ($2::bigint IS NULL OR r.hit = $2::bigint) "
                      "AND ($3::bigint IS NULL OR r.instance_id = $3::bigint "
                      "     OR e.instance_id = $3::bigint) "
                      "ORDER BY r.id DESC LIMIT $4::bigint",
                      {Param::Int(query.before_id), Param::OptInt(hit),
                       Param::OptInt(query.instance_id), Param::Int(limit + 1)},
                      "list recalls"));
  RecallPage page;
  for (int i = 0; i < r.rows(); ++i) {
    IOM_ASSIGN_OR_RETURN(RecallLogEntry entry, EntryFromRow(r, i));
    page.recalls.push_back(std::move(entry));
  }
  if (page.recalls.size() > static_cast<size_t>(limit)) {
    page.recalls.pop_back();
    page.next_cursor = page.recalls.back().recall.id;
  }
  return page;
}

StatusOr<JobRecord> PgReadTxn::GetJob(int64_t id) {
  IOM_ASSIGN_OR_RETURN(Result r, Query("SELECT " IOM_PG_JOB_COLUMNS
                                       " FROM jobs WHERE id = $1::bigint",
                                       {Param::Int(id)}, "get job"));
  if (r.rows() == 0) return Missing("job", id);
  return internal::JobFromRow(r, 0);
}

StatusOr<std::optional<JobRecord>> PgReadTxn::FindJobForEncounter(
    int64_t encounter_id, std::optional<std::string_view> kind) {
  IOM_ASSIGN_OR_RETURN(Result r,
                       Query("SELECT " IOM_PG_JOB_COLUMNS
                             " FROM jobs WHERE encounter_id = $1::bigint "
                             "AND ($2::text IS NULL OR kind = $2::text) "
                             "ORDER BY id DESC LIMIT 1",
                             {Param::Int(encounter_id),
                              kind ? Param::Text(*kind) : Param::Null()},
                             "find job for encounter"));
  if (r.rows() == 0) return std::optional<JobRecord>();
  IOM_ASSIGN_OR_RETURN(JobRecord job, internal::JobFromRow(r, 0));
  return std::optional<JobRecord>(std::move(job));
}

StatusOr<int64_t> PgReadTxn::CountJobs(JobState state) {
  IOM_ASSIGN_OR_RETURN(Result r,
                       Query("SELECT count(*) FROM jobs WHERE state = $1::text",
                             {Param::Text(ToString(state))}, "count jobs"));
  return r.Int(0, 0);
}

}  // namespace iom::store::pg
