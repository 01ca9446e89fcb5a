// SqliteReadTxn::ExportRows and SqliteWriteTxn::ImportRows: the SQLite side
// of the table-level copy (rows.h). The SQL is built from the catalog only,
// never from caller text.
#include <string>

#include "server/store/sqlite_txn.h"

namespace iom::store {
namespace {

using sqlite::Statement;

std::string ColumnList(const TableSpec& t, size_t first, size_t count,
                       std::string_view sep, std::string_view pattern) {
  std::string out;
  for (size_t c = first; c < first + count; ++c) {
    if (!out.empty()) out += sep;
    std::string item(pattern);
    for (size_t at; (at = item.find('$')) != std::string::npos;) {
      item.replace(at, 1, t.columns[c].name);
    }
    out += item;
  }
  return out;
}

std::string SelectSql(const TableSpec& t) {
  if (t.name == kIdSequences) {
    std::string names;
    for (const TableSpec& g : CopyTables()) {
      if (!g.generated_id) continue;
      names += (names.empty() ? "'" : ", '") + std::string(g.name) + "'";
    }
    return "SELECT name, seq FROM sqlite_sequence WHERE name IN (" + names +
           ") ORDER BY name";
  }
  return "SELECT " + ColumnList(t, 0, t.columns.size(), ", ", "$") + " FROM " +
         std::string(t.name) + " ORDER BY " +
         ColumnList(t, 0, t.primary_key_columns, ", ", "$");
}

// INSERT ... ON CONFLICT (pk) DO UPDATE ... WHERE something differs: an
// identical row is not rewritten, so triggers and changes() stay quiet.
std::string UpsertSql(const TableSpec& t) {
  const size_t n = t.columns.size(), pk = t.primary_key_columns;
  std::string params;
  for (size_t c = 1; c <= n; ++c) {
    params += (c > 1 ? ", ?" : "?") + std::to_string(c);
  }
  return "INSERT INTO " + std::string(t.name) + " (" +
         ColumnList(t, 0, n, ", ", "$") + ") VALUES (" + params +
         ") ON CONFLICT (" + ColumnList(t, 0, pk, ", ", "$") +
         ") DO UPDATE SET " +
         ColumnList(t, pk, n - pk, ", ", "$ = excluded.$") + " WHERE " +
         ColumnList(t, pk, n - pk, " OR ", "$ IS NOT excluded.$");
}

Value Cell(const Statement& st, int c, ColumnType type) {
  if (st.IsNull(c)) return Value::Null();
  switch (type) {
    case ColumnType::kInt:
      return Value::Int(st.Int(c));
    case ColumnType::kReal:
      return Value::Real(st.Double(c));
    case ColumnType::kText:
      return Value::Bytes(st.Text(c));
    case ColumnType::kBlob:
      return Value::Bytes(st.Blob(c));
  }
  return Value::Null();
}

void Bind(Statement& st, int index, const Value& v, ColumnType type) {
  if (v.null) return st.BindNull(index);
  switch (type) {
    case ColumnType::kInt:
      return st.BindInt(index, v.i);
    case ColumnType::kReal:
      return st.BindDouble(index, v.d);
    case ColumnType::kText:
      return st.BindText(index, v.bytes);
    case ColumnType::kBlob:
      return st.BindBlob(index, v.bytes);
  }
}

}  // namespace

Status SqliteReadTxn::ExportRows(const TableSpec& table,
                                 const RowVisitor& visit) {
  IOM_ASSIGN_OR_RETURN(const TableSpec* t, CatalogEntry(table));
  IOM_ASSIGN_OR_RETURN(Statement st, db_.Prepare(SelectSql(*t), "export rows"));
  Row row(t->columns.size());
  for (;;) {
    IOM_ASSIGN_OR_RETURN(bool more, st.Step());
    if (!more) return Status::Ok();
    for (size_t c = 0; c < row.size(); ++c) {
      row[c] = Cell(st, static_cast<int>(c), t->columns[c].type);
    }
    IOM_RETURN_IF_ERROR(visit(row));
  }
}

// sqlite_sequence has no key to upsert on: update, else insert.
StatusOr<int64_t> SqliteWriteTxn::ImportIdSequence(const Row& row) {
  bool generated = false;
  for (const TableSpec& g : CopyTables()) {
    generated |= g.generated_id && !row[0].null && g.name == row[0].bytes;
  }
  if (!generated || row[1].null) {
    return InvalidArgument("store: copy: bad id_sequences row");
  }
  IOM_ASSIGN_OR_RETURN(Statement update,
                       db_.Prepare("UPDATE sqlite_sequence SET seq = ?2 "
                                   "WHERE name = ?1 AND seq IS NOT ?2",
                                   "import id sequence"));
  update.BindText(1, row[0].bytes);
  update.BindInt(2, row[1].i);
  IOM_RETURN_IF_ERROR(update.Run());
  if (db_.Changes() > 0) return 1;
  IOM_ASSIGN_OR_RETURN(
      Statement insert,
      db_.Prepare("INSERT INTO sqlite_sequence (name, seq) SELECT ?1, ?2 "
                  "WHERE NOT EXISTS (SELECT 1 FROM sqlite_sequence "
                  "                  WHERE name = ?1)",
                  "insert id sequence"));
  insert.BindText(1, row[0].bytes);
  insert.BindInt(2, row[1].i);
  IOM_RETURN_IF_ERROR(insert.Run());
  return db_.Changes();
}

StatusOr<int64_t> SqliteWriteTxn::ImportRows(const TableSpec& table,
                                             const std::vector<Row>& rows) {
  IOM_ASSIGN_OR_RETURN(const TableSpec* t, CatalogEntry(table));
  IOM_RETURN_IF_ERROR(CheckRowWidths(*t, rows));
  int64_t changed = 0;
  if (t->name == kIdSequences) {
    for (const Row& row : rows) {
      IOM_ASSIGN_OR_RETURN(int64_t n, ImportIdSequence(row));
      changed += n;
    }
    return changed;
  }
  IOM_ASSIGN_OR_RETURN(Statement st, db_.Prepare(UpsertSql(*t), "import rows"));
  for (const Row& row : rows) {
    st.Reset();
    for (size_t c = 0; c < row.size(); ++c) {
      Bind(st, static_cast<int>(c + 1), row[c], t->columns[c].type);
    }
    IOM_RETURN_IF_ERROR(st.Run());
    changed += db_.Changes();
  }
  return changed;
}

}  // namespace iom::store
