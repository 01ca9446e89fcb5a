#include "proto/rule_distiller.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "proto/catalog_lookup.h"

namespace iom {
namespace {

const Outcome S = Outcome::kSucceeded;
const Outcome F = Outcome::kFailed;
const Outcome U = Outcome::kUnknown;

Task Load(const std::string& name) {
  StatusOr<Task> task = BuiltinTask(name);
  EXPECT_TRUE(task.ok()) << task.status().ToString();
  return *task;
}

TEST(RuleDistillerTest, FailedProbeRevealsTheLatch) {
  const Task mw = Load("microwave");
  const auto d = DistillOutcomes(
      mw, {{"open-door", F}, {"release-latch", S}, {"open-door", S}});
  ASSERT_TRUE(d.revealed) << d.reason;
  EXPECT_EQ(d.procedure, (Procedure{"release-latch", "open-door"}));
  EXPECT_EQ(d.consistent.size(), 1u);
}

TEST(RuleDistillerTest, RevelationNotCompletionDecides) {
  // The encounter failed the task (gave up after the probe) but still
  // revealed the state: same K̂ as a success.
  const Task mw = Load("microwave");
  const auto d = DistillOutcomes(mw, {{"open-door", F}});
  ASSERT_TRUE(d.revealed);
  EXPECT_EQ(d.procedure, (Procedure{"release-latch", "open-door"}));
}

TEST(RuleDistillerTest, ARedundantButSuccessfulRunRevealsNothing) {
  const Task mw = Load("microwave");
  const auto d = DistillOutcomes(mw, {{"release-latch", S}, {"open-door", S}});
  EXPECT_FALSE(d.revealed);
  EXPECT_EQ(d.consistent.size(), 2u);
  EXPECT_TRUE(d.procedure.empty());
}

TEST(RuleDistillerTest, FailureContradictedBySameOpIsNoise) {
  const Task mw = Load("microwave");
  // A slipped grasp: open fails, then open succeeds with nothing between.
  const auto d = DistillOutcomes(mw, {{"open-door", F}, {"open-door", S}});
  ASSERT_TRUE(d.revealed) << d.reason;
  EXPECT_EQ(d.noise, std::vector<size_t>{0});
  EXPECT_EQ(d.procedure, Procedure{"open-door"});
}

TEST(RuleDistillerTest, FailureFollowedByAStateChangeIsEvidence) {
  const Task door = Load("door");
  const auto d = DistillOutcomes(
      door,
      {{"turn-clockwise", F}, {"turn-counterclockwise", S}, {"open-door", S}});
  ASSERT_TRUE(d.revealed);
  EXPECT_TRUE(d.noise.empty());
  EXPECT_EQ(d.procedure, (Procedure{"turn-counterclockwise", "open-door"}));
}

TEST(RuleDistillerTest, UnknownOutcomesAreNotEvidence) {
  const Task mw = Load("microwave");
  EXPECT_FALSE(DistillOutcomes(mw, {{"open-door", U}}).revealed);
  const auto d = DistillOutcomes(mw, {{"open-door", U}, {"open-door", F}});
  ASSERT_TRUE(d.revealed);
  EXPECT_EQ(d.procedure, (Procedure{"release-latch", "open-door"}));
}

TEST(RuleDistillerTest, ContradictoryLogIsNotRevealed) {
  const Task mw = Load("microwave");
  const auto d = DistillOutcomes(
      mw, {{"release-latch", S}, {"open-door", F}, {"release-latch", F}});
  EXPECT_FALSE(d.revealed);
  EXPECT_NE(d.reason.find("contradict"), std::string::npos);
}

TEST(RuleDistillerTest, IntegerTurnCountIsRecovered) {
  const Task pen = Load("pen");
  const auto d = DistillOutcomes(pen, {{"pull-cap", F},
                                       {"twist-cap", S},
                                       {"pull-cap", F},
                                       {"twist-cap", S},
                                       {"pull-cap", S}});
  ASSERT_TRUE(d.revealed) << d.reason;
  EXPECT_EQ(d.procedure, (Procedure{"twist-cap", "twist-cap", "pull-cap"}));
}

TEST(RuleDistillerTest, PartialRevelationOfTwoVariables) {
  const Task window = Load("window");
  // Slide-left failing leaves (locked, left), (locked, right), (free, right).
  const auto d = DistillOutcomes(window, {{"slide-left", F}});
  EXPECT_FALSE(d.revealed);
  EXPECT_EQ(d.consistent.size(), 3u);
}

TEST(RuleDistillerTest, NarrowedStartCandidatesForPersistingState) {
  const Task safe = Load("safe");
  std::vector<WorldState> unlocked;
  for (const WorldState& s : safe.hidden_states()) {
    if (safe.DescribeState(s)["locked"] == false) unlocked.push_back(s);
  }
  const auto d = DistillOutcomes(safe,
                                 {{"turn-handle", S},
                                  {"pull-door", F},
                                  {"turn-handle", S},
                                  {"pull-door", S}},
                                 unlocked);
  ASSERT_TRUE(d.revealed) << d.reason;
  EXPECT_EQ(d.procedure,
            (Procedure{"turn-handle", "turn-handle", "pull-door"}));
}

}  // namespace
}  // namespace iom
