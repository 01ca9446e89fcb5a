#include "server/vlm/concurrency_limiter.h"

#include <gtest/gtest.h>

#include <thread>

namespace iom::vlm {
namespace {

using std::chrono::milliseconds;
using std::chrono::steady_clock;

TEST(ConcurrencyLimiterTest, WaitEndsAtTheDeadlineWhenFull) {
  ConcurrencyLimiter limiter(2);
  ConcurrencyLimiter::Permit a(limiter, steady_clock::now());
  ConcurrencyLimiter::Permit b(limiter, steady_clock::now());
  ASSERT_TRUE(a.held());
  ASSERT_TRUE(b.held());
  EXPECT_EQ(limiter.in_flight(), 2);
  const auto start = steady_clock::now();
  ConcurrencyLimiter::Permit c(limiter, start + milliseconds(20));
  EXPECT_FALSE(c.held());
  EXPECT_LT(steady_clock::now() - start, milliseconds(5000));  // generous
  EXPECT_EQ(limiter.waiting(), 0);
}

TEST(ConcurrencyLimiterTest, ReleaseWakesAWaiter) {
  ConcurrencyLimiter limiter(1);
  ASSERT_TRUE(limiter.AcquireUntil(steady_clock::now()));
  bool got = false;
  std::thread waiter([&] {
    got = limiter.AcquireUntil(steady_clock::now() + milliseconds(10000));
  });
  while (limiter.waiting() == 0) std::this_thread::yield();
  limiter.Release();
  waiter.join();
  EXPECT_TRUE(got);
  EXPECT_EQ(limiter.in_flight(), 1);
  limiter.Release();
  EXPECT_EQ(limiter.in_flight(), 0);
}

}  // namespace
}  // namespace iom::vlm
