// The iom-robot binary: its help and usage errors, a dry run from a video
// file with a scripted executor (probe, then recall), and an outage: the
// encounter is spooled with the locally cached task's probe, and
// `iom-robot flush` delivers it once.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "robot/test/robot_fixture.h"

namespace iom::robot {
namespace {

using testing::RunRobot;

class RobotCliTest : public testing::RobotTest {
 protected:
  void SetUp() override {
    RobotTest::SetUp();
    ASSERT_TRUE(testing::WriteCoilVideo(Path("approach.avi"), 7, 10));
    testing::WriteFile(Path("latched.json"), R"({"state": {"latched": true}})");
  }
  std::vector<std::string> DryRun(const std::string& url) {
    return {"run",          "--dry-run",
            "--server",     url,
            "--task",       "microwave",
            "--camera",     Path("approach.avi"),
            "--executor",   "script:" + Path("latched.json"),
            "--spool",      Path("spool"),
            "--robot-id",   "r7",
            "--retries",    "0",
            "--max-frames", "2"};
  }
  nlohmann::json Json(const testing::CommandResult& r) {
    nlohmann::json j = nlohmann::json::parse(r.out, nullptr, false);
    EXPECT_TRUE(j.is_object()) << "stdout: " << r.out << "\nstderr: " << r.err;
    return j;
  }
  static std::vector<std::string> Ops(const nlohmann::json& report) {
    std::vector<std::string> out;
    for (const auto& op : report["operations"]) {
      out.push_back(op["op"].get<std::string>() + ":" +
                    op["outcome"].get<std::string>());
    }
    return out;
  }
  // An address where nothing listens.
  std::string DeadUrl() const { return nobody_.url(); }

  testing::RefusingPort nobody_;
};

TEST_F(RobotCliTest, HelpAndUsageErrors) {
  testing::CommandResult help = RunRobot({"run", "--help"});
  EXPECT_EQ(help.exit_code, 0);
  for (const char* flag :
       {"--server", "--task", "--camera", "--executor", "--token", "--spool",
        "--robot-id", "--op-timeout-ms", "--max-frames", "--dry-run"}) {
    EXPECT_NE(help.out.find(flag), std::string::npos) << flag;
  }
  EXPECT_EQ(RunRobot({}).exit_code, 2);
  EXPECT_EQ(RunRobot({"run", "--task", "microwave"}).exit_code, 2);

  std::vector<std::string> missing = DryRun(DeadUrl());
  missing[7] = Path("nowhere.avi");  // --camera
  testing::CommandResult no_camera = RunRobot(missing);
  EXPECT_EQ(no_camera.exit_code, 2);
  EXPECT_NE(no_camera.err.find("nowhere.avi: no such file"), std::string::npos)
      << no_camera.err;

  std::vector<std::string> live = DryRun(DeadUrl());
  live[9] = "exec:./skills/{op}.sh";  // --executor
  testing::CommandResult not_dry = RunRobot(live);
  EXPECT_EQ(not_dry.exit_code, 2);
  EXPECT_NE(not_dry.err.find("--dry-run needs --executor script:FILE"),
            std::string::npos)
      << not_dry.err;
}

TEST_F(RobotCliTest, DryRunProbesThenRecalls) {
  const std::string url = StartDaemon();
  testing::CommandResult first = RunRobot(DryRun(url));
  ASSERT_EQ(first.exit_code, 0) << first.err;
  nlohmann::json a = Json(first);
  EXPECT_EQ(a["source"], "probe");
  EXPECT_EQ(a["task_origin"], "daemon");
  EXPECT_EQ(Ops(a), (std::vector<std::string>{"open-door:failed",
                                              "release-latch:succeeded",
                                              "open-door:succeeded"}));
  EXPECT_EQ(a["delivery"], "delivered");
  EXPECT_EQ(a["frames"], 2);
  EXPECT_EQ(a["encounter"]["procedure"],
            nlohmann::json({"release-latch", "open-door"}));

  testing::CommandResult second = RunRobot(DryRun(url));
  ASSERT_EQ(second.exit_code, 0) << second.err;
  nlohmann::json b = Json(second);
  EXPECT_EQ(b["source"], "recalled");
  EXPECT_EQ(b["recall"]["instance_id"], a["encounter"]["instance_id"]);
  EXPECT_EQ(Ops(b), (std::vector<std::string>{"release-latch:succeeded",
                                              "open-door:succeeded"}));
  EXPECT_EQ(b["spool_pending"], 0);
}

TEST_F(RobotCliTest, ExecSkillsWithAnOpTimeout) {
  const std::string url = StartDaemon();
  std::filesystem::create_directories(Path("skills"));
  testing::WriteFile(Path("skills/open-door.sh"),
                     "#!/bin/sh\n[ -f \"$1/unlatched\" ] && exit 0\nexit 1\n",
                     true);
  testing::WriteFile(Path("skills/release-latch.sh"),
                     "#!/bin/sh\ntouch \"$1/unlatched\"\nsleep 30\n", true);
  std::vector<std::string> args = DryRun(url);
  args.erase(args.begin() + 1);  // not a dry run
  args[8] = "exec:" + Path("skills") + "/{op}.sh " + dir_.string();
  // Every op may take 10 minutes but release-latch, which hangs, 1.5 s (time to
  // start and act first).
  for (const char* extra :
       {"--op-timeout-ms", "600000", "--op-timeout", "release-latch=1500"}) {
    args.push_back(extra);
  }
  testing::CommandResult run = RunRobot(args);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  nlohmann::json r = Json(run);
  EXPECT_EQ(Ops(r), (std::vector<std::string>{"open-door:failed",
                                              "release-latch:unknown",
                                              "open-door:succeeded"}));
  EXPECT_EQ(r["delivery"], "delivered");

  args.back() = "release-latch=0";
  EXPECT_EQ(RunRobot(args).exit_code, 2);
}

TEST_F(RobotCliTest, OutageSpoolsWithTheCachedProbeAndFlushDeliversOnce) {
  // A first run while the daemon is up caches the task model.
  const std::string url = StartDaemon();
  ASSERT_EQ(RunRobot(DryRun(url)).exit_code, 0);
  daemon().Stop();

  testing::CommandResult down = RunRobot(DryRun(DeadUrl()));
  EXPECT_EQ(down.exit_code, 3) << down.err;
  nlohmann::json d = Json(down);
  EXPECT_EQ(d["task_origin"], "cache");
  EXPECT_EQ(d["source"], "probe");
  EXPECT_TRUE(d["recall"].is_null());
  EXPECT_NE(d["recall_error"], "");
  EXPECT_EQ(d["delivery"], "spooled");
  EXPECT_EQ(d["spool_pending"], 1);
  EXPECT_EQ(Ops(d).front(), "open-door:failed");

  testing::CommandResult still_down =
      RunRobot({"flush", "--server", DeadUrl(), "--spool", Path("spool"),
                "--retries", "0"});
  EXPECT_EQ(still_down.exit_code, 3);
  EXPECT_EQ(Json(still_down)["kept"], 1);

  const std::string again = StartDaemon();
  testing::CommandResult flushed =
      RunRobot({"flush", "--server", again, "--spool", Path("spool")});
  ASSERT_EQ(flushed.exit_code, 0) << flushed.err;
  EXPECT_EQ(Json(flushed)["delivered"], 1);
  testing::CommandResult empty =
      RunRobot({"flush", "--server", again, "--spool", Path("spool")});
  EXPECT_EQ(empty.exit_code, 0);
  EXPECT_EQ(Json(empty)["delivered"], 0);

  // The daemon holds the first run's encounter and the flushed one.
  auto client = ClientFor(again);
  auto instances = client->ListInstances();
  ASSERT_TRUE(instances.ok());
  int64_t encounters = 0;
  for (const auto& summary : instances->data) {
    encounters += client->GetInstance(summary.instance_id)->encounters;
  }
  EXPECT_EQ(encounters, 2);
}

}  // namespace
}  // namespace iom::robot
