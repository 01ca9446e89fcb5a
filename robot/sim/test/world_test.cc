#include "robot/sim/world.h"

#include <gtest/gtest.h>

#include "proto/catalog_lookup.h"
#include "robot/sim/evaluator.h"
#include "robot/sim/report.h"

namespace iom::sim {
namespace {

WorldConfig Config(int instances, uint64_t seed, double lookalike = 0) {
  WorldConfig c;
  c.instances = instances;
  c.seed = seed;
  c.lookalike_share = lookalike;
  return c;
}

TEST(WorldTest, SameSeedSameWorld) {
  const Task door = *BuiltinTask("door");
  const auto a = MakeWorld(door, Config(30, 5));
  const auto b = MakeWorld(door, Config(30, 5));
  const auto c = MakeWorld(door, Config(30, 6));
  ASSERT_EQ(a.size(), 30u);
  int differ = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].start, b[i].start);
    differ += a[i].start != c[i].start;
  }
  EXPECT_GT(differ, 0);
  // Both hidden states occur under the uniform prior.
  int cw = 0;
  for (const auto& inst : a) cw += door.DescribeState(inst.start)["turns_clockwise"] == true;
  EXPECT_GT(cw, 5);
  EXPECT_LT(cw, 25);
}

TEST(WorldTest, LookAlikesAliasEarlierInstances) {
  const Task mw = *BuiltinTask("microwave");
  const auto world =
      MakeWorld(mw, Config(40, 3, 0.5));
  int aliases = 0;
  for (const auto& inst : world) {
    if (inst.looks_like < 0) continue;
    ++aliases;
    EXPECT_LT(inst.looks_like, inst.index);
  }
  EXPECT_GT(aliases, 5);
}

TEST(WorldTest, NoiseMakesOpsFailWithoutChangingState) {
  const Task mw = *BuiltinTask("microwave");
  std::mt19937_64 rng(1);
  WorldState s = mw.hidden_states()[0];  // unlatched
  const WorldState before = s;
  EXPECT_FALSE(ExecuteOp(mw, "open-door", s, 1.0, rng));
  EXPECT_EQ(s, before);
  EXPECT_TRUE(ExecuteOp(mw, "open-door", s, 0.0, rng));
  EXPECT_EQ(RenderStateOf(mw, s).open, 1.0);
}

TEST(EvaluatorTest, OfflineVariantsAreDeterministicAndGtIsCheaper) {
  EvalConfig config;
  config.encounters = 5;
  config.variants = {"Random", "GT"};
  config.seed = 9;
  const Task mw = *BuiltinTask("microwave");
  Evaluator a(config, nullptr), b(config, nullptr);
  const TaskReport ra = *a.RunTask(mw, 30);
  const TaskReport rb = *b.RunTask(mw, 30);
  EXPECT_EQ(ReportJson(config, {ra}), ReportJson(config, {rb}));
  const double random = ra.variants.at("Random").RepeatOps();
  const double gt = ra.variants.at("GT").RepeatOps();
  EXPECT_LT(gt, random);
  EXPECT_GT(ra.variants.at("GT").RepeatSuccess(), 0.9);
  // GT cannot beat the minimum: one op for a free latch, two for a latched.
  EXPECT_GE(gt, 1.0);
}

}  // namespace
}  // namespace iom::sim
