#include "server/store/pg/store.h"

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <exception>
#include <random>
#include <thread>
#include <utility>

#include "server/store/pg/migrations.h"

namespace iom::store::pg {
namespace {

// The PgStore whose Write runs on this thread (re-entry would wait on the
// pool for a connection this thread holds).
thread_local const PgStore* tls_writing = nullptr;

std::string HostName() {
  char name[256] = {};
  if (::gethostname(name, sizeof name - 1) != 0 || name[0] == '\0') {
    return "iomd";
  }
  return name;
}

// A random pause growing with the attempt (at most ~64 ms), so replicas
// that collided do not collide again in lockstep.
void Backoff(int attempt) {
  thread_local std::minstd_rand rng(std::random_device{}());
  const int cap = 1 << std::min(attempt + 1, 6);
  std::uniform_int_distribution<int> ms(1, cap);
  std::this_thread::sleep_for(std::chrono::milliseconds(ms(rng)));
}

}  // namespace

PgStore::PgStore(PgStoreOptions options)
    : options_(std::move(options)),
      pool_({.conn = options_.conn,
             .size = options_.pool_size,
             .wait_ms = options_.pool_wait_ms}) {}

StatusOr<std::unique_ptr<PgStore>> PgStore::Open(PgStoreOptions options) {
  if (options.clock == nullptr) return InvalidArgument("store: no clock given");
  if (options.lease.replica_id.empty()) options.lease.replica_id = HostName();
  std::unique_ptr<PgStore> store(new PgStore(std::move(options)));
  IOM_ASSIGN_OR_RETURN(Pool::Lease lease, store->pool_.Acquire());
  IOM_ASSIGN_OR_RETURN(store->schema_version_,
                       ApplyPgMigrations(lease.conn(), PgMigrations()));
  return store;
}

Status PgStore::RunOnce(const char* begin,
                        const std::function<Status(Conn&)>& body, bool& stale) {
  stale = false;
  StatusOr<Pool::Lease> leased = pool_.Acquire();
  if (!leased.ok()) {
    // Refused credentials (a rotated password) are the database's problem,
    // not the client's: retry later, not 401.
    if (leased.status().code() == StatusCode::kUnauthenticated) {
      return Unavailable(leased.status().message());
    }
    return leased.status();
  }
  Pool::Lease lease = std::move(*leased);
  Conn& conn = lease.conn();
  Status started = conn.Run(begin, "begin");
  if (!started.ok()) {
    stale = !conn.healthy();
    if (stale) pool_.DropIdle();
    return started;
  }
  Status status;
  try {
    status = body(conn);
  } catch (const std::exception& e) {
    status =
        Internal(std::string("store: exception in transaction: ") + e.what());
  }
  if (status.ok() && conn.in_failed_transaction()) {
    // The callback went on after a failed statement; COMMIT would silently
    // roll back, so it must not be reported as committed.
    status = Internal(
        "store: postgresql: the callback ignored a failed "
        "statement; transaction rolled back");
  }
  if (status.ok()) status = conn.Run("COMMIT", "commit");
  if (!status.ok() && conn.healthy() && conn.in_transaction()) {
    (void)conn.Run("ROLLBACK", "rollback");
  }
  return status;
}

Status PgStore::Write(const std::function<Status(WriteTxn&)>& fn) {
  if (tls_writing == this) {
    return Internal("store: Write called from inside a Write on this store");
  }
  const PgStore* outer = std::exchange(tls_writing, this);
  Status status;
  const int attempts = std::max(1, options_.max_write_attempts);
  for (int attempt = 0; attempt < attempts; ++attempt) {
    bool stale = false;
    status = RunOnce(
        "BEGIN ISOLATION LEVEL SERIALIZABLE",
        [&](Conn& conn) {
          PgWriteTxn txn(conn, *options_.clock, options_.lease);
          return fn(txn);
        },
        stale);
    if (status.ok()) break;
    if (stale && attempt == 0) continue;
    if (!IsRetryableTxn(status)) break;
    Backoff(attempt);
  }
  tls_writing = outer;
  return status;
}

Status PgStore::Read(const std::function<Status(ReadTxn&)>& fn) {
  Status status;
  for (int attempt = 0; attempt < 2; ++attempt) {
    bool stale = false;
    status = RunOnce(
        "BEGIN ISOLATION LEVEL REPEATABLE READ READ ONLY",
        [&](Conn& conn) {
          PgReadTxn txn(conn, *options_.clock);
          return fn(txn);
        },
        stale);
    if (!stale) break;
  }
  return status;
}

Status PgStore::Backup(const std::string& dest_path) {
  (void)dest_path;
  return FailedPrecondition(
      "store: the PostgreSQL backend is backed up with pg_dump or "
      "pg_basebackup (docs/operations.md#postgresql-backend), not iomctl "
      "backup");
}

Status PgStore::Checkpoint() { return Status::Ok(); }

StatusOr<std::string> PgStore::IntegrityCheck() {
  std::string problems;
  IOM_RETURN_IF_ERROR(Read([&](ReadTxn& txn) -> Status {
    problems.clear();
    StatusOr<int64_t> seq = txn.KeyViewChangeSeq();
    if (!seq.ok()) problems += seq.status().message() + "\n";
    return Status::Ok();
  }));
  IOM_ASSIGN_OR_RETURN(Pool::Lease lease, pool_.Acquire());
  IOM_ASSIGN_OR_RETURN(int version, PgSchemaVersion(lease.conn()));
  if (version != schema_version_) {
    problems += "schema version " + std::to_string(version) +
                " differs from the one opened (" +
                std::to_string(schema_version_) + ")\n";
  }
  if (problems.empty()) return std::string("ok");
  problems.pop_back();
  return problems;
}

int64_t PgStore::DatabaseSizeBytes() const {
  StatusOr<Pool::Lease> lease = pool_.Acquire();
  if (!lease.ok()) return -1;
  StatusOr<Result> r = lease->conn().Exec(
      "SELECT pg_database_size(current_database())", {}, "database size");
  return r.ok() ? r->Int(0, 0) : -1;
}

StatusOr<bool> PgStore::WaitForChange(int64_t after_seq,
                                      std::chrono::milliseconds timeout) {
  std::lock_guard lock(listen_mu_);
  if (listen_ == nullptr || !listen_->healthy()) {
    listen_.reset();
    ConnOptions conn = options_.conn;
    conn.application_name = "iomd-listen:" + options_.lease.replica_id;
    conn.statement_timeout_ms = 0;  // it idles in LISTEN by design
    StatusOr<std::unique_ptr<Conn>> opened = Conn::Open(conn);
    Status listening = opened.ok()
                           ? (*opened)->Run("LISTEN iom_changes", "listen")
                           : opened.status();
    if (!listening.ok()) {
      std::this_thread::sleep_for(timeout);  // no busy loop while it is down
      return listening;
    }
    listen_ = std::move(opened).value();
    return true;  // changes may have gone by unheard: catch up
  }
  StatusOr<std::vector<std::string>> got =
      listen_->WaitForNotifications(static_cast<int>(timeout.count()));
  if (!got.ok()) {
    listen_.reset();
    return got.status();
  }
  for (const std::string& payload : *got) {
    char* end = nullptr;
    const long long seq = std::strtoll(payload.c_str(), &end, 10);
    if (end == payload.c_str() || seq > after_seq) return true;
  }
  return false;
}

}  // namespace iom::store::pg
