// iom::client::Error and Result<T>: how the IOM client reports failures.
//
// Every Client call returns a Result<T>: either the value or an Error. The
// client never throws. An Error carries the daemon's JSON error body
// ({"error": {"code", "message", "request_id"}}, docs/api.md) when there was
// an HTTP answer, or a client-side code when there was none:
//
//   code                 http_status  meaning
//   "unavailable"        0            could not connect, or the connection
//                                     was lost before an answer
//   "deadline_exceeded"  0            connect/read/write timeout
//   "invalid_response"   2xx/other    the answer was not what the API says
//   "invalid_argument"   0            the call was refused before sending
//                                     (bad base_url, empty required field)
//
// Thread-safety: value types.
#ifndef IOM_CLIENT_STATUS_H_
#define IOM_CLIENT_STATUS_H_

#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace iom::client {

struct Error {
  std::string code;     // "not_found", "unprocessable", ... (see above)
  int http_status = 0;  // 0 when the daemon gave no HTTP answer
  std::string message;
  std::string request_id;  // the daemon's X-Request-ID, for its logs
  // The same call may succeed later unchanged (429, 503, 504, transport).
  // The client already retried it max_retries times when allowed.
  bool retryable = false;

  // No HTTP answer at all: the daemon is down, unreachable or too slow.
  bool transport_failure() const {
    return http_status == 0 &&
           (code == "unavailable" || code == "deadline_exceeded");
  }
  // "not_found (404): instance 7 not found [request 3f2a...]".
  std::string ToString() const;
};

// Either a T or an Error. Accessing value() of an error Result (or error()
// of an ok one) is a programming error and aborts with a message: check
// ok() first.
template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::in_place_index<0>, std::move(value)) {}
  Result(Error error) : v_(std::in_place_index<1>, std::move(error)) {}

  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }

  const T& value() const& { return std::get<0>(Checked(true)); }
  T& value() & { return std::get<0>(Checked(true)); }
  T&& value() && { return std::move(std::get<0>(Checked(true))); }
  const Error& error() const { return std::get<1>(Checked(false)); }

  const T& operator*() const& { return value(); }
  T& operator*() & { return value(); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }

 private:
  const std::variant<T, Error>& Checked(bool want_value) const {
    if (ok() != want_value) Abort(want_value);
    return v_;
  }
  std::variant<T, Error>& Checked(bool want_value) {
    if (ok() != want_value) Abort(want_value);
    return v_;
  }
  [[noreturn]] static void Abort(bool wanted_value) {
    std::fputs(wanted_value ? "iom::client::Result: value() of an error\n"
                            : "iom::client::Result: error() of a value\n",
               stderr);
    std::abort();
  }

  std::variant<T, Error> v_;
};

// A call that answers nothing but success (DELETE: 204).
template <>
class [[nodiscard]] Result<void> {
 public:
  Result() = default;
  Result(Error error) : error_(std::move(error)) {}

  bool ok() const { return !error_.has_value(); }
  explicit operator bool() const { return ok(); }
  const Error& error() const {
    if (!error_) {
      std::fputs("iom::client::Result: error() of a value\n", stderr);
      std::abort();
    }
    return *error_;
  }

 private:
  std::optional<Error> error_;
};

}  // namespace iom::client

#endif  // IOM_CLIENT_STATUS_H_
