#include "proto/task.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "proto/catalog_lookup.h"
#include "proto/task_derive.h"

namespace iom {
namespace {

Task Load(const std::string& name) {
  StatusOr<Task> task = BuiltinTask(name);
  EXPECT_TRUE(task.ok()) << task.status().ToString();
  return *task;
}

WorldState State(const Task& task, const nlohmann::json& hidden) {
  for (const WorldState& s : task.hidden_states()) {
    if (task.DescribeState(s) == hidden) return s;
  }
  ADD_FAILURE() << "no hidden state " << hidden.dump();
  return task.hidden_states().front();
}

TEST(TaskTest, FailedOpChangesNothingAndSucceededOpAppliesEffects) {
  const Task mw = Load("microwave");
  WorldState latched = State(mw, {{"latched", true}});
  WorldState before = latched;
  EXPECT_FALSE(mw.Apply(*mw.OpIndex("open-door"), latched));
  EXPECT_EQ(latched, before);
  EXPECT_TRUE(mw.Apply(*mw.OpIndex("release-latch"), latched));
  EXPECT_TRUE(mw.Apply(*mw.OpIndex("open-door"), latched));
  EXPECT_TRUE(mw.GoalHolds(latched));
}

TEST(TaskTest, ExecutionStopsAtTheGoal) {
  const Task mw = Load("microwave");
  const Execution run = mw.Execute(State(mw, {{"latched", false}}),
                                   {"open-door", "release-latch", "open-door"});
  EXPECT_TRUE(run.reached_goal);
  EXPECT_EQ(run.outcomes.size(), 1u);
}

TEST(TaskTest, KappaPerHiddenStateMatchesThePaper) {
  const Task mw = Load("microwave");
  EXPECT_EQ(mw.optimal_for(State(mw, {{"latched", false}})),
            std::vector<Procedure>{{"open-door"}});
  EXPECT_EQ(mw.optimal_for(State(mw, {{"latched", true}})),
            (std::vector<Procedure>{{"release-latch", "open-door"}}));
  const Task door = Load("door");
  EXPECT_EQ(door.optimal_for(State(door, {{"turns_clockwise", false}})),
            (std::vector<Procedure>{{"turn-counterclockwise", "open-door"}}));
}

TEST(TaskTest, RedundancyCountsDroppableOps) {
  const Task mw = Load("microwave");
  const WorldState free = State(mw, {{"latched", false}});
  const WorldState latched = State(mw, {{"latched", true}});
  // The paper's example: [release, open] on an unlatched microwave has no
  // retry yet is redundant.
  EXPECT_EQ(mw.redundancy({"release-latch", "open-door"}, free), 1);
  EXPECT_EQ(mw.redundancy({"open-door"}, free), 0);
  EXPECT_EQ(mw.redundancy({"release-latch", "open-door"}, latched), 0);
  // A retry sequence: the failed first open is droppable.
  EXPECT_EQ(mw.redundancy({"open-door", "release-latch", "open-door"}, latched),
            1);
  EXPECT_EQ(mw.redundancy({"open-door"}, latched), std::nullopt);
}

// The paper's Table of example encounters and their K°(p).
TEST(TaskTest, TrainingConditionsMatchThePaperTable) {
  struct Row {
    std::string task;
    std::vector<ExecutedOp> log;
    std::vector<Procedure> expected;
  };
  const Outcome F = Outcome::kFailed, S = Outcome::kSucceeded;
  const std::vector<Row> rows = {
      {"microwave",
       {{"open-door", F}, {"release-latch", S}, {"open-door", S}},
       {{"open-door"}}},
      {"door",
       {{"turn-clockwise", F}, {"turn-counterclockwise", S}, {"open-door", S}},
       {{"turn-clockwise", "open-door"}}},
      {"bottle",
       {{"lift-cap", F}, {"unscrew-cap", S}, {"lift-cap", S}},
       {{"lift-cap"}}},
      {"cabinet",
       {{"pull-drawer", F}, {"release-latch", S}, {"pull-drawer", S}},
       {{"pull-drawer"}}},
  };
  for (const Row& row : rows) {
    EXPECT_EQ(Load(row.task).training_conditions(row.log), row.expected)
        << row.task;
  }
  // Without a retry the condition is the sequence itself.
  EXPECT_EQ(Load("microwave")
                .training_conditions({{"release-latch", S}, {"open-door", S}}),
            (std::vector<Procedure>{{"release-latch", "open-door"}}));
}

TEST(TaskTest, PaperProbesAreUncoveringAndOthersAreNot) {
  const Task mw = Load("microwave");
  EXPECT_TRUE(mw.IsUncovering({"open-door"}));
  // [release, open] succeeds either way and reveals nothing.
  EXPECT_FALSE(mw.IsUncovering({"release-latch", "open-door"}));
  const Task door = Load("door");
  EXPECT_TRUE(door.IsUncovering({"turn-clockwise", "open-door"}));
  EXPECT_TRUE(door.IsUncovering({"turn-counterclockwise", "open-door"}));
}

TEST(TaskTest, IntegerTurnsAreStoredExactly) {
  const Task pen = Load("pen");
  // Derived: one procedure per hidden turn count.
  EXPECT_EQ(pen.procedures(),
            (std::vector<Procedure>{{"pull-cap"},
                                    {"twist-cap", "pull-cap"},
                                    {"twist-cap", "twist-cap", "pull-cap"}}));
  EXPECT_EQ(pen.optimal_for(State(pen, {{"turns_needed", 2}})),
            (std::vector<Procedure>{{"twist-cap", "twist-cap", "pull-cap"}}));
  // No candidate uncovers N, so the probe interleaves pulls and twists.
  ASSERT_EQ(pen.probes().size(), 1u);
  EXPECT_TRUE(pen.IsUncovering(pen.probes()[0]));
  EXPECT_EQ(pen.probes()[0], (Procedure{"pull-cap", "twist-cap", "pull-cap"}));
}

TEST(TaskTest, OrderImmaterialOpsGiveSeveralOptimalProcedures) {
  StatusOr<Task> task = Task::FromJsonText(R"({
    "name": "two-latches", "instruction": "open the box",
    "variables": {"top": {"values": [false, true], "hidden": true},
                  "bottom": {"values": [false, true], "hidden": true},
                  "open": {"values": [false, true]}},
    "operations": {
      "release-top": {"effects": {"top": false}},
      "release-bottom": {"effects": {"bottom": false}},
      "open-lid": {"requires": {"top": false, "bottom": false},
                   "effects": {"open": true}}},
    "goal": {"open": true}})");
  ASSERT_TRUE(task.ok()) << task.status().ToString();
  const auto kappa =
      task->optimal_for(State(*task, {{"top", true}, {"bottom", true}}));
  EXPECT_EQ(kappa, (std::vector<Procedure>{
                       {"release-top", "release-bottom", "open-lid"},
                       {"release-bottom", "release-top", "open-lid"}}));
  // Outcomes cannot tell which single latch is engaged, so no probe
  // uncovers the state; the derived probe is the candidate that works from
  // every state.
  EXPECT_FALSE(task->IsUncovering(task->probes().front()));
  for (const WorldState& s : task->hidden_states()) {
    EXPECT_TRUE(task->Execute(s, task->probes().front()).reached_goal);
  }
}

TEST(TaskTest, PersistingVariablesCarryOverToTheNextEncounter) {
  const Task safe = Load("safe");
  const WorldState locked =
      State(safe, {{"locked", true}, {"turns_needed", 2}});
  const Procedure run = {"turn-handle", "enter-code", "turn-handle",
                         "turn-handle", "pull-door"};
  std::vector<ExecutedOp> log;
  for (const std::string& op : run) log.push_back({op, Outcome::kSucceeded});
  log[0].outcome = Outcome::kFailed;  // the handle did not move: locked
  const WorldState left = safe.StateAfter(locked, log);
  EXPECT_TRUE(safe.GoalHolds(left));
  const WorldState next = safe.NextEncounterStart(locked, left);
  // Unlocked stays unlocked; the door and handle were reset.
  EXPECT_EQ(safe.DescribeState(next, true), (nlohmann::json{{"locked", false},
                                                            {"turns_needed", 2},
                                                            {"handle", 0},
                                                            {"open", false}}));
  EXPECT_EQ(
      safe.optimal_for(next),
      (std::vector<Procedure>{{"turn-handle", "turn-handle", "pull-door"}}));
}

TEST(TaskTest, DerivedSetsForTwoHiddenVariables) {
  const Task window = Load("window");
  EXPECT_EQ(window.hidden_states().size(), 4u);
  EXPECT_EQ(window.procedures().size(), 4u);
  ASSERT_FALSE(window.probes().empty());
  EXPECT_TRUE(window.IsUncovering(window.probes()[0]));
}

TEST(TaskTest, JsonRoundTripKeepsTheModel) {
  for (const char* name : {"microwave", "door", "pen", "safe", "window"}) {
    const Task task = Load(name);
    StatusOr<Task> again = Task::FromJson(task.ToJson());
    ASSERT_TRUE(again.ok()) << name << ": " << again.status().ToString();
    EXPECT_EQ(again->ToJson(), task.ToJson()) << name;
    EXPECT_EQ(again->hidden_states(), task.hidden_states()) << name;
  }
}

TEST(TaskTest, ParseStateRoundTrip) {
  const Task safe = Load("safe");
  for (const WorldState& s : safe.hidden_states()) {
    StatusOr<WorldState> parsed = safe.ParseState(safe.DescribeState(s, true));
    ASSERT_TRUE(parsed.ok());
    EXPECT_EQ(*parsed, s);
  }
  EXPECT_FALSE(safe.ParseState({{"locked", 3}}).ok());
}

}  // namespace
}  // namespace iom
