// The client's retry policy and connection handling against a scripted
// local HTTP server (cpp-httplib), where the daemon cannot be made to
// answer 503 on demand.
#include <gtest/gtest.h>
#include <httplib.h>

#include <atomic>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "iom/client.h"

namespace iom::client {
namespace {

using json = nlohmann::json;
using std::chrono::milliseconds;
using Handler =
    std::function<void(int hit, const httplib::Request&, httplib::Response&)>;

struct Seen {
  std::string method, path, body, authorization, user_agent;
  int remote_port = 0;
};

// Answers every request with `handler(hit number from 0, ...)` and records
// what it saw.
class FakeServer {
 public:
  explicit FakeServer(Handler handler, int keep_alive_seconds = 10)
      : handler_(std::move(handler)) {
    auto serve = [this](const httplib::Request& req, httplib::Response& res) {
      int hit;
      {
        std::lock_guard<std::mutex> lock(mu_);
        hit = static_cast<int>(seen_.size());
        seen_.push_back({req.method, req.path, req.body,
                         req.get_header_value("Authorization"),
                         req.get_header_value("User-Agent"), req.remote_port});
      }
      handler_(hit, req, res);
    };
    server_.set_tcp_nodelay(true);
    server_.set_keep_alive_max_count(1000);  // the default 5 would hide reuse
    server_.set_keep_alive_timeout(keep_alive_seconds);
    server_.Get(".*", serve);
    server_.Post(".*", serve);
    server_.Put(".*", serve);
    server_.Delete(".*", serve);
    port_ = server_.bind_to_any_port("127.0.0.1");
    thread_ = std::thread([this] { server_.listen_after_bind(); });
    while (!server_.is_running()) std::this_thread::sleep_for(milliseconds(1));
  }
  ~FakeServer() {
    server_.stop();
    thread_.join();
  }

  std::string url() const {
    return "http://127.0.0.1:" + std::to_string(port_);
  }
  std::vector<Seen> seen() {
    std::lock_guard<std::mutex> lock(mu_);
    return seen_;
  }

 private:
  Handler handler_;
  httplib::Server server_;
  int port_ = 0;
  std::thread thread_;
  std::mutex mu_;
  std::vector<Seen> seen_;
};

void Busy(httplib::Response& res, const char* retry_after) {
  res.status = 503;
  if (retry_after) res.set_header("Retry-After", retry_after);
  res.set_content(R"({"error":{"code":"resource_exhausted","message":"busy",)"
                  R"("request_id":"r503"}})",
                  "application/json");
}

const char kHealthy[] = R"({"status":"ok"})";

ClientOptions Fast(const std::string& url) {
  ClientOptions o;
  o.base_url = url;
  o.initial_backoff = milliseconds(5);
  o.max_backoff = milliseconds(20);
  return o;
}

TEST(Retry, HonoursRetryAfterOn503ThenSucceeds) {
  FakeServer server(
      [](int hit, const httplib::Request&, httplib::Response& res) {
        if (hit < 2) return Busy(res, "1");
        res.set_content(kHealthy, "application/json");
      });
  Client client(Fast(server.url()));
  const auto start = std::chrono::steady_clock::now();
  Result<ProbeStatus> r = client.Health();
  const auto waited = std::chrono::steady_clock::now() - start;
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  EXPECT_EQ(r->status, "ok");
  EXPECT_EQ(server.seen().size(), 3u);
  // Two pauses of Retry-After: 1 s, not the 5 ms backoff.
  EXPECT_GE(waited, milliseconds(1900));
}

TEST(Retry, BacksOffOn429WithoutRetryAfter) {
  FakeServer server(
      [](int hit, const httplib::Request&, httplib::Response& res) {
        if (hit == 0) {
          res.status = 429;
          return;
        }
        res.set_content(kHealthy, "application/json");
      });
  Client client(Fast(server.url()));
  ASSERT_TRUE(client.Health().ok());
  EXPECT_EQ(server.seen().size(), 2u);
}

TEST(Retry, GivesUpAfterMaxRetriesWithTheDaemonsError) {
  FakeServer server([](int, const httplib::Request&, httplib::Response& res) {
    Busy(res, "0");
  });
  ClientOptions o = Fast(server.url());
  o.max_retries = 2;
  Client client(o);
  Result<TaskList> r = client.ListTasks();
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().http_status, 503);
  EXPECT_EQ(r.error().code, "resource_exhausted");
  EXPECT_EQ(r.error().request_id, "r503");
  EXPECT_TRUE(r.error().retryable);
  EXPECT_EQ(server.seen().size(), 3u);
}

TEST(Retry, DoesNotWaitLongerThanAllowed) {
  FakeServer server([](int, const httplib::Request&, httplib::Response& res) {
    Busy(res, "120");
  });
  ClientOptions o = Fast(server.url());
  o.max_retry_after = milliseconds(1000);
  Client client(o);
  Result<ProbeStatus> r = client.Health();
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().http_status, 503);
  EXPECT_EQ(server.seen().size(), 1u);
}

TEST(Retry, ReadinessIsReportedNotRetried) {
  FakeServer server([](int, const httplib::Request&, httplib::Response& res) {
    Busy(res, "0");
  });
  Client client(Fast(server.url()));
  Result<ProbeStatus> r = client.Ready();
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().http_status, 503);
  EXPECT_EQ(server.seen().size(), 1u);
}

TEST(Retry, EncounterRetriesReuseOneGeneratedIdempotencyKey) {
  FakeServer server(
      [](int hit, const httplib::Request&, httplib::Response& res) {
        if (hit == 0) return Busy(res, "0");
        res.status = 201;
        res.set_content(
            R"({"encounter_id":9,"instance_id":2,"distillation":"done",)"
            R"("procedure":["open-door"]})",
            "application/json");
      });
  Client client(Fast(server.url()));
  EncounterRequest req;
  req.task = "microwave";
  req.instance_id = 2;
  req.operations = {{"open-door", Outcome::kSucceeded}};
  req.success = true;
  Result<EncounterResult> r = client.PostEncounter(req);
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  EXPECT_EQ(r->encounter_id, 9);
  std::vector<Seen> seen = server.seen();
  ASSERT_EQ(seen.size(), 2u);
  const std::string key = json::parse(seen[0].body)["idempotency_key"];
  EXPECT_EQ(key.rfind("iomc-", 0), 0u);
  EXPECT_EQ(json::parse(seen[1].body)["idempotency_key"], key);
  EXPECT_EQ(r->idempotency_key, key);
  // A second call gets a fresh key; a given key is sent as is.
  ASSERT_TRUE(client.PostEncounter(req).ok());
  req.idempotency_key = "robot-7-episode-12";
  ASSERT_TRUE(client.PostEncounter(req).ok());
  seen = server.seen();
  EXPECT_NE(json::parse(seen[2].body)["idempotency_key"], key);
  EXPECT_EQ(json::parse(seen[3].body)["idempotency_key"], "robot-7-episode-12");
}

TEST(Retry, LostAnswerRetriesIdempotentCallsButNotBackup) {
  // Every request times out on the client side: it reached the server, so
  // only calls that may be repeated are.
  FakeServer server([](int, const httplib::Request&, httplib::Response& res) {
    std::this_thread::sleep_for(milliseconds(400));
    res.set_content(kHealthy, "application/json");
  });
  ClientOptions o = Fast(server.url());
  o.read_timeout = milliseconds(100);
  o.max_retries = 1;
  Client client(o);
  Result<ProbeStatus> health = client.Health();
  ASSERT_FALSE(health.ok());
  EXPECT_EQ(health.error().code, "deadline_exceeded");
  EXPECT_TRUE(health.error().transport_failure());
  EXPECT_EQ(server.seen().size(), 2u);
  Result<BackupResult> backup = client.Backup();
  ASSERT_FALSE(backup.ok());
  EXPECT_TRUE(backup.error().transport_failure());
  EXPECT_EQ(server.seen().size(), 3u);
}

TEST(Retry, RefusedConnectionIsATransportFailure) {
  int port;
  {
    FakeServer gone([](int, const httplib::Request&, httplib::Response&) {});
    port = std::stoi(gone.url().substr(gone.url().rfind(':') + 1));
  }
  ClientOptions o = Fast("http://127.0.0.1:" + std::to_string(port));
  Client client(o);
  Result<ProbeStatus> r = client.Health();
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, "unavailable");
  EXPECT_EQ(r.error().http_status, 0);
  EXPECT_TRUE(r.error().transport_failure());
  EXPECT_TRUE(r.error().retryable);
}

TEST(Connections, KeepAliveTokenUserAgentAndPrefix) {
  FakeServer server([](int, const httplib::Request&, httplib::Response& res) {
    res.set_content(kHealthy, "application/json");
  });
  ClientOptions o = Fast(server.url() + "/iom/");
  o.token = "secret-token";
  o.user_agent = "test-agent/1";
  Client client(o);
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(client.Health().ok());
  std::vector<Seen> seen = server.seen();
  ASSERT_EQ(seen.size(), 5u);
  for (const Seen& s : seen) {
    EXPECT_EQ(s.path, "/iom/healthz");
    EXPECT_EQ(s.authorization, "Bearer secret-token");
    EXPECT_EQ(s.user_agent, "test-agent/1");
    EXPECT_EQ(s.remote_port, seen[0].remote_port) << "a new connection";
  }
}

TEST(Connections, IdleConnectionClosedByTheServerIsReplaced) {
  FakeServer server(
      [](int, const httplib::Request&, httplib::Response& res) {
        res.set_content(kHealthy, "application/json");
      },
      /*keep_alive_seconds=*/1);
  ClientOptions o = Fast(server.url());
  o.max_retries = 0;  // a stale pooled socket must not cost the call
  Client client(o);
  ASSERT_TRUE(client.Health().ok());
  std::this_thread::sleep_for(milliseconds(1600));
  Result<ProbeStatus> r = client.Health();
  EXPECT_TRUE(r.ok()) << r.error().ToString();
}

TEST(Connections, ConcurrentCallsFromManyThreads) {
  FakeServer server([](int, const httplib::Request& req,
                       httplib::Response& res) {
    std::this_thread::sleep_for(milliseconds(2));
    res.set_content(R"({"status":")" + req.path + "\"}", "application/json");
  });
  Client client(Fast(server.url()));
  std::atomic<int> ok{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t) {
    threads.emplace_back([&] {
      for (int i = 0; i < 25; ++i) {
        Result<ProbeStatus> r = client.Ready();
        if (r.ok() && r->status == "/readyz") ++ok;
      }
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(ok.load(), 200);
  std::set<int> ports;
  for (const Seen& s : server.seen()) ports.insert(s.remote_port);
  EXPECT_LE(ports.size(), 8u);  // pooled: one connection per thread at most
}

}  // namespace
}  // namespace iom::client
