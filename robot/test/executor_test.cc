// The skill executors on their own: command templates, exit codes, a hung
// command killed at its timeout, an HTTP endpoint that fails, answers
// garbage or hangs, and the scripted dry-run executor.
#include <gtest/gtest.h>
#include <httplib.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "robot/command_executor.h"
#include "robot/http_executor.h"
#include "robot/scripted_executor.h"
#include "robot/test/robot_fixture.h"
#include "robot/test/skill_endpoint.h"

namespace iom::robot {
namespace {

using testing::RobotTest;

SkillRequest Op(const std::string& op) {
  SkillRequest r;
  r.op = op;
  r.task = "microwave";
  r.robot_id = "r7";
  r.encounter_key = "r7-test";
  return r;
}

TEST(RobotCommandTemplateTest, SplitsLikeAShellWithoutOne) {
  auto args = SplitCommandTemplate(
      R"(./skills/{op}.sh  --task {task} 'a b' "c d" e\ f)");
  ASSERT_TRUE(args.ok());
  EXPECT_EQ(*args, (std::vector<std::string>{"./skills/{op}.sh", "--task",
                                             "{task}", "a b", "c d", "e f"}));
  EXPECT_FALSE(SplitCommandTemplate("run 'open").ok());
  EXPECT_FALSE(SplitCommandTemplate("   ").ok());
}

TEST(RobotCommandTemplateTest, OnlyPlainNamesReachACommand) {
  EXPECT_TRUE(IsSafeSkillToken("release-latch"));
  EXPECT_TRUE(IsSafeSkillToken("rotate_cap.v2"));
  for (const char* bad :
       {"", "-rf", ".hidden", "../x", "a/b", "a b", "a;b", "$(id)", "a\nb"}) {
    EXPECT_FALSE(IsSafeSkillToken(bad)) << bad;
  }
  // A command named by the op alone would be looked up on PATH.
  EXPECT_FALSE(CommandExecutor::Create("{op}", {}).ok());
}

// Whether process `pid` ends (is gone or a zombie) within 30 s, as it does
// at once after a SIGKILL.
bool Ends(int pid) {
  for (int i = 0; i < 3000; ++i) {
    std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
    std::string line;
    if (!std::getline(stat, line)) return true;
    const size_t paren = line.rfind(')');
    if (paren != std::string::npos && paren + 2 < line.size() &&
        (line[paren + 2] == 'Z' || line[paren + 2] == 'X')) {
      return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

class RobotCommandExecutorTest : public RobotTest {
 protected:
  // skill.sh OP: checks IOM_OP and behaves as the op's name says.
  std::unique_ptr<CommandExecutor> Make(int timeout_ms,
                                        int hang_timeout_ms = 0) {
    testing::WriteFile(Path("skill.sh"), R"(#!/bin/sh
[ "$IOM_OP" = "$2" ] || exit 7
[ -z "$IOM_TOKEN" ] || exit 8
case "$2" in
  ok) exit 0 ;;
  bad) exit 1 ;;
  odd) exit 3 ;;
  hang) touch "$1/hung"; sleep 30 & echo $! > "$1/sleeper.pid"; wait;
        touch "$1/survived"; exit 0 ;;
esac
exit 9
)",
                       true);
    ExecutorOptions options;
    options.op_timeout = std::chrono::milliseconds(timeout_ms);
    if (hang_timeout_ms > 0) {
      options.op_timeouts["hang"] = std::chrono::milliseconds(hang_timeout_ms);
    }
    options.kill_grace = std::chrono::milliseconds(100);
    auto made = CommandExecutor::Create(
        Path("skill.sh") + " " + dir_.string() + " {op}", options);
    EXPECT_TRUE(made.ok()) << made.status().ToString();
    return std::move(made).value();
  }
};

TEST_F(RobotCommandExecutorTest, ExitCodesAreOutcomes) {
  ::setenv("IOM_TOKEN", "secret", 1);  // must not leak to skills
  auto exec = Make(10000);
  EXPECT_EQ(exec->Run(Op("ok")).outcome, Outcome::kSucceeded);
  EXPECT_EQ(exec->Run(Op("bad")).outcome, Outcome::kFailed);
  SkillResult odd = exec->Run(Op("odd"));
  EXPECT_EQ(odd.outcome, Outcome::kUnknown);
  EXPECT_TRUE(odd.ran);
  EXPECT_EQ(odd.detail, "exit 3");
  ::unsetenv("IOM_TOKEN");
}

TEST_F(RobotCommandExecutorTest, HungSkillIsKilledAndUnknown) {
  // Only "hang" has a short timeout; every other op would get 10 minutes.
  auto exec = Make(600000, /*hang_timeout_ms=*/1500);
  SkillResult hung = exec->Run(Op("hang"));
  EXPECT_TRUE(hung.timed_out);
  EXPECT_TRUE(hung.ran);
  EXPECT_EQ(hung.outcome, Outcome::kUnknown);
  EXPECT_EQ(hung.detail, "timed out after 1500 ms");
  EXPECT_TRUE(std::filesystem::exists(Path("hung")));
  // The whole process group went: the skill's `sleep` did not outlive it.
  std::ifstream pid_file(Path("sleeper.pid"));
  int sleeper = 0;
  ASSERT_TRUE(pid_file >> sleeper);
  EXPECT_TRUE(Ends(sleeper)) << "pid " << sleeper << " survived";
  EXPECT_FALSE(std::filesystem::exists(Path("survived")));
}

TEST_F(RobotCommandExecutorTest, UnsafeOpAndMissingCommandDoNotRun) {
  auto exec = Make(1000);
  SkillResult unsafe = exec->Run(Op("ok;touch pwned"));
  EXPECT_FALSE(unsafe.ran);
  auto missing = CommandExecutor::Create(Path("no-such-skill") + " {op}", {});
  ASSERT_TRUE(missing.ok());
  SkillResult absent = (*missing)->Run(Op("ok"));
  EXPECT_FALSE(absent.ran);
  EXPECT_NE(absent.detail.find("no-such-skill"), std::string::npos);
}

using testing::FakeSkillEndpoint;

// Answers as the op's name says.
void ByName(const std::string& op, int, const nlohmann::json& body,
            httplib::Response& res, const FakeSkillEndpoint& self) {
  if (body.value("task", "") != "microwave") {
    res.status = 400;
  } else if (op == "ok") {
    res.set_content(R"({"outcome":"succeeded","goal_reached":true})",
                    "application/json");
  } else if (op == "bad") {
    FakeSkillEndpoint::Answer(res, "failed");
  } else if (op == "garbage") {
    res.set_content("<html>oops</html>", "text/html");
  } else if (op == "slow") {
    self.Stall();
    FakeSkillEndpoint::Answer(res, "succeeded");
  } else {
    res.status = 500;
  }
}

TEST(RobotHttpExecutorTest, AnswersFailuresGarbageAndTimeouts) {
  FakeSkillEndpoint* self = nullptr;
  FakeSkillEndpoint server(
      [&self](const std::string& op, int call, const nlohmann::json& body,
              httplib::Response& res) { ByName(op, call, body, res, *self); });
  self = &server;
  ExecutorOptions options;
  options.op_timeout = std::chrono::milliseconds(600000);
  options.op_timeouts["slow"] = std::chrono::milliseconds(300);
  auto exec = HttpSkillExecutor::Create(server.url(), options);
  ASSERT_TRUE(exec.ok()) << exec.status().ToString();
  SkillResult ok = (*exec)->Run(Op("ok"));
  EXPECT_EQ(ok.outcome, Outcome::kSucceeded);
  EXPECT_EQ(ok.goal_reached, std::optional<bool>(true));
  EXPECT_EQ((*exec)->Run(Op("bad")).outcome, Outcome::kFailed);
  SkillResult garbage = (*exec)->Run(Op("garbage"));
  EXPECT_EQ(garbage.outcome, Outcome::kUnknown);
  EXPECT_TRUE(garbage.ran);
  EXPECT_EQ((*exec)->Run(Op("error")).outcome, Outcome::kUnknown);
  SkillResult slow = (*exec)->Run(Op("slow"));
  EXPECT_EQ(slow.outcome, Outcome::kUnknown);
  EXPECT_TRUE(slow.timed_out);
  // The connection is usable again after an abandoned request.
  EXPECT_EQ((*exec)->Run(Op("ok")).outcome, Outcome::kSucceeded);
}

TEST(RobotHttpExecutorTest, RefusedConnectionDidNotRun) {
  const testing::RefusingPort nobody;
  auto exec = HttpSkillExecutor::Create(nobody.url() + "/skill", {});
  ASSERT_TRUE(exec.ok());
  EXPECT_FALSE((*exec)->Run(Op("ok")).ran);
  EXPECT_FALSE(HttpSkillExecutor::Create("ftp://x/skill", {}).ok());
}

TEST(RobotOpTimeoutTest, ParsesOpEqualsMilliseconds) {
  ExecutorOptions options;
  ASSERT_TRUE(AddOpTimeout("open-door=60000", options).ok());
  EXPECT_EQ(options.TimeoutFor("open-door"), std::chrono::milliseconds(60000));
  EXPECT_EQ(options.TimeoutFor("release-latch"), options.op_timeout);
  for (const char* bad :
       {"open-door", "open-door=", "=5", "open-door=0", "open-door=-5",
        "open-door=5s", "a/b=5", "open-door=9999999999"}) {
    EXPECT_FALSE(AddOpTimeout(bad, options).ok()) << bad;
  }
  options.op_timeouts["open-door"] = std::chrono::milliseconds(0);
  EXPECT_FALSE(MakeExecutor("exec:./skills/{op}.sh", options).ok());
}

TEST(RobotSkillAnswerTest, ReadsOutcomeAndGoal) {
  EXPECT_EQ(ParseSkillAnswer(200, R"({"outcome":"failed"})").outcome,
            Outcome::kFailed);
  EXPECT_EQ(ParseSkillAnswer(200, R"({"outcome":"maybe"})").outcome,
            Outcome::kUnknown);
  EXPECT_EQ(ParseSkillAnswer(200, R"(["succeeded"])").outcome,
            Outcome::kUnknown);
  EXPECT_EQ(ParseSkillAnswer(503, R"({"outcome":"succeeded"})").outcome,
            Outcome::kUnknown);
  EXPECT_FALSE(ParseSkillAnswer(200, R"({"outcome":"succeeded"})")
                   .goal_reached.has_value());
}

class RobotScriptedExecutorTest : public RobotTest {};

TEST_F(RobotScriptedExecutorTest, FollowsTheModelFromTheHiddenState) {
  auto script = ParseScript(R"({"state": {"latched": true}})");
  ASSERT_TRUE(script.ok()) << script.status().ToString();
  ScriptedExecutor exec(*script, "test");
  exec.BeginEncounter(Microwave());
  SkillResult first = exec.Run(Op("open-door"));
  EXPECT_EQ(first.outcome, Outcome::kFailed);
  EXPECT_EQ(first.goal_reached, std::optional<bool>(false));
  EXPECT_EQ(exec.Run(Op("release-latch")).outcome, Outcome::kSucceeded);
  SkillResult open = exec.Run(Op("open-door"));
  EXPECT_EQ(open.outcome, Outcome::kSucceeded);
  EXPECT_EQ(open.goal_reached, std::optional<bool>(true));
  // The next encounter starts latched and closed again (reset task).
  exec.BeginEncounter(Microwave());
  EXPECT_EQ(exec.Run(Op("open-door")).outcome, Outcome::kFailed);
}

TEST_F(RobotScriptedExecutorTest, OverridesAreSlipsConsumedInOrder) {
  auto script = ParseScript(
      R"({"state": {"latched": false}, "outcomes": {"open-door": ["failed"]}})");
  ASSERT_TRUE(script.ok());
  ScriptedExecutor exec(*script, "test");
  exec.BeginEncounter(Microwave());
  SkillResult slip = exec.Run(Op("open-door"));
  EXPECT_EQ(slip.outcome, Outcome::kFailed);
  EXPECT_EQ(slip.goal_reached, std::optional<bool>(false));  // nothing moved
  EXPECT_EQ(exec.Run(Op("open-door")).outcome, Outcome::kSucceeded);
}

TEST_F(RobotScriptedExecutorTest, DefaultsAndErrors) {
  auto plain = ParseScript(R"({"default": "failed"})");
  ASSERT_TRUE(plain.ok());
  ScriptedExecutor exec(*plain, "test");
  exec.BeginEncounter(Microwave());
  SkillResult r = exec.Run(Op("open-door"));
  EXPECT_EQ(r.outcome, Outcome::kFailed);
  EXPECT_FALSE(r.goal_reached.has_value());

  EXPECT_FALSE(ParseScript("[1]").ok());
  EXPECT_FALSE(ParseScript(R"({"outcomes": {"open-door": "failed"}})").ok());
  EXPECT_FALSE(ParseScript(R"({"default": "maybe"})").ok());
  EXPECT_FALSE(ParseScript(R"({"stat": {}})").ok());
  EXPECT_FALSE(StartStateFor(Microwave(), nlohmann::json::object()).ok());
  EXPECT_FALSE(
      StartStateFor(Microwave(), nlohmann::json{{"latchd", true}}).ok());
  EXPECT_FALSE(MakeExecutor("script:" + Path("none.json"), {}).ok());
  EXPECT_FALSE(MakeExecutor("telepathy:now", {}).ok());
}

}  // namespace
}  // namespace iom::robot
