#include "server/store/copy.h"

#include <openssl/evp.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <utility>

#include "server/store/rows.h"

namespace iom::store {
namespace {

using Digest = std::array<unsigned char, 32>;

Digest Sha256(std::string_view bytes) {
  Digest out{};
  unsigned int len = 0;
  EVP_Digest(bytes.data(), bytes.size(), out.data(), &len, EVP_sha256(),
             nullptr);
  return out;
}

// Row count and checksum of a table: each row's digest, keyed by its
// encoded primary key, sorted by key, hashed in that order. Sorting here
// rather than in SQL keeps the order the same on every backend (collations
// differ); only keys and digests are held, not the rows.
class TableDigest {
 public:
  explicit TableDigest(const TableSpec& table) : table_(table) {}

  void Add(const Row& row) {
    std::string key, encoded;
    EncodeRow(table_, row, 0, table_.primary_key_columns, &key);
    EncodeRow(table_, row, 0, table_.columns.size(), &encoded);
    rows_.emplace_back(std::move(key), Sha256(encoded));
  }
  int64_t count() const { return static_cast<int64_t>(rows_.size()); }

  std::string Finish() {
    std::sort(rows_.begin(), rows_.end());
    std::string all;
    all.reserve(rows_.size() * 32);
    for (const auto& [key, digest] : rows_) {
      all.append(reinterpret_cast<const char*>(digest.data()), digest.size());
    }
    std::string hex;
    char byte[3];
    for (unsigned char b : Sha256(all)) {
      std::snprintf(byte, sizeof(byte), "%02x", b);
      hex += byte;
    }
    return hex;
  }

 private:
  const TableSpec& table_;
  std::vector<std::pair<std::string, Digest>> rows_;
};

size_t RowBytes(const Row& row) {
  size_t bytes = 16 * row.size();
  for (const Value& v : row) bytes += v.bytes.size();
  return bytes;
}

// Exports `table` from the source snapshot into the target in batches.
Status CopyTable(ReadTxn& source, Store& to, const TableSpec& table,
                 const CopyOptions& options, TableReport* report) {
  TableDigest digest(table);
  std::vector<Row> batch;
  size_t batch_bytes = 0;
  int64_t written = 0;
  auto flush = [&]() -> Status {
    if (batch.empty()) return Status::Ok();
    int64_t changed = 0;
    IOM_RETURN_IF_ERROR(to.Write([&](WriteTxn& txn) -> Status {
      IOM_ASSIGN_OR_RETURN(changed, txn.ImportRows(table, batch));
      return Status::Ok();
    }));
    written += changed;
    batch.clear();
    batch_bytes = 0;
    return Status::Ok();
  };
  IOM_RETURN_IF_ERROR(source.ExportRows(table, [&](const Row& row) -> Status {
    digest.Add(row);
    if (options.verify_only) return Status::Ok();
    batch.push_back(row);
    batch_bytes += RowBytes(row);
    if (batch.size() >= options.batch_rows ||
        batch_bytes >= options.batch_bytes) {
      return flush();
    }
    return Status::Ok();
  }));
  IOM_RETURN_IF_ERROR(flush());
  report->table = std::string(table.name);
  report->source_rows = digest.count();
  report->source_sha256 = digest.Finish();
  report->written_rows = written;
  return Status::Ok();
}

}  // namespace

bool CopyReport::ok() const {
  return std::all_of(tables.begin(), tables.end(),
                     [](const TableReport& t) { return t.ok(); });
}

StatusOr<CopyReport> CopyStore(Store& from, Store& to,
                               const CopyOptions& options) {
  const auto tables = CopyTables();
  CopyReport report;
  IOM_RETURN_IF_ERROR(from.Read([&](ReadTxn& source) -> Status {
    // A backend may re-run this callback: start over each time.
    report.tables.assign(tables.size(), TableReport{});
    for (size_t i = 0; i < tables.size(); ++i) {
      IOM_RETURN_IF_ERROR(
          CopyTable(source, to, tables[i], options, &report.tables[i]));
    }
    return Status::Ok();
  }));
  IOM_RETURN_IF_ERROR(to.Read([&](ReadTxn& target) -> Status {
    for (size_t i = 0; i < tables.size(); ++i) {
      TableDigest digest(tables[i]);
      IOM_RETURN_IF_ERROR(target.ExportRows(tables[i], [&](const Row& row) {
        digest.Add(row);
        return Status::Ok();
      }));
      report.tables[i].target_rows = digest.count();
      report.tables[i].target_sha256 = digest.Finish();
    }
    return Status::Ok();
  }));
  return report;
}

std::string FormatCopyReport(const CopyReport& report) {
  std::string out;
  char line[256];
  std::snprintf(line, sizeof(line), "%-20s %12s %12s %10s  %-16s  %-16s  %s\n",
                "table", "source rows", "target rows", "written",
                "source sha256", "target sha256", "result");
  out += line;
  int64_t written = 0;
  std::string mismatched;
  for (const TableReport& t : report.tables) {
    std::snprintf(line, sizeof(line),
                  "%-20s %12lld %12lld %10lld  %-16.16s  %-16.16s  %s\n",
                  t.table.c_str(), static_cast<long long>(t.source_rows),
                  static_cast<long long>(t.target_rows),
                  static_cast<long long>(t.written_rows),
                  t.source_sha256.c_str(), t.target_sha256.c_str(),
                  t.ok() ? "OK" : "MISMATCH");
    out += line;
    written += t.written_rows;
    if (!t.ok()) mismatched += (mismatched.empty() ? "" : ", ") + t.table;
  }
  if (mismatched.empty()) {
    out += "migrate: OK, " + std::to_string(report.tables.size()) +
           " tables verified, " + std::to_string(written) + " rows written\n";
  } else {
    out += "migrate: MISMATCH in " + mismatched + "\n";
  }
  return out;
}

}  // namespace iom::store
