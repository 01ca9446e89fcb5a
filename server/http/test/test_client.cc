#include "server/http/test/test_client.h"

#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <sstream>
#include <stdexcept>

#include "nlohmann/json.hpp"
#include "tests/support/loopback.h"

namespace iom::http::testing {

using Steady = std::chrono::steady_clock;
using std::chrono::milliseconds;

RawSocket::RawSocket(int port) : fd_(iom::testing::ConnectLoopback(port)) {}

RawSocket::~RawSocket() {
  if (fd_ >= 0) ::close(fd_);
}

bool RawSocket::Send(const std::string& data) {
  size_t done = 0;
  while (done < data.size()) {
    ssize_t n =
        ::send(fd_, data.data() + done, data.size() - done, MSG_NOSIGNAL);
    if (n <= 0) return false;
    done += size_t(n);
  }
  return true;
}

bool RawSocket::WaitReadable(milliseconds timeout) {
  pollfd p{fd_, POLLIN, 0};
  return ::poll(&p, 1, int(timeout.count())) > 0;
}

std::string RawSocket::ReadUntilClose(milliseconds timeout, bool* eof) {
  std::string out;
  *eof = false;
  const auto end = Steady::now() + timeout;
  char buf[4096];
  while (Steady::now() < end) {
    auto left = std::chrono::duration_cast<milliseconds>(end - Steady::now());
    if (!WaitReadable(left)) break;
    ssize_t n = ::recv(fd_, buf, sizeof(buf), 0);
    if (n <= 0) {  // EOF, or a reset after the response
      *eof = true;
      break;
    }
    out.append(buf, size_t(n));
  }
  return out;
}

std::string RawSocket::ReadUntil(const std::string& needle,
                                 milliseconds timeout) {
  std::string out;
  const auto end = Steady::now() + timeout;
  char buf[4096];
  while (Steady::now() < end && out.find(needle) == std::string::npos) {
    auto left = std::chrono::duration_cast<milliseconds>(end - Steady::now());
    if (!WaitReadable(left)) break;
    ssize_t n = ::recv(fd_, buf, sizeof(buf), 0);
    if (n <= 0) break;
    out.append(buf, size_t(n));
  }
  return out;
}

int CountResponses(const std::string& raw) {
  int count = 0;
  for (size_t pos = raw.find("HTTP/1.1 "); pos != std::string::npos;
       pos = raw.find("HTTP/1.1 ", pos + 1)) {
    ++count;
  }
  return count;
}

int FirstStatus(const std::string& raw) {
  if (raw.rfind("HTTP/1.1 ", 0) != 0 || raw.size() < 12) return 0;
  return std::stoi(raw.substr(9, 3));
}

bool HasHeader(const std::string& raw, const std::string& name,
               const std::string& value_prefix) {
  return raw.find("\r\n" + name + ": " + value_prefix) != std::string::npos;
}

double MetricValue(const std::string& text, const std::string& series) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(series + " ", 0) == 0) {
      return std::stod(line.substr(series.size() + 1));
    }
  }
  return -1;
}

void AddTestRoutes(HttpServer* s, TestRoutes* t) {
  RouteOptions light{.scope = Scope::kRead, .heavy = false};
  s->Route("GET", "/v1/echo/{id}", light, [](const HttpRequest& r) {
    return HttpResponse::Json(
        200, {{"id", r.path_params.at("id")},
              {"route", r.route},
              {"method", r.method},
              {"x", r.query_param("x").value_or("")},
              {"principal", r.principal},
              {"scope", std::string(ScopeName(r.scope))},
              {"has_authorization", r.header("Authorization").has_value()},
              {"request_id", r.request_id},
              {"remote", r.remote_addr}});
  });
  s->Route("POST", "/v1/upload",
           {.scope = Scope::kWrite, .max_body_bytes = 1024},
           [](const HttpRequest& r) {
             return HttpResponse::Json(
                 200, {{"size", r.body.size()}, {"body", r.body}});
           });
  s->Route("POST", "/v1/recall",
           {.scope = Scope::kWrite, .accept_multipart = true},
           [](const HttpRequest& r) {
             nlohmann::json parts = nlohmann::json::array();
             for (const auto& p : r.parts) {
               parts.push_back({{"name", p.name},
                                {"filename", p.filename},
                                {"content_type", p.content_type},
                                {"size", p.data.size()}});
             }
             return HttpResponse::Json(200, {{"parts", parts}});
           });
  s->Route("GET", "/healthz", {.public_probe = true, .heavy = false},
           [](const HttpRequest& r) {
             return HttpResponse::Json(
                 200, {{"ok", true}, {"principal", r.principal}});
           });
  s->Route("GET", "/v1/throw", light, [](const HttpRequest&) -> HttpResponse {
    throw std::runtime_error("boom");
  });
  s->Route("GET", "/v1/unavailable", light, [](const HttpRequest& r) {
    return HttpResponse::Error(Unavailable("db busy"), r.request_id);
  });
  s->Route("GET", "/v1/admin", {.scope = Scope::kAdmin, .heavy = false},
           [](const HttpRequest&) { return HttpResponse::Json(200, {}); });
  s->Route("DELETE", "/v1/echo/{id}", {.scope = Scope::kWrite},
           [](const HttpRequest&) {
             HttpResponse r;
             r.status = 204;
             return r;
           });
  s->Route("POST", "/v1/block", {.scope = Scope::kWrite},
           [t](const HttpRequest&) {
             if (t->first.exchange(false)) t->entered.count_down();
             t->gate.wait();
             return HttpResponse::Json(200, {{"ok", true}});
           });
}

TokenStore TestTokens() {
  auto store = ParseTokensEnv("r:read:read-token,w:write:write-token," +
                              std::string("a:admin:admin-token"));
  if (!store.ok()) throw std::logic_error(store.status().ToString());
  return *store;
}

}  // namespace iom::http::testing
