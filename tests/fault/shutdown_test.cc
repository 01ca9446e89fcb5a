// Graceful shutdown under load: SIGTERM while robots have recalls (slowed
// by VLM verification, so some are surely mid-handler) and encounter posts
// (ten frames each) in flight. Every request gets either a complete answer
// or a connection error, never a cut-off response; the requests in a
// handler at SIGTERM finish with their answer; iomd exits 0; and every
// acknowledged encounter is there after the restart.
#include <atomic>
#include <mutex>
#include <thread>

#include "tests/fault/fault_fixture.h"

namespace iom::testing {
namespace {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

struct Outcome {
  Clock::time_point start, end;
  int status = 0;         // 0: connection error
  bool complete = false;  // the body was whole JSON
  bool recall = false;
  int64_t encounter_id = 0;
  std::string key;
};

TEST_F(FaultTest, SigtermUnderLoadFinishesInFlightRequestsAndExitsZero) {
  auto mock = std::make_unique<MockVlmProcess>(
      (dir_ / "mock.log").string(),
      std::vector<std::string>{"--latency-ms", "600"});
  ASSERT_TRUE(mock->Start());
  StartDaemon({"--vlm-base-url", mock->base_url(), "--vlm-model", "mock-vlm",
               "--recall-verifier", "vlm", "--recall-vlm-deadline-ms", "3000",
               "--shutdown-drain-ms", "10000"});
  ASSERT_EQ(Post("/v1/encounters",
                 {{"task", "lamp"},
                  {"first_frame", Image(SceneJpeg(41, 0))},
                  {"operations", Ops({{"press-switch", "succeeded"}})},
                  {"success", true}})
                .status,
            201);
  std::mutex mu;
  std::vector<Outcome> outcomes;
  std::atomic<bool> stop{false};
  std::atomic<int> serial{0};
  auto record = [&](Outcome o, const httplib::Result& res) {
    o.end = Clock::now();
    if (res) {
      o.status = res->status;
      const json body = json::parse(res->body, nullptr, false);
      o.complete = !body.is_discarded();
      if (o.status == 201 || o.status == 200) {
        o.encounter_id = body.value("encounter_id", int64_t{0});
      }
    }
    std::lock_guard<std::mutex> lock(mu);
    outcomes.push_back(std::move(o));
  };
  const int port = daemon_->port();
  std::vector<std::thread> robots;
  for (int r = 0; r < 4; ++r) {
    robots.emplace_back([&, r] {
      httplib::Client c("127.0.0.1", port);
      c.set_tcp_nodelay(true);
      c.set_read_timeout(30, 0);
      c.set_connection_timeout(2, 0);
      while (!stop) {
        Outcome o;
        o.start = Clock::now();
        std::string path = "/v1/recall", body;
        if (r < 2) {
          o.recall = true;
          body = json({{"task", "lamp"},
                       {"image", DaemonTest::Image(SceneJpeg(41, 1 + r))}})
                     .dump();
        } else {
          const int n = serial++;
          o.key = "shutdown-" + std::to_string(n);
          path = "/v1/encounters";
          body = LabelledEncounter(o.key, 10, n % 2 == 0, n).dump();
        }
        httplib::Result res = c.Post(path, body, "application/json");
        const bool refused = !res;
        record(std::move(o), res);
        if (refused) break;  // the daemon has gone
      }
    });
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const Clock::time_point sigterm = Clock::now();
  const int exit_code = daemon_->Stop();
  const Clock::time_point exited = Clock::now();
  stop = true;
  for (std::thread& t : robots) t.join();
  EXPECT_EQ(exit_code, 0) << daemon_->Log();

  int finished_across = 0, acked = 0, errors = 0, refused_503 = 0;
  for (const Outcome& o : outcomes) {
    if (o.status == 0) {
      ++errors;
      continue;
    }
    EXPECT_TRUE(o.complete) << "cut-off answer, status " << o.status;
    EXPECT_TRUE(o.status == 200 || o.status == 201 || o.status == 503)
        << o.status;
    if (o.status == 503) ++refused_503;
    if (o.start < sigterm && o.end > sigterm && o.status / 100 == 2) {
      ++finished_across;
    }
  }
  // Requests in a handler when SIGTERM came finished with their answer.
  EXPECT_GT(finished_across, 0);

  ASSERT_TRUE(daemon_->Start()) << daemon_->Log();
  client_ = NewClient();
  EXPECT_TRUE(CheckDatabase(DbPath()).empty());
  for (const Outcome& o : outcomes) {
    if (o.recall || o.encounter_id == 0) continue;
    ++acked;
    Reply enc = Send("GET", "/v1/encounters/" + std::to_string(o.encounter_id));
    ASSERT_EQ(enc.status, 200) << "lost " << o.key;
    EXPECT_EQ(enc.body["frame_count"], 10);
  }
  EXPECT_GT(acked, 0);
  std::printf(
      "shutdown: requests=%zu finished_across_sigterm=%d answered_503=%d "
      "connection_errors=%d encounters_acknowledged=%d lost=0 exit=%d "
      "sigterm_to_exit=%.2fs\n",
      outcomes.size(), finished_across, refused_503, errors, acked, exit_code,
      std::chrono::duration<double>(exited - sigterm).count());
}

}  // namespace
}  // namespace iom::testing
