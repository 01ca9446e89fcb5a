// VLM-backed distillation and recall against the mock VLM, a real HTTP
// server on loopback: the durable job end to end, jobs surviving a crash,
// and a dead, slow or babbling VLM costing neither encounters nor recall.
#include <thread>

#include "tests/integration/daemon_fixture.h"

namespace iom::testing {
namespace {

using json = nlohmann::json;

class DaemonVlmTest : public DaemonTest {
 protected:
  void StartMock(std::vector<std::string> args = {}) {
    mock_ = std::make_unique<MockVlmProcess>((dir_ / "mock.log").string(),
                                             std::move(args));
    ASSERT_TRUE(mock_->Start());
  }
  void StartWithVlm(std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"--vlm-base-url", mock_->base_url(),
                                     "--vlm-model", "mock-vlm"};
    args.insert(args.end(), extra.begin(), extra.end());
    StartDaemon(args);
  }
  void ConfigureMock(const json& config) {
    httplib::Client c("127.0.0.1", mock_->port());
    auto res = c.Post("/_mock/config", config.dump(), "application/json");
    ASSERT_TRUE(res && res->status == 200) << (res ? res->body : "no answer");
  }
  // An encounter as a robot without outcome sensing posts it: op names,
  // frames and actions only.
  Reply PostUnlabelled(const std::string& key) {
    return Post("/v1/encounters",
                {{"task", "microwave"},
                 {"object_key", key},
                 {"first_frame", Image(SceneJpeg(5, 0, 320, 240))},
                 {"frames", {Image(SceneJpeg(5, 1, 320, 240))}},
                 {"operations",
                  {{{"op", "open-door"}},
                   {{"op", "release-latch"}},
                   {{"op", "open-door"}}}},
                 {"actions", {{0.0, 0.1}, {0.2, 0.3}, {0.4, 0.5}}},
                 {"success", true}});
  }
  // Polls the encounter until its distillation leaves "pending".
  json WaitDistilled(int64_t encounter, int seconds = 60) {
    json enc;
    for (int i = 0; i < seconds * 10; ++i) {
      enc = Send("GET", "/v1/encounters/" + std::to_string(encounter)).body;
      if (enc.value("distillation", "") != "pending") return enc;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return enc;
  }

  std::unique_ptr<MockVlmProcess> mock_;
};

TEST_F(DaemonVlmTest, DistillationJobEndToEnd) {
  StartMock();
  StartWithVlm();
  Reply posted = PostUnlabelled("mw-vlm");
  ASSERT_EQ(posted.status, 201) << posted.raw;
  EXPECT_EQ(posted.body["distillation"], "pending");
  const json done = WaitDistilled(posted.body["encounter_id"]);
  EXPECT_EQ(done["distillation"], "done") << done.dump();
  EXPECT_EQ(done["procedure"], json({"release-latch", "open-door"}));
  EXPECT_EQ(done["job"]["state"], "done");
  Reply recall =
      Post("/v1/recall", {{"task", "microwave"}, {"object_key", "mw-vlm"}});
  EXPECT_EQ(recall.body["kind"], "recalled");
  EXPECT_EQ(recall.body["procedure"], json({"release-latch", "open-door"}));
  Reply inst =
      Send("GET", "/v1/instances/" +
                      std::to_string(posted.body["instance_id"].get<int>()));
  EXPECT_EQ(inst.body["procedures"]["microwave"]["source"], "vlm");
  EXPECT_EQ(inst.body["procedures"]["microwave"]["model"], "mock-vlm");
}

TEST_F(DaemonVlmTest, OutcomesGoToTheRuleDistillerNotTheVlm) {
  StartMock();
  StartWithVlm();
  Reply posted =
      Post("/v1/encounters", {{"task", "microwave"},
                              {"object_key", "rule"},
                              {"operations", Ops({{"open-door", "succeeded"}})},
                              {"success", true}});
  EXPECT_EQ(posted.body["distillation"], "done");
  httplib::Client c("127.0.0.1", mock_->port());
  auto stats = c.Get("/_mock/stats");
  ASSERT_TRUE(stats);
  EXPECT_NE(stats->body.find("\"chat_requests\":0"), std::string::npos)
      << stats->body;
}

TEST_F(DaemonVlmTest, PendingJobsSurviveACrashAndResume) {
  StartMock({"--error-rate", "1"});
  StartWithVlm({"--job-max-attempts", "50"});
  Reply posted = PostUnlabelled("crash");
  ASSERT_EQ(posted.status, 201);
  daemon_->Kill();  // with the job queued or mid-retry
  ConfigureMock({{"error_rate", 0}});
  ASSERT_TRUE(daemon_->Start()) << daemon_->Log();
  client_ = std::make_unique<httplib::Client>("127.0.0.1", daemon_->port());
  const json done = WaitDistilled(posted.body["encounter_id"]);
  EXPECT_EQ(done["distillation"], "done") << done.dump();
  EXPECT_EQ(done["procedure"], json({"release-latch", "open-door"}));
}

TEST_F(DaemonVlmTest, AVlmThatBabblesIsGivenUpAndTheEncounterKept) {
  StartMock({"--malformed-rate", "1"});
  StartWithVlm({"--job-max-attempts", "2", "--vlm-max-retries", "0"});
  Reply posted = PostUnlabelled("garbage");
  ASSERT_EQ(posted.status, 201);
  const json failed = WaitDistilled(posted.body["encounter_id"], 90);
  EXPECT_EQ(failed["distillation"], "failed") << failed.dump();
  EXPECT_NE(failed["detail"].get<std::string>().find("gave up"),
            std::string::npos);
  EXPECT_EQ(failed["operations"].size(), 3u);  // the encounter is all there
  EXPECT_EQ(failed["frame_count"], 2);
}

TEST_F(DaemonVlmTest, RecallVerificationUsesTheVlmAndFallsBackWhenSlow) {
  StartMock();
  StartWithVlm({"--recall-verifier", "vlm", "--recall-vlm-deadline-ms", "500"});
  ASSERT_EQ(Post("/v1/encounters",
                 {{"task", "lamp"},
                  {"first_frame", Image(SceneJpeg(21, 0))},
                  {"operations", Ops({{"press-switch", "succeeded"}})},
                  {"success", true}})
                .status,
            201);
  Reply verified = Post("/v1/recall",
                        {{"task", "lamp"}, {"image", Image(SceneJpeg(21, 1))}});
  ASSERT_EQ(verified.status, 200) << verified.raw;
  EXPECT_EQ(verified.body["verifier"]["status"], "ok") << verified.raw;
  EXPECT_TRUE(verified.body["hit"]);

  ConfigureMock({{"latency_ms", 5000}});
  Reply fallback = Post("/v1/recall",
                        {{"task", "lamp"}, {"image", Image(SceneJpeg(21, 2))}});
  ASSERT_EQ(fallback.status, 200);
  EXPECT_EQ(fallback.body["verifier"]["status"], "fallback") << fallback.raw;
  EXPECT_TRUE(fallback.body["hit"]);  // appearance alone still decides

  mock_->Kill();  // a dead VLM: same
  Reply dead = Post("/v1/recall",
                    {{"task", "lamp"}, {"image", Image(SceneJpeg(21, 1))}});
  EXPECT_EQ(dead.body["verifier"]["status"], "fallback");
  EXPECT_TRUE(dead.body["hit"]);
}

}  // namespace
}  // namespace iom::testing
