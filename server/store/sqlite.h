// The SQLite adapter: RAII connections, cached prepared statements,
// transactions, and the one mapping of SQLite result codes to Status.
//
// This header and sqlite.cc are the only places in IOM that know SQLite's
// C API; everything above speaks Status and plain C++ types.
//
// Error mapping (MapError, used for every failing call):
//   SQLITE_FULL, SQLITE_IOERR*            -> kStorageFull (retryable)
//   SQLITE_BUSY*, SQLITE_LOCKED*          -> kUnavailable (after busy_timeout)
//   SQLITE_CORRUPT*, SQLITE_NOTADB        -> kDataLoss
//   SQLITE_CONSTRAINT* (UNIQUE, FK, ...)  -> kConflict
//   SQLITE_CANTOPEN*, SQLITE_READONLY*, SQLITE_PERM, SQLITE_AUTH
//                                          -> kFailedPrecondition (a path or
//                                             permission the operator must fix)
//   anything else                          -> kInternal
// Messages read "store: <operation>: <sqlite message> [sqlite <code>]".
//
// Ownership: a Db owns its sqlite3 handle and every statement it prepared;
// a Statement is a short-lived handle borrowed from its Db and must be
// destroyed before the Db.
//
// Thread-safety: a Db and its Statements may be used by one thread at a
// time (connections are opened SQLITE_OPEN_NOMUTEX); callers serialise.
#ifndef IOM_SERVER_STORE_SQLITE_H_
#define IOM_SERVER_STORE_SQLITE_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>

#include "proto/status.h"

struct sqlite3;
struct sqlite3_stmt;

namespace iom::store::sqlite {

// Maps a SQLite result code to a Status naming `op`. `db` (may be null)
// supplies the detailed message when it still describes `rc`.
Status MapError(int rc, std::string_view op, sqlite3* db);

struct DbOptions {
  bool read_only = false;
  // FULL syncs the WAL on every commit (durable against power loss);
  // NORMAL only at checkpoints (durable against process crashes).
  bool synchronous_full = true;
  int busy_timeout_ms = 5000;
};

enum class TxnMode { kDeferred, kImmediate };

class Db;

// A prepared statement borrowed from a Db's cache. Binding errors are
// latched and reported by the next Step(). Destroying the handle resets the
// statement and clears its bindings so the cache can hand it out again.
class Statement {
 public:
  Statement(Statement&& other) noexcept;
  Statement& operator=(Statement&&) = delete;
  Statement(const Statement&) = delete;
  ~Statement();

  // Parameters are 1-based, as in the SQL text (?1, ?2, ...).
  void BindInt(int index, int64_t value);
  void BindDouble(int index, double value);
  void BindText(int index, std::string_view value);
  void BindBlob(int index, std::string_view bytes);
  void BindNull(int index);
  void BindOptInt(int index, const std::optional<int64_t>& value);
  void BindOptText(int index, const std::optional<std::string>& value);

  // True when a row is available, false when the statement is done.
  StatusOr<bool> Step();
  // Steps to completion, ignoring any rows (INSERT, UPDATE, PRAGMA x = y).
  Status Run();
  // Makes the statement ready to run again, keeping its bindings.
  void Reset();

  // Columns are 0-based. Views stay valid until the next Step or reset.
  bool IsNull(int col) const;
  int64_t Int(int col) const;
  double Double(int col) const;
  std::string_view TextView(int col) const;
  std::string_view BlobView(int col) const;
  std::string Text(int col) const { return std::string(TextView(col)); }
  std::string Blob(int col) const { return std::string(BlobView(col)); }
  std::optional<int64_t> OptInt(int col) const;
  std::optional<std::string> OptText(int col) const;

 private:
  friend class Db;
  // `in_use` is the cache slot's busy flag, or null for an uncached
  // statement the handle finalizes itself.
  Statement(Db* db, sqlite3_stmt* stmt, bool* in_use, std::string_view op);
  void Latch(int rc);

  Db* db_;
  sqlite3_stmt* stmt_;
  bool* in_use_;
  std::string_view op_;  // a string literal naming the operation
  int bind_rc_ = 0;      // first failing bind's result code, 0 if none
};

class Db {
 public:
  // Opens (creating unless read_only) the database file at `path` and
  // applies the per-connection settings: extended result codes,
  // busy_timeout, foreign_keys=ON, synchronous. Journal mode is a property
  // of the file and is set by SetWalMode.
  static StatusOr<std::unique_ptr<Db>> Open(const std::string& path,
                                            const DbOptions& options);
  ~Db();
  Db(const Db&) = delete;
  Db& operator=(const Db&) = delete;

  // Returns a handle to the cached statement for `sql`, preparing it on
  // first use. If that statement is already borrowed (a nested query with
  // the same text), a private uncached copy is returned instead. `op` must
  // be a string literal; it names the operation in error messages.
  StatusOr<Statement> Prepare(std::string_view sql, std::string_view op);

  // Runs one or more SQL statements with no parameters (migrations).
  Status Exec(const char* sql, std::string_view op);

  // Switches the file to WAL; fails unless SQLite reports "wal".
  Status SetWalMode();
  StatusOr<int64_t> PragmaInt(std::string_view pragma);

  // Starts a transaction. kImmediate takes the write lock at once; on
  // SQLITE_BUSY it retries until busy_timeout has passed.
  Status Begin(TxnMode mode);
  Status Commit();
  // Rolls back if a transaction is open; safe to call when none is.
  void Rollback();
  bool InTransaction() const;

  int64_t LastInsertRowId() const;
  int64_t Changes() const;
  const std::string& path() const { return path_; }

 private:
  struct CachedStatement {
    sqlite3_stmt* stmt = nullptr;
    bool in_use = false;
  };
  // Lets the cache be searched by string_view, without building a key
  // string on every query.
  struct SqlHash {
    using is_transparent = void;
    size_t operator()(std::string_view sql) const {
      return std::hash<std::string_view>()(sql);
    }
  };

  Db(sqlite3* db, std::string path, const DbOptions& options);
  Status Configure();

  sqlite3* db_;
  std::string path_;
  DbOptions options_;
  std::unordered_map<std::string, CachedStatement, SqlHash, std::equal_to<>>
      cache_;
};

// Runs `fn` inside a transaction on `db`: COMMIT when it returns OK,
// ROLLBACK when it fails or throws, and when COMMIT itself fails. An
// exception escaping `fn` becomes kInternal.
Status RunTransaction(Db& db, TxnMode mode, const std::function<Status()>& fn);

}  // namespace iom::store::sqlite

#endif  // IOM_SERVER_STORE_SQLITE_H_
