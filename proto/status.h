// Status and StatusOr: how errors cross component boundaries in IOM.
//
// A Status is a code plus a human-readable message. The code says what kind
// of failure happened and therefore whether a caller may retry
// (IsRetryable). Codes are mapped to HTTP statuses exactly once, in
// server/http; nothing else knows about HTTP.
//
// Thread-safety: value types, safe to copy between threads.
#ifndef IOM_PROTO_STATUS_H_
#define IOM_PROTO_STATUS_H_

#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>

namespace iom {

enum class StatusCode {
  kOk = 0,
  kInvalidArgument,   // malformed input: bad JSON, bad base64, wrong type
  kUnprocessable,     // well-formed but wrong values (op not in the task)
  kUnsupportedMedia,  // not JPEG/PNG, compressed request body
  kPayloadTooLarge,   // body, image or field over a configured cap
  kLengthRequired,    // chunked body where a length is required
  kNotFound,
  kConflict,            // state conflict: version mismatch, duplicate id
  kUnauthenticated,     // no or bad credentials
  kPermissionDenied,    // credentials lack the scope
  kFailedPrecondition,  // system not in a state to do this (db newer)
  kResourceExhausted,   // overloaded: queue full, rate limited (retry later)
  kUnavailable,         // transient: dependency down, db busy (retry)
  kDeadlineExceeded,    // took too long (retry may succeed)
  kStorageFull,         // disk full or I/O error on write (retry later)
  kDataLoss,            // corruption detected
  kInternal,            // a bug
};

// Stable snake_case name used in JSON error bodies ("invalid_argument").
std::string_view StatusCodeName(StatusCode code);

// True when the same request may succeed if sent again later unchanged.
bool IsRetryable(StatusCode code);

class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message)
      : code_(code), message_(std::move(message)) {}

  static Status Ok() { return Status(); }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  std::string ToString() const;

  // Prefixes the message with context, keeping the code ("store: ...").
  Status WithContext(std::string_view context) const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

inline Status InvalidArgument(std::string m) {
  return Status(StatusCode::kInvalidArgument, std::move(m));
}
inline Status Unprocessable(std::string m) {
  return Status(StatusCode::kUnprocessable, std::move(m));
}
inline Status NotFound(std::string m) {
  return Status(StatusCode::kNotFound, std::move(m));
}
inline Status Conflict(std::string m) {
  return Status(StatusCode::kConflict, std::move(m));
}
inline Status Unavailable(std::string m) {
  return Status(StatusCode::kUnavailable, std::move(m));
}
inline Status Internal(std::string m) {
  return Status(StatusCode::kInternal, std::move(m));
}
inline Status FailedPrecondition(std::string m) {
  return Status(StatusCode::kFailedPrecondition, std::move(m));
}

// Either a value or a non-OK Status.
template <typename T>
class [[nodiscard]] StatusOr {
 public:
  StatusOr(const Status& status) : rep_(status) {  // NOLINT: implicit
    if (status.ok()) rep_ = Status(StatusCode::kInternal, "OK status as value");
  }
  StatusOr(Status&& status) : rep_(std::move(status)) {  // NOLINT: implicit
    if (std::get<Status>(rep_).ok()) {
      rep_ = Status(StatusCode::kInternal, "OK status as value");
    }
  }
  StatusOr(const T& value) : rep_(value) {}        // NOLINT: implicit
  StatusOr(T&& value) : rep_(std::move(value)) {}  // NOLINT: implicit

  bool ok() const { return std::holds_alternative<T>(rep_); }
  Status status() const { return ok() ? Status::Ok() : std::get<Status>(rep_); }
  const T& value() const& { return std::get<T>(rep_); }
  T& value() & { return std::get<T>(rep_); }
  // By value, so `for (auto& x : *MakeStatusOr())` cannot dangle.
  T value() && { return std::get<T>(std::move(rep_)); }
  const T& operator*() const& { return value(); }
  T& operator*() & { return value(); }
  T operator*() && { return std::move(*this).value(); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }

 private:
  std::variant<Status, T> rep_;
};

}  // namespace iom

#define IOM_STATUS_CONCAT_INNER_(a, b) a##b
#define IOM_STATUS_CONCAT_(a, b) IOM_STATUS_CONCAT_INNER_(a, b)

#define IOM_RETURN_IF_ERROR(expr)              \
  do {                                         \
    ::iom::Status iom_status_ = (expr);        \
    if (!iom_status_.ok()) return iom_status_; \
  } while (0)

#define IOM_ASSIGN_OR_RETURN(lhs, expr) \
  IOM_ASSIGN_OR_RETURN_IMPL_(IOM_STATUS_CONCAT_(iom_sor_, __LINE__), lhs, expr)
#define IOM_ASSIGN_OR_RETURN_IMPL_(tmp, lhs, expr) \
  auto tmp = (expr);                               \
  if (!tmp.ok()) return tmp.status();              \
  lhs = std::move(tmp).value()

#endif  // IOM_PROTO_STATUS_H_
