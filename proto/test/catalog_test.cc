// Every catalog task, every hidden state: the probe plus a recovery reveals
// the state, and the distilled K̂ then succeeds with c = 0.
#include "proto/catalog.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "proto/rule_distiller.h"
#include "proto/task_derive.h"

namespace iom {
namespace {

// Runs `probe` from `start`, then completes along a shortest path: the log an
// uncovering first encounter produces.
std::vector<ExecutedOp> ProbeThenRecover(const Task& task,
                                         const WorldState& start,
                                         const Procedure& probe) {
  std::vector<ExecutedOp> log;
  WorldState state = start;
  for (const std::string& op : probe) {
    if (task.GoalHolds(state)) break;
    const bool ok = task.Apply(*task.OpIndex(op), state);
    log.push_back({op, ok ? Outcome::kSucceeded : Outcome::kFailed});
  }
  if (!task.GoalHolds(state)) {
    const auto rest = ShortestCompletions(task, state, 1);
    EXPECT_FALSE(rest.empty());
    for (const std::string& op : rest.front()) {
      EXPECT_TRUE(task.Apply(*task.OpIndex(op), state));
      log.push_back({op, Outcome::kSucceeded});
    }
  }
  return log;
}

TEST(CatalogTest, ShipsThePaperTasksAndAdaManipsOthers) {
  StatusOr<std::vector<Task>> tasks = BuiltinTasks();
  ASSERT_TRUE(tasks.ok()) << tasks.status().ToString();
  std::vector<std::string> names;
  for (const Task& t : *tasks) names.push_back(t.name());
  EXPECT_EQ(names,
            (std::vector<std::string>{"bottle", "cabinet", "coffee-machine",
                                      "door", "lamp", "microwave", "pen",
                                      "pressure-cooker", "safe", "window"}));
}

TEST(CatalogTest, PaperTasksMatchTheTableOfProcedureSets) {
  StatusOr<std::vector<Task>> tasks = BuiltinTasks();
  ASSERT_TRUE(tasks.ok());
  std::map<std::string, std::pair<std::vector<Procedure>, Procedure>> table = {
      {"microwave",
       {{{"open-door"}, {"release-latch", "open-door"}}, {"open-door"}}},
      {"door",
       {{{"turn-clockwise", "open-door"},
         {"turn-counterclockwise", "open-door"}},
        {"turn-clockwise", "open-door"}}},
      {"bottle", {{{"lift-cap"}, {"unscrew-cap", "lift-cap"}}, {"lift-cap"}}},
      {"cabinet",
       {{{"pull-drawer"}, {"release-latch", "pull-drawer"}}, {"pull-drawer"}}},
  };
  for (const Task& t : *tasks) {
    auto row = table.find(t.name());
    if (row == table.end()) continue;
    EXPECT_EQ(t.procedures(), row->second.first) << t.name();
    EXPECT_EQ(t.probes().front(), row->second.second) << t.name();
    EXPECT_EQ(t.hidden_states().size(), 2u) << t.name();
  }
}

TEST(CatalogTest, DistilledProcedureIsOptimalFromEveryHiddenState) {
  StatusOr<std::vector<Task>> tasks = BuiltinTasks();
  ASSERT_TRUE(tasks.ok());
  for (const Task& task : *tasks) {
    for (const Procedure& probe : task.probes()) {
      for (const WorldState& s : task.hidden_states()) {
        const std::string where =
            task.name() + " " + task.DescribeState(s).dump();
        const auto log = ProbeThenRecover(task, s, probe);
        const RuleDistillation d = DistillOutcomes(task, log);
        ASSERT_TRUE(d.revealed) << where << ": " << d.reason;
        const Execution run = task.Execute(s, d.procedure);
        EXPECT_TRUE(run.reached_goal) << where;
        EXPECT_EQ(run.failures, 0) << where;
        EXPECT_EQ(task.redundancy(d.procedure, s), 0) << where;
        EXPECT_EQ(task.optimal_for(s), d.optimal) << where;
      }
    }
  }
}

TEST(CatalogTest, LoadsADirectoryAndNamesTheBadFile) {
  const auto dir = std::filesystem::temp_directory_path() / "iom_catalog_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  StatusOr<std::vector<Task>> builtin = BuiltinTasks();
  ASSERT_TRUE(builtin.ok());
  std::ofstream(dir / "microwave.json") << builtin->front().ToJson().dump();
  StatusOr<std::vector<Task>> loaded = LoadTaskDir(dir.string());
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  EXPECT_EQ(loaded->size(), 1u);
  std::ofstream(dir / "broken.json") << "{\"name\": \"x\"}";
  loaded = LoadTaskDir(dir.string());
  ASSERT_FALSE(loaded.ok());
  EXPECT_NE(loaded.status().message().find("broken.json"), std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace iom
