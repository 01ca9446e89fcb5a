// The VLM client against a misbehaving mock: slow, trickling, dead,
// answering garbage, cut off or oversized, and under concurrent load. Every
// case must end in a clean Status by the call's deadline.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include "server/vlm/test/integration_fixture.h"

namespace iom::vlm::testing {
namespace {

using FaultTest = VlmIntegrationTest;
using std::chrono::milliseconds;
using std::chrono::steady_clock;

// Generous: the deadline plus slack for a loaded 2-core machine. The tests
// assert statuses; this bound only catches a call that ignores its deadline.
constexpr auto kSlack = milliseconds(1500);

TEST_F(FaultTest, SlowServerEndsInDeadlineExceededByTheDeadline) {
  ASSERT_EQ(mock_->Configure({{"latency_ms", 1500}}), 200);
  auto client = Client(Config());
  const auto start = steady_clock::now();
  auto got = client->Choose(DistillRequest(), In(300));
  EXPECT_EQ(got.status().code(), StatusCode::kDeadlineExceeded)
      << got.status().ToString();
  EXPECT_LT(steady_clock::now() - start, milliseconds(300) + kSlack);
  EXPECT_EQ(client->Stats().attempts, 1u);  // no retry without time left
  EXPECT_EQ(client->Stats().failures_of(FailureKind::kTimeout), 1u);
}

TEST_F(FaultTest, AttemptTimeoutIsRetriedWhileTheDeadlineAllows) {
  ASSERT_EQ(mock_->Configure({{"latency_ms", 1000}}), 200);
  VlmConfig config = Config();
  config.request_timeout_ms = 150;
  config.max_retries = 1;
  auto client = Client(config);
  auto got = client->Choose(DistillRequest(), In(5000));
  EXPECT_EQ(got.status().code(), StatusCode::kDeadlineExceeded);
  EXPECT_EQ(client->Stats().attempts, 2u);
}

TEST_F(FaultTest, TricklingBodyEndsAtTheDeadline) {
  ASSERT_EQ(mock_->Configure({{"trickle", 20}}), 200);
  auto client = Client(Config());
  const auto start = steady_clock::now();
  auto got = client->Choose(DistillRequest(), In(400));
  EXPECT_EQ(got.status().code(), StatusCode::kDeadlineExceeded)
      << got.status().ToString();
  EXPECT_LT(steady_clock::now() - start, milliseconds(400) + kSlack);
}

TEST_F(FaultTest, StalledTransferIsAbortedByTheLowSpeedLimit) {
  ASSERT_EQ(mock_->Configure({{"trickle", 400}}), 200);
  VlmConfig config = Config();
  // libcurl averages upload and download over a few seconds: a small
  // request (no frames) and a high limit make the stall show within ~1 s.
  config.low_speed_limit_bytes = 20000;
  config.low_speed_time_s = 1;
  config.max_retries = 0;
  auto client = Client(config);
  DistillationInput small = LatchedMicrowave();
  small.frames.clear();
  auto got = client->Choose(DistillRequest(small), In(8000));
  EXPECT_EQ(got.status().code(), StatusCode::kUnavailable)
      << got.status().ToString();
  EXPECT_EQ(client->Stats().failures_of(FailureKind::kStalled), 1u);
}

TEST_F(FaultTest, EveryKindOfGarbageIsRejectedAndNotRetried) {
  ASSERT_EQ(mock_->Configure({{"malformed_rate", 1.0}}), 200);
  auto client = Client(Config());
  constexpr int kKinds = 6;  // the mock cycles through six kinds
  for (int i = 0; i < kKinds; ++i) {
    auto got = client->Choose(DistillRequest(), In(5000));
    EXPECT_EQ(got.status().code(), StatusCode::kUnavailable) << i;
    EXPECT_NE(got.status().message().find("unusable answer"), std::string::npos)
        << got.status().message();
  }
  const ClientStats s = client->Stats();
  EXPECT_EQ(s.failures_of(FailureKind::kGarbage), kKinds);
  EXPECT_EQ(s.attempts, kKinds);
  EXPECT_EQ(MockStat("malformed"), kKinds);
}

TEST_F(FaultTest, TruncatedBodiesAreRetriedThenRejected) {
  ASSERT_EQ(mock_->Configure({{"truncate_rate", 1.0}}), 200);
  VlmConfig config = Config();
  config.max_retries = 1;
  auto client = Client(config);
  auto got = client->Choose(DistillRequest(), In(5000));
  EXPECT_EQ(got.status().code(), StatusCode::kUnavailable)
      << got.status().ToString();
  EXPECT_EQ(client->Stats().failures_of(FailureKind::kTruncated), 2u);
  // A healthy answer afterwards: the broken connection was not reused.
  ASSERT_EQ(mock_->Configure({{"truncate_rate", 0.0}}), 200);
  EXPECT_TRUE(client->Choose(DistillRequest(), In(5000)).ok());
}

TEST_F(FaultTest, OversizedBodiesAbortTheTransfer) {
  ASSERT_EQ(
      mock_->Configure({{"oversize_rate", 1.0}, {"oversize_bytes", 3 << 20}}),
      200);
  VlmConfig config = Config();
  config.max_response_bytes = 64 << 10;
  auto client = Client(config);
  auto got = client->Choose(DistillRequest(), In(5000));
  EXPECT_EQ(got.status().code(), StatusCode::kUnavailable);
  EXPECT_NE(got.status().message().find("larger than 65536"), std::string::npos)
      << got.status().message();
  EXPECT_EQ(client->Stats().failures_of(FailureKind::kOversize), 1u);
  EXPECT_EQ(client->Stats().attempts, 1u);

  // Under the cap the same padded body is valid JSON and accepted.
  config.max_response_bytes = 8 << 20;
  EXPECT_TRUE(Client(config)->Choose(DistillRequest(), In(5000)).ok());
}

TEST_F(FaultTest, RefusedConnectionIsUnavailableAfterRetries) {
  VlmConfig config = Config();
  config.base_url =
      "http://127.0.0.1:" + std::to_string(UnusedLoopbackPort()) + "/v1";
  auto client = Client(config);
  auto got = client->Choose(DistillRequest(), In(5000));
  EXPECT_EQ(got.status().code(), StatusCode::kUnavailable);
  EXPECT_NE(got.status().message().find("cannot connect"), std::string::npos);
  EXPECT_EQ(client->Stats().failures_of(FailureKind::kConnect), 3u);
}

TEST_F(FaultTest, PassedDeadlineFailsWithoutARequest) {
  auto client = Client(Config());
  EXPECT_EQ(client->Choose(DistillRequest(), In(-1)).status().code(),
            StatusCode::kDeadlineExceeded);
  EXPECT_EQ(client->Stats().attempts, 0u);
}

TEST_F(FaultTest, ConcurrencyLimitBoundsRequestsInFlight) {
  // Handlers of earlier tests' abandoned requests may still be sleeping in
  // the mock; they would count towards its max_in_flight.
  for (int i = 0; i < 500 && MockStat("in_flight") != 0; ++i) {
    std::this_thread::sleep_for(milliseconds(10));
  }
  ASSERT_TRUE(mock_->Reset());
  ASSERT_EQ(mock_->Configure({{"latency_ms", 100}}), 200);
  VlmConfig config = Config();
  config.max_concurrency = 2;
  auto client = Client(config);
  const ChoiceRequest req = DistillRequest();
  std::atomic<int> ok{0};
  std::vector<std::thread> threads;
  for (int i = 0; i < 6; ++i) {
    threads.emplace_back([&] {
      if (client->Choose(req, In(20000)).ok()) ++ok;
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(ok.load(), 6);
  EXPECT_LE(MockStat("max_in_flight"), 2);
  EXPECT_GE(MockStat("max_in_flight"), 1);
}

TEST_F(FaultTest, WaitingForASlotCountsAgainstTheDeadline) {
  ASSERT_EQ(mock_->Configure({{"latency_ms", 700}}), 200);
  VlmConfig config = Config();
  config.max_concurrency = 1;
  auto client = Client(config);
  const ChoiceRequest req = DistillRequest();
  Status first;
  std::thread holder([&] { first = client->Choose(req, In(20000)).status(); });
  while (client->Stats().in_flight == 0) std::this_thread::yield();

  const auto start = steady_clock::now();
  auto queued = client->Choose(req, In(200));
  EXPECT_EQ(queued.status().code(), StatusCode::kDeadlineExceeded);
  EXPECT_LT(steady_clock::now() - start, milliseconds(200) + kSlack);
  EXPECT_EQ(client->Stats().failures_of(FailureKind::kQueueTimeout), 1u);
  holder.join();
  EXPECT_TRUE(first.ok()) << first.ToString();
  EXPECT_EQ(MockStat("chat_requests"), 1);
}

}  // namespace
}  // namespace iom::vlm::testing
