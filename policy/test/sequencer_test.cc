#include "policy/sequencer.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "proto/catalog.h"
#include "proto/catalog_lookup.h"
#include "proto/rule_distiller.h"

namespace iom::policy {
namespace {

struct Episode {
  bool success = false;
  int ops = 0;
  int failures = 0;
};

// Runs the sequencer against the deterministic task model from `start`;
// `slip_at` makes those op indices fail as execution noise.
Episode RunEpisode(const Task& task, const WorldState& start,
                   const Procedure& k, ProcedureOrigin source,
                   std::vector<int> slip_at = {}) {
  SoftBiasSequencer seq(task, k, source);
  WorldState state = start;
  Episode episode;
  while (std::optional<std::string> op = seq.Next()) {
    const bool slip =
        std::find(slip_at.begin(), slip_at.end(), episode.ops) != slip_at.end();
    const bool ok = !slip && task.Apply(*task.OpIndex(*op), state);
    ++episode.ops;
    if (!ok) ++episode.failures;
    seq.Report(*op, ok ? Outcome::kSucceeded : Outcome::kFailed,
               task.GoalHolds(state));
  }
  episode.success = task.GoalHolds(state);
  return episode;
}

TEST(SequencerTest, RecoversFromEveryWrongProcedureOnEveryTask) {
  StatusOr<std::vector<Task>> tasks = BuiltinTasks();
  ASSERT_TRUE(tasks.ok());
  for (const Task& task : *tasks) {
    std::vector<Procedure> ks = task.procedures();
    ks.insert(ks.end(), task.probes().begin(), task.probes().end());
    for (const WorldState& s : task.hidden_states()) {
      for (const Procedure& k : ks) {
        for (ProcedureOrigin source :
             {ProcedureOrigin::kRecalled, ProcedureOrigin::kRandom}) {
          const Episode e = RunEpisode(task, s, k, source);
          EXPECT_TRUE(e.success)
              << task.name() << " " << task.DescribeState(s).dump()
              << " K=" << nlohmann::json(k).dump();
          EXPECT_LE(e.ops, 10) << task.name();
        }
      }
    }
  }
}

// What makes the next encounter cheap: a noise-free probe episode reveals
// the hidden state (or a set of states sharing κ) on every catalog task.
TEST(SequencerTest, AProbeEpisodeRevealsTheStateOnEveryTask) {
  StatusOr<std::vector<Task>> tasks = BuiltinTasks();
  ASSERT_TRUE(tasks.ok());
  for (const Task& task : *tasks) {
    for (const WorldState& s : task.hidden_states()) {
      SoftBiasSequencer seq(task, task.probes().front(),
                            ProcedureOrigin::kProbe);
      WorldState state = s;
      while (std::optional<std::string> op = seq.Next()) {
        const bool ok = task.Apply(*task.OpIndex(*op), state);
        seq.Report(*op, ok ? Outcome::kSucceeded : Outcome::kFailed,
                   task.GoalHolds(state));
      }
      ASSERT_TRUE(seq.goal_reached()) << task.name();
      const RuleDistillation d = DistillOutcomes(task, seq.log());
      EXPECT_TRUE(d.revealed)
          << task.name() << " " << task.DescribeState(s).dump() << ": "
          << d.reason;
      if (d.revealed) {
        EXPECT_EQ(d.optimal, task.optimal_for(s)) << task.name();
      }
    }
  }
}

TEST(SequencerTest, ACorrectProcedureRunsExactlyAsGiven) {
  StatusOr<std::vector<Task>> tasks = BuiltinTasks();
  ASSERT_TRUE(tasks.ok());
  for (const Task& task : *tasks) {
    for (const WorldState& s : task.hidden_states()) {
      for (const Procedure& k : task.optimal_for(s)) {
        const Episode e = RunEpisode(task, s, k, ProcedureOrigin::kRecalled);
        EXPECT_TRUE(e.success);
        EXPECT_EQ(e.ops, static_cast<int>(k.size())) << task.name();
        EXPECT_EQ(e.failures, 0);
      }
    }
  }
}

TEST(SequencerTest, ProbeThenRecoverCostsThePaperSequence) {
  const Task mw = *BuiltinTask("microwave");
  const WorldState latched = mw.hidden_states()[1];
  ASSERT_EQ(mw.DescribeState(latched)["latched"], true);
  SoftBiasSequencer seq(mw, {"open-door"}, ProcedureOrigin::kProbe);
  WorldState state = latched;
  std::vector<std::string> ran;
  while (auto op = seq.Next()) {
    ran.push_back(*op);
    const bool ok = mw.Apply(*mw.OpIndex(*op), state);
    seq.Report(*op, ok ? Outcome::kSucceeded : Outcome::kFailed);
  }
  // [open, release, open]: the paper's retry sequence.
  EXPECT_EQ(ran, (std::vector<std::string>{"open-door", "release-latch",
                                           "open-door"}));
  EXPECT_TRUE(seq.goal_reached());
  EXPECT_TRUE(seq.deviated());
}

TEST(SequencerTest, TrustedProcedureSurvivesASlippedGrasp) {
  const Task mw = *BuiltinTask("microwave");
  const WorldState free = mw.hidden_states()[0];
  // The recalled [open-door] slips once; the re-attempt succeeds and the
  // sequencer never releases a latch it knows is free.
  const Episode recalled =
      RunEpisode(mw, free, {"open-door"}, ProcedureOrigin::kRecalled, {0});
  EXPECT_TRUE(recalled.success);
  EXPECT_EQ(recalled.ops, 2);
  // An untrusted probe reads the same failure as evidence of the latch.
  const Episode probe =
      RunEpisode(mw, free, {"open-door"}, ProcedureOrigin::kProbe, {0});
  EXPECT_TRUE(probe.success);
  EXPECT_EQ(probe.ops, 3);
}

TEST(SequencerTest, IntegerTurnsRecoveredOneTwistAtATime) {
  const Task pen = *BuiltinTask("pen");
  for (const WorldState& s : pen.hidden_states()) {
    const Episode e =
        RunEpisode(pen, s, pen.probes().front(), ProcedureOrigin::kProbe);
    EXPECT_TRUE(e.success) << pen.DescribeState(s).dump();
  }
}

TEST(SequencerTest, TimesOutAfterTheOpBudget) {
  const Task mw = *BuiltinTask("microwave");
  SoftBiasSequencer seq(mw, {"open-door"}, ProcedureOrigin::kProbe,
                        SequencerOptions{.max_ops = 3});
  int ops = 0;
  while (auto op = seq.Next()) {
    seq.Report(*op, Outcome::kFailed, false);  // nothing ever works
    ++ops;
  }
  EXPECT_EQ(ops, 3);
  EXPECT_TRUE(seq.timed_out());
  EXPECT_FALSE(seq.goal_reached());
}

}  // namespace
}  // namespace iom::policy
