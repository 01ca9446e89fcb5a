#include "policy/encoding.h"

#include <gtest/gtest.h>

#include "proto/catalog_lookup.h"

namespace iom::policy {
namespace {

TEST(EncodingTest, CanonicalTextRoundTrip) {
  const Procedure k = {"release-latch", "open-door"};
  EXPECT_EQ(CanonicalText(k), "[release-latch, open-door]");
  EXPECT_EQ(*ParseCanonicalText(" [release-latch,open-door] "), k);
  EXPECT_TRUE(ParseCanonicalText("[]")->empty());
  EXPECT_FALSE(ParseCanonicalText("release-latch").ok());
  EXPECT_FALSE(ParseCanonicalText("[a,]").ok());
  EXPECT_FALSE(ParseCanonicalText("[a,,b]").ok());
}

TEST(EncodingTest, OneHotOverCandidates) {
  const Task mw = *BuiltinTask("microwave");
  EXPECT_EQ(OneHot(mw, {"release-latch", "open-door"}),
            (std::vector<float>{0, 1, 0}));
  EXPECT_EQ(OneHot(mw, {"open-door", "open-door"}),
            (std::vector<float>{0, 0, 1}));
}

}  // namespace
}  // namespace iom::policy
