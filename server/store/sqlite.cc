#include "server/store/sqlite.h"

#include <sqlite3.h>

#include <chrono>
#include <exception>
#include <string>
#include <thread>
#include <utility>

namespace iom::store::sqlite {
namespace {

StatusCode CodeFor(int rc) {
  switch (rc & 0xff) {
    case SQLITE_FULL:
    case SQLITE_IOERR:
      return StatusCode::kStorageFull;
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
      return StatusCode::kUnavailable;
    case SQLITE_CORRUPT:
    case SQLITE_NOTADB:
      return StatusCode::kDataLoss;
    case SQLITE_CONSTRAINT:
      return StatusCode::kConflict;
    case SQLITE_CANTOPEN:
    case SQLITE_READONLY:
    case SQLITE_PERM:
    case SQLITE_AUTH:
      return StatusCode::kFailedPrecondition;
    default:
      return StatusCode::kInternal;
  }
}

}  // namespace

Status MapError(int rc, std::string_view op, sqlite3* db) {
  // sqlite3_errmsg describes the connection's most recent error, which is
  // only `rc` if nothing ran since; otherwise fall back to the generic text.
  const char* detail = (db != nullptr && sqlite3_extended_errcode(db) == rc)
                           ? sqlite3_errmsg(db)
                           : sqlite3_errstr(rc);
  std::string message = "store: ";
  message.append(op);
  message.append(": ");
  message.append(detail);
  message.append(" [sqlite ");
  message.append(std::to_string(rc));
  message.append("]");
  return Status(CodeFor(rc), std::move(message));
}

// ---------------------------------------------------------------- Statement

Statement::Statement(Db* db, sqlite3_stmt* stmt, bool* in_use,
                     std::string_view op)
    : db_(db), stmt_(stmt), in_use_(in_use), op_(op) {}

Statement::Statement(Statement&& other) noexcept
    : db_(other.db_),
      stmt_(std::exchange(other.stmt_, nullptr)),
      in_use_(std::exchange(other.in_use_, nullptr)),
      op_(other.op_),
      bind_rc_(other.bind_rc_) {}

Statement::~Statement() {
  if (stmt_ == nullptr) return;
  if (in_use_ == nullptr) {
    sqlite3_finalize(stmt_);
    return;
  }
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
  *in_use_ = false;
}

void Statement::Latch(int rc) {
  if (rc != SQLITE_OK && bind_rc_ == 0) bind_rc_ = rc;
}

void Statement::BindInt(int index, int64_t value) {
  Latch(sqlite3_bind_int64(stmt_, index, value));
}

void Statement::BindDouble(int index, double value) {
  Latch(sqlite3_bind_double(stmt_, index, value));
}

void Statement::BindText(int index, std::string_view value) {
  Latch(sqlite3_bind_text64(stmt_, index, value.data(), value.size(),
                            SQLITE_TRANSIENT, SQLITE_UTF8));
}

void Statement::BindBlob(int index, std::string_view bytes) {
  // A null data pointer would bind NULL rather than an empty blob.
  if (bytes.empty()) {
    Latch(sqlite3_bind_zeroblob(stmt_, index, 0));
    return;
  }
  Latch(sqlite3_bind_blob64(stmt_, index, bytes.data(), bytes.size(),
                            SQLITE_TRANSIENT));
}

void Statement::BindNull(int index) { Latch(sqlite3_bind_null(stmt_, index)); }

void Statement::BindOptInt(int index, const std::optional<int64_t>& value) {
  if (value) {
    BindInt(index, *value);
  } else {
    BindNull(index);
  }
}

void Statement::BindOptText(int index,
                            const std::optional<std::string>& value) {
  if (value) {
    BindText(index, *value);
  } else {
    BindNull(index);
  }
}

StatusOr<bool> Statement::Step() {
  if (bind_rc_ != 0) return MapError(bind_rc_, op_, nullptr);
  int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  return MapError(rc, op_, sqlite3_db_handle(stmt_));
}

Status Statement::Run() {
  for (;;) {
    IOM_ASSIGN_OR_RETURN(bool row, Step());
    if (!row) return Status::Ok();
  }
}

void Statement::Reset() { sqlite3_reset(stmt_); }

bool Statement::IsNull(int col) const {
  return sqlite3_column_type(stmt_, col) == SQLITE_NULL;
}

int64_t Statement::Int(int col) const {
  return sqlite3_column_int64(stmt_, col);
}

double Statement::Double(int col) const {
  return sqlite3_column_double(stmt_, col);
}

std::string_view Statement::TextView(int col) const {
  const unsigned char* text = sqlite3_column_text(stmt_, col);
  if (text == nullptr) return {};
  return {reinterpret_cast<const char*>(text),
          static_cast<size_t>(sqlite3_column_bytes(stmt_, col))};
}

std::string_view Statement::BlobView(int col) const {
  const void* blob = sqlite3_column_blob(stmt_, col);
  if (blob == nullptr) return {};
  return {static_cast<const char*>(blob),
          static_cast<size_t>(sqlite3_column_bytes(stmt_, col))};
}

std::optional<int64_t> Statement::OptInt(int col) const {
  if (IsNull(col)) return std::nullopt;
  return Int(col);
}

std::optional<std::string> Statement::OptText(int col) const {
  if (IsNull(col)) return std::nullopt;
  return Text(col);
}

// ----------------------------------------------------------------------- Db

Db::Db(sqlite3* db, std::string path, const DbOptions& options)
    : db_(db), path_(std::move(path)), options_(options) {}

Db::~Db() {
  for (auto& [sql, cached] : cache_) sqlite3_finalize(cached.stmt);
  sqlite3_close_v2(db_);
}

StatusOr<std::unique_ptr<Db>> Db::Open(const std::string& path,
                                       const DbOptions& options) {
  int flags = SQLITE_OPEN_NOMUTEX |
              (options.read_only ? SQLITE_OPEN_READONLY
                                 : SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  sqlite3* handle = nullptr;
  int rc = sqlite3_open_v2(path.c_str(), &handle, flags, nullptr);
  if (rc != SQLITE_OK) {
    Status status = MapError(rc, "open " + path, handle);
    sqlite3_close_v2(handle);
    return status;
  }
  std::unique_ptr<Db> db(new Db(handle, path, options));
  IOM_RETURN_IF_ERROR(db->Configure());
  return db;
}

Status Db::Configure() {
  sqlite3_extended_result_codes(db_, 1);
  int rc = sqlite3_busy_timeout(db_, options_.busy_timeout_ms);
  if (rc != SQLITE_OK) return MapError(rc, "set busy timeout", db_);
  IOM_RETURN_IF_ERROR(Exec("PRAGMA foreign_keys = ON", "enable foreign keys"));
  IOM_ASSIGN_OR_RETURN(int64_t fk, PragmaInt("foreign_keys"));
  if (fk != 1) return Internal("store: SQLite lacks foreign key support");
  if (options_.read_only) return Status::Ok();
  IOM_RETURN_IF_ERROR(Exec(options_.synchronous_full
                               ? "PRAGMA synchronous = FULL"
                               : "PRAGMA synchronous = NORMAL",
                           "set synchronous"));
  // Bounds the WAL file left behind after checkpoints of large encounters.
  return Exec("PRAGMA journal_size_limit = 67108864", "set journal size");
}

StatusOr<Statement> Db::Prepare(std::string_view sql, std::string_view op) {
  auto it = cache_.find(sql);
  if (it != cache_.end() && !it->second.in_use) {
    it->second.in_use = true;
    return Statement(this, it->second.stmt, &it->second.in_use, op);
  }
  const bool inserted = it == cache_.end();
  if (inserted) it = cache_.try_emplace(std::string(sql)).first;
  CachedStatement& slot = it->second;
  sqlite3_stmt* stmt = nullptr;
  int rc = sqlite3_prepare_v3(db_, sql.data(), static_cast<int>(sql.size()),
                              inserted ? SQLITE_PREPARE_PERSISTENT : 0, &stmt,
                              nullptr);
  if (rc != SQLITE_OK || stmt == nullptr) {
    Status status = rc != SQLITE_OK
                        ? MapError(rc, op, db_)
                        : Internal("store: " + std::string(op) + ": empty SQL");
    sqlite3_finalize(stmt);
    if (inserted) cache_.erase(it);
    return status;
  }
  if (!inserted) return Statement(this, stmt, nullptr, op);
  slot.stmt = stmt;
  slot.in_use = true;
  return Statement(this, stmt, &slot.in_use, op);
}

Status Db::Exec(const char* sql, std::string_view op) {
  int rc = sqlite3_exec(db_, sql, nullptr, nullptr, nullptr);
  if (rc != SQLITE_OK) return MapError(rc, op, db_);
  return Status::Ok();
}

Status Db::SetWalMode() {
  IOM_ASSIGN_OR_RETURN(Statement st,
                       Prepare("PRAGMA journal_mode = WAL", "set WAL mode"));
  IOM_ASSIGN_OR_RETURN(bool row, st.Step());
  std::string mode = row ? st.Text(0) : "";
  if (mode != "wal") {
    return FailedPrecondition(
        "store: set WAL mode: SQLite kept journal mode '" + mode + "' for " +
        path_);
  }
  return Status::Ok();
}

StatusOr<int64_t> Db::PragmaInt(std::string_view pragma) {
  std::string sql = "PRAGMA " + std::string(pragma);
  IOM_ASSIGN_OR_RETURN(Statement st, Prepare(sql, "read pragma"));
  IOM_ASSIGN_OR_RETURN(bool row, st.Step());
  if (!row) return Internal("store: PRAGMA " + std::string(pragma) + " empty");
  return st.Int(0);
}

Status Db::Begin(TxnMode mode) {
  if (InTransaction()) {
    return Internal("store: begin transaction: one is already open on " +
                    path_);
  }
  const char* sql = mode == TxnMode::kImmediate ? "BEGIN IMMEDIATE" : "BEGIN";
  // The busy handler normally absorbs lock waits, but SQLite returns BUSY
  // without calling it in some cases (e.g. while another connection runs WAL
  // recovery), so BEGIN is retried until the same deadline.
  auto deadline = std::chrono::steady_clock::now() +
                  std::chrono::milliseconds(options_.busy_timeout_ms);
  for (;;) {
    Status status;
    {
      IOM_ASSIGN_OR_RETURN(Statement st, Prepare(sql, "begin transaction"));
      status = st.Run();
    }
    if (status.ok() || status.code() != StatusCode::kUnavailable ||
        std::chrono::steady_clock::now() >= deadline) {
      return status;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

Status Db::Commit() {
  IOM_ASSIGN_OR_RETURN(Statement st, Prepare("COMMIT", "commit"));
  return st.Run();
}

void Db::Rollback() {
  if (!InTransaction()) return;
  // The caller is already reporting the error that led here; should the
  // ROLLBACK itself fail, the next Begin reports the still-open transaction.
  sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
}

bool Db::InTransaction() const { return sqlite3_get_autocommit(db_) == 0; }

int64_t Db::LastInsertRowId() const { return sqlite3_last_insert_rowid(db_); }

int64_t Db::Changes() const { return sqlite3_changes64(db_); }

// ---------------------------------------------------------------- helpers

Status RunTransaction(Db& db, TxnMode mode, const std::function<Status()>& fn) {
  IOM_RETURN_IF_ERROR(db.Begin(mode));
  Status status;
  try {
    status = fn();
  } catch (const std::exception& e) {
    status =
        Internal(std::string("store: exception in transaction: ") + e.what());
  } catch (...) {
    status = Internal("store: unknown exception in transaction");
  }
  if (status.ok()) status = db.Commit();
  if (!status.ok()) db.Rollback();
  return status;
}

}  // namespace iom::store::sqlite
