// PgReadTxn::ExportRows and PgWriteTxn::ImportRows: the PostgreSQL side of
// the table-level copy (server/store/rows.h, `iomd migrate`). The SQL is
// built from the catalog only, never from caller text; every cell is cast
// to its catalog type so rows encode, and checksum, as on SQLite.
#include <string>

#include "server/store/pg/txn.h"

namespace iom::store::pg {
namespace {

// Rows fetched per round trip of an export: bounded memory for the image
// tables.
constexpr int kFetchRows = 500;

const char* SqlType(ColumnType type) {
  switch (type) {
    case ColumnType::kInt:
      return "bigint";
    case ColumnType::kReal:
      return "double precision";
    case ColumnType::kText:
      return "text";
    case ColumnType::kBlob:
      return "bytea";
  }
  return "text";
}

std::string Quoted(std::string_view name) {
  return "\"" + std::string(name) + "\"";
}

std::string SelectSql(const TableSpec& t) {
  if (t.name == kIdSequences) {
    // The last id each generated-id table handed out; none for a sequence
    // never used (pg_sequence_last_value is NULL), as sqlite_sequence.
    std::string values;
    for (const TableSpec& g : CopyTables()) {
      if (!g.generated_id) continue;
      values += (values.empty() ? "('" : ", ('") + std::string(g.name) + "')";
    }
    return "SELECT name, pg_sequence_last_value("
           "pg_get_serial_sequence(name, 'id')::regclass) AS seq "
           "FROM (VALUES " +
           values +
           ") AS v(name) WHERE pg_sequence_last_value("
           "pg_get_serial_sequence(name, 'id')::regclass) IS NOT NULL";
  }
  std::string cols;
  for (const ColumnSpec& c : t.columns) {
    if (!cols.empty()) cols += ", ";
    cols += Quoted(c.name) + "::" + SqlType(c.type);
  }
  return "SELECT " + cols + " FROM " + Quoted(t.name);
}

// INSERT ... ON CONFLICT (pk) DO UPDATE ... WHERE something differs: an
// identical row is not rewritten (no trigger, no change-sequence bump).
std::string UpsertSql(const TableSpec& t) {
  const size_t n = t.columns.size(), pk = t.primary_key_columns;
  std::string cols, params, keys, sets, differs;
  for (size_t c = 0; c < n; ++c) {
    const std::string name = Quoted(t.columns[c].name);
    cols += (c ? ", " : "") + name;
    params += (c ? ", $" : "$") + std::to_string(c + 1) +
              "::" + SqlType(t.columns[c].type);
    if (c < pk) {
      keys += (c ? ", " : "") + name;
      continue;
    }
    sets += (c > pk ? ", " : "") + name + " = excluded." + name;
    differs += (c > pk ? " OR " : "") + Quoted(t.name) + "." + name +
               " IS DISTINCT FROM excluded." + name;
  }
  std::string sql = "INSERT INTO " + Quoted(t.name) + " (" + cols +
                    ") VALUES (" + params + ") ON CONFLICT (" + keys + ") ";
  if (pk == n) return sql + "DO NOTHING";
  return sql + "DO UPDATE SET " + sets + " WHERE " + differs;
}

Value Cell(const Result& r, int row, int col, ColumnType type) {
  if (r.IsNull(row, col)) return Value::Null();
  switch (type) {
    case ColumnType::kInt:
      return Value::Int(r.Int(row, col));
    case ColumnType::kReal:
      return Value::Real(r.Double(row, col));
    case ColumnType::kText:
    case ColumnType::kBlob:
      return Value::Bytes(std::string(r.BytesView(row, col)));
  }
  return Value::Null();
}

Param ToParam(const Value& v, ColumnType type) {
  if (v.null) return Param::Null();
  switch (type) {
    case ColumnType::kInt:
      return Param::Int(v.i);
    case ColumnType::kReal:
      return Param::Double(v.d);
    case ColumnType::kText:
      return Param::Text(v.bytes);
    case ColumnType::kBlob:
      return Param::Bytes(v.bytes);
  }
  return Param::Null();
}

}  // namespace

Status PgReadTxn::ExportRows(const TableSpec& table, const RowVisitor& visit) {
  IOM_ASSIGN_OR_RETURN(const TableSpec* t, CatalogEntry(table));
  // A cursor inside the transaction: one snapshot, kFetchRows at a time.
  IOM_RETURN_IF_ERROR(
      Query("DECLARE iom_export NO SCROLL CURSOR FOR " + SelectSql(*t), {},
            "export rows")
          .status());
  Row row(t->columns.size());
  for (;;) {
    IOM_ASSIGN_OR_RETURN(Result r, Query("FETCH " + std::to_string(kFetchRows) +
                                             " FROM iom_export",
                                         {}, "export rows"));
    for (int i = 0; i < r.rows(); ++i) {
      for (size_t c = 0; c < row.size(); ++c) {
        row[c] = Cell(r, i, static_cast<int>(c), t->columns[c].type);
      }
      IOM_RETURN_IF_ERROR(visit(row));
    }
    if (r.rows() < kFetchRows) break;
  }
  return Query("CLOSE iom_export", {}, "export rows").status();
}

StatusOr<int64_t> PgWriteTxn::ImportIdSequence(const Row& row) {
  bool generated = false;
  for (const TableSpec& g : CopyTables()) {
    generated |= g.generated_id && !row[0].null && g.name == row[0].bytes;
  }
  if (!generated || row[1].null || row[1].i < 1) {
    return InvalidArgument("store: copy: bad id_sequences row");
  }
  IOM_ASSIGN_OR_RETURN(
      Result r,
      Query("SELECT setval(s, $2::bigint, true) FROM "
            "(SELECT pg_get_serial_sequence($1::text, 'id')::regclass AS s) q "
            "WHERE pg_sequence_last_value(s) IS DISTINCT FROM $2::bigint",
            {Param::Text(row[0].bytes), Param::Int(row[1].i)},
            "import id sequence"));
  return r.rows();
}

StatusOr<int64_t> PgWriteTxn::ImportRows(const TableSpec& table,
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
  const std::string sql = UpsertSql(*t);
  std::vector<Param> params(t->columns.size());
  for (const Row& row : rows) {
    for (size_t c = 0; c < row.size(); ++c) {
      params[c] = ToParam(row[c], t->columns[c].type);
    }
    IOM_ASSIGN_OR_RETURN(Result r, Query(sql, params, "import rows"));
    changed += r.affected();
  }
  return changed;
}

}  // namespace iom::store::pg
