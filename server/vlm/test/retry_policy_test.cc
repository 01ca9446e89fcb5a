#include "server/vlm/retry_policy.h"

#include <gtest/gtest.h>

namespace iom::vlm {
namespace {

TEST(RetryPolicyTest, BackoffDoublesWithinJitterBoundsAndCaps) {
  for (double j : {0.0, 0.5, 0.999}) {
    for (int retry = 0; retry < 8; ++retry) {
      int64_t d = 100;
      for (int i = 0; i < retry; ++i) d = std::min<int64_t>(d * 2, 1000);
      const int64_t got = BackoffDelayMs(retry, 100, 1000, j);
      EXPECT_GE(got, d / 2);
      EXPECT_LE(got, d);
    }
  }
  EXPECT_EQ(BackoffDelayMs(0, 100, 1000, 0.0), 50);
  EXPECT_EQ(BackoffDelayMs(20, 100, 1000, 0.0), 500);
  EXPECT_EQ(BackoffDelayMs(3, 0, 0, 0.7), 0);
}

TEST(RetryPolicyTest, ParsesRetryAfterForms) {
  const int64_t now = 784111777000;  // Sun, 06 Nov 1994 08:49:37 GMT
  EXPECT_EQ(ParseRetryAfterMs("", "", now), std::nullopt);
  EXPECT_EQ(ParseRetryAfterMs("3", "", now), 3000);
  EXPECT_EQ(ParseRetryAfterMs("0", "", now), 0);
  EXPECT_EQ(ParseRetryAfterMs("3", "250", now), 250);  // ms header first
  EXPECT_EQ(ParseRetryAfterMs("Sun, 06 Nov 1994 08:49:47 GMT", "", now), 10000);
  EXPECT_EQ(ParseRetryAfterMs("Sun, 06 Nov 1994 08:49:27 GMT", "", now), 0);
  EXPECT_EQ(ParseRetryAfterMs("-5", "", now), std::nullopt);
  EXPECT_EQ(ParseRetryAfterMs("soon", "x", now), std::nullopt);
  EXPECT_EQ(ParseRetryAfterMs("1.5", "", now), std::nullopt);
}

TEST(RetryPolicyTest, OnlyTransientKindsAreRetryable) {
  EXPECT_TRUE(IsRetryableKind(FailureKind::kConnect));
  EXPECT_TRUE(IsRetryableKind(FailureKind::kHttp429));
  EXPECT_TRUE(IsRetryableKind(FailureKind::kHttp5xx));
  EXPECT_TRUE(IsRetryableKind(FailureKind::kTruncated));
  EXPECT_FALSE(IsRetryableKind(FailureKind::kGarbage));
  EXPECT_FALSE(IsRetryableKind(FailureKind::kOversize));
  EXPECT_FALSE(IsRetryableKind(FailureKind::kHttp4xx));
}

TEST(RetryPolicyTest, KindsHaveStableNames) {
  EXPECT_EQ(FailureKindName(FailureKind::kHttp5xx), "http_5xx");
  EXPECT_EQ(FailureKindName(FailureKind::kQueueTimeout), "queue_timeout");
  EXPECT_EQ(BreakerStateName(BreakerState::kHalfOpen), "half_open");
}

}  // namespace
}  // namespace iom::vlm
