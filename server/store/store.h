// Store: the durable SQLite memory of iomd (tasks, instances and their keys,
// procedures and their history, encounters, recalls, the job queue).
//
// One file in WAL mode. Writes run one at a time on a single writer
// connection inside BEGIN IMMEDIATE; reads run on a small pool of read-only
// connections and, thanks to WAL, proceed while a write is in progress, each
// on a consistent snapshot. Open() applies the embedded migrations
// (schema/sql) and refuses a database written by a newer binary.
//
// Usage:
//   IOM_ASSIGN_OR_RETURN(auto store, Store::Open({.path = "data/iom.db"}));
//   IOM_RETURN_IF_ERROR(store->Write([&](WriteTxn& txn) -> Status {
//     IOM_ASSIGN_OR_RETURN(int64_t id, txn.CreateInstance(std::nullopt));
//     return txn.AddExplicitKey("object_key", "mug-7", id);
//   }));
//
// Ownership: the Store owns its connections; StoreOptions::clock must
// outlive it. Thread-safety: all methods are safe to call concurrently from
// any number of threads. Callbacks must not call back into the same Store
// (a nested Write on the same thread is refused with kInternal).
#ifndef IOM_SERVER_STORE_STORE_H_
#define IOM_SERVER_STORE_STORE_H_

#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "proto/clock.h"
#include "proto/status.h"
#include "server/store/records.h"
#include "server/store/sqlite.h"
#include "server/store/txn.h"

namespace iom::store {

struct StoreOptions {
  std::string path;  // the database file; its directory must exist
  // false selects synchronous=NORMAL: commits survive a process crash but
  // the last ones may be lost on power failure.
  bool synchronous_full = true;
  // How long a write waits for another process's lock (an iomctl backup, a
  // second daemon) before failing with kUnavailable.
  int busy_timeout_ms = 5000;
  int reader_connections = 4;  // at least 1
  const Clock* clock = &SystemClock::Get();
};

class Store {
 public:
  static StatusOr<std::unique_ptr<Store>> Open(const StoreOptions& options);
  ~Store();
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  // Runs `fn` in a BEGIN IMMEDIATE transaction on the writer: COMMIT if it
  // returns OK, ROLLBACK otherwise (and if COMMIT fails). OK means the
  // writes are committed, and durable as configured.
  Status Write(const std::function<Status(WriteTxn&)>& fn);
  // Runs `fn` on a consistent snapshot, on a pooled reader. Waits for a
  // free reader when all are busy.
  Status Read(const std::function<Status(ReadTxn&)>& fn);

  // Writes a consistent, compacted copy of the database (VACUUM INTO) and
  // syncs it. kConflict if `dest_path` exists. Does not block writers.
  Status Backup(const std::string& dest_path);
  // Copies the WAL into the database and truncates it; for graceful
  // shutdown. kUnavailable if readers kept it from completing.
  Status Checkpoint();
  // "ok", or the problems found by integrity_check and foreign_key_check,
  // one per line.
  StatusOr<std::string> IntegrityCheck();

  int schema_version() const { return schema_version_; }
  // Size of the database file plus its WAL, in bytes.
  int64_t DatabaseSizeBytes() const;
  const std::string& path() const { return options_.path; }

 private:
  class ReaderLease;

  explicit Store(const StoreOptions& options) : options_(options) {}
  Status OpenConnections();

  StoreOptions options_;
  int schema_version_ = 0;

  std::mutex write_mu_;  // held for the whole of a write transaction
  std::unique_ptr<sqlite::Db> writer_;

  std::mutex pool_mu_;
  std::condition_variable pool_cv_;
  std::vector<std::unique_ptr<sqlite::Db>> readers_;
  std::vector<sqlite::Db*> idle_readers_;  // guarded by pool_mu_
};

}  // namespace iom::store

#endif  // IOM_SERVER_STORE_STORE_H_
