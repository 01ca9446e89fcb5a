// SqliteStore: the Store (store.h) in one SQLite file, the embedded default
// backend of iomd.
//
// One file in WAL mode. Writes run one at a time on a single writer
// connection inside BEGIN IMMEDIATE (so a Write callback runs exactly
// once); reads run on a small pool of read-only connections and, thanks to
// WAL, proceed while a write is in progress, each on a consistent
// snapshot. Open() applies the embedded migrations (schema/sql) and refuses
// a database written by a newer binary. Another process holding the write
// lock (iomctl backup, a second daemon) makes a Write wait busy_timeout_ms,
// then fail with kUnavailable.
//
// Usage:
//   IOM_ASSIGN_OR_RETURN(auto store,
//                        SqliteStore::Open({.path = "data/iom.db"}));
//
// Ownership: the store owns its connections; SqliteStoreOptions::clock
// must outlive it. Thread-safety: as Store.
#ifndef IOM_SERVER_STORE_SQLITE_STORE_H_
#define IOM_SERVER_STORE_SQLITE_STORE_H_

#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "proto/clock.h"
#include "proto/status.h"
#include "server/store/sqlite.h"
#include "server/store/store.h"
#include "server/store/txn.h"

namespace iom::store {

struct SqliteStoreOptions {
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

class SqliteStore final : public Store {
 public:
  static StatusOr<std::unique_ptr<SqliteStore>> Open(
      const SqliteStoreOptions& options);
  ~SqliteStore() override;

  // BEGIN IMMEDIATE on the writer; runs `fn` once.
  Status Write(const std::function<Status(WriteTxn&)>& fn) override;
  // A deferred transaction on a pooled reader.
  Status Read(const std::function<Status(ReadTxn&)>& fn) override;

  // VACUUM INTO `dest_path`, then fsync of the file and its directory.
  Status Backup(const std::string& dest_path) override;
  // wal_checkpoint(TRUNCATE).
  Status Checkpoint() override;
  StatusOr<std::string> IntegrityCheck() override;

  int schema_version() const override { return schema_version_; }
  // Size of the database file plus its WAL, in bytes.
  int64_t DatabaseSizeBytes() const override;
  const std::string& path() const { return options_.path; }

 private:
  class ReaderLease;

  explicit SqliteStore(const SqliteStoreOptions& options) : options_(options) {}
  Status OpenConnections();

  SqliteStoreOptions options_;
  int schema_version_ = 0;

  std::mutex write_mu_;  // held for the whole of a write transaction
  std::unique_ptr<sqlite::Db> writer_;

  std::mutex pool_mu_;
  std::condition_variable pool_cv_;
  std::vector<std::unique_ptr<sqlite::Db>> readers_;
  std::vector<sqlite::Db*> idle_readers_;  // guarded by pool_mu_
};

}  // namespace iom::store

#endif  // IOM_SERVER_STORE_SQLITE_STORE_H_
