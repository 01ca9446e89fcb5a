// A small evaluation end to end against a real iomd: IOM must recall, save
// operations on repeat encounters, and be deterministic under a seed.
#include <gtest/gtest.h>

#include <filesystem>

#include "proto/catalog_lookup.h"
#include "robot/sim/evaluator.h"
#include "robot/sim/report.h"
#include "tests/support/daemon_process.h"

namespace iom::sim {
namespace {

class EvalTest : public ::testing::Test {
 protected:
  std::string Start(const std::string& name) {
    const auto dir = std::filesystem::temp_directory_path() /
                     ("iom_sim_" + std::to_string(::getpid()) + "_" + name);
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    dirs_.push_back(dir);
    iom::testing::DaemonOptions options;
    options.data_dir = (dir / "data").string();
    options.log_path = (dir / "iomd.log").string();
    daemons_.push_back(std::make_unique<iom::testing::DaemonProcess>(options));
    EXPECT_TRUE(daemons_.back()->Start()) << daemons_.back()->Log();
    return daemons_.back()->url();
  }
  void TearDown() override {
    daemons_.clear();
    for (const auto& d : dirs_) std::filesystem::remove_all(d);
  }
  nlohmann::json Run(const std::string& url, const EvalConfig& config) {
    client::ClientOptions options;
    options.base_url = url;
    client::Client client(options);
    Evaluator evaluator(config, &client);
    std::vector<TaskReport> reports;
    for (const TaskPlan& plan : config.tasks) {
      StatusOr<TaskReport> r =
          evaluator.RunTask(*BuiltinTask(plan.task), plan.instances);
      EXPECT_TRUE(r.ok()) << r.status().ToString();
      reports.push_back(*r);
    }
    return ReportJson(config, reports);
  }

  std::vector<std::filesystem::path> dirs_;
  std::vector<std::unique_ptr<iom::testing::DaemonProcess>> daemons_;
};

TEST_F(EvalTest, IomRecallsAndSavesOperationsDeterministically) {
  EvalConfig config;
  config.tasks = {{"microwave", 6}, {"door", 6}};
  config.encounters = 3;
  // False hits depend on the drawn world: the recognizer confuses some
  // microwaves (docs/evaluation.md); seed 2's worlds have no confusable pair
  // since the sampler became Rng (seeds 1 and 4 do), and the assertion
  // below checks that recognition keeps it that way.
  config.seed = 2;
  config.difficulty = 0.3;
  nlohmann::json a = Run(Start("a"), config);
  for (const char* task : {"microwave", "door"}) {
    const nlohmann::json& t = a["tasks"][task];
    EXPECT_LE(t["IOM"]["ops"].get<double>(), t["Random"]["ops"].get<double>())
        << task << ": " << t.dump();
    EXPECT_GE(t["IOM"]["success"].get<double>(),
              t["Random"]["success"].get<double>());
    EXPECT_GT(t["IOM"]["recalled"].get<int>(), 0) << t.dump();
    const auto& rec = t["IOM"]["recognition"];
    EXPECT_EQ(rec["true_hits"].get<int>() + rec["misses"].get<int>() +
                  rec["false_hits"].get<int>() + rec["true_rejects"].get<int>(),
              18);
    EXPECT_EQ(rec["false_hits"], 0) << t.dump();
  }
  // A fresh daemon and the same seed give the same report.
  nlohmann::json b = Run(Start("b"), config);
  for (nlohmann::json* r : std::vector<nlohmann::json*>{&a, &b}) {
    for (auto& [task, t] : (*r)["tasks"].items()) t["IOM"].erase("recall_ms");
  }
  EXPECT_EQ(a, b);
}

}  // namespace
}  // namespace iom::sim
