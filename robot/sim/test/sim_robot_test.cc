// The simulated robot in the robot's own encounter loop, against a real
// iomd: the camera renders the instance's present state, the executor
// changes it, kAtEnd records one frame of the state the episode leaves, and
// the after_recall hook's procedure is the one the robot runs and posts.
#include "robot/sim/sim_robot.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "proto/catalog_lookup.h"
#include "robot/encounter_runner.h"
#include "robot/sim/world.h"
#include "tests/support/daemon_process.h"

namespace iom::sim {
namespace {

class SimRobotTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("iom_sim_robot_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    iom::testing::DaemonOptions options;
    options.data_dir = (dir_ / "data").string();
    options.log_path = (dir_ / "iomd.log").string();
    daemon_ = std::make_unique<iom::testing::DaemonProcess>(options);
    ASSERT_TRUE(daemon_->Start()) << daemon_->Log();
    client::ClientOptions c;
    c.base_url = daemon_->url();
    client_ = std::make_unique<client::Client>(c);
  }
  void TearDown() override {
    daemon_.reset();
    std::filesystem::remove_all(dir_);
  }

  std::filesystem::path dir_;
  std::unique_ptr<iom::testing::DaemonProcess> daemon_;
  std::unique_ptr<client::Client> client_;
};

TEST_F(SimRobotTest, TheRobotLoopActsOnTheWorldAndPostsTheLeftState) {
  const Task task = *BuiltinTask("microwave");
  WorldConfig wc;
  wc.instances = 1;
  const SimInstance inst = MakeWorld(task, wc).front();
  Rng rng(5);
  SimulatedObject object{&task, &inst.appearance, RandomView(3, 0.2),
                         inst.start, 0.0, &rng};
  SimCamera camera(&object);
  SimExecutor executor(&object);
  const StatusOr<std::string> first = camera.Capture({});
  ASSERT_TRUE(first.ok());

  robot::RunnerOptions options;
  options.robot_id = "sim-test";
  options.max_frames = 1;
  options.frame_timing = robot::FrameTiming::kAtEnd;
  // The oracle procedure in place of the recall's: the loop must run it.
  const Procedure oracle = task.optimal_for(inst.start).front();
  bool hooked = false;
  options.after_recall = [&](const Task&, robot::EncounterReport& r) {
    hooked = true;
    r.procedure = oracle;
  };
  robot::EncounterRunner runner(options, client_.get(), &executor, &camera);
  StatusOr<robot::EncounterReport> report = runner.RunEncounter(task);
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  EXPECT_TRUE(hooked);
  EXPECT_EQ(report->procedure, oracle);
  EXPECT_TRUE(report->goal_reached);
  EXPECT_TRUE(task.GoalHolds(object.state));
  EXPECT_NE(object.state, inst.start);
  ASSERT_EQ(report->operations.size(), oracle.size());
  for (size_t i = 0; i < oracle.size(); ++i) {
    EXPECT_EQ(report->operations[i].op, oracle[i]);
    EXPECT_EQ(report->operations[i].outcome, Outcome::kSucceeded);
  }
  EXPECT_EQ(report->frames, 1);  // one, at the end
  ASSERT_EQ(report->delivery, robot::Delivery::kDelivered)
      << report->post_error;
  // The end frame is of the state left, not of the first frame's.
  const StatusOr<std::string> last = camera.Capture({});
  ASSERT_TRUE(last.ok());
  EXPECT_NE(*last, *first);
}

}  // namespace
}  // namespace iom::sim
