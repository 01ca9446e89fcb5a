#include "server/store/pg/conn.h"

#include <libpq-fe.h>
#include <poll.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <utility>

namespace iom::store::pg {
namespace {

// Type oids of pg_type.h (server headers are not in libpq-dev).
constexpr Oid kBoolOid = 16;
constexpr Oid kByteaOid = 17;
constexpr Oid kInt8Oid = 20;
constexpr Oid kInt2Oid = 21;
constexpr Oid kInt4Oid = 23;
constexpr Oid kFloat8Oid = 701;

uint64_t BigEndian(const char* p, int n) {
  uint64_t v = 0;
  for (int i = 0; i < n; ++i) v = (v << 8) | static_cast<unsigned char>(p[i]);
  return v;
}

// The server's message without the "ERROR:  " prefix and trailing newline.
std::string Message(const char* text) {
  std::string m = text ? text : "";
  while (!m.empty() && (m.back() == '\n' || m.back() == ' ')) m.pop_back();
  return m;
}

StatusCode CodeForSqlState(std::string_view state) {
  if (state.starts_with("08")) return StatusCode::kUnavailable;
  if (state == "57P01" || state == "57P02" || state == "57P03") {
    return StatusCode::kUnavailable;  // admin/crash shutdown, cannot connect
  }
  if (state == "40001" || state == "40P01") return StatusCode::kUnavailable;
  if (state == "23505") return StatusCode::kConflict;
  if (state == "57014") return StatusCode::kDeadlineExceeded;
  if (state.starts_with("53")) return StatusCode::kResourceExhausted;
  if (state == "28P01" || state == "28000") return StatusCode::kUnauthenticated;
  if (state == "25006") return StatusCode::kFailedPrecondition;  // read only
  return StatusCode::kInternal;
}

// The marker IsRetryableTxn looks for; part of the message so that it
// survives WithContext.
constexpr std::string_view kRetryMarker = "[sqlstate 40001]";
constexpr std::string_view kDeadlockMarker = "[sqlstate 40P01]";

Status StatusFromFailure(PGconn* conn, PGresult* res, std::string_view what) {
  const char* state = res ? PQresultErrorField(res, PG_DIAG_SQLSTATE) : nullptr;
  std::string message =
      Message(res ? PQresultErrorMessage(res) : PQerrorMessage(conn));
  if (message.empty()) message = Message(PQerrorMessage(conn));
  if (state == nullptr || PQstatus(conn) == CONNECTION_BAD) {
    // No SQLSTATE: the connection itself failed (server gone, socket
    // closed); retrying later on a fresh connection may succeed.
    return Unavailable("store: postgresql: " + std::string(what) +
                       ": connection failed: " + message);
  }
  return Status(CodeForSqlState(state),
                "store: postgresql: " + std::string(what) + ": " + message +
                    " [sqlstate " + state + "]");
}

// The connection keywords `url` sets; kInvalidArgument if libpq cannot
// parse it (the message names no password: libpq's never does).
StatusOr<std::vector<std::string>> UrlKeywords(const std::string& url) {
  char* error = nullptr;
  PQconninfoOption* parsed = PQconninfoParse(url.c_str(), &error);
  if (parsed == nullptr) {
    std::string message = Message(error);
    PQfreemem(error);
    return InvalidArgument("database-url: " +
                           (message.empty() ? "cannot be parsed" : message));
  }
  std::vector<std::string> keys;
  for (PQconninfoOption* o = parsed; o->keyword != nullptr; ++o) {
    if (o->val != nullptr) keys.emplace_back(o->keyword);
  }
  PQconninfoFree(parsed);
  return keys;
}

}  // namespace

Param Param::Double(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return {Kind::kText, buf};
}

bool IsRetryableTxn(const Status& status) {
  return status.code() == StatusCode::kUnavailable &&
         (status.message().find(kRetryMarker) != std::string::npos ||
          status.message().find(kDeadlockMarker) != std::string::npos);
}

Result::Result(pg_result* res) : res_(res, PQclear) {}

int Result::rows() const { return res_ ? PQntuples(res_.get()) : 0; }

int64_t Result::affected() const {
  if (!res_) return 0;
  const char* n = PQcmdTuples(res_.get());
  return (n && *n) ? std::strtoll(n, nullptr, 10) : 0;
}

bool Result::IsNull(int row, int col) const {
  return PQgetisnull(res_.get(), row, col) != 0;
}

std::string_view Result::TextView(int row, int col) const {
  if (IsNull(row, col)) return {};
  return {PQgetvalue(res_.get(), row, col),
          static_cast<size_t>(PQgetlength(res_.get(), row, col))};
}

std::string Result::Text(int row, int col) const {
  return std::string(TextView(row, col));
}

int64_t Result::Int(int row, int col) const {
  if (IsNull(row, col)) return 0;
  const char* p = PQgetvalue(res_.get(), row, col);
  switch (PQftype(res_.get(), col)) {
    case kInt8Oid:
      return static_cast<int64_t>(BigEndian(p, 8));
    case kInt4Oid:
      return static_cast<int32_t>(BigEndian(p, 4));
    case kInt2Oid:
      return static_cast<int16_t>(BigEndian(p, 2));
    case kBoolOid:
      return p[0] != 0;
    default:
      return 0;  // a column of another type: cast it in the query
  }
}

double Result::Double(int row, int col) const {
  if (IsNull(row, col) || PQftype(res_.get(), col) != kFloat8Oid) return 0;
  uint64_t bits = BigEndian(PQgetvalue(res_.get(), row, col), 8);
  double v;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

bool Result::Bool(int row, int col) const { return Int(row, col) != 0; }

std::optional<std::string> Result::OptText(int row, int col) const {
  if (IsNull(row, col)) return std::nullopt;
  return Text(row, col);
}

std::optional<int64_t> Result::OptInt(int row, int col) const {
  if (IsNull(row, col)) return std::nullopt;
  return Int(row, col);
}

StatusOr<std::string> ReadPasswordFile(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  if (!in || !std::getline(in, line)) {
    return FailedPrecondition("store: postgresql: cannot read password file " +
                              path);
  }
  if (!line.empty() && line.back() == '\r') line.pop_back();
  return line;
}

StatusOr<std::unique_ptr<Conn>> Conn::Open(const ConnOptions& options) {
  std::string password;
  if (!options.password_file.empty()) {
    IOM_ASSIGN_OR_RETURN(password, ReadPasswordFile(options.password_file));
  }
  const std::string timeout = std::to_string(options.connect_timeout_s);
  const std::string server_options =
      "-c statement_timeout=" + std::to_string(options.statement_timeout_ms);
  // dbname carries the URL (expand_dbname); the keywords after it would
  // override the URL's own settings, so they are given only where the URL
  // is silent.
  IOM_ASSIGN_OR_RETURN(std::vector<std::string> in_url,
                       UrlKeywords(options.url));
  auto given = [&](std::string_view key) {
    return std::find(in_url.begin(), in_url.end(), key) != in_url.end();
  };
  std::vector<const char*> keys = {"dbname"};
  std::vector<const char*> values = {options.url.c_str()};
  auto add = [&](const char* key, const std::string& value) {
    if (given(key)) return;
    keys.push_back(key);
    values.push_back(value.c_str());
  };
  add("connect_timeout", timeout);
  add("options", server_options);
  add("application_name", options.application_name);
  if (!password.empty()) {
    keys.push_back("password");
    values.push_back(password.c_str());
  }
  keys.push_back(nullptr);
  values.push_back(nullptr);
  PGconn* conn = PQconnectdbParams(keys.data(), values.data(), 1);
  if (conn == nullptr) return Internal("store: postgresql: out of memory");
  if (PQstatus(conn) != CONNECTION_OK) {
    std::string message = Message(PQerrorMessage(conn));
    PQfinish(conn);
    // libpq reports no SQLSTATE here; the text tells a refused password
    // from an unreachable server. Neither message contains the password.
    if (message.find("password authentication failed") != std::string::npos ||
        message.find("no password supplied") != std::string::npos) {
      return Status(StatusCode::kUnauthenticated,
                    "store: postgresql: " + message);
    }
    if (message.find("invalid") != std::string::npos &&
        message.find("URI") != std::string::npos) {
      return InvalidArgument("store: postgresql: " + message);
    }
    return Unavailable("store: postgresql: cannot connect: " + message);
  }
  // Server notices (WARNING, NOTICE) would go to stderr; the failures that
  // matter come back as errors of the statement instead.
  PQsetNoticeProcessor(
      conn, [](void*, const char*) {}, nullptr);
  return std::unique_ptr<Conn>(new Conn(conn));
}

Conn::~Conn() { PQfinish(conn_); }

bool Conn::healthy() const { return PQstatus(conn_) == CONNECTION_OK; }

bool Conn::in_transaction() const {
  const PGTransactionStatusType st = PQtransactionStatus(conn_);
  return st == PQTRANS_INTRANS || st == PQTRANS_INERROR;
}

bool Conn::in_failed_transaction() const {
  return PQtransactionStatus(conn_) == PQTRANS_INERROR;
}

int Conn::backend_pid() const { return PQbackendPID(conn_); }

StatusOr<Result> Conn::Exec(std::string_view sql,
                            const std::vector<Param>& params,
                            std::string_view what) {
  std::vector<const char*> values(params.size());
  std::vector<int> lengths(params.size());
  std::vector<int> formats(params.size());
  std::vector<Oid> types(params.size());
  for (size_t i = 0; i < params.size(); ++i) {
    const Param& p = params[i];
    values[i] = p.kind == Param::Kind::kNull ? nullptr : p.value.data();
    lengths[i] = static_cast<int>(p.value.size());
    formats[i] = p.kind == Param::Kind::kBinary ? 1 : 0;
    types[i] = p.kind == Param::Kind::kBinary ? kByteaOid : 0;
  }
  const std::string text(sql);
  PGresult* res =
      PQexecParams(conn_, text.c_str(), static_cast<int>(params.size()),
                   types.data(), values.data(), lengths.data(), formats.data(),
                   /*resultFormat=*/1);
  ExecStatusType st = res ? PQresultStatus(res) : PGRES_FATAL_ERROR;
  if (st == PGRES_COMMAND_OK || st == PGRES_TUPLES_OK) return Result(res);
  Status status = StatusFromFailure(conn_, res, what);
  PQclear(res);
  return status;
}

Status Conn::Run(std::string_view sql, std::string_view what) {
  const std::string text(sql);
  PGresult* res = PQexec(conn_, text.c_str());
  ExecStatusType st = res ? PQresultStatus(res) : PGRES_FATAL_ERROR;
  if (st == PGRES_COMMAND_OK || st == PGRES_TUPLES_OK) {
    PQclear(res);
    return Status::Ok();
  }
  Status status = StatusFromFailure(conn_, res, what);
  PQclear(res);
  return status;
}

// Notifications arrive on the socket between statements: poll it, let
// libpq read what came, and drain the queue.
StatusOr<std::vector<std::string>> Conn::WaitForNotifications(int timeout_ms) {
  std::vector<std::string> out;
  auto drain = [&] {
    while (PGnotify* n = PQnotifies(conn_)) {
      out.emplace_back(n->extra);
      PQfreemem(n);
    }
  };
  drain();
  if (!out.empty()) return out;
  const int fd = PQsocket(conn_);
  if (fd < 0) return Unavailable("store: postgresql: listen connection lost");
  pollfd pfd{.fd = fd, .events = POLLIN, .revents = 0};
  const int ready = ::poll(&pfd, 1, timeout_ms);
  if (ready < 0 && errno != EINTR) {
    return Unavailable("store: postgresql: poll failed on listen connection");
  }
  if (ready > 0 && (PQconsumeInput(conn_) == 0 || !healthy())) {
    return Unavailable("store: postgresql: listen connection lost: " +
                       Message(PQerrorMessage(conn_)));
  }
  drain();
  return out;
}

}  // namespace iom::store::pg
