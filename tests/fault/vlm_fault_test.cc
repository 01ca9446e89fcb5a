// VLM faults at the daemon: a VLM that refuses connections, never answers,
// trickles its bytes, rate-limits (429 + Retry-After), fails (500, 503),
// babbles, cuts its body short or sends far too much. For each, against the
// real iomd and the mock VLM:
//  - recall with VLM verification answers within its deadline (plus a
//    generous margin), falling back to appearance;
//  - an encounter that needs the VLM is acknowledged at once (pending), and
//    its job ends (given up after its attempts) within the job's bound,
//    with the encounter intact;
//  - SIGTERM with that job's VLM call in flight still exits 0 promptly.
// (A crash with a job pending is in tests/integration/daemon_vlm_test.cc
// and the crash loop.)
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "tests/fault/fault_fixture.h"
#include "tests/support/loopback.h"

namespace iom::testing {
namespace {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

struct VlmFault {
  const char* name;
  std::vector<std::string> mock_args;  // empty name list: no mock (refused)
  bool refused = false;
};

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

class VlmFaultTest : public FaultTest,
                     public ::testing::WithParamInterface<VlmFault> {};

// Deadlines the daemon is given, and the margin the test allows on top
// (a loaded CI machine, sanitizers): behaviour, not timing.
constexpr int kRecallDeadlineMs = 800;
constexpr int kDistillDeadlineMs = 3000;
constexpr double kMarginS = 8.0;

TEST_P(VlmFaultTest, NoRequestWaitsPastItsDeadlineAndNoEncounterIsLost) {
  const VlmFault& fault = GetParam();
  std::unique_ptr<MockVlmProcess> mock;
  std::string base_url;
  if (fault.refused) {
    base_url = "http://127.0.0.1:" + std::to_string(UnusedLoopbackPort()) + "/v1";
  } else {
    mock = std::make_unique<MockVlmProcess>((dir_ / "mock.log").string(),
                                            fault.mock_args);
    ASSERT_TRUE(mock->Start());
    base_url = mock->base_url();
  }
  StartDaemon({"--vlm-base-url", base_url, "--vlm-model", "mock-vlm",
               "--recall-verifier", "vlm", "--recall-vlm-deadline-ms",
               std::to_string(kRecallDeadlineMs), "--distill-vlm-deadline-ms",
               std::to_string(kDistillDeadlineMs), "--vlm-timeout-ms", "2000",
               "--vlm-max-retries", "1", "--job-max-attempts", "1",
               "--shutdown-drain-ms", "2000"});
  // A known instance, distilled by the rule distiller (no VLM).
  Reply known = Post("/v1/encounters",
                     {{"task", "lamp"},
                      {"first_frame", Image(SceneJpeg(31, 0))},
                      {"operations", Ops({{"press-switch", "succeeded"}})},
                      {"success", true}});
  ASSERT_EQ(known.status, 201) << known.raw;

  Clock::time_point t0 = Clock::now();
  Reply recall = Post("/v1/recall",
                      {{"task", "lamp"}, {"image", Image(SceneJpeg(31, 1))}});
  const double recall_s = Seconds(t0);
  ASSERT_EQ(recall.status, 200) << recall.raw;
  EXPECT_EQ(recall.body["verifier"]["status"], "fallback") << recall.raw;
  EXPECT_TRUE(recall.body["hit"]) << recall.raw;
  EXPECT_LT(recall_s, kRecallDeadlineMs / 1000.0 + kMarginS);

  t0 = Clock::now();
  Reply posted = Post("/v1/encounters", UnlabelledEncounter("vlm-fault", 2, 7));
  const double post_s = Seconds(t0);
  ASSERT_EQ(posted.status, 201) << posted.raw;
  EXPECT_EQ(posted.body["distillation"], "pending");
  EXPECT_LT(post_s, kMarginS);  // the post never waits for the VLM
  const std::string path =
      "/v1/encounters/" +
      std::to_string(posted.body["encounter_id"].get<int64_t>());

  // One attempt, bounded by the distillation deadline, then given up.
  t0 = Clock::now();
  json enc;
  while (Seconds(t0) < kDistillDeadlineMs / 1000.0 + 2 * kMarginS) {
    enc = Send("GET", path).body;
    if (enc.value("distillation", "") != "pending") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_EQ(enc["distillation"], "failed") << enc.dump();
  EXPECT_EQ(enc["frame_count"], 2);
  EXPECT_EQ(enc["operations"].size(), 3u);
  EXPECT_TRUE(CheckDatabase(DbPath()).empty());

  // Shut down with a VLM call in flight (a second job): exits 0, promptly.
  ASSERT_EQ(
      Post("/v1/encounters", UnlabelledEncounter("in-flight", 1, 8)).status,
      201);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  t0 = Clock::now();
  EXPECT_EQ(daemon_->Stop(), 0) << daemon_->Log();
  EXPECT_LT(Seconds(t0), kDistillDeadlineMs / 1000.0 + 2.0 + kMarginS);
  // Still there after the restart; the interrupted job resumes (and fails
  // again against the same VLM) rather than vanishing.
  ASSERT_TRUE(daemon_->Start());
  client_ = NewClient();
  Reply again = Send("GET", path);
  EXPECT_EQ(again.body["frame_count"], 2) << again.raw;
  std::printf("vlm-fault %s: recall %.2fs (deadline %.1fs) post %.2fs\n",
              fault.name, recall_s, kRecallDeadlineMs / 1000.0, post_s);
}

INSTANTIATE_TEST_SUITE_P(
    Faults, VlmFaultTest,
    ::testing::Values(
        VlmFault{"refused", {}, true},
        VlmFault{"no_answer", {"--latency-ms", "60000"}},
        VlmFault{"trickle", {"--trickle", "300"}},
        VlmFault{"rate_limited",
                 {"--error-rate", "1", "--http-status", "429", "--retry-after",
                  "1"}},
        VlmFault{"server_error", {"--error-rate", "1", "--http-status", "500"}},
        VlmFault{"unavailable", {"--error-rate", "1", "--http-status", "503"}},
        VlmFault{"garbage", {"--malformed-rate", "1"}},
        VlmFault{"truncated", {"--truncate-rate", "1"}},
        VlmFault{"oversized",
                 {"--oversize-rate", "1", "--oversize-bytes", "8388608"}}),
    [](const ::testing::TestParamInfo<VlmFault>& info) {
      return std::string(info.param.name);
    });

}  // namespace
}  // namespace iom::testing
