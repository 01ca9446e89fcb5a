#include "server/http/limits.h"

#include <gtest/gtest.h>

#include <thread>

namespace iom::http {
namespace {

using std::chrono::milliseconds;

TEST(AuthFailureLimiterTest, LimitsAfterNFailuresAndRecovers) {
  FakeClock clock;
  AuthFailureLimiter limiter(3, 100, &clock);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(limiter.RetryAfterSeconds("10.0.0.1"), 0);
    limiter.RecordFailure("10.0.0.1");
  }
  int wait = limiter.RetryAfterSeconds("10.0.0.1");
  EXPECT_GE(wait, 1);
  EXPECT_LE(wait, 20);  // one attempt back per 60/3 s
  EXPECT_EQ(limiter.RetryAfterSeconds("10.0.0.2"), 0);  // per address
  clock.AdvanceMs(int64_t(wait) * 1000);
  EXPECT_EQ(limiter.RetryAfterSeconds("10.0.0.1"), 0);
  limiter.RecordFailure("10.0.0.1");
  EXPECT_GE(limiter.RetryAfterSeconds("10.0.0.1"), 1);
  clock.AdvanceMs(60'000);
  EXPECT_EQ(limiter.RetryAfterSeconds("10.0.0.1"), 0);
}

TEST(AuthFailureLimiterTest, BoundedTableForgetsRecoveredAddresses) {
  FakeClock clock;
  AuthFailureLimiter limiter(2, 2, &clock);
  limiter.RecordFailure("a");
  limiter.RecordFailure("b");
  limiter.RecordFailure("c");  // full, nobody recovered: not tracked
  EXPECT_EQ(limiter.tracked(), 2u);
  limiter.RecordFailure("c");
  EXPECT_EQ(limiter.RetryAfterSeconds("c"), 0);  // fails open
  clock.AdvanceMs(120'000);
  limiter.RecordFailure("c");  // a and b recovered: swept
  EXPECT_EQ(limiter.tracked(), 1u);
}

TEST(AuthFailureLimiterTest, ZeroDisables) {
  FakeClock clock;
  AuthFailureLimiter limiter(0, 10, &clock);
  for (int i = 0; i < 100; ++i) limiter.RecordFailure("a");
  EXPECT_EQ(limiter.RetryAfterSeconds("a"), 0);
}

TEST(WorkLimiterTest, AdmitsQueuesAndRefuses) {
  metrics::Gauge inflight, queued;
  WorkLimiter limiter(1, 1, &inflight, &queued);
  EXPECT_TRUE(limiter.WouldAdmit());
  ASSERT_EQ(limiter.Acquire(milliseconds(0)), WorkLimiter::Result::kAdmitted);
  EXPECT_EQ(inflight.Value(), 1);
  EXPECT_TRUE(limiter.WouldAdmit());  // queue room
  EXPECT_EQ(limiter.Acquire(milliseconds(1)), WorkLimiter::Result::kTimedOut);

  WorkLimiter::Result waiter_result{};
  std::thread waiter(
      [&] { waiter_result = limiter.Acquire(milliseconds(60'000)); });
  while (limiter.queued() == 0) std::this_thread::yield();
  EXPECT_EQ(queued.Value(), 1);
  EXPECT_FALSE(limiter.WouldAdmit());
  EXPECT_EQ(limiter.Acquire(milliseconds(60'000)),
            WorkLimiter::Result::kQueueFull);
  limiter.Release();  // hands the slot to the waiter
  waiter.join();
  EXPECT_EQ(waiter_result, WorkLimiter::Result::kAdmitted);
  EXPECT_EQ(limiter.inflight(), 1u);
  EXPECT_EQ(queued.Value(), 0);
  limiter.Release();
  EXPECT_EQ(inflight.Value(), 0);
}

}  // namespace
}  // namespace iom::http
