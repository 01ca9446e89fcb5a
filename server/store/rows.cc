#include "server/store/rows.h"

#include <bit>

namespace iom::store {
namespace {

using T = ColumnType;

// Left out on purpose (migration 0005 / pg 0002): instance_keys.change_seq
// and key_view_tombstones. They tell the replicas of one database what
// changed since a seq of THAT database; a copy is a new database, whose
// triggers number the copied views themselves, and whose replicas load
// everything at start, so the source's tombstones would only replay
// deletes of rows the copy never had.
const std::vector<TableSpec>& Catalog() {
  static const std::vector<TableSpec> tables = {
      {"tasks",
       {{"name", T::kText}, {"json", T::kText}, {"updated_at", T::kInt}},
       1},
      {"instances",
       {{"id", T::kInt},
        {"label", T::kText, true},
        {"created_at", T::kInt},
        {"updated_at", T::kInt}},
       1,
       true},
      {"instance_keys",
       {{"id", T::kInt},
        {"instance_id", T::kInt},
        {"descriptor", T::kBlob},
        {"encounter_id", T::kInt, true},
        {"created_at", T::kInt},
        {"frame_index", T::kInt, true}},
       1,
       true},
      {"instance_key_images", {{"key_id", T::kInt}, {"jpeg", T::kBlob}}, 1},
      {"explicit_keys",
       {{"kind", T::kText},
        {"value", T::kText},
        {"instance_id", T::kInt},
        {"created_at", T::kInt}},
       2},
      {"procedures",
       {{"instance_id", T::kInt},
        {"task", T::kText},
        {"procedure", T::kText},
        {"source", T::kText},
        {"model", T::kText},
        {"version", T::kInt},
        {"contradictions", T::kInt},
        {"ambiguous", T::kInt},
        {"state", T::kText},
        {"updated_at", T::kInt}},
       2},
      {"procedure_history",
       {{"id", T::kInt},
        {"instance_id", T::kInt},
        {"task", T::kText},
        {"version", T::kInt},
        {"procedure", T::kText},
        {"previous", T::kText, true},
        {"source", T::kText},
        {"model", T::kText},
        {"reason", T::kText},
        {"encounter_id", T::kInt, true},
        {"created_at", T::kInt}},
       1,
       true},
      {"encounters",
       {{"id", T::kInt},
        {"idempotency_key", T::kText, true},
        {"task", T::kText},
        {"robot_id", T::kText},
        {"recall_id", T::kInt, true},
        {"instance_id", T::kInt, true},
        {"body", T::kText},
        {"distillation", T::kText},
        {"procedure", T::kText, true},
        {"detail", T::kText},
        {"frame_count", T::kInt},
        {"created_at", T::kInt},
        {"updated_at", T::kInt}},
       1,
       true},
      {"encounter_frames",
       {{"encounter_id", T::kInt}, {"idx", T::kInt}, {"image", T::kBlob}},
       2},
      {"recalls",
       {{"id", T::kInt},
        {"task", T::kText},
        {"robot_id", T::kText},
        {"instance_id", T::kInt, true},
        {"hit", T::kInt},
        {"kind", T::kText},
        {"procedure", T::kText},
        {"confidence", T::kReal},
        {"candidates", T::kText},
        {"detail", T::kText},
        {"created_at", T::kInt},
        {"evidence", T::kText}},
       1,
       true},
      {"jobs",
       {{"id", T::kInt},
        {"kind", T::kText},
        {"encounter_id", T::kInt},
        {"state", T::kText},
        {"attempts", T::kInt},
        {"next_run_at", T::kInt},
        {"last_error", T::kText},
        {"created_at", T::kInt},
        {"updated_at", T::kInt},
        {"progress", T::kInt}},
       1,
       true},
      {"key_view_change_seq", {{"id", T::kInt}, {"seq", T::kInt}}, 1},
      {"id_sequences", {{"name", T::kText}, {"seq", T::kInt}}, 1},
  };
  return tables;
}

void AppendBigEndian(uint64_t v, std::string* out) {
  for (int shift = 56; shift >= 0; shift -= 8) {
    out->push_back(static_cast<char>((v >> shift) & 0xff));
  }
}

}  // namespace

std::span<const TableSpec> CopyTables() { return Catalog(); }

void EncodeRow(const TableSpec& table, const Row& row, size_t first,
               size_t count, std::string* out) {
  for (size_t c = first; c < first + count && c < row.size(); ++c) {
    const Value& v = row[c];
    if (v.null) {
      out->push_back('n');
      continue;
    }
    switch (table.columns[c].type) {
      case ColumnType::kInt:
        out->push_back('i');
        AppendBigEndian(static_cast<uint64_t>(v.i), out);
        break;
      case ColumnType::kReal:
        out->push_back('r');
        AppendBigEndian(std::bit_cast<uint64_t>(v.d), out);
        break;
      case ColumnType::kText:
      case ColumnType::kBlob:
        out->push_back(table.columns[c].type == ColumnType::kText ? 't' : 'b');
        AppendBigEndian(v.bytes.size(), out);
        out->append(v.bytes);
        break;
    }
  }
}

StatusOr<const TableSpec*> CatalogEntry(const TableSpec& table) {
  for (const TableSpec& t : CopyTables()) {
    if (t.name == table.name && t.columns.size() == table.columns.size()) {
      return &t;
    }
  }
  return InvalidArgument("store: copy: no table '" + std::string(table.name) +
                         "' in the catalog");
}

Status CheckRowWidths(const TableSpec& table, const std::vector<Row>& rows) {
  for (const Row& row : rows) {
    if (row.size() != table.columns.size()) {
      return InvalidArgument("store: copy: a row of " +
                             std::string(table.name) +
                             " has the wrong number of cells");
    }
  }
  return Status::Ok();
}

}  // namespace iom::store
