// Transport: the client's only contact with cpp-httplib. Sends one logical
// call with the retry policy documented in iom/client.h, over a pool of
// keep-alive connections, and turns every non-2xx answer into an Error.
//
// Ownership: owns its connections. Thread-safety: Send() may run
// concurrently from many threads; the pool is guarded by a mutex and each
// call uses a connection no other call holds.
#ifndef IOM_CLIENT_SRC_TRANSPORT_H_
#define IOM_CLIENT_SRC_TRANSPORT_H_

#include <chrono>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "iom/client.h"
#include "iom/status.h"

namespace httplib {
class Client;
}

namespace iom::client::internal {

struct HttpCall {
  std::string method;  // "GET", "POST", "PUT", "DELETE"
  std::string path;    // route path and query, already percent-encoded
  std::string body;
  std::string content_type;  // of the body
  // Sending the call twice is harmless, so it may be repeated after a
  // connection failed once the request may have reached the daemon.
  bool idempotent = true;
  // False: one attempt whatever happens (a probe reports the state now).
  bool retry = true;
};

struct HttpAnswer {
  int status = 0;
  std::string body;
  std::string content_type;
  std::string request_id;
};

// "http://host:port/prefix" split into what httplib connects to and the
// path prefix; invalid_argument for anything else.
struct BaseUrl {
  std::string scheme_host_port;
  std::string prefix;  // "" or "/prefix" without a trailing slash
};
Result<BaseUrl> ParseBaseUrl(const std::string& url);

// The Error for a non-2xx answer: the daemon's JSON error body, or a code
// derived from the HTTP status when the body is not one (a proxy's page).
Error ErrorFromAnswer(const HttpAnswer& answer);

// The delay a Retry-After value asks for (delta-seconds or an HTTP-date);
// nullopt when absent or unparseable.
std::optional<std::chrono::milliseconds> ParseRetryAfter(
    const std::string& value);

class Transport {
 public:
  explicit Transport(ClientOptions options);
  ~Transport();
  Transport(const Transport&) = delete;
  Transport& operator=(const Transport&) = delete;

  Result<HttpAnswer> Send(const HttpCall& call);

 private:
  struct Attempt;
  Attempt SendOnce(const HttpCall& call);
  std::unique_ptr<httplib::Client> Borrow();
  void Return(std::unique_ptr<httplib::Client> connection);
  std::chrono::milliseconds Backoff(int attempt) const;

  const ClientOptions options_;
  std::optional<Error> config_error_;  // a bad base_url fails every call
  BaseUrl url_;
  std::mutex mu_;
  std::vector<std::unique_ptr<httplib::Client>> idle_;  // guarded by mu_
};

}  // namespace iom::client::internal

#endif  // IOM_CLIENT_SRC_TRANSPORT_H_
