#include "client/src/transport.h"

#include <httplib.h>

#include <ctime>
#include <nlohmann/json.hpp>
#include <random>
#include <regex>
#include <thread>

namespace iom::client::internal {
namespace {

using json = nlohmann::json;
using std::chrono::milliseconds;

Error MakeError(std::string code, std::string message) {
  Error e;
  e.code = std::move(code);
  e.message = std::move(message);
  return e;
}

// What an HTTP status means when the body does not say (errors.h of iomd
// uses the same names).
std::string CodeForStatus(int status) {
  switch (status) {
    case 400:
      return "invalid_argument";
    case 401:
      return "unauthenticated";
    case 403:
      return "permission_denied";
    case 404:
    case 405:
      return "not_found";
    case 408:
    case 504:
      return "deadline_exceeded";
    case 409:
      return "conflict";
    case 411:
      return "length_required";
    case 413:
    case 431:
      return "payload_too_large";
    case 415:
      return "unsupported_media_type";
    case 422:
      return "unprocessable";
    case 429:
      return "resource_exhausted";
    case 502:
    case 503:
      return "unavailable";
    case 507:
      return "insufficient_storage";
    default:
      break;
  }
  if (status >= 200 && status < 300) return "invalid_response";
  return status >= 500 ? "internal" : "unknown";
}

bool IsRetryableAnswer(int status, const std::string& code) {
  return status == 429 || status == 503 || status == 504 ||
         code == "resource_exhausted" || code == "unavailable" ||
         code == "deadline_exceeded" || code == "insufficient_storage";
}

// A request that failed this way never left the client: repeating it
// cannot do the work twice.
bool NothingSent(httplib::Error error) {
  return error == httplib::Error::Connection ||
         error == httplib::Error::ConnectionTimeout ||
         error == httplib::Error::SSLConnection ||
         error == httplib::Error::BindIPAddress;
}

std::mt19937_64& Rng() {
  thread_local std::mt19937_64 rng{std::random_device{}()};
  return rng;
}

}  // namespace

struct Transport::Attempt {
  std::optional<HttpAnswer> answer;
  std::string retry_after;  // the answer's Retry-After header
  Error error;              // when there is no answer
  bool nothing_sent = false;
};

Result<BaseUrl> ParseBaseUrl(const std::string& url) {
  static const std::regex kUrl(
      R"(^(https?)://(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9._-]+)(:([0-9]{1,5}))?(/.*)?$)");
  std::smatch m;
  if (!std::regex_match(url, m, kUrl)) {
    return MakeError(
        "invalid_argument",
        "base_url: expected http(s)://host[:port][/prefix], got '" +
            url.substr(0, 128) + "'");
  }
  if (m[4].matched &&
      (std::stoi(m[4].str()) < 1 || std::stoi(m[4].str()) > 65535)) {
    return MakeError("invalid_argument", "base_url: port out of range");
  }
  BaseUrl out;
  out.scheme_host_port = m[1].str() + "://" + m[2].str() + m[3].str();
  out.prefix = m[5].str();
  while (!out.prefix.empty() && out.prefix.back() == '/') out.prefix.pop_back();
  return out;
}

Error ErrorFromAnswer(const HttpAnswer& answer) {
  Error e;
  e.http_status = answer.status;
  e.request_id = answer.request_id;
  json body = json::parse(answer.body, nullptr, false);
  const json* error = nullptr;
  if (body.is_object() && body.contains("error") && body["error"].is_object()) {
    error = &body["error"];
  }
  auto text = [&](const char* key) -> std::string {
    if (!error || !error->contains(key) || !(*error)[key].is_string()) {
      return "";
    }
    return (*error)[key].get<std::string>();
  };
  e.code = text("code");
  e.message = text("message");
  if (e.request_id.empty()) e.request_id = text("request_id");
  if (e.code.empty()) e.code = CodeForStatus(answer.status);
  if (e.message.empty()) {
    e.message = answer.status >= 200 && answer.status < 300
                    ? "unexpected answer"
                    : "HTTP " + std::to_string(answer.status) + ": " +
                          answer.body.substr(0, 200);
  }
  e.retryable = IsRetryableAnswer(answer.status, e.code);
  return e;
}

std::optional<milliseconds> ParseRetryAfter(const std::string& value) {
  if (value.empty()) return std::nullopt;
  if (value.find_first_not_of("0123456789") == std::string::npos) {
    if (value.size() > 9) return std::nullopt;
    return milliseconds(std::stoll(value) * 1000);
  }
  std::tm tm{};
  const char* end = strptime(value.c_str(), "%a, %d %b %Y %H:%M:%S GMT", &tm);
  if (end == nullptr || *end != '\0') return std::nullopt;
  const std::time_t at = timegm(&tm);
  const std::time_t now = std::time(nullptr);
  return milliseconds(at > now ? (at - now) * 1000 : 0);
}

Transport::Transport(ClientOptions options) : options_(std::move(options)) {
  Result<BaseUrl> url = ParseBaseUrl(options_.base_url);
  if (url.ok()) {
    url_ = std::move(url).value();
  } else {
    config_error_ = url.error();
  }
}

Transport::~Transport() = default;

std::unique_ptr<httplib::Client> Transport::Borrow() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (!idle_.empty()) {
      std::unique_ptr<httplib::Client> c = std::move(idle_.back());
      idle_.pop_back();
      return c;
    }
  }
  auto c = std::make_unique<httplib::Client>(url_.scheme_host_port);
  c->set_tcp_nodelay(true);
  c->set_keep_alive(true);
  c->set_url_encode(false);  // paths arrive percent-encoded
  c->set_connection_timeout(options_.connect_timeout);
  c->set_read_timeout(options_.read_timeout);
  c->set_write_timeout(options_.write_timeout);
  if (!options_.token.empty()) c->set_bearer_token_auth(options_.token);
  c->set_default_headers(
      {{"User-Agent", options_.user_agent}, {"Accept", "application/json"}});
  return c;
}

void Transport::Return(std::unique_ptr<httplib::Client> connection) {
  std::lock_guard<std::mutex> lock(mu_);
  if (idle_.size() < options_.max_idle_connections) {
    idle_.push_back(std::move(connection));
  }
}

milliseconds Transport::Backoff(int attempt) const {
  const int64_t base = options_.initial_backoff.count();
  const int64_t cap = options_.max_backoff.count();
  const int64_t exp = attempt >= 20 ? cap : std::min(cap, base << attempt);
  // Half fixed, half random: spreads clients that failed together.
  std::uniform_int_distribution<int64_t> jitter(0, exp / 2);
  return milliseconds(exp - exp / 2 + jitter(Rng()));
}

Transport::Attempt Transport::SendOnce(const HttpCall& call) {
  std::unique_ptr<httplib::Client> c = Borrow();
  const std::string path = url_.prefix + call.path;
  const auto started = std::chrono::steady_clock::now();
  httplib::Result r = [&] {
    if (call.method == "GET") return c->Get(path);
    if (call.method == "POST")
      return c->Post(path, call.body, call.content_type);
    if (call.method == "PUT") return c->Put(path, call.body, call.content_type);
    return c->Delete(path, call.body, call.content_type);
  }();
  Attempt a;
  if (!r) {
    a.nothing_sent = NothingSent(r.error());
    // httplib reports a timeout like any other read/connect failure.
    const milliseconds limit =
        a.nothing_sent
            ? options_.connect_timeout
            : std::min(options_.read_timeout, options_.write_timeout);
    const bool timed_out = std::chrono::steady_clock::now() - started >= limit;
    a.error = MakeError(timed_out ? "deadline_exceeded" : "unavailable",
                        call.method + " " + url_.scheme_host_port + path +
                            ": " + httplib::to_string(r.error()));
    a.error.retryable = true;
    return a;  // the connection's state is unknown: not pooled again
  }
  HttpAnswer answer;
  answer.status = r->status;
  answer.body = std::move(r->body);
  answer.content_type = r->get_header_value("Content-Type");
  answer.request_id = r->get_header_value("X-Request-ID");
  a.retry_after = r->get_header_value("Retry-After");
  a.answer = std::move(answer);
  Return(std::move(c));
  return a;
}

Result<HttpAnswer> Transport::Send(const HttpCall& call) {
  if (config_error_) return *config_error_;
  for (int attempt = 0;; ++attempt) {
    Attempt a = SendOnce(call);
    const bool last = !call.retry || attempt >= options_.max_retries;
    if (!a.answer) {
      if (last || !(a.nothing_sent || call.idempotent)) return a.error;
      std::this_thread::sleep_for(Backoff(attempt));
      continue;
    }
    const int status = a.answer->status;
    if (status >= 200 && status < 300) return std::move(*a.answer);
    if ((status == 429 || status == 503) && !last) {
      const std::optional<milliseconds> asked = ParseRetryAfter(a.retry_after);
      // A daemon asking for a longer pause than the caller allows gets
      // its answer back instead: the caller decides.
      if (!asked || *asked <= options_.max_retry_after) {
        std::this_thread::sleep_for(asked ? *asked : Backoff(attempt));
        continue;
      }
    }
    return ErrorFromAnswer(*a.answer);
  }
}

}  // namespace iom::client::internal
