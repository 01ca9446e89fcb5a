// The VLM client against the real mock process: answers, what goes on the
// wire, authentication, retries and the circuit breaker.
#include <gtest/gtest.h>

#include <mutex>
#include <vector>

#include "proto/base64.h"
#include "server/vlm/test/integration_fixture.h"

namespace iom::vlm::testing {
namespace {

using ClientTest = VlmIntegrationTest;
using std::chrono::milliseconds;

TEST_F(ClientTest, DistillsTheProcedureTheEncounterRevealed) {
  auto client = Client(Config());
  auto latched = client->Choose(DistillRequest(), In(5000));
  ASSERT_TRUE(latched.ok()) << latched.status().ToString();
  EXPECT_EQ(*latched, Choice::Index(1));  // release-latch, open-door

  DistillationInput unlatched = LatchedMicrowave();
  unlatched.operations = {{"open-door", Outcome::kSucceeded}};
  auto open = client->Choose(DistillRequest(unlatched), In(5000));
  ASSERT_TRUE(open.ok()) << open.status().ToString();
  EXPECT_EQ(*open, Choice::Index(0));

  const ClientStats s = client->Stats();
  EXPECT_EQ(s.calls, 2u);
  EXPECT_EQ(s.successes, 2u);
  EXPECT_EQ(s.attempts, 2u);
  EXPECT_EQ(MockStat("distill_requests"), 2);
}

TEST_F(ClientTest, SendsAnOpenAiRequestWithSchemaAndKeyframes) {
  auto client = Client(Config());
  ASSERT_TRUE(client->Choose(DistillRequest(), In(5000)).ok());
  const nlohmann::json sent = mock_->LastRequest();
  ASSERT_TRUE(sent.is_object());
  EXPECT_EQ(sent["model"], "mock-model");
  EXPECT_EQ(sent["response_format"]["type"], "json_schema");
  EXPECT_EQ(sent["response_format"]["json_schema"]["schema"]["properties"]
                ["choice"]["enum"],
            nlohmann::json({0, 1}));
  const auto& content = sent["messages"][1]["content"];
  int images = 0;
  for (const auto& part : content) {
    if (part["type"] != "image_url") continue;
    ++images;
    const std::string url = part["image_url"]["url"];
    ASSERT_EQ(url.rfind("data:image/jpeg;base64,", 0), 0u);
    EXPECT_TRUE(Base64Decode(url.substr(23)).ok());
  }
  EXPECT_EQ(images, 6);  // PromptLimits::max_keyframes of 10 frames
}

TEST_F(ClientTest, ToleratesFencedAnswers) {
  ASSERT_EQ(mock_->Configure({{"fence", true}}), 200);
  auto got = Client(Config())->Choose(DistillRequest(), In(5000));
  ASSERT_TRUE(got.ok()) << got.status().ToString();
  EXPECT_EQ(*got, Choice::Index(1));
}

TEST_F(ClientTest, RecallPicksTheSameInstanceOrNone) {
  RecallInput in;
  in.instruction = "open the cabinet";
  in.query_image = ColourJpeg(200, 30, 30);  // red
  in.candidate_images = {ColourJpeg(30, 30, 200), ColourJpeg(190, 35, 40),
                         ColourJpeg(30, 200, 30)};
  auto req = BuildRecallRequest(in, PromptLimits{});
  ASSERT_TRUE(req.ok());
  auto client = Client(Config());
  auto hit = client->Choose(*req, In(5000));
  ASSERT_TRUE(hit.ok()) << hit.status().ToString();
  EXPECT_EQ(*hit, Choice::Index(1));

  in.query_image = ColourJpeg(230, 220, 20);  // yellow: none of them
  auto miss = client->Choose(*BuildRecallRequest(in, PromptLimits{}), In(5000));
  ASSERT_TRUE(miss.ok()) << miss.status().ToString();
  EXPECT_TRUE(miss->is_none());
  EXPECT_EQ(MockStat("recall_requests"), 2);
}

TEST_F(ClientTest, WrongAnswersAreValidAnswers) {
  // The paper's ~12% door case: a wrong but well-formed procedure is the
  // caller's to recover from, not a transport error.
  ASSERT_EQ(mock_->Configure({{"wrong_rate", 1.0}}), 200);
  auto got = Client(Config())->Choose(DistillRequest(), In(5000));
  ASSERT_TRUE(got.ok()) << got.status().ToString();
  EXPECT_EQ(*got, Choice::Index(0));
  EXPECT_EQ(MockStat("wrong"), 1);
}

TEST_F(ClientTest, SendsTheBearerTokenAndReportsBadOnes) {
  ASSERT_EQ(mock_->Configure({{"api_key", "sk-test-123"}}), 200);
  VlmConfig good = Config();
  good.api_key = "sk-test-123";
  EXPECT_TRUE(Client(good)->Choose(DistillRequest(), In(5000)).ok());

  VlmConfig bad = Config();
  bad.api_key = "sk-wrong";
  auto client = Client(bad);
  auto got = client->Choose(DistillRequest(), In(5000));
  EXPECT_EQ(got.status().code(), StatusCode::kUnauthenticated);
  EXPECT_EQ(client->Stats().attempts, 1u);  // not retried
  EXPECT_EQ(client->Stats().failures_of(FailureKind::kHttp4xx), 1u);
  EXPECT_EQ(Client(Config())->ListModels(In(5000)).status().code(),
            StatusCode::kUnauthenticated);
  EXPECT_EQ(MockStat("unauthorized"), 2);
}

TEST_F(ClientTest, ListsModels) {
  auto models = Client(Config())->ListModels(In(5000));
  ASSERT_TRUE(models.ok()) << models.status().ToString();
  EXPECT_EQ(*models, std::vector<std::string>{"iom-mock-vlm"});
}

TEST_F(ClientTest, RetriesServerErrorsThenSucceeds) {
  ASSERT_EQ(mock_->Configure({{"fail_next", 2}, {"http_status", 500}}), 200);
  VlmConfig config = Config();
  config.max_retries = 3;
  auto client = Client(config);
  auto got = client->Choose(DistillRequest(), In(10000));
  ASSERT_TRUE(got.ok()) << got.status().ToString();
  EXPECT_EQ(*got, Choice::Index(1));
  const ClientStats s = client->Stats();
  EXPECT_EQ(s.attempts, 3u);
  EXPECT_EQ(s.retries, 2u);
  EXPECT_EQ(s.failures_of(FailureKind::kHttp5xx), 2u);
  EXPECT_EQ(MockStat("injected_errors"), 2);
}

TEST_F(ClientTest, GivesUpAfterMaxRetries) {
  ASSERT_EQ(mock_->Configure({{"error_rate", 1.0}, {"http_status", 503}}), 200);
  auto client = Client(Config());
  auto got = client->Choose(DistillRequest(), In(10000));
  EXPECT_EQ(got.status().code(), StatusCode::kUnavailable);
  EXPECT_NE(got.status().message().find("HTTP 503"), std::string::npos);
  EXPECT_EQ(client->Stats().attempts, 3u);
}

// Records the backoff delays the client asks for, and sleeps them.
struct SleepRecorder {
  std::mutex mu;
  std::vector<int64_t> delays;
  VlmClient::SleepFn Fn() {
    return [this](milliseconds d) {
      {
        std::lock_guard<std::mutex> lock(mu);
        delays.push_back(d.count());
      }
      std::this_thread::sleep_for(d);
    };
  }
};

TEST_F(ClientTest, HonoursRetryAfterOn429UpToTheCap) {
  ASSERT_EQ(mock_->Configure(
                {{"fail_next", 1}, {"http_status", 429}, {"retry_after", 30}}),
            200);
  VlmConfig config = Config();
  config.retry_after_cap_ms = 150;
  SleepRecorder sleeps;
  auto client = Client(config, SystemClock::Get(), sleeps.Fn());
  auto got = client->Choose(DistillRequest(), In(10000));
  ASSERT_TRUE(got.ok()) << got.status().ToString();
  EXPECT_EQ(sleeps.delays, std::vector<int64_t>{150});  // 30 s, capped
  EXPECT_EQ(client->Stats().failures_of(FailureKind::kHttp429), 1u);

  // Without Retry-After the jittered backoff applies: [5, 10] ms.
  ASSERT_EQ(mock_->Configure({{"fail_next", 1}, {"retry_after", -1}}), 200);
  sleeps.delays.clear();
  ASSERT_TRUE(client->Choose(DistillRequest(), In(10000)).ok());
  ASSERT_EQ(sleeps.delays.size(), 1u);
  EXPECT_GE(sleeps.delays[0], 5);
  EXPECT_LE(sleeps.delays[0], 10);
}

TEST_F(ClientTest, DoesNotSleepPastTheDeadlineForRetryAfter) {
  ASSERT_EQ(mock_->Configure(
                {{"fail_next", 1}, {"http_status", 429}, {"retry_after", 30}}),
            200);
  VlmConfig config = Config();
  config.retry_after_cap_ms = 60000;
  SleepRecorder sleeps;
  auto client = Client(config, SystemClock::Get(), sleeps.Fn());
  auto got = client->Choose(DistillRequest(), In(2000));
  EXPECT_EQ(got.status().code(), StatusCode::kResourceExhausted);
  EXPECT_TRUE(sleeps.delays.empty());
  EXPECT_EQ(client->Stats().attempts, 1u);
}

TEST_F(ClientTest, BreakerOpensAfterFailuresAndHalfOpensLater) {
  FakeClock clock(SystemClock::Get().NowMs());
  VlmConfig config = Config();
  config.max_retries = 0;
  config.breaker_failure_threshold = 3;
  config.breaker_open_ms = 60000;
  auto client = Client(config, clock);
  ASSERT_EQ(mock_->Configure({{"error_rate", 1.0}}), 200);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(
        client->Choose(DistillRequest(), clock.NowMs() + 5000).status().code(),
        StatusCode::kUnavailable);
  }
  EXPECT_EQ(client->Stats().breaker_state, BreakerState::kOpen);
  auto rejected = client->Choose(DistillRequest(), clock.NowMs() + 5000);
  EXPECT_EQ(rejected.status().code(), StatusCode::kUnavailable);
  EXPECT_NE(rejected.status().message().find("circuit open"),
            std::string::npos);
  EXPECT_EQ(MockStat("chat_requests"), 3);  // never reached the server
  EXPECT_EQ(client->Stats().failures_of(FailureKind::kBreakerOpen), 1u);

  // Half-open: one failed trial re-opens it ...
  clock.AdvanceMs(60000);
  EXPECT_EQ(client->Stats().breaker_state, BreakerState::kHalfOpen);
  EXPECT_FALSE(client->Choose(DistillRequest(), clock.NowMs() + 5000).ok());
  EXPECT_EQ(MockStat("chat_requests"), 4);
  EXPECT_EQ(client->Stats().breaker_state, BreakerState::kOpen);
  EXPECT_EQ(client->Stats().breaker_opened, 2u);

  // ... and a successful one closes it.
  ASSERT_EQ(mock_->Configure({{"error_rate", 0.0}}), 200);
  clock.AdvanceMs(60000);
  auto trial = client->Choose(DistillRequest(), clock.NowMs() + 5000);
  ASSERT_TRUE(trial.ok()) << trial.status().ToString();
  EXPECT_EQ(client->Stats().breaker_state, BreakerState::kClosed);
  EXPECT_TRUE(client->Choose(DistillRequest(), clock.NowMs() + 5000).ok());
}

TEST_F(ClientTest, MockReportsBadPromptsAsInvalidArgument) {
  ChoiceRequest req;
  req.schema_name = "other";
  req.user_parts = {ContentPart::Text("What is in this picture?")};
  req.num_candidates = 2;
  auto got = Client(Config())->Choose(req, In(5000));
  EXPECT_EQ(got.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(MockStat("bad_requests"), 1);
}

}  // namespace
}  // namespace iom::vlm::testing
