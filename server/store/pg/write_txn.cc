// PgWriteTxn: tasks, instances, keys and procedures.
#include <utility>

#include "server/store/codec.h"
#include "server/store/pg/txn.h"

namespace iom::store::pg {

namespace codec = ::iom::store::internal;

Status PgWriteTxn::ChangeOne(std::string_view sql,
                             const std::vector<Param>& params,
                             std::string_view what, std::string_view noun,
                             int64_t id) {
  IOM_ASSIGN_OR_RETURN(Result r, Query(sql, params, what));
  if (r.affected() == 1) return Status::Ok();
  return NotFound(std::string(noun) + " " + std::to_string(id) + " not found");
}

Status PgWriteTxn::TouchInstance(int64_t id) {
  return ChangeOne(
      "UPDATE instances SET updated_at = $2::bigint WHERE id = $1::bigint",
      {Param::Int(id), Param::Int(clock_.NowMs())}, "touch instance",
      "instance", id);
}

Status PgWriteTxn::UpsertTask(std::string_view name, std::string_view json) {
  if (name.empty()) return InvalidArgument("store: task name is empty");
  return Query(
             "INSERT INTO tasks (name, json, updated_at) "
             "VALUES ($1::text, $2::text, $3::bigint) ON CONFLICT (name) DO "
             "UPDATE SET json = excluded.json, updated_at = "
             "excluded.updated_at",
             {Param::Text(name), Param::Text(json), Param::Int(clock_.NowMs())},
             "upsert task")
      .status();
}

StatusOr<int64_t> PgWriteTxn::CreateInstance(
    const std::optional<std::string>& label) {
  IOM_ASSIGN_OR_RETURN(
      Result r, Query("INSERT INTO instances (label, created_at, updated_at) "
                      "VALUES ($1::text, $2::bigint, $2::bigint) RETURNING id",
                      {Param::OptText(label), Param::Int(clock_.NowMs())},
                      "create instance"));
  return r.Int(0, 0);
}

Status PgWriteTxn::DeleteInstance(int64_t id) {
  // Keys, procedures and history go by ON DELETE CASCADE; encounters keep
  // their rows with instance_id set to NULL (schema/pg/0001_initial.sql).
  return ChangeOne("DELETE FROM instances WHERE id = $1::bigint",
                   {Param::Int(id)}, "delete instance", "instance", id);
}

Status PgWriteTxn::SetInstanceLabel(int64_t id,
                                    const std::optional<std::string>& label) {
  return ChangeOne(
      "UPDATE instances SET label = $2::text, updated_at = $3::bigint "
      "WHERE id = $1::bigint",
      {Param::Int(id), Param::OptText(label), Param::Int(clock_.NowMs())},
      "set instance label", "instance", id);
}

StatusOr<int64_t> PgWriteTxn::AddKeyView(int64_t instance_id,
                                         std::string_view descriptor,
                                         std::string_view view_jpeg,
                                         std::optional<int64_t> encounter_id,
                                         std::optional<int64_t> frame_index) {
  IOM_RETURN_IF_ERROR(TouchInstance(instance_id));
  IOM_ASSIGN_OR_RETURN(
      Result r,
      Query("INSERT INTO instance_keys (instance_id, descriptor, "
            "encounter_id, created_at, frame_index) VALUES "
            "($1::bigint, $2, $3::bigint, $4::bigint, $5::bigint) RETURNING id",
            {Param::Int(instance_id), Param::Bytes(descriptor),
             Param::OptInt(encounter_id), Param::Int(clock_.NowMs()),
             Param::OptInt(frame_index)},
            "add key view"));
  const int64_t id = r.Int(0, 0);
  if (!view_jpeg.empty()) {
    IOM_RETURN_IF_ERROR(Query("INSERT INTO instance_key_images (key_id, jpeg) "
                              "VALUES ($1::bigint, $2)",
                              {Param::Int(id), Param::Bytes(view_jpeg)},
                              "add key view image")
                            .status());
  }
  return id;
}

Status PgWriteTxn::ReplaceKeyView(int64_t id, std::string_view descriptor,
                                  std::string_view view_jpeg,
                                  std::optional<int64_t> encounter_id,
                                  std::optional<int64_t> frame_index) {
  IOM_ASSIGN_OR_RETURN(
      Result r, Query("UPDATE instance_keys SET descriptor = $2, "
                      "encounter_id = $3::bigint, frame_index = $4::bigint, "
                      "created_at = $5::bigint WHERE id = $1::bigint "
                      "RETURNING instance_id",
                      {Param::Int(id), Param::Bytes(descriptor),
                       Param::OptInt(encounter_id), Param::OptInt(frame_index),
                       Param::Int(clock_.NowMs())},
                      "replace key view"));
  if (r.rows() == 0) {
    return NotFound("key view " + std::to_string(id) + " not found");
  }
  IOM_RETURN_IF_ERROR(TouchInstance(r.Int(0, 0)));
  if (view_jpeg.empty()) {
    return Query("DELETE FROM instance_key_images WHERE key_id = $1::bigint",
                 {Param::Int(id)}, "replace key view image")
        .status();
  }
  return Query(
             "INSERT INTO instance_key_images (key_id, jpeg) "
             "VALUES ($1::bigint, $2) ON CONFLICT (key_id) DO UPDATE "
             "SET jpeg = excluded.jpeg",
             {Param::Int(id), Param::Bytes(view_jpeg)},
             "replace key view image")
      .status();
}

Status PgWriteTxn::DeleteKeyView(int64_t id) {
  return ChangeOne("DELETE FROM instance_keys WHERE id = $1::bigint",
                   {Param::Int(id)}, "delete key view", "key view", id);
}

Status PgWriteTxn::AddExplicitKey(std::string_view kind, std::string_view value,
                                  int64_t instance_id) {
  IOM_ASSIGN_OR_RETURN(std::optional<int64_t> owner,
                       FindInstanceByExplicitKey(kind, value));
  if (owner == instance_id) return Status::Ok();
  if (owner) {
    return Conflict("store: " + std::string(kind) + " '" + std::string(value) +
                    "' already names instance " + std::to_string(*owner));
  }
  IOM_RETURN_IF_ERROR(TouchInstance(instance_id));
  // A replica adding the same key concurrently makes this a unique
  // violation (kConflict) or a serialization failure (retried: the re-run
  // then finds the key above).
  return Query(
             "INSERT INTO explicit_keys (kind, value, instance_id, "
             "created_at) VALUES ($1::text, $2::text, $3::bigint, $4::bigint)",
             {Param::Text(kind), Param::Text(value), Param::Int(instance_id),
              Param::Int(clock_.NowMs())},
             "add explicit key")
      .status();
}

StatusOr<ProcedureRecord> PgWriteTxn::SetProcedure(
    int64_t instance_id, const ProcedureChange& change) {
  if (change.task.empty()) return InvalidArgument("store: task is empty");
  IOM_RETURN_IF_ERROR(TouchInstance(instance_id));
  IOM_ASSIGN_OR_RETURN(std::optional<ProcedureRecord> current,
                       GetProcedure(instance_id, change.task));
  const std::string procedure = codec::EncodeProcedure(change.procedure);
  const int64_t version = current ? current->version + 1 : 1;
  const int64_t now = clock_.NowMs();
  IOM_RETURN_IF_ERROR(
      Query("INSERT INTO procedures (instance_id, task, procedure, source, "
            "model, version, updated_at, state) VALUES ($1::bigint, $2::text, "
            "$3::text, $4::text, $5::text, $6::bigint, $7::bigint, $8::text) "
            "ON CONFLICT (instance_id, task) DO UPDATE SET "
            "procedure = excluded.procedure, source = excluded.source, "
            "model = excluded.model, version = excluded.version, "
            "updated_at = excluded.updated_at, state = excluded.state",
            {Param::Int(instance_id), Param::Text(change.task),
             Param::Text(procedure), Param::Text(ToString(change.source)),
             Param::Text(change.model), Param::Int(version), Param::Int(now),
             Param::Text(change.state)},
            "set procedure")
          .status());
  IOM_RETURN_IF_ERROR(
      Query("INSERT INTO procedure_history (instance_id, task, version, "
            "procedure, previous, source, model, reason, encounter_id, "
            "created_at) VALUES ($1::bigint, $2::text, $3::bigint, $4::text, "
            "$5::text, $6::text, $7::text, $8::text, $9::bigint, $10::bigint)",
            {Param::Int(instance_id), Param::Text(change.task),
             Param::Int(version), Param::Text(procedure),
             current ? Param::Text(codec::EncodeProcedure(current->procedure))
                     : Param::Null(),
             Param::Text(ToString(change.source)), Param::Text(change.model),
             Param::Text(change.reason), Param::OptInt(change.encounter_id),
             Param::Int(now)},
            "record procedure history")
          .status());
  IOM_ASSIGN_OR_RETURN(std::optional<ProcedureRecord> updated,
                       GetProcedure(instance_id, change.task));
  if (!updated) return Internal("store: procedure vanished after its write");
  return std::move(*updated);
}

Status PgWriteTxn::UpdateProcedureFlags(int64_t instance_id,
                                        std::string_view task,
                                        const ProcedureFlags& flags) {
  IOM_ASSIGN_OR_RETURN(
      Result r,
      Query("UPDATE procedures SET contradictions = $3::bigint, "
            "ambiguous = $4::bigint, state = $5::text, updated_at = $6::bigint "
            "WHERE instance_id = $1::bigint AND task = $2::text",
            {Param::Int(instance_id), Param::Text(task),
             Param::Int(flags.contradictions), Param::Int(flags.ambiguous),
             Param::Text(flags.state), Param::Int(clock_.NowMs())},
            "update procedure flags"));
  if (r.affected() == 1) return Status::Ok();
  return NotFound("instance " + std::to_string(instance_id) +
                  " has no procedure for task '" + std::string(task) + "'");
}

}  // namespace iom::store::pg
