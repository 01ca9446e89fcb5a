#include "server/store/sqlite_store.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <utility>

#include "server/store/migrations.h"
#include "server/store/sqlite_txn.h"

namespace iom::store {
namespace {

// The SqliteStore whose Write is running on this thread, to refuse re-entry
// that would otherwise deadlock on the writer mutex.
thread_local const SqliteStore* tls_writing = nullptr;

Status SyncPath(const std::string& path, int flags) {
  int fd = ::open(path.c_str(), flags | O_CLOEXEC);
  if (fd < 0) {
    return Status(StatusCode::kStorageFull,
                  "store: backup: open " + path + ": " + std::strerror(errno));
  }
  int rc = ::fsync(fd);
  int err = errno;
  ::close(fd);
  if (rc != 0) {
    return Status(StatusCode::kStorageFull,
                  "store: backup: fsync " + path + ": " + std::strerror(err));
  }
  return Status::Ok();
}

}  // namespace

// Exclusive use of one idle reader connection for the lease's lifetime.
class SqliteStore::ReaderLease {
 public:
  explicit ReaderLease(SqliteStore& store) : store_(store) {
    std::unique_lock lock(store_.pool_mu_);
    store_.pool_cv_.wait(lock, [&] { return !store_.idle_readers_.empty(); });
    db_ = store_.idle_readers_.back();
    store_.idle_readers_.pop_back();
  }
  ~ReaderLease() {
    {
      std::lock_guard lock(store_.pool_mu_);
      store_.idle_readers_.push_back(db_);
    }
    store_.pool_cv_.notify_one();
  }
  ReaderLease(const ReaderLease&) = delete;
  ReaderLease& operator=(const ReaderLease&) = delete;

  sqlite::Db& db() { return *db_; }

 private:
  SqliteStore& store_;
  sqlite::Db* db_;
};

StatusOr<std::unique_ptr<SqliteStore>> SqliteStore::Open(
    const SqliteStoreOptions& options) {
  if (options.path.empty()) {
    return InvalidArgument("store: no database path given");
  }
  if (options.clock == nullptr) return InvalidArgument("store: no clock given");
  std::unique_ptr<SqliteStore> store(new SqliteStore(options));
  IOM_RETURN_IF_ERROR(store->OpenConnections());
  return store;
}

SqliteStore::~SqliteStore() {
  // Readers close first so that the writer, closing last, checkpoints the
  // WAL into the database file and removes it.
  readers_.clear();
  writer_.reset();
}

Status SqliteStore::OpenConnections() {
  sqlite::DbOptions writer_options{
      .read_only = false,
      .synchronous_full = options_.synchronous_full,
      .busy_timeout_ms = options_.busy_timeout_ms,
  };
  IOM_ASSIGN_OR_RETURN(writer_,
                       sqlite::Db::Open(options_.path, writer_options));
  IOM_ASSIGN_OR_RETURN(schema_version_,
                       ApplyMigrations(*writer_, EmbeddedMigrations()));
  sqlite::DbOptions reader_options = writer_options;
  reader_options.read_only = true;
  const int readers = std::max(1, options_.reader_connections);
  for (int i = 0; i < readers; ++i) {
    IOM_ASSIGN_OR_RETURN(std::unique_ptr<sqlite::Db> reader,
                         sqlite::Db::Open(options_.path, reader_options));
    idle_readers_.push_back(reader.get());
    readers_.push_back(std::move(reader));
  }
  return Status::Ok();
}

Status SqliteStore::Write(const std::function<Status(WriteTxn&)>& fn) {
  if (tls_writing == this) {
    return Internal("store: Write called from inside a Write on this store");
  }
  std::lock_guard lock(write_mu_);
  const SqliteStore* outer = std::exchange(tls_writing, this);
  SqliteWriteTxn txn(*writer_, *options_.clock);
  Status status = sqlite::RunTransaction(*writer_, sqlite::TxnMode::kImmediate,
                                         [&] { return fn(txn); });
  tls_writing = outer;
  return status;
}

Status SqliteStore::Read(const std::function<Status(ReadTxn&)>& fn) {
  ReaderLease lease(*this);
  SqliteReadTxn txn(lease.db(), *options_.clock);
  return sqlite::RunTransaction(lease.db(), sqlite::TxnMode::kDeferred,
                                [&] { return fn(txn); });
}

Status SqliteStore::Backup(const std::string& dest_path) {
  if (dest_path.empty()) return InvalidArgument("store: backup: no path given");
  std::error_code ec;
  if (std::filesystem::exists(dest_path, ec) || ec) {
    return Conflict("store: backup: " + dest_path + " already exists");
  }
  {
    ReaderLease lease(*this);
    IOM_ASSIGN_OR_RETURN(sqlite::Statement st,
                         lease.db().Prepare("VACUUM INTO ?1", "backup"));
    st.BindText(1, dest_path);
    IOM_RETURN_IF_ERROR(st.Run());
  }
  // VACUUM INTO leaves the copy in the page cache; a backup is only a
  // backup once it is on disk, together with its directory entry.
  IOM_RETURN_IF_ERROR(SyncPath(dest_path, O_RDONLY));
  std::string dir = std::filesystem::path(dest_path).parent_path().string();
  return SyncPath(dir.empty() ? "." : dir, O_RDONLY | O_DIRECTORY);
}

Status SqliteStore::Checkpoint() {
  if (tls_writing == this) {
    return Internal("store: Checkpoint called from inside a Write");
  }
  std::lock_guard lock(write_mu_);
  IOM_ASSIGN_OR_RETURN(
      sqlite::Statement st,
      writer_->Prepare("PRAGMA wal_checkpoint(TRUNCATE)", "checkpoint"));
  IOM_ASSIGN_OR_RETURN(bool row, st.Step());
  if (row && st.Int(0) != 0) {
    return Unavailable("store: checkpoint: readers kept the WAL in use");
  }
  return Status::Ok();
}

StatusOr<std::string> SqliteStore::IntegrityCheck() {
  ReaderLease lease(*this);
  std::string problems;
  {
    IOM_ASSIGN_OR_RETURN(
        sqlite::Statement st,
        lease.db().Prepare("PRAGMA integrity_check", "integrity check"));
    for (;;) {
      IOM_ASSIGN_OR_RETURN(bool row, st.Step());
      if (!row) break;
      if (st.TextView(0) == "ok") continue;
      problems.append(st.TextView(0)).append("\n");
    }
  }
  IOM_ASSIGN_OR_RETURN(
      sqlite::Statement st,
      lease.db().Prepare("PRAGMA foreign_key_check", "foreign key check"));
  for (;;) {
    IOM_ASSIGN_OR_RETURN(bool row, st.Step());
    if (!row) break;
    problems.append("foreign key violation: ")
        .append(st.TextView(0))
        .append(" row ")
        .append(std::to_string(st.Int(1)))
        .append(" references missing ")
        .append(st.TextView(2))
        .append("\n");
  }
  if (problems.empty()) return std::string("ok");
  problems.pop_back();
  return problems;
}

int64_t SqliteStore::DatabaseSizeBytes() const {
  int64_t total = 0;
  for (const std::string& file : {options_.path, options_.path + "-wal"}) {
    std::error_code ec;
    auto size = std::filesystem::file_size(file, ec);
    if (!ec) total += static_cast<int64_t>(size);
  }
  return total;
}

}  // namespace iom::store
