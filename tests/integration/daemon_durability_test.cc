// Nothing acknowledged is lost: across a graceful restart and across
// SIGKILL in the middle of a stream of encounter posts.
#include <atomic>
#include <mutex>
#include <thread>

#include "tests/integration/daemon_fixture.h"

namespace iom::testing {
namespace {

using json = nlohmann::json;

TEST_F(DaemonTest, RestartKeepsInstancesKeysAndProcedures) {
  StartDaemon();
  Reply posted =
      Post("/v1/encounters", {{"task", "bottle"},
                              {"first_frame", Image(SceneJpeg(11, 0))},
                              {"operations", Ops({{"lift-cap", "failed"},
                                                  {"unscrew-cap", "succeeded"},
                                                  {"lift-cap", "succeeded"}})},
                              {"success", true}});
  ASSERT_EQ(posted.status, 201) << posted.raw;
  Restart();
  Reply recalled = Post(
      "/v1/recall", {{"task", "bottle"}, {"image", Image(SceneJpeg(11, 1))}});
  EXPECT_TRUE(recalled.body["hit"]) << recalled.raw;
  EXPECT_EQ(recalled.body["instance_id"], posted.body["instance_id"]);
  EXPECT_EQ(recalled.body["procedure"], json({"unscrew-cap", "lift-cap"}));
}

TEST_F(DaemonTest, KillDuringAStreamOfEncountersLosesNothingAcknowledged) {
  StartDaemon();
  std::vector<std::pair<int64_t, std::string>> acknowledged;
  int next = 0;
  for (int round = 0; round < 3; ++round) {
    std::mutex mu;
    std::atomic<bool> stop{false};
    std::thread writer([&] {
      httplib::Client c("127.0.0.1", daemon_->port());
      c.set_tcp_nodelay(true);
      while (!stop) {
        const std::string key = "stream-" + std::to_string(next++);
        const json body = {{"task", "microwave"},
                           {"object_key", key},
                           {"idempotency_key", key},
                           {"frames", {Image(SceneJpeg(next, 0, 160, 120))}},
                           {"operations", Ops({{"open-door", "succeeded"}})},
                           {"success", true}};
        auto res = c.Post("/v1/encounters", body.dump(), "application/json");
        if (!res) break;  // the daemon died under us: not acknowledged
        if (res->status == 201) {
          std::lock_guard<std::mutex> lock(mu);
          acknowledged.emplace_back(json::parse(res->body)["encounter_id"],
                                    key);
        }
      }
    });
    while (true) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      std::lock_guard<std::mutex> lock(mu);
      if (acknowledged.size() >= static_cast<size_t>(10 * (round + 1))) break;
    }
    daemon_->Kill();
    stop = true;
    writer.join();
    ASSERT_TRUE(daemon_->Start()) << daemon_->Log();
    client_ = std::make_unique<httplib::Client>("127.0.0.1", daemon_->port());
    for (const auto& [id, key] : acknowledged) {
      Reply enc = Send("GET", "/v1/encounters/" + std::to_string(id));
      ASSERT_EQ(enc.status, 200) << "lost encounter " << id;
      EXPECT_EQ(enc.body["frame_count"], 1);
      Reply recall =
          Post("/v1/recall", {{"task", "microwave"}, {"object_key", key}});
      EXPECT_EQ(recall.body["procedure"], json({"open-door"})) << key;
    }
  }
  EXPECT_GE(acknowledged.size(), 30u);
}

}  // namespace
}  // namespace iom::testing
