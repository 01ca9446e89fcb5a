// PgWriteTxn: encounters, recalls and jobs (claimed with FOR UPDATE SKIP
// LOCKED, under a lease: txn.h).
#include <utility>

#include "server/store/codec.h"
#include "server/store/pg/txn.h"

namespace iom::store::pg {

namespace codec = ::iom::store::internal;

Param internal::KindsParam(const std::vector<std::string>& kinds) {
  if (kinds.empty()) return Param::Null();
  // An array literal: every element quoted, '"' and '\' escaped.
  std::string literal = "{";
  for (size_t i = 0; i < kinds.size(); ++i) {
    if (i > 0) literal += ',';
    literal += '"';
    for (char c : kinds[i]) {
      if (c == '"' || c == '\\') literal += '\\';
      literal += c;
    }
    literal += '"';
  }
  literal += '}';
  return Param::Text(literal);
}

StatusOr<int64_t> PgWriteTxn::InsertEncounter(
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
  // A concurrent insert with the same key on another replica: the UNIQUE
  // constraint answers kConflict (or a serialization failure, retried).
  IOM_ASSIGN_OR_RETURN(
      Result r,
      Query("INSERT INTO encounters (idempotency_key, task, robot_id, "
            "recall_id, instance_id, body, distillation, procedure, detail, "
            "frame_count, created_at, updated_at) VALUES ($1::text, $2::text, "
            "$3::text, $4::bigint, $5::bigint, $6::text, $7::text, $8::text, "
            "$9::text, $10::bigint, $11::bigint, $11::bigint) RETURNING id",
            {Param::OptText(e.idempotency_key), Param::Text(e.task),
             Param::Text(e.robot_id), Param::OptInt(e.recall_id),
             Param::OptInt(e.instance_id), Param::Text(e.body),
             Param::Text(ToString(e.distillation)),
             e.procedure ? Param::Text(codec::EncodeProcedure(*e.procedure))
                         : Param::Null(),
             Param::Text(e.detail),
             Param::Int(static_cast<int64_t>(frames.size())),
             Param::Int(clock_.NowMs())},
            "insert encounter"));
  const int64_t id = r.Int(0, 0);
  for (size_t i = 0; i < frames.size(); ++i) {
    IOM_RETURN_IF_ERROR(
        Query("INSERT INTO encounter_frames (encounter_id, idx, image) "
              "VALUES ($1::bigint, $2::bigint, $3)",
              {Param::Int(id), Param::Int(static_cast<int64_t>(i)),
               Param::Bytes(frames[i])},
              "insert encounter frame")
            .status());
  }
  return id;
}

Status PgWriteTxn::UpdateEncounterDistillation(
    int64_t id, DistillationState state,
    const std::optional<Procedure>& procedure, std::string_view detail) {
  return ChangeOne(
      "UPDATE encounters SET distillation = $2::text, procedure = $3::text, "
      "detail = $4::text, updated_at = $5::bigint WHERE id = $1::bigint",
      {Param::Int(id), Param::Text(ToString(state)),
       procedure ? Param::Text(codec::EncodeProcedure(*procedure))
                 : Param::Null(),
       Param::Text(detail), Param::Int(clock_.NowMs())},
      "update encounter distillation", "encounter", id);
}

Status PgWriteTxn::SetEncounterInstance(int64_t id,
                                        std::optional<int64_t> instance_id) {
  if (instance_id) IOM_RETURN_IF_ERROR(GetInstance(*instance_id).status());
  return ChangeOne(
      "UPDATE encounters SET instance_id = $2::bigint, updated_at = $3::bigint "
      "WHERE id = $1::bigint",
      {Param::Int(id), Param::OptInt(instance_id), Param::Int(clock_.NowMs())},
      "set encounter instance", "encounter", id);
}

StatusOr<int64_t> PgWriteTxn::InsertRecall(const RecallRecord& c) {
  if (c.task.empty()) return InvalidArgument("store: recall has no task");
  IOM_ASSIGN_OR_RETURN(
      Result r,
      Query("INSERT INTO recalls (task, robot_id, instance_id, hit, kind, "
            "procedure, confidence, candidates, detail, created_at, evidence) "
            "VALUES ($1::text, $2::text, $3::bigint, $4::bigint, $5::text, "
            "$6::text, $7::double precision, $8::text, $9::text, $10::bigint, "
            "$11::text) RETURNING id",
            {Param::Text(c.task), Param::Text(c.robot_id),
             Param::OptInt(c.instance_id), Param::Int(c.hit ? 1 : 0),
             Param::Text(ToString(c.kind)),
             Param::Text(codec::EncodeProcedure(c.procedure)),
             Param::Double(c.confidence),
             Param::Text(codec::EncodeCandidates(c.candidates)),
             Param::Text(c.detail), Param::Int(clock_.NowMs()),
             Param::Text(c.evidence.empty() ? "{}" : c.evidence)},
            "insert recall"));
  return r.Int(0, 0);
}

StatusOr<int64_t> PgWriteTxn::EnqueueJob(std::string_view kind,
                                         int64_t encounter_id, int64_t run_at) {
  if (kind.empty()) return InvalidArgument("store: job kind is empty");
  IOM_RETURN_IF_ERROR(GetEncounter(encounter_id).status());
  IOM_ASSIGN_OR_RETURN(
      Result r,
      Query("INSERT INTO jobs (kind, encounter_id, state, attempts, "
            "next_run_at, created_at, updated_at) VALUES ($1::text, "
            "$2::bigint, 'queued', 0, $3::bigint, $4::bigint, $4::bigint) "
            "RETURNING id",
            {Param::Text(kind), Param::Int(encounter_id), Param::Int(run_at),
             Param::Int(clock_.NowMs())},
            "enqueue job"));
  return r.Int(0, 0);
}

StatusOr<std::optional<JobRecord>> PgWriteTxn::ClaimNextJob(
    int64_t now, const std::vector<std::string>& kinds) {
  // SKIP LOCKED: a job another replica is claiming right now is passed
  // over instead of waited for, so each job is claimed once fleet-wide.
  const int64_t at = clock_.NowMs();
  IOM_ASSIGN_OR_RETURN(
      Result r,
      Query("UPDATE jobs SET state = 'running', attempts = attempts + 1, "
            "updated_at = $2::bigint, claimed_by = $3::text, "
            "lease_until = $4::bigint WHERE id = ("
            "  SELECT id FROM jobs WHERE state = 'queued' "
            "  AND next_run_at <= $1::bigint "
            "  AND ($5::text[] IS NULL OR kind = ANY($5::text[])) "
            "  ORDER BY next_run_at, id LIMIT 1 FOR UPDATE SKIP LOCKED) "
            "RETURNING " IOM_PG_JOB_COLUMNS,
            {Param::Int(now), Param::Int(at), Param::Text(lease_.replica_id),
             Param::Int(at + lease_.lease_ms), internal::KindsParam(kinds)},
            "claim job"));
  if (r.rows() == 0) return std::optional<JobRecord>();
  IOM_ASSIGN_OR_RETURN(JobRecord job, internal::JobFromRow(r, 0));
  return std::optional<JobRecord>(std::move(job));
}

Status PgWriteTxn::FinishJob(int64_t id, JobState state,
                             std::string_view error) {
  if (state != JobState::kDone && state != JobState::kFailed) {
    return InvalidArgument("store: a job finishes as done or failed, not " +
                           std::string(ToString(state)));
  }
  return ChangeOne(
      "UPDATE jobs SET state = $2::text, last_error = $3::text, "
      "updated_at = $4::bigint, lease_until = 0 WHERE id = $1::bigint",
      {Param::Int(id), Param::Text(ToString(state)), Param::Text(error),
       Param::Int(clock_.NowMs())},
      "finish job", "job", id);
}

Status PgWriteTxn::RescheduleJob(int64_t id, int64_t next_run_at,
                                 std::string_view error) {
  return ChangeOne(
      "UPDATE jobs SET state = 'queued', next_run_at = $2::bigint, "
      "last_error = $3::text, updated_at = $4::bigint, lease_until = 0 "
      "WHERE id = $1::bigint",
      {Param::Int(id), Param::Int(next_run_at), Param::Text(error),
       Param::Int(clock_.NowMs())},
      "reschedule job", "job", id);
}

Status PgWriteTxn::SetJobProgress(int64_t id, int64_t progress) {
  // Progress renews the lease of a running job: a long job that keeps
  // reporting is not taken over.
  const int64_t now = clock_.NowMs();
  return ChangeOne(
      "UPDATE jobs SET progress = $2::bigint, updated_at = $3::bigint, "
      "lease_until = CASE WHEN state = 'running' THEN $4::bigint "
      "ELSE lease_until END WHERE id = $1::bigint",
      {Param::Int(id), Param::Int(progress), Param::Int(now),
       Param::Int(now + lease_.lease_ms)},
      "set job progress", "job", id);
}

StatusOr<int64_t> PgWriteTxn::RequeueRunningJobs(
    const std::vector<std::string>& kinds) {
  IOM_ASSIGN_OR_RETURN(
      Result r,
      Query("UPDATE jobs SET state = 'queued', updated_at = $1::bigint, "
            "lease_until = 0 WHERE state = 'running' "
            "AND (claimed_by = $2::text OR lease_until < $1::bigint) "
            "AND ($3::text[] IS NULL OR kind = ANY($3::text[]))",
            {Param::Int(clock_.NowMs()), Param::Text(lease_.replica_id),
             internal::KindsParam(kinds)},
            "requeue running jobs"));
  return r.affected();
}

}  // namespace iom::store::pg
