#include "server/distill/distiller.h"

#include <gtest/gtest.h>

#include "proto/catalog_lookup.h"

namespace iom::distill {
namespace {

const Outcome S = Outcome::kSucceeded;
const Outcome F = Outcome::kFailed;
const Outcome U = Outcome::kUnknown;

class PlanTest : public ::testing::Test {
 protected:
  Task mw_ = *BuiltinTask("microwave");
  DistillPlan Run(std::vector<ExecutedOp> log, VlmMode mode, bool vlm) {
    return PlanDistillation(mw_, log, mw_.hidden_states(), mode, vlm);
  }
};

TEST_F(PlanTest, RevealingOutcomesAreDistilledByRule) {
  for (VlmMode mode : {VlmMode::kNever, VlmMode::kFallback}) {
    const DistillPlan p = Run(
        {{"open-door", F}, {"release-latch", S}, {"open-door", S}}, mode, true);
    EXPECT_EQ(p.action, DistillPlan::Action::kDone);
    EXPECT_EQ(p.rule.procedure, (Procedure{"release-latch", "open-door"}));
  }
}

TEST_F(PlanTest, AlwaysQueuesTheVlmButKeepsTheRuleForComparison) {
  const DistillPlan p = Run({{"open-door", S}}, VlmMode::kAlways, true);
  EXPECT_EQ(p.action, DistillPlan::Action::kQueueVlm);
  EXPECT_TRUE(p.rule_ran);
  EXPECT_TRUE(p.rule.revealed);
}

TEST_F(PlanTest, NoOutcomesGoToTheVlmOrAreSkipped) {
  EXPECT_EQ(Run({{"open-door", U}}, VlmMode::kFallback, true).action,
            DistillPlan::Action::kQueueVlm);
  EXPECT_EQ(Run({{"open-door", U}}, VlmMode::kFallback, false).action,
            DistillPlan::Action::kSkip);
  EXPECT_EQ(Run({{"open-door", U}}, VlmMode::kNever, true).action,
            DistillPlan::Action::kSkip);
  EXPECT_EQ(Run({}, VlmMode::kAlways, false).action,
            DistillPlan::Action::kSkip);
}

TEST_F(PlanTest, UnrevealingOutcomesFallBackToTheVlm) {
  const std::vector<ExecutedOp> log = {{"release-latch", S}, {"open-door", S}};
  EXPECT_EQ(Run(log, VlmMode::kFallback, true).action,
            DistillPlan::Action::kQueueVlm);
  const DistillPlan skipped = Run(log, VlmMode::kNever, true);
  EXPECT_EQ(skipped.action, DistillPlan::Action::kSkip);
  EXPECT_NE(skipped.reason.find("not revealed"), std::string::npos);
}

TEST(VlmModeTest, ParsesNames) {
  EXPECT_EQ(*ParseVlmMode("fallback"), VlmMode::kFallback);
  EXPECT_FALSE(ParseVlmMode("sometimes").ok());
  EXPECT_EQ(VlmModeName(VlmMode::kAlways), "always");
}

}  // namespace
}  // namespace iom::distill
