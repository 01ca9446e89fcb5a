// PgReadTxn: tasks, instances, keys, procedures and their history.
#include <algorithm>
#include <utility>

#include "server/store/changes.h"
#include "server/store/codec.h"
#include "server/store/pg/txn.h"

namespace iom::store::pg {
namespace {

#define IOM_PG_PROCEDURE_COLUMNS                                       \
  "instance_id, task, procedure, source, model, version, updated_at, " \
  "contradictions, ambiguous, state"
#define IOM_PG_HISTORY_COLUMNS                                           \
  "id, instance_id, task, version, procedure, previous, source, model, " \
  "reason, encounter_id, created_at"

// How many key views ForEachKeyView fetches per query: bounded memory on a
// large store; REPEATABLE READ keeps the pages on one snapshot.
constexpr int kScanPage = 1000;

InstanceRecord InstanceFromRow(const Result& r, int i) {
  return {r.Int(i, 0), r.OptText(i, 1), r.Int(i, 2), r.Int(i, 3)};
}

StatusOr<ProcedureRecord> ProcedureFromRow(const Result& r, int i) {
  ProcedureRecord p;
  p.instance_id = r.Int(i, 0);
  p.task = r.Text(i, 1);
  IOM_ASSIGN_OR_RETURN(p.procedure,
                       store::internal::DecodeProcedure(r.TextView(i, 2)));
  IOM_ASSIGN_OR_RETURN(p.source,
                       store::internal::StoredSource(r.TextView(i, 3)));
  p.model = r.Text(i, 4);
  p.version = r.Int(i, 5);
  p.updated_at = r.Int(i, 6);
  p.contradictions = r.Int(i, 7);
  p.ambiguous = r.Int(i, 8) != 0;
  p.state = r.Text(i, 9);
  return p;
}

StatusOr<HistoryRecord> HistoryFromRow(const Result& r, int i) {
  HistoryRecord h;
  h.id = r.Int(i, 0);
  h.instance_id = r.Int(i, 1);
  h.task = r.Text(i, 2);
  h.version = r.Int(i, 3);
  IOM_ASSIGN_OR_RETURN(h.procedure,
                       store::internal::DecodeProcedure(r.TextView(i, 4)));
  if (!r.IsNull(i, 5)) {
    IOM_ASSIGN_OR_RETURN(h.previous,
                         store::internal::DecodeProcedure(r.TextView(i, 5)));
  }
  IOM_ASSIGN_OR_RETURN(h.source,
                       store::internal::StoredSource(r.TextView(i, 6)));
  h.model = r.Text(i, 7);
  h.reason = r.Text(i, 8);
  h.encounter_id = r.OptInt(i, 9);
  h.created_at = r.Int(i, 10);
  return h;
}

template <typename T>
StatusOr<std::vector<T>> Collect(const Result& r,
                                 StatusOr<T> (*decode)(const Result&, int)) {
  std::vector<T> rows;
  rows.reserve(r.rows());
  for (int i = 0; i < r.rows(); ++i) {
    IOM_ASSIGN_OR_RETURN(T row, decode(r, i));
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace

StatusOr<TaskRecord> PgReadTxn::GetTask(std::string_view name) {
  IOM_ASSIGN_OR_RETURN(Result r,
                       Query("SELECT name, json, updated_at FROM tasks "
                             "WHERE name = $1::text",
                             {Param::Text(name)}, "get task"));
  if (r.rows() == 0) {
    return NotFound("task '" + std::string(name) + "' not found");
  }
  return TaskRecord{r.Text(0, 0), r.Text(0, 1), r.Int(0, 2)};
}

StatusOr<std::vector<TaskRecord>> PgReadTxn::ListTasks() {
  IOM_ASSIGN_OR_RETURN(Result r,
                       Query("SELECT name, json, updated_at FROM tasks "
                             "ORDER BY name COLLATE \"C\"",
                             {}, "list tasks"));
  std::vector<TaskRecord> tasks;
  for (int i = 0; i < r.rows(); ++i) {
    tasks.push_back({r.Text(i, 0), r.Text(i, 1), r.Int(i, 2)});
  }
  return tasks;
}

StatusOr<InstanceRecord> PgReadTxn::GetInstance(int64_t id) {
  IOM_ASSIGN_OR_RETURN(Result r,
                       Query("SELECT id, label, created_at, updated_at "
                             "FROM instances WHERE id = $1::bigint",
                             {Param::Int(id)}, "get instance"));
  if (r.rows() == 0) {
    return NotFound("instance " + std::to_string(id) + " not found");
  }
  return InstanceFromRow(r, 0);
}

StatusOr<InstancePage> PgReadTxn::ListInstances(const InstanceQuery& query) {
  const int limit = std::clamp(query.limit, 1, 1000);
  IOM_ASSIGN_OR_RETURN(
      Result r,
      Query("SELECT id, label, created_at, updated_at FROM instances i "
            "WHERE id > $1::bigint AND ($2::text IS NULL "
            "  OR EXISTS (SELECT 1 FROM procedures p "
            "             WHERE p.instance_id = i.id AND p.task = $2::text) "
            "  OR EXISTS (SELECT 1 FROM encounters e "
            "             WHERE e.instance_id = i.id AND e.task = $2::text)) "
            "AND ($4::text IS NULL OR strpos(lower(coalesce(label, '')), "
            "                                lower($4::text)) > 0) "
            "ORDER BY id LIMIT $3::bigint",
            {Param::Int(query.after_id), Param::OptText(query.task),
             Param::Int(limit + 1), Param::OptText(query.label_contains)},
            "list instances"));
  InstancePage page;
  for (int i = 0; i < r.rows(); ++i) {
    page.instances.push_back(InstanceFromRow(r, i));
  }
  // One row more than asked tells whether another page follows.
  if (page.instances.size() > static_cast<size_t>(limit)) {
    page.instances.pop_back();
    page.next_cursor = page.instances.back().id;
  }
  return page;
}

StatusOr<int64_t> PgReadTxn::CountEncounters(int64_t instance_id) {
  IOM_ASSIGN_OR_RETURN(Result r,
                       Query("SELECT count(*) FROM encounters "
                             "WHERE instance_id = $1::bigint",
                             {Param::Int(instance_id)}, "count encounters"));
  return r.Int(0, 0);
}

StatusOr<std::optional<int64_t>> PgReadTxn::FindInstanceByExplicitKey(
    std::string_view kind, std::string_view value) {
  IOM_ASSIGN_OR_RETURN(
      Result r,
      Query("SELECT instance_id FROM explicit_keys "
            "WHERE kind = $1::text AND value = $2::text",
            {Param::Text(kind), Param::Text(value)}, "find explicit key"));
  if (r.rows() == 0) return std::optional<int64_t>();
  return std::optional<int64_t>(r.Int(0, 0));
}

StatusOr<std::vector<ExplicitKeyRecord>> PgReadTxn::ListExplicitKeys(
    int64_t instance_id) {
  IOM_ASSIGN_OR_RETURN(
      Result r,
      Query("SELECT kind, value, instance_id, created_at FROM explicit_keys "
            "WHERE instance_id = $1::bigint "
            "ORDER BY kind COLLATE \"C\", value COLLATE \"C\"",
            {Param::Int(instance_id)}, "list explicit keys"));
  std::vector<ExplicitKeyRecord> keys;
  for (int i = 0; i < r.rows(); ++i) {
    keys.push_back({r.Text(i, 0), r.Text(i, 1), r.Int(i, 2), r.Int(i, 3)});
  }
  return keys;
}

StatusOr<std::vector<KeyViewRecord>> PgReadTxn::ListKeyViews(
    int64_t instance_id) {
  IOM_ASSIGN_OR_RETURN(
      Result r,
      Query("SELECT id, instance_id, descriptor, encounter_id, created_at, "
            "frame_index FROM instance_keys WHERE instance_id = $1::bigint "
            "ORDER BY id",
            {Param::Int(instance_id)}, "list key views"));
  std::vector<KeyViewRecord> views;
  for (int i = 0; i < r.rows(); ++i) {
    views.push_back({r.Int(i, 0), r.Int(i, 1), std::string(r.BytesView(i, 2)),
                     r.OptInt(i, 3), r.Int(i, 4), r.OptInt(i, 5)});
  }
  return views;
}

Status PgReadTxn::ForEachKeyView(const KeyViewVisitor& visit) {
  int64_t after = 0;
  for (;;) {
    IOM_ASSIGN_OR_RETURN(
        Result r,
        Query("SELECT instance_id, id, descriptor FROM instance_keys "
              "WHERE id > $1::bigint ORDER BY id LIMIT $2::bigint",
              {Param::Int(after), Param::Int(kScanPage)}, "scan key views"));
    for (int i = 0; i < r.rows(); ++i) {
      IOM_RETURN_IF_ERROR(visit(r.Int(i, 0), r.Int(i, 1), r.BytesView(i, 2)));
    }
    if (r.rows() < kScanPage) return Status::Ok();
    after = r.Int(r.rows() - 1, 1);
  }
}

StatusOr<int64_t> PgReadTxn::KeyViewChangeSeq() {
  IOM_ASSIGN_OR_RETURN(
      Result r, Query("SELECT seq FROM key_view_change_seq WHERE id = 1", {},
                      "read key view change seq"));
  if (r.rows() == 0) return Internal("store: key_view_change_seq has no row");
  return r.Int(0, 0);
}

StatusOr<KeyViewChanges> PgReadTxn::KeyViewChangesSince(int64_t after,
                                                        int limit) {
  if (limit <= 0) return InvalidArgument("store: change limit must be > 0");
  IOM_ASSIGN_OR_RETURN(
      Result w,
      Query("SELECT change_seq, instance_id, id, descriptor "
            "FROM instance_keys WHERE change_seq > $1::bigint "
            "ORDER BY change_seq LIMIT $2::bigint",
            {Param::Int(after), Param::Int(limit)}, "read written key views"));
  std::vector<WrittenKeyView> views;
  for (int i = 0; i < w.rows(); ++i) {
    views.push_back({w.Int(i, 0), w.Int(i, 1), w.Int(i, 2),
                     std::string(w.BytesView(i, 3))});
  }
  IOM_ASSIGN_OR_RETURN(
      Result d, Query("SELECT seq, instance_id, coalesce(key_view_id, 0) "
                      "FROM key_view_tombstones WHERE seq > $1::bigint "
                      "ORDER BY seq LIMIT $2::bigint",
                      {Param::Int(after), Param::Int(limit)},
                      "read key view tombstones"));
  std::vector<DeletedKeyView> gone;
  for (int i = 0; i < d.rows(); ++i) {
    gone.push_back({d.Int(i, 0), d.Int(i, 1), d.Int(i, 2)});
  }
  IOM_ASSIGN_OR_RETURN(int64_t current, KeyViewChangeSeq());
  return store::internal::MergeKeyViewChanges(std::move(views), std::move(gone),
                                              limit, current);
}

StatusOr<std::string> PgReadTxn::GetKeyViewJpeg(int64_t key_view_id) {
  IOM_ASSIGN_OR_RETURN(
      Result r, Query("SELECT coalesce(i.jpeg, ''::bytea) FROM instance_keys k "
                      "LEFT JOIN instance_key_images i ON i.key_id = k.id "
                      "WHERE k.id = $1::bigint",
                      {Param::Int(key_view_id)}, "get key view image"));
  if (r.rows() == 0) {
    return NotFound("key view " + std::to_string(key_view_id) + " not found");
  }
  return std::string(r.BytesView(0, 0));
}

StatusOr<std::string> PgReadTxn::GetFirstKeyViewJpeg(int64_t instance_id) {
  IOM_ASSIGN_OR_RETURN(
      Result r, Query("SELECT i.jpeg FROM instance_keys k "
                      "JOIN instance_key_images i ON i.key_id = k.id "
                      "WHERE k.instance_id = $1::bigint ORDER BY k.id LIMIT 1",
                      {Param::Int(instance_id)}, "get instance image"));
  if (r.rows() == 0) {
    return NotFound("instance " + std::to_string(instance_id) +
                    " has no key view image");
  }
  return std::string(r.BytesView(0, 0));
}

StatusOr<std::optional<ProcedureRecord>> PgReadTxn::GetProcedure(
    int64_t instance_id, std::string_view task) {
  IOM_ASSIGN_OR_RETURN(
      Result r,
      Query("SELECT " IOM_PG_PROCEDURE_COLUMNS
            " FROM procedures WHERE instance_id = $1::bigint "
            "AND task = $2::text",
            {Param::Int(instance_id), Param::Text(task)}, "get procedure"));
  if (r.rows() == 0) return std::optional<ProcedureRecord>();
  IOM_ASSIGN_OR_RETURN(ProcedureRecord record, ProcedureFromRow(r, 0));
  return std::optional<ProcedureRecord>(std::move(record));
}

StatusOr<std::vector<ProcedureRecord>> PgReadTxn::ListProcedures(
    int64_t instance_id) {
  IOM_ASSIGN_OR_RETURN(Result r,
                       Query("SELECT " IOM_PG_PROCEDURE_COLUMNS
                             " FROM procedures WHERE instance_id = $1::bigint "
                             "ORDER BY task COLLATE \"C\"",
                             {Param::Int(instance_id)}, "list procedures"));
  return Collect(r, ProcedureFromRow);
}

StatusOr<std::vector<HistoryRecord>> PgReadTxn::GetHistory(
    int64_t instance_id, const std::optional<std::string>& task) {
  IOM_ASSIGN_OR_RETURN(
      Result r, Query("SELECT " IOM_PG_HISTORY_COLUMNS
                      " FROM procedure_history WHERE instance_id = $1::bigint "
                      "AND ($2::text IS NULL OR task = $2::text) ORDER BY id",
                      {Param::Int(instance_id), Param::OptText(task)},
                      "get procedure history"));
  return Collect(r, HistoryFromRow);
}

}  // namespace iom::store::pg
