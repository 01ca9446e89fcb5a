// The libpq adapter of the PostgreSQL store: one connection (Conn), the
// result of one statement (Result), and the mapping of libpq failures and
// SQLSTATEs to iom::Status. Nothing outside server/store/pg sees libpq.
//
// Statements are always sent with PQexecParams, parameters out of line
// (never spliced into SQL text); a Param is NULL, text, or binary (BYTEA).
// Results always come back in binary format, so descriptors and images
// arrive as raw bytes without hex decoding; Result decodes int2/4/8, float8,
// bool, text and bytea columns (anything else is the caller's bug: cast it
// in SQL, e.g. sum(...)::bigint). Failure mapping:
//   connection lost / admin shutdown / cannot connect (08xxx, 57P01..03,
//     CONNECTION_BAD)                     -> kUnavailable (HTTP 503 +
//     Retry-After)
//   40001 serialization_failure, 40P01 deadlock -> kUnavailable, and
//     IsRetryableTxn() true: Store::Write re-runs the transaction
//   23505 unique_violation                -> kConflict
//   57014 query_canceled (statement_timeout) -> kDeadlineExceeded
//   53xxx insufficient resources          -> kResourceExhausted
//   anything else                         -> kInternal (a bug: bad SQL)
//
// Ownership: Conn owns its PGconn, Result its PGresult. Thread-safety: a
// Conn is used by one thread at a time (the pool hands it out); Results are
// immutable values.
#ifndef IOM_SERVER_STORE_PG_CONN_H_
#define IOM_SERVER_STORE_PG_CONN_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "proto/status.h"

struct pg_conn;
struct pg_result;

namespace iom::store::pg {

// How to reach the server. `url` is a libpq URI (postgresql://...); its
// password, if any, is used but never logged.
struct ConnOptions {
  std::string url = "";
  // A file whose first line is the password (IOM_DATABASE_PASSWORD_FILE);
  // "" for none (libpq then uses the URL, PGPASSWORD or PGPASSFILE).
  std::string password_file = "";
  int connect_timeout_s = 5;
  // Per statement, server side; 0 for none.
  int statement_timeout_ms = 10000;
  std::string application_name = "iomd";
};

// One statement parameter.
struct Param {
  enum class Kind { kNull, kText, kBinary };
  Kind kind = Kind::kNull;
  std::string value;

  static Param Null() { return {}; }
  static Param Text(std::string_view v) {
    return {Kind::kText, std::string(v)};
  }
  static Param Int(int64_t v) { return {Kind::kText, std::to_string(v)}; }
  static Param Bool(bool v) { return {Kind::kText, v ? "true" : "false"}; }
  static Param Double(double v);
  static Param Bytes(std::string_view v) {
    return {Kind::kBinary, std::string(v)};
  }
  static Param OptText(const std::optional<std::string>& v) {
    return v ? Text(*v) : Null();
  }
  static Param OptInt(std::optional<int64_t> v) { return v ? Int(*v) : Null(); }
};

class Result {
 public:
  Result() = default;
  explicit Result(pg_result* res);
  int rows() const;
  int64_t affected() const;  // rows changed by INSERT/UPDATE/DELETE
  bool IsNull(int row, int col) const;
  std::string Text(int row, int col) const;
  std::string_view TextView(int row, int col) const;
  // The raw bytes of a bytea (or text) column.
  std::string_view BytesView(int row, int col) const {
    return TextView(row, col);
  }
  int64_t Int(int row, int col) const;
  double Double(int row, int col) const;
  bool Bool(int row, int col) const;
  std::optional<std::string> OptText(int row, int col) const;
  std::optional<int64_t> OptInt(int row, int col) const;

 private:
  std::shared_ptr<pg_result> res_;
};

// True for the statuses Store::Write retries the whole transaction on.
bool IsRetryableTxn(const Status& status);

class Conn {
 public:
  // kUnavailable if the server cannot be reached; kUnauthenticated if it
  // refuses the credentials; kInvalidArgument for a malformed URL.
  static StatusOr<std::unique_ptr<Conn>> Open(const ConnOptions& options);
  ~Conn();
  Conn(const Conn&) = delete;
  Conn& operator=(const Conn&) = delete;

  // Runs one statement with `params` ($1, $2, ...). `what` names it in
  // errors.
  StatusOr<Result> Exec(std::string_view sql, const std::vector<Param>& params,
                        std::string_view what);
  // Runs a script of several statements without parameters (migrations,
  // BEGIN/COMMIT).
  Status Run(std::string_view sql, std::string_view what);
  // False once the connection is broken; the pool then replaces it.
  bool healthy() const;
  // True inside a transaction a failed statement aborted: COMMIT would
  // only roll it back.
  bool in_failed_transaction() const;
  // True between BEGIN and COMMIT/ROLLBACK (also when failed).
  bool in_transaction() const;
  // On a connection that ran LISTEN: waits up to `timeout_ms` for
  // notifications and returns the payloads that arrived (empty at the
  // timeout). kUnavailable once the connection is lost.
  StatusOr<std::vector<std::string>> WaitForNotifications(int timeout_ms);
  // The server's process id, for tests that terminate a session.
  int backend_pid() const;

 private:
  explicit Conn(pg_conn* conn) : conn_(conn) {}
  pg_conn* conn_;
};

// Reads the password file (its first line); kFailedPrecondition if it
// cannot be read.
StatusOr<std::string> ReadPasswordFile(const std::string& path);

}  // namespace iom::store::pg

#endif  // IOM_SERVER_STORE_PG_CONN_H_
