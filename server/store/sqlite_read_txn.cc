// SqliteReadTxn: tasks, instances, keys, procedures and their history.
#include <algorithm>
#include <utility>

#include "server/store/changes.h"
#include "server/store/codec.h"
#include "server/store/sqlite_txn.h"

namespace iom::store {
namespace {

using sqlite::Statement;

// Column lists shared by the queries that decode the same record.
#define IOM_PROCEDURE_COLUMNS                                          \
  "instance_id, task, procedure, source, model, version, updated_at, " \
  "contradictions, ambiguous, state"
#define IOM_HISTORY_COLUMNS                                              \
  "id, instance_id, task, version, procedure, previous, source, model, " \
  "reason, encounter_id, created_at"

InstanceRecord InstanceFromRow(const Statement& st) {
  return {st.Int(0), st.OptText(1), st.Int(2), st.Int(3)};
}

StatusOr<ProcedureRecord> ProcedureFromRow(const Statement& st) {
  ProcedureRecord r;
  r.instance_id = st.Int(0);
  r.task = st.Text(1);
  IOM_ASSIGN_OR_RETURN(r.procedure, internal::DecodeProcedure(st.TextView(2)));
  IOM_ASSIGN_OR_RETURN(r.source, internal::StoredSource(st.TextView(3)));
  r.model = st.Text(4);
  r.version = st.Int(5);
  r.updated_at = st.Int(6);
  r.contradictions = st.Int(7);
  r.ambiguous = st.Int(8) != 0;
  r.state = st.Text(9);
  return r;
}

StatusOr<HistoryRecord> HistoryFromRow(const Statement& st) {
  HistoryRecord r;
  r.id = st.Int(0);
  r.instance_id = st.Int(1);
  r.task = st.Text(2);
  r.version = st.Int(3);
  IOM_ASSIGN_OR_RETURN(r.procedure, internal::DecodeProcedure(st.TextView(4)));
  if (!st.IsNull(5)) {
    IOM_ASSIGN_OR_RETURN(r.previous, internal::DecodeProcedure(st.TextView(5)));
  }
  IOM_ASSIGN_OR_RETURN(r.source, internal::StoredSource(st.TextView(6)));
  r.model = st.Text(7);
  r.reason = st.Text(8);
  r.encounter_id = st.OptInt(9);
  r.created_at = st.Int(10);
  return r;
}

// Steps `st` to the end, decoding each row with `decode`.
template <typename Decode>
auto CollectRows(Statement& st, Decode decode)
    -> StatusOr<std::vector<std::decay_t<decltype(*decode(st))>>> {
  std::vector<std::decay_t<decltype(*decode(st))>> rows;
  for (;;) {
    IOM_ASSIGN_OR_RETURN(bool row, st.Step());
    if (!row) return rows;
    auto decoded = decode(st);
    if (!decoded.ok()) return decoded.status();
    rows.push_back(std::move(*decoded));
  }
}

}  // namespace

StatusOr<TaskRecord> SqliteReadTxn::GetTask(std::string_view name) {
  IOM_ASSIGN_OR_RETURN(
      Statement st,
      db_.Prepare("SELECT name, json, updated_at FROM tasks WHERE name = ?1",
                  "get task"));
  st.BindText(1, name);
  IOM_ASSIGN_OR_RETURN(bool row, st.Step());
  if (!row) return NotFound("task '" + std::string(name) + "' not found");
  return TaskRecord{st.Text(0), st.Text(1), st.Int(2)};
}

StatusOr<std::vector<TaskRecord>> SqliteReadTxn::ListTasks() {
  IOM_ASSIGN_OR_RETURN(
      Statement st,
      db_.Prepare("SELECT name, json, updated_at FROM tasks ORDER BY name",
                  "list tasks"));
  return CollectRows(st, [](const Statement& s) -> StatusOr<TaskRecord> {
    return TaskRecord{s.Text(0), s.Text(1), s.Int(2)};
  });
}

StatusOr<InstanceRecord> SqliteReadTxn::GetInstance(int64_t id) {
  IOM_ASSIGN_OR_RETURN(Statement st,
                       db_.Prepare("SELECT id, label, created_at, updated_at "
                                   "FROM instances WHERE id = ?1",
                                   "get instance"));
  st.BindInt(1, id);
  IOM_ASSIGN_OR_RETURN(bool row, st.Step());
  if (!row) return NotFound("instance " + std::to_string(id) + " not found");
  return InstanceFromRow(st);
}

StatusOr<InstancePage> SqliteReadTxn::ListInstances(
    const InstanceQuery& query) {
  const int limit = std::clamp(query.limit, 1, 1000);
  IOM_ASSIGN_OR_RETURN(
      Statement st,
      db_.Prepare("SELECT id, label, created_at, updated_at FROM instances i "
                  "WHERE id > ?1 AND (?2 IS NULL "
                  "  OR EXISTS (SELECT 1 FROM procedures p "
                  "             WHERE p.instance_id = i.id AND p.task = ?2) "
                  "  OR EXISTS (SELECT 1 FROM encounters e "
                  "             WHERE e.instance_id = i.id AND e.task = ?2)) "
                  "AND (?4 IS NULL OR instr(lower(coalesce(label, '')), "
                  "                         lower(?4)) > 0) "
                  "ORDER BY id LIMIT ?3",
                  "list instances"));
  st.BindInt(1, query.after_id);
  st.BindOptText(2, query.task);
  // One row more than asked tells whether another page follows.
  st.BindInt(3, limit + 1);
  st.BindOptText(4, query.label_contains);
  InstancePage page;
  IOM_ASSIGN_OR_RETURN(
      page.instances,
      CollectRows(st, [](const Statement& s) -> StatusOr<InstanceRecord> {
        return InstanceFromRow(s);
      }));
  if (page.instances.size() > static_cast<size_t>(limit)) {
    page.instances.pop_back();
    page.next_cursor = page.instances.back().id;
  }
  return page;
}

StatusOr<int64_t> SqliteReadTxn::CountEncounters(int64_t instance_id) {
  IOM_ASSIGN_OR_RETURN(
      Statement st,
      db_.Prepare("SELECT count(*) FROM encounters WHERE instance_id = ?1",
                  "count encounters"));
  st.BindInt(1, instance_id);
  IOM_ASSIGN_OR_RETURN(bool row, st.Step());
  return row ? st.Int(0) : 0;
}

StatusOr<std::optional<int64_t>> SqliteReadTxn::FindInstanceByExplicitKey(
    std::string_view kind, std::string_view value) {
  IOM_ASSIGN_OR_RETURN(Statement st,
                       db_.Prepare("SELECT instance_id FROM explicit_keys "
                                   "WHERE kind = ?1 AND value = ?2",
                                   "find explicit key"));
  st.BindText(1, kind);
  st.BindText(2, value);
  IOM_ASSIGN_OR_RETURN(bool row, st.Step());
  if (!row) return std::optional<int64_t>();
  return std::optional<int64_t>(st.Int(0));
}

StatusOr<std::vector<ExplicitKeyRecord>> SqliteReadTxn::ListExplicitKeys(
    int64_t instance_id) {
  IOM_ASSIGN_OR_RETURN(
      Statement st, db_.Prepare("SELECT kind, value, instance_id, created_at "
                                "FROM explicit_keys WHERE instance_id = ?1 "
                                "ORDER BY kind, value",
                                "list explicit keys"));
  st.BindInt(1, instance_id);
  return CollectRows(st, [](const Statement& s) -> StatusOr<ExplicitKeyRecord> {
    return ExplicitKeyRecord{s.Text(0), s.Text(1), s.Int(2), s.Int(3)};
  });
}

StatusOr<std::vector<KeyViewRecord>> SqliteReadTxn::ListKeyViews(
    int64_t instance_id) {
  IOM_ASSIGN_OR_RETURN(
      Statement st,
      db_.Prepare("SELECT id, instance_id, descriptor, encounter_id, "
                  "created_at, frame_index FROM instance_keys "
                  "WHERE instance_id = ?1 ORDER BY id",
                  "list key views"));
  st.BindInt(1, instance_id);
  return CollectRows(st, [](const Statement& s) -> StatusOr<KeyViewRecord> {
    return KeyViewRecord{s.Int(0),    s.Int(1), s.Blob(2),
                         s.OptInt(3), s.Int(4), s.OptInt(5)};
  });
}

Status SqliteReadTxn::ForEachKeyView(const KeyViewVisitor& visit) {
  IOM_ASSIGN_OR_RETURN(
      Statement st,
      db_.Prepare("SELECT instance_id, id, descriptor FROM instance_keys "
                  "ORDER BY id",
                  "scan key views"));
  for (;;) {
    IOM_ASSIGN_OR_RETURN(bool row, st.Step());
    if (!row) return Status::Ok();
    IOM_RETURN_IF_ERROR(visit(st.Int(0), st.Int(1), st.BlobView(2)));
  }
}

StatusOr<int64_t> SqliteReadTxn::KeyViewChangeSeq() {
  IOM_ASSIGN_OR_RETURN(
      Statement st,
      db_.Prepare("SELECT seq FROM key_view_change_seq WHERE id = 1",
                  "read key view change seq"));
  IOM_ASSIGN_OR_RETURN(bool row, st.Step());
  if (!row) return Internal("store: key_view_change_seq has no row");
  return st.Int(0);
}

StatusOr<KeyViewChanges> SqliteReadTxn::KeyViewChangesSince(int64_t after,
                                                            int limit) {
  if (limit <= 0) return InvalidArgument("store: change limit must be > 0");
  IOM_ASSIGN_OR_RETURN(
      Statement written,
      db_.Prepare("SELECT change_seq, instance_id, id, descriptor "
                  "FROM instance_keys WHERE change_seq > ?1 "
                  "ORDER BY change_seq LIMIT ?2",
                  "read written key views"));
  written.BindInt(1, after);
  written.BindInt(2, limit);
  IOM_ASSIGN_OR_RETURN(
      std::vector<WrittenKeyView> views,
      CollectRows(written, [](const Statement& s) -> StatusOr<WrittenKeyView> {
        return WrittenKeyView{s.Int(0), s.Int(1), s.Int(2), s.Blob(3)};
      }));
  IOM_ASSIGN_OR_RETURN(
      Statement deleted,
      db_.Prepare("SELECT seq, instance_id, coalesce(key_view_id, 0) "
                  "FROM key_view_tombstones WHERE seq > ?1 "
                  "ORDER BY seq LIMIT ?2",
                  "read key view tombstones"));
  deleted.BindInt(1, after);
  deleted.BindInt(2, limit);
  IOM_ASSIGN_OR_RETURN(
      std::vector<DeletedKeyView> gone,
      CollectRows(deleted, [](const Statement& s) -> StatusOr<DeletedKeyView> {
        return DeletedKeyView{s.Int(0), s.Int(1), s.Int(2)};
      }));
  IOM_ASSIGN_OR_RETURN(int64_t current, KeyViewChangeSeq());
  return internal::MergeKeyViewChanges(std::move(views), std::move(gone), limit,
                                       current);
}

StatusOr<std::string> SqliteReadTxn::GetKeyViewJpeg(int64_t key_view_id) {
  IOM_ASSIGN_OR_RETURN(
      Statement st,
      db_.Prepare("SELECT coalesce(i.jpeg, x'') FROM instance_keys k "
                  "LEFT JOIN instance_key_images i ON i.key_id = k.id "
                  "WHERE k.id = ?1",
                  "get key view image"));
  st.BindInt(1, key_view_id);
  IOM_ASSIGN_OR_RETURN(bool row, st.Step());
  if (!row) {
    return NotFound("key view " + std::to_string(key_view_id) + " not found");
  }
  return st.Blob(0);
}

StatusOr<std::string> SqliteReadTxn::GetFirstKeyViewJpeg(int64_t instance_id) {
  IOM_ASSIGN_OR_RETURN(
      Statement st,
      db_.Prepare("SELECT i.jpeg FROM instance_keys k "
                  "JOIN instance_key_images i ON i.key_id = k.id "
                  "WHERE k.instance_id = ?1 ORDER BY k.id LIMIT 1",
                  "get instance image"));
  st.BindInt(1, instance_id);
  IOM_ASSIGN_OR_RETURN(bool row, st.Step());
  if (!row) {
    return NotFound("instance " + std::to_string(instance_id) +
                    " has no key view image");
  }
  return st.Blob(0);
}

StatusOr<std::optional<ProcedureRecord>> SqliteReadTxn::GetProcedure(
    int64_t instance_id, std::string_view task) {
  IOM_ASSIGN_OR_RETURN(
      Statement st,
      db_.Prepare("SELECT " IOM_PROCEDURE_COLUMNS
                  " FROM procedures WHERE instance_id = ?1 AND task = ?2",
                  "get procedure"));
  st.BindInt(1, instance_id);
  st.BindText(2, task);
  IOM_ASSIGN_OR_RETURN(bool row, st.Step());
  if (!row) return std::optional<ProcedureRecord>();
  IOM_ASSIGN_OR_RETURN(ProcedureRecord record, ProcedureFromRow(st));
  return std::optional<ProcedureRecord>(std::move(record));
}

StatusOr<std::vector<ProcedureRecord>> SqliteReadTxn::ListProcedures(
    int64_t instance_id) {
  IOM_ASSIGN_OR_RETURN(
      Statement st,
      db_.Prepare("SELECT " IOM_PROCEDURE_COLUMNS
                  " FROM procedures WHERE instance_id = ?1 ORDER BY task",
                  "list procedures"));
  st.BindInt(1, instance_id);
  return CollectRows(st, ProcedureFromRow);
}

StatusOr<std::vector<HistoryRecord>> SqliteReadTxn::GetHistory(
    int64_t instance_id, const std::optional<std::string>& task) {
  IOM_ASSIGN_OR_RETURN(
      Statement st,
      db_.Prepare("SELECT " IOM_HISTORY_COLUMNS
                  " FROM procedure_history WHERE instance_id = ?1 "
                  "AND (?2 IS NULL OR task = ?2) ORDER BY id",
                  "get procedure history"));
  st.BindInt(1, instance_id);
  st.BindOptText(2, task);
  return CollectRows(st, HistoryFromRow);
}

}  // namespace iom::store
