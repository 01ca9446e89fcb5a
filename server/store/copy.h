// CopyStore: copies every table of one Store into another, whatever their
// backends, and verifies the copy: `iomd migrate` (docs/operations.md#migrate).
//
// The source is read on ONE snapshot; the target is written in batches,
// parents before children (rows.h's CopyTables order), by upsert on the
// primary key with ids kept, so an interrupted or repeated copy is finished
// or left unchanged by running it again. Then each table is verified: row
// count and SHA-256 of the rows' canonical encodings sorted by primary key,
// on the source snapshot and on the target. A target with rows the source
// lacks, or changed rows, fails verification (a copy never deletes).
//
// Run it with no iomd using the target: the change sequence is set to the
// source's at the end, which a replica watching it would see go back.
//
// Thread-safety: a call uses both stores as any other caller does.
#ifndef IOM_SERVER_STORE_COPY_H_
#define IOM_SERVER_STORE_COPY_H_

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "proto/status.h"
#include "server/store/store.h"

namespace iom::store {

struct CopyOptions {
  bool verify_only = false;  // compare, write nothing
  // A batch (one target transaction) ends at whichever comes first.
  size_t batch_rows = 500;
  size_t batch_bytes = 8 << 20;
};

struct TableReport {
  std::string table;
  int64_t source_rows = 0;
  int64_t target_rows = 0;
  int64_t written_rows = 0;   // inserted or changed in the target
  std::string source_sha256;  // hex
  std::string target_sha256;
  bool ok() const {
    return source_rows == target_rows && source_sha256 == target_sha256;
  }
};

struct CopyReport {
  std::vector<TableReport> tables;  // in copy order
  bool ok() const;
};

// Errors (a store unavailable, a unique clash in the target) abort the
// copy; a verification failure is not an error but a report with !ok().
StatusOr<CopyReport> CopyStore(Store& from, Store& to,
                               const CopyOptions& options = {});

// One line per table (rows, written, checksum prefixes, OK or MISMATCH)
// and a summary line.
std::string FormatCopyReport(const CopyReport& report);

}  // namespace iom::store

#endif  // IOM_SERVER_STORE_COPY_H_
