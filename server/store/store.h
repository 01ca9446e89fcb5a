// Store: the durable memory of iomd (tasks, instances and their keys,
// procedures and their history, encounters, recalls, the job queue), as an
// interface with one implementation per database: SqliteStore
// (sqlite_store.h, the embedded default) and the PostgreSQL backend (pg/).
// OpenStore (open_store.h) picks one from a database URL.
//
// What every backend guarantees (checked on each by the shared suite,
// test/backends.h):
// - Read runs its callback on one consistent snapshot (see txn.h).
// - Write is atomic: every write of the callback commits, or none does.
//   Once Write returns OK the writes are durable (as the backend's
//   durability setting promises) and visible to every later Read, in this
//   process and in any other process using the same database.
// - Unique keys are enforced by the database: a clash is kConflict.
// - kUnavailable (and kStorageFull) mean "retry later": the database is
//   busy, unreachable or full, nothing was committed. The HTTP layer turns
//   them into 503 + Retry-After.
// - An exception thrown by a callback rolls the transaction back and is
//   returned as kInternal.
// - A Write from inside a Write on the same Store and thread is refused
//   with kInternal (it would otherwise deadlock).
//
// A Write callback may be RUN MORE THAN ONCE: a backend that retries
// serialization failures (PostgreSQL) rolls back and calls it again. So a
// callback must have effects only through its WriteTxn, and must reset
// every output it captures at its start:
//   int64_t id = 0;
//   IOM_RETURN_IF_ERROR(store->Write([&](WriteTxn& txn) -> Status {
//     IOM_ASSIGN_OR_RETURN(id, txn.CreateInstance(std::nullopt));  // resets
//     return txn.AddExplicitKey("object_key", "mug-7", id);
//   }));
// Read callbacks may be re-run the same way.
//
// Ownership: a Store owns its connections; the Clock it was opened with
// must outlive it. Thread-safety: all methods are safe to call concurrently
// from any number of threads. Callbacks must not call back into the same
// Store.
#ifndef IOM_SERVER_STORE_STORE_H_
#define IOM_SERVER_STORE_STORE_H_

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>

#include "proto/status.h"
#include "server/store/records.h"
#include "server/store/txn.h"

namespace iom::store {

class Store {
 public:
  virtual ~Store() = default;
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  // Runs `fn` in a write transaction: commits if it returns OK, rolls back
  // otherwise (and if the commit fails). OK means the writes are committed.
  virtual Status Write(const std::function<Status(WriteTxn&)>& fn) = 0;
  // Runs `fn` on a consistent snapshot. Waits for a free connection when
  // all are busy (SQLite: as long as it takes; a networked backend bounds
  // the wait and answers kUnavailable).
  virtual Status Read(const std::function<Status(ReadTxn&)>& fn) = 0;

  // Writes a consistent copy of the store to `dest_path` on this host, and
  // syncs it; kConflict if `dest_path` exists. Does not block writers.
  // SQLite: a compacted database file (VACUUM INTO). A backend that cannot
  // (PostgreSQL: use pg_dump, docs/operations.md) returns
  // kFailedPrecondition saying so.
  virtual Status Backup(const std::string& dest_path) = 0;
  // Makes everything committed so far independent of logs the backend would
  // replay at the next open; for graceful shutdown. SQLite: copies the WAL
  // into the database file and truncates it, kUnavailable if readers kept
  // it from completing. Backends with nothing to do return OK.
  virtual Status Checkpoint() = 0;
  // "ok", or the problems the database's own consistency checks found, one
  // per line. SQLite: integrity_check and foreign_key_check.
  virtual StatusOr<std::string> IntegrityCheck() = 0;

  // Waits until the key-view change seq (txn.h) may have passed
  // `after_seq`, at most `timeout`; true when it may have (read
  // KeyViewChangesSince to see), false at the timeout. A replica's index
  // follows the others with it (server/index_sync.h). This default, for a
  // backend without notifications (SQLite), reads the counter once and
  // otherwise sleeps out the timeout. PostgreSQL listens on 'iom_changes'
  // on a connection of its own; after reconnecting it answers true, so a
  // notification lost with the connection only delays the catch-up.
  virtual StatusOr<bool> WaitForChange(int64_t after_seq,
                                       std::chrono::milliseconds timeout);

  // The migration the schema is at (each backend numbers its own; the
  // store refuses to open a schema newer than the binary).
  virtual int schema_version() const = 0;
  // Bytes the store takes on disk. SQLite: the file plus its WAL;
  // PostgreSQL: pg_database_size. -1 if unknown.
  virtual int64_t DatabaseSizeBytes() const = 0;

 protected:
  Store() = default;
};

}  // namespace iom::store

#endif  // IOM_SERVER_STORE_STORE_H_
