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
  Rng rng(1);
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

namespace iom::sim {
namespace {

TEST(SeedTest, MixSeedFoldsLeftToRightWithOneMix) {
  EXPECT_EQ(MixSeed(1, 2, 3), MixSeed(MixSeed(1, 2), 3));
  EXPECT_EQ(MixSeed(1, 2, 3, 4), MixSeed(MixSeed(MixSeed(1, 2), 3), 4));
  EXPECT_NE(MixSeed(1, 2), MixSeed(2, 1));
  // FNV-1a of "a" (the published test vector): the same on every platform.
  EXPECT_EQ(NameSeed("a"), 0xaf63dc4c8601ec8cULL);
}

TEST(SeedTest, WeightedDrawsFollowTheWeights) {
  Rng rng(42);
  int counts[3] = {0, 0, 0};
  for (int i = 0; i < 4000; ++i) ++counts[rng.Weighted({0.0, 1.0, 3.0})];
  EXPECT_EQ(counts[0], 0);  // weight 0: never
  EXPECT_GT(counts[2], 2 * counts[1]);
  EXPECT_LT(counts[2], 4 * counts[1]);
  EXPECT_EQ(rng.Weighted({0.0, 0.0}), 0u);  // nothing to draw
}

}  // namespace
}  // namespace iom::sim
