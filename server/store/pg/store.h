// PgStore: the PostgreSQL backend of iom::store::Store (server/store/
// store.h), for several iomd replicas sharing one database.
//
// Connections come from a bounded Pool (pool.h); every statement has a
// server-side statement_timeout, every connect a connect_timeout, so no
// call hangs past a bounded time while the server is away: it fails with
// kUnavailable (503 + Retry-After at the API) and the pool reconnects once
// the server is back.
//
// Reads run on a REPEATABLE READ READ ONLY transaction: one snapshot for
// the whole callback, never blocking writers.
//
// Writes run in SERIALIZABLE transactions, retried (the whole callback,
// as store.h allows) on serialization failure or deadlock up to
// max_write_attempts times with a short random backoff. Serializable
// rather than READ COMMITTED plus hand-placed row or advisory locks because
// the write callbacks of server/memory read-then-write across several
// tables (look a key up, create the instance, add the key; read a
// procedure, write its next version): SSI makes every such callback behave
// as if the replicas ran one at a time, without each caller having to know
// which rows to lock, so two replicas creating the same instance end with
// one, and overrides of one instance are serialised. Unique constraints
// (explicit keys, idempotency keys) hold fleet-wide: a clash is kConflict.
// The cost is retries under contention on the same rows; the change
// sequence row (key_view_change_seq) is one such hot row for key-view
// writes.
//
// Jobs are claimed with FOR UPDATE SKIP LOCKED under a lease (txn.h).
//
// Ownership: owns its pool; the Clock must outlive it. Thread-safety: all
// methods are safe from any number of threads; a nested Write on the same
// thread is refused with kInternal.
#ifndef IOM_SERVER_STORE_PG_STORE_H_
#define IOM_SERVER_STORE_PG_STORE_H_

#include <chrono>
#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include "proto/clock.h"
#include "proto/status.h"
#include "server/store/pg/conn.h"
#include "server/store/pg/pool.h"
#include "server/store/pg/txn.h"
#include "server/store/store.h"

namespace iom::store::pg {

struct PgStoreOptions {
  ConnOptions conn = {};
  int pool_size = 8;
  int pool_wait_ms = 5000;
  // Attempts of one Write on serialization failure or deadlock. Job
  // claims of several workers race for the same oldest rows, and under
  // SERIALIZABLE a claim can lose many times in a row: with 10 attempts
  // four workers on 200 jobs ran out in 5 of 12 runs.
  int max_write_attempts = 32;
  // replica_id defaults to the host name (OpenStore: IOM_REPLICA_ID).
  JobLease lease = {};
  const Clock* clock = &SystemClock::Get();
};

class PgStore final : public Store {
 public:
  // Connects, applies the migrations of schema/pg and refuses a database
  // newer than this binary (kFailedPrecondition). kUnavailable if the
  // server cannot be reached.
  static StatusOr<std::unique_ptr<PgStore>> Open(PgStoreOptions options);

  Status Write(const std::function<Status(WriteTxn&)>& fn) override;
  Status Read(const std::function<Status(ReadTxn&)>& fn) override;
  // kFailedPrecondition: back up with pg_dump or pg_basebackup
  // (docs/operations.md#postgresql-backend).
  Status Backup(const std::string& dest_path) override;
  // Nothing to do: PostgreSQL checkpoints on its own.
  Status Checkpoint() override;
  // "ok" when the schema and its one-row tables are in place (PostgreSQL
  // enforces the foreign keys itself).
  StatusOr<std::string> IntegrityCheck() override;
  // LISTEN 'iom_changes' on a connection of its own (application_name
  // "iomd-listen:<replica_id>"), opened on first use and again after a
  // loss; true right after (re)connecting. One waiter at a time.
  StatusOr<bool> WaitForChange(int64_t after_seq,
                               std::chrono::milliseconds timeout) override;
  int schema_version() const override { return schema_version_; }
  // pg_database_size of the database; -1 if it cannot be asked.
  int64_t DatabaseSizeBytes() const override;

 private:
  explicit PgStore(PgStoreOptions options);
  // BEGIN `begin`, fn, COMMIT on one leased connection; ROLLBACK on failure.
  // `stale` tells that a pooled connection failed at BEGIN, before anything
  // was sent: the server went away since (a restart), and one more try on a
  // fresh connection is safe.
  Status RunOnce(const char* begin, const std::function<Status(Conn&)>& body,
                 bool& stale);

  const PgStoreOptions options_;
  mutable Pool pool_;
  std::mutex listen_mu_;
  std::unique_ptr<Conn> listen_;  // guarded by listen_mu_
  int schema_version_ = 0;
};

}  // namespace iom::store::pg

#endif  // IOM_SERVER_STORE_PG_STORE_H_
