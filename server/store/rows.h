// The store as plain tables, for copying it between backends (copy.h,
// `iomd migrate`): a typed cell value, a row, and the catalog of every
// table a copy moves, with its columns, their types and its primary key.
//
// The catalog is the logical schema both backends keep: the same tables and
// columns with the same meaning, whatever the SQL types (a backend maps its
// boolean or BYTEA to kInt and kBlob). A backend's ExportRows returns each
// cell as the column's type (or null), so a row encodes, and checksums, the
// same on every backend.
//
// Two entries are not plain tables: "key_view_change_seq" (one row, the
// change sequence of txn.h's KeyViewChangeSeq) and "id_sequences" (name of
// a table with generated ids, and the last id handed out, so that a copy
// never reuses an id its source had already given away).
//
// Thread-safety: value types; the catalog is immutable.
#ifndef IOM_SERVER_STORE_ROWS_H_
#define IOM_SERVER_STORE_ROWS_H_

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "proto/status.h"

namespace iom::store {

enum class ColumnType { kInt, kReal, kText, kBlob };

// One cell: null, or a value of its column's type.
struct Value {
  bool null = true;
  int64_t i = 0;      // kInt
  double d = 0;       // kReal
  std::string bytes;  // kText, kBlob

  static Value Null() { return Value(); }
  static Value Int(int64_t v) {
    Value x;
    x.null = false;
    x.i = v;
    return x;
  }
  static Value Real(double v) {
    Value x;
    x.null = false;
    x.d = v;
    return x;
  }
  static Value Bytes(std::string v) {
    Value x;
    x.null = false;
    x.bytes = std::move(v);
    return x;
  }
};

using Row = std::vector<Value>;  // one Value per TableSpec::columns entry

struct ColumnSpec {
  ColumnSpec(std::string_view n, ColumnType t, bool null_ok = false)
      : name(n), type(t), nullable(null_ok) {}
  std::string_view name;
  ColumnType type;
  bool nullable;
};

struct TableSpec {
  TableSpec(std::string_view n, std::vector<ColumnSpec> c, size_t pk,
            bool generated = false)
      : name(n),
        columns(std::move(c)),
        primary_key_columns(pk),
        generated_id(generated) {}
  std::string_view name;
  std::vector<ColumnSpec> columns;
  size_t primary_key_columns;  // the first N columns are the primary key
  bool generated_id;           // column 0 "id" is handed out by the store
};

// Every table, parents before children (the order a copy writes them),
// the two special entries last.
std::span<const TableSpec> CopyTables();

// The special catalog entry of the id sequences (name, last id handed out).
inline constexpr std::string_view kIdSequences = "id_sequences";

// The catalog's entry named like `table`, checked to have its columns;
// kInvalidArgument for a table not in the catalog. Both backends' Export
// and Import start with it, so they refuse the same requests.
StatusOr<const TableSpec*> CatalogEntry(const TableSpec& table);
// kInvalidArgument unless every row has one cell per column of `table`.
Status CheckRowWidths(const TableSpec& table, const std::vector<Row>& rows);

// Called once per row. A non-OK return stops the export and is returned.
using RowVisitor = std::function<Status(const Row& row)>;

// Appends the canonical encoding of `row` (a tag byte per cell, integers
// and doubles as 8 big-endian bytes, text and blobs length-prefixed) to
// `out`: equal rows encode equally on every backend.
void EncodeRow(const TableSpec& table, const Row& row, size_t first,
               size_t count, std::string* out);

}  // namespace iom::store

#endif  // IOM_SERVER_STORE_ROWS_H_
