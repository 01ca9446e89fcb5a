#include "server/vlm/circuit_breaker.h"

#include <gtest/gtest.h>

namespace iom::vlm {
namespace {

TEST(CircuitBreakerTest, OpensAfterConsecutiveFailuresOnly) {
  FakeClock clock;
  CircuitBreaker breaker(3, 1000, clock);
  for (int i = 0; i < 2; ++i) {
    ASSERT_TRUE(breaker.Allow());
    breaker.RecordFailure();
  }
  ASSERT_TRUE(breaker.Allow());
  breaker.RecordSuccess();  // resets the run
  for (int i = 0; i < 2; ++i) {
    ASSERT_TRUE(breaker.Allow());
    breaker.RecordFailure();
  }
  EXPECT_EQ(breaker.state(), BreakerState::kClosed);
  ASSERT_TRUE(breaker.Allow());
  breaker.RecordFailure();
  EXPECT_EQ(breaker.state(), BreakerState::kOpen);
  EXPECT_EQ(breaker.times_opened(), 1u);
  EXPECT_FALSE(breaker.Allow());
  EXPECT_EQ(breaker.RemainingOpenMs(), 1000);
}

TEST(CircuitBreakerTest, HalfOpenAdmitsOneTrialAndClosesOnSuccess) {
  FakeClock clock;
  CircuitBreaker breaker(1, 500, clock);
  ASSERT_TRUE(breaker.Allow());
  breaker.RecordFailure();
  clock.AdvanceMs(499);
  EXPECT_FALSE(breaker.Allow());
  clock.AdvanceMs(1);
  EXPECT_EQ(breaker.state(), BreakerState::kHalfOpen);
  EXPECT_TRUE(breaker.Allow());   // the trial
  EXPECT_FALSE(breaker.Allow());  // only one at a time
  breaker.RecordSuccess();
  EXPECT_EQ(breaker.state(), BreakerState::kClosed);
  EXPECT_TRUE(breaker.Allow());
  EXPECT_TRUE(breaker.Allow());
}

TEST(CircuitBreakerTest, FailedTrialReopensForAnotherPeriod) {
  FakeClock clock;
  CircuitBreaker breaker(2, 100, clock);
  for (int i = 0; i < 2; ++i) {
    ASSERT_TRUE(breaker.Allow());
    breaker.RecordFailure();
  }
  clock.AdvanceMs(100);
  ASSERT_TRUE(breaker.Allow());
  breaker.RecordFailure();  // a single failed trial is enough
  EXPECT_EQ(breaker.state(), BreakerState::kOpen);
  EXPECT_EQ(breaker.times_opened(), 2u);
  EXPECT_FALSE(breaker.Allow());
  clock.AdvanceMs(100);
  EXPECT_TRUE(breaker.Allow());
}

TEST(CircuitBreakerTest, LateFailureWhileOpenDoesNotExtendThePeriod) {
  FakeClock clock;
  CircuitBreaker breaker(1, 100, clock);
  ASSERT_TRUE(breaker.Allow());
  ASSERT_TRUE(breaker.Allow());  // two attempts in flight
  breaker.RecordFailure();
  clock.AdvanceMs(60);
  breaker.RecordFailure();  // the second one finishes late
  EXPECT_EQ(breaker.RemainingOpenMs(), 40);
}

}  // namespace
}  // namespace iom::vlm
