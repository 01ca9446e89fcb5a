// SqliteWriteTxn: tasks, instances, keys and procedures.
#include <utility>

#include "server/store/codec.h"
#include "server/store/sqlite_txn.h"

namespace iom::store {

using sqlite::Statement;

Status SqliteWriteTxn::TouchInstance(int64_t id) {
  IOM_ASSIGN_OR_RETURN(
      Statement st,
      db_.Prepare("UPDATE instances SET updated_at = ?2 WHERE id = ?1",
                  "touch instance"));
  st.BindInt(1, id);
  st.BindInt(2, clock_.NowMs());
  IOM_RETURN_IF_ERROR(st.Run());
  return ExpectOneChange("instance", id);
}

Status SqliteWriteTxn::ExpectOneChange(std::string_view what, int64_t id) {
  if (db_.Changes() == 1) return Status::Ok();
  return NotFound(std::string(what) + " " + std::to_string(id) + " not found");
}

Status SqliteWriteTxn::UpsertTask(std::string_view name,
                                  std::string_view json) {
  if (name.empty()) return InvalidArgument("store: task name is empty");
  IOM_ASSIGN_OR_RETURN(
      Statement st,
      db_.Prepare("INSERT INTO tasks (name, json, updated_at) "
                  "VALUES (?1, ?2, ?3) ON CONFLICT (name) DO UPDATE SET "
                  "json = excluded.json, updated_at = excluded.updated_at",
                  "upsert task"));
  st.BindText(1, name);
  st.BindText(2, json);
  st.BindInt(3, clock_.NowMs());
  return st.Run();
}

StatusOr<int64_t> SqliteWriteTxn::CreateInstance(
    const std::optional<std::string>& label) {
  IOM_ASSIGN_OR_RETURN(
      Statement st,
      db_.Prepare("INSERT INTO instances (label, created_at, updated_at) "
                  "VALUES (?1, ?2, ?2)",
                  "create instance"));
  st.BindOptText(1, label);
  st.BindInt(2, clock_.NowMs());
  IOM_RETURN_IF_ERROR(st.Run());
  return db_.LastInsertRowId();
}

Status SqliteWriteTxn::DeleteInstance(int64_t id) {
  // Keys, procedures and history go by ON DELETE CASCADE; encounters keep
  // their rows with instance_id set to NULL (see 0001_initial.sql).
  IOM_ASSIGN_OR_RETURN(
      Statement st,
      db_.Prepare("DELETE FROM instances WHERE id = ?1", "delete instance"));
  st.BindInt(1, id);
  IOM_RETURN_IF_ERROR(st.Run());
  return ExpectOneChange("instance", id);
}

Status SqliteWriteTxn::SetInstanceLabel(
    int64_t id, const std::optional<std::string>& label) {
  IOM_ASSIGN_OR_RETURN(
      Statement st,
      db_.Prepare("UPDATE instances SET label = ?2, updated_at = ?3 "
                  "WHERE id = ?1",
                  "set instance label"));
  st.BindInt(1, id);
  st.BindOptText(2, label);
  st.BindInt(3, clock_.NowMs());
  IOM_RETURN_IF_ERROR(st.Run());
  return ExpectOneChange("instance", id);
}

StatusOr<int64_t> SqliteWriteTxn::AddKeyView(
    int64_t instance_id, std::string_view descriptor,
    std::string_view view_jpeg, std::optional<int64_t> encounter_id,
    std::optional<int64_t> frame_index) {
  IOM_RETURN_IF_ERROR(TouchInstance(instance_id));
  int64_t id = 0;
  {
    IOM_ASSIGN_OR_RETURN(
        Statement st,
        db_.Prepare("INSERT INTO instance_keys (instance_id, descriptor, "
                    "encounter_id, created_at, frame_index) "
                    "VALUES (?1, ?2, ?3, ?4, ?5)",
                    "add key view"));
    st.BindInt(1, instance_id);
    st.BindBlob(2, descriptor);
    st.BindOptInt(3, encounter_id);
    st.BindInt(4, clock_.NowMs());
    st.BindOptInt(5, frame_index);
    IOM_RETURN_IF_ERROR(st.Run());
    id = db_.LastInsertRowId();
  }
  return PutKeyViewImage(id, view_jpeg);
}

Status SqliteWriteTxn::ReplaceKeyView(int64_t id, std::string_view descriptor,
                                      std::string_view view_jpeg,
                                      std::optional<int64_t> encounter_id,
                                      std::optional<int64_t> frame_index) {
  {
    IOM_ASSIGN_OR_RETURN(
        Statement st,
        db_.Prepare("UPDATE instance_keys SET descriptor = ?2, "
                    "encounter_id = ?3, frame_index = ?4, created_at = ?5 "
                    "WHERE id = ?1 RETURNING instance_id",
                    "replace key view"));
    st.BindInt(1, id);
    st.BindBlob(2, descriptor);
    st.BindOptInt(3, encounter_id);
    st.BindOptInt(4, frame_index);
    st.BindInt(5, clock_.NowMs());
    IOM_ASSIGN_OR_RETURN(bool row, st.Step());
    if (!row) return NotFound("key view " + std::to_string(id) + " not found");
    const int64_t instance_id = st.Int(0);
    IOM_RETURN_IF_ERROR(st.Run());  // finish the statement
    IOM_RETURN_IF_ERROR(TouchInstance(instance_id));
  }
  IOM_ASSIGN_OR_RETURN(Statement st,
                       db_.Prepare("DELETE FROM instance_key_images "
                                   "WHERE key_id = ?1",
                                   "replace key view image"));
  st.BindInt(1, id);
  IOM_RETURN_IF_ERROR(st.Run());
  return PutKeyViewImage(id, view_jpeg).status();
}

StatusOr<int64_t> SqliteWriteTxn::PutKeyViewImage(int64_t id,
                                                  std::string_view view_jpeg) {
  if (view_jpeg.empty()) return id;
  IOM_ASSIGN_OR_RETURN(
      Statement st,
      db_.Prepare("INSERT INTO instance_key_images (key_id, jpeg) "
                  "VALUES (?1, ?2)",
                  "add key view image"));
  st.BindInt(1, id);
  st.BindBlob(2, view_jpeg);
  IOM_RETURN_IF_ERROR(st.Run());
  return id;
}

Status SqliteWriteTxn::DeleteKeyView(int64_t id) {
  IOM_ASSIGN_OR_RETURN(Statement st,
                       db_.Prepare("DELETE FROM instance_keys WHERE id = ?1",
                                   "delete key view"));
  st.BindInt(1, id);
  IOM_RETURN_IF_ERROR(st.Run());
  return ExpectOneChange("key view", id);
}

Status SqliteWriteTxn::AddExplicitKey(std::string_view kind,
                                      std::string_view value,
                                      int64_t instance_id) {
  IOM_ASSIGN_OR_RETURN(std::optional<int64_t> owner,
                       FindInstanceByExplicitKey(kind, value));
  if (owner == instance_id) return Status::Ok();
  if (owner) {
    return Conflict("store: " + std::string(kind) + " '" + std::string(value) +
                    "' already names instance " + std::to_string(*owner));
  }
  IOM_RETURN_IF_ERROR(TouchInstance(instance_id));
  IOM_ASSIGN_OR_RETURN(
      Statement st,
      db_.Prepare("INSERT INTO explicit_keys (kind, value, instance_id, "
                  "created_at) VALUES (?1, ?2, ?3, ?4)",
                  "add explicit key"));
  st.BindText(1, kind);
  st.BindText(2, value);
  st.BindInt(3, instance_id);
  st.BindInt(4, clock_.NowMs());
  return st.Run();
}

namespace {

// One procedure version being written: the current row and its history row.
struct ProcedureWrite {
  int64_t instance_id;
  const ProcedureChange& change;
  std::string procedure;  // change.procedure, encoded
  int64_t version;
  int64_t now;
};

Status WriteCurrentProcedure(sqlite::Db& db, const ProcedureWrite& w) {
  IOM_ASSIGN_OR_RETURN(
      Statement st,
      db.Prepare(
          "INSERT INTO procedures (instance_id, task, procedure, source, "
          "model, version, updated_at, state) "
          "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8) "
          "ON CONFLICT (instance_id, task) DO UPDATE SET "
          "procedure = excluded.procedure, source = excluded.source, "
          "model = excluded.model, version = excluded.version, "
          "updated_at = excluded.updated_at, state = excluded.state",
          "set procedure"));
  st.BindInt(1, w.instance_id);
  st.BindText(2, w.change.task);
  st.BindText(3, w.procedure);
  st.BindText(4, ToString(w.change.source));
  st.BindText(5, w.change.model);
  st.BindInt(6, w.version);
  st.BindInt(7, w.now);
  st.BindText(8, w.change.state);
  return st.Run();
}

Status WriteHistory(sqlite::Db& db, const ProcedureWrite& w,
                    const std::optional<ProcedureRecord>& previous) {
  IOM_ASSIGN_OR_RETURN(
      Statement st,
      db.Prepare("INSERT INTO procedure_history (instance_id, task, version, "
                 "procedure, previous, source, model, reason, encounter_id, "
                 "created_at) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10)",
                 "record procedure history"));
  st.BindInt(1, w.instance_id);
  st.BindText(2, w.change.task);
  st.BindInt(3, w.version);
  st.BindText(4, w.procedure);
  if (previous) {
    st.BindText(5, internal::EncodeProcedure(previous->procedure));
  } else {
    st.BindNull(5);
  }
  st.BindText(6, ToString(w.change.source));
  st.BindText(7, w.change.model);
  st.BindText(8, w.change.reason);
  st.BindOptInt(9, w.change.encounter_id);
  st.BindInt(10, w.now);
  return st.Run();
}

}  // namespace

StatusOr<ProcedureRecord> SqliteWriteTxn::SetProcedure(
    int64_t instance_id, const ProcedureChange& change) {
  if (change.task.empty()) return InvalidArgument("store: task is empty");
  IOM_RETURN_IF_ERROR(TouchInstance(instance_id));
  IOM_ASSIGN_OR_RETURN(std::optional<ProcedureRecord> current,
                       GetProcedure(instance_id, change.task));
  const ProcedureWrite write{
      .instance_id = instance_id,
      .change = change,
      .procedure = internal::EncodeProcedure(change.procedure),
      .version = current ? current->version + 1 : 1,
      .now = clock_.NowMs(),
  };
  IOM_RETURN_IF_ERROR(WriteCurrentProcedure(db_, write));
  IOM_RETURN_IF_ERROR(WriteHistory(db_, write, current));
  IOM_ASSIGN_OR_RETURN(std::optional<ProcedureRecord> updated,
                       GetProcedure(instance_id, change.task));
  if (!updated) return Internal("store: procedure vanished after its write");
  return std::move(*updated);
}

Status SqliteWriteTxn::UpdateProcedureFlags(int64_t instance_id,
                                            std::string_view task,
                                            const ProcedureFlags& flags) {
  IOM_ASSIGN_OR_RETURN(
      Statement st,
      db_.Prepare("UPDATE procedures SET contradictions = ?3, ambiguous = ?4, "
                  "state = ?5, updated_at = ?6 "
                  "WHERE instance_id = ?1 AND task = ?2",
                  "update procedure flags"));
  st.BindInt(1, instance_id);
  st.BindText(2, task);
  st.BindInt(3, flags.contradictions);
  st.BindInt(4, flags.ambiguous ? 1 : 0);
  st.BindText(5, flags.state);
  st.BindInt(6, clock_.NowMs());
  IOM_RETURN_IF_ERROR(st.Run());
  if (db_.Changes() == 1) return Status::Ok();
  return NotFound("instance " + std::to_string(instance_id) +
                  " has no procedure for task '" + std::string(task) + "'");
}

}  // namespace iom::store
