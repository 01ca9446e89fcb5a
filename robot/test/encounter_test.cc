// The encounter loop against real iomd processes: a dry run probes, the
// daemon distils, and the next run recalls without probing; a daemon that
// dies mid-run leaves the encounter in the spool, and a flush delivers it
// exactly once; skills that hang, fail or answer garbage are recovered from
// or end the episode, and the encounter is posted with those outcomes.
#include <gtest/gtest.h>

#include <filesystem>

#include "robot/iom_robot.h"
#include "robot/test/robot_fixture.h"
#include "robot/test/skill_endpoint.h"

namespace iom::robot {
namespace {

using testing::FakeSkillEndpoint;

std::vector<ExecutedOp> Ops(
    std::initializer_list<std::pair<const char*, Outcome>> ops) {
  std::vector<ExecutedOp> out;
  for (const auto& [op, outcome] : ops) out.push_back({op, outcome});
  return out;
}

// Runs the executor's ops and kills the daemon before the first one.
class KillingExecutor final : public SkillExecutor {
 public:
  KillingExecutor(SkillExecutor* inner, iom::testing::DaemonProcess* daemon)
      : inner_(inner), daemon_(daemon) {}
  void BeginEncounter(const Task& task) override {
    inner_->BeginEncounter(task);
  }
  SkillResult Run(const SkillRequest& request) override {
    if (daemon_->running()) daemon_->Kill();
    return inner_->Run(request);
  }
  std::string Describe() const override { return "killing"; }

 private:
  SkillExecutor* inner_;
  iom::testing::DaemonProcess* daemon_;
};

class RobotEncounterTest : public testing::RobotTest {
 protected:
  void Connect(const std::string& url) {
    client_ = ClientFor(url);
    auto spool = Spool::Open(Path("spool"));
    ASSERT_TRUE(spool.ok()) << spool.status().ToString();
    spool_ = std::move(spool).value();
    auto task = LoadTask(client_.get(), "microwave", Path("tasks"));
    ASSERT_TRUE(task.ok()) << task.status().ToString();
    EXPECT_EQ(task->origin, "daemon");
    task_ = std::make_unique<Task>(std::move(task->task));
    ASSERT_TRUE(testing::WriteCoilVideo(Path("approach.avi"), 1, 12));
  }
  EncounterReport Run(SkillExecutor* executor, int max_frames = 8,
                      int max_ops = 12) {
    auto camera = VideoCamera::Open(Path("approach.avi"));
    EXPECT_TRUE(camera.ok()) << camera.status().ToString();
    RunnerOptions options;
    options.robot_id = "r7";
    options.max_frames = max_frames;
    options.sequencer.max_ops = max_ops;
    EncounterRunner runner(options, client_.get(), executor, camera->get(),
                           spool_.get());
    StatusOr<EncounterReport> report = runner.RunEncounter(*task_);
    EXPECT_TRUE(report.ok()) << report.status().ToString();
    return report.ok() ? *report : EncounterReport{};
  }
  // The operations the daemon stored for the report's encounter.
  std::vector<ExecutedOp> Stored(const EncounterReport& report) {
    std::vector<ExecutedOp> out;
    if (!report.posted) return out;
    auto stored = client_->GetEncounter(report.posted->encounter_id);
    EXPECT_TRUE(stored.ok());
    if (!stored.ok()) return out;
    for (const client::ExecutedOp& op : stored->operations) {
      out.push_back({op.op, *ParseOutcome(client::OutcomeName(op.outcome))});
    }
    return out;
  }
  size_t SpoolSize() { return spool_->Pending()->size(); }

  std::unique_ptr<client::Client> client_;
  std::unique_ptr<Spool> spool_;
  std::unique_ptr<Task> task_;
};

TEST_F(RobotEncounterTest, DryRunProbesThenRecallsWithoutProbing) {
  Connect(StartDaemon());
  EXPECT_TRUE(std::filesystem::exists(Path("tasks/microwave.json")));
  auto script = ParseScript(R"({"state": {"latched": true}})");
  ASSERT_TRUE(script.ok());

  ScriptedExecutor first_exec(*script, "latched");
  const EncounterReport first = Run(&first_exec, /*max_frames=*/2);
  EXPECT_EQ(first.source, policy::ProcedureOrigin::kProbe);
  EXPECT_EQ(first.procedure, Procedure{"open-door"});
  EXPECT_EQ(first.operations, Ops({{"open-door", Outcome::kFailed},
                                   {"release-latch", Outcome::kSucceeded},
                                   {"open-door", Outcome::kSucceeded}}));
  EXPECT_TRUE(first.goal_reached);
  ASSERT_EQ(first.delivery, Delivery::kDelivered) << first.post_error;
  EXPECT_EQ(first.posted->distillation, "done");
  ASSERT_TRUE(first.posted->procedure.has_value());
  EXPECT_EQ(*first.posted->procedure,
            (Procedure{"release-latch", "open-door"}));
  EXPECT_EQ(first.frames, 2);  // three ops, at most two frames
  auto stored = client_->GetEncounter(first.posted->encounter_id);
  ASSERT_TRUE(stored.ok());
  EXPECT_EQ(stored->frame_count, 3);  // the first frame and two more
  EXPECT_EQ(Stored(first), first.operations);

  ScriptedExecutor second_exec(*script, "latched");
  const EncounterReport second = Run(&second_exec);
  ASSERT_TRUE(second.recall.has_value()) << second.recall_error;
  EXPECT_EQ(second.recall->kind, "recalled");
  EXPECT_EQ(second.recall->instance_id, first.posted->instance_id);
  EXPECT_EQ(second.source, policy::ProcedureOrigin::kRecalled);
  EXPECT_EQ(second.operations, Ops({{"release-latch", Outcome::kSucceeded},
                                    {"open-door", Outcome::kSucceeded}}));
  EXPECT_TRUE(second.goal_reached);
  EXPECT_EQ(second.delivery, Delivery::kDelivered);
  EXPECT_EQ(SpoolSize(), 0u);
}

TEST_F(RobotEncounterTest, DaemonDownMidRunIsSpooledThenDeliveredOnce) {
  Connect(StartDaemon("data"));
  auto script = ParseScript(R"({"state": {"latched": false}})");
  ASSERT_TRUE(script.ok());
  ScriptedExecutor inner(*script, "unlatched");
  KillingExecutor killer(&inner, &daemon());
  const EncounterReport report = Run(&killer);
  ASSERT_TRUE(report.recall.has_value());  // answered before the kill
  EXPECT_TRUE(report.goal_reached);
  EXPECT_EQ(report.delivery, Delivery::kSpooled);
  EXPECT_FALSE(report.post_error.empty());
  ASSERT_EQ(*spool_->Pending(),
            std::vector<std::string>{report.idempotency_key});
  auto kept = spool_->Get(report.idempotency_key);
  ASSERT_TRUE(kept.ok());
  EXPECT_EQ(kept->recall_id, report.recall->recall_id);

  // Still down: a flush keeps it.
  FlushStats down = spool_->Flush(*client_);
  EXPECT_EQ(down.delivered, 0);
  EXPECT_EQ(down.kept, 1);
  EXPECT_EQ(SpoolSize(), 1u);

  client_ = ClientFor(StartDaemon("data"));  // the same store, a new port
  FlushStats up = spool_->Flush(*client_);
  EXPECT_EQ(up.delivered, 1) << up.last_error;
  EXPECT_EQ(up.kept, 0);
  EXPECT_EQ(SpoolSize(), 0u);
  EXPECT_EQ(spool_->Flush(*client_).delivered, 0);

  // Posting it again is answered as a replay of the one stored encounter.
  auto again = client_->PostEncounter(*kept);
  ASSERT_TRUE(again.ok()) << again.error().ToString();
  EXPECT_TRUE(again->replayed);
  ASSERT_TRUE(again->instance_id.has_value());
  auto instance = client_->GetInstance(*again->instance_id);
  ASSERT_TRUE(instance.ok());
  EXPECT_EQ(instance->encounters, 1);
  auto stored = client_->GetEncounter(again->encounter_id);
  ASSERT_TRUE(stored.ok());
  EXPECT_EQ(stored->idempotency_key, report.idempotency_key);
  EXPECT_EQ(stored->recall_id, report.recall->recall_id);
}

TEST_F(RobotEncounterTest, HungAndFailingCommandsAreRecoveredFrom) {
  Connect(StartDaemon());
  std::filesystem::create_directories(Path("skills"));
  testing::WriteFile(Path("skills/open-door.sh"),
                     "#!/bin/sh\n[ -f \"$1/unlatched\" ] && exit 0\nexit 1\n",
                     true);
  testing::WriteFile(Path("skills/release-latch.sh"),
                     "#!/bin/sh\ntouch \"$1/unlatched\"\nsleep 30\n", true);
  ExecutorOptions options;
  options.op_timeout = std::chrono::milliseconds(1500);
  options.kill_grace = std::chrono::milliseconds(100);
  auto exec = CommandExecutor::Create(
      Path("skills") + "/{op}.sh " + dir_.string(), options);
  ASSERT_TRUE(exec.ok()) << exec.status().ToString();
  const EncounterReport report = Run(exec->get());
  // open-door exits 1 (latched); release-latch acts, then hangs and is
  // killed (unknown); open-door then succeeds.
  EXPECT_EQ(report.operations, Ops({{"open-door", Outcome::kFailed},
                                    {"release-latch", Outcome::kUnknown},
                                    {"open-door", Outcome::kSucceeded}}));
  EXPECT_TRUE(report.goal_reached);
  ASSERT_EQ(report.delivery, Delivery::kDelivered) << report.post_error;
  EXPECT_EQ(Stored(report), report.operations);
}

TEST_F(RobotEncounterTest, HttpSkillFailureGarbageAndSlownessArePosted) {
  Connect(StartDaemon());
  FakeSkillEndpoint* self = nullptr;
  FakeSkillEndpoint endpoint([&self](const std::string& op, int call,
                                     const nlohmann::json&,
                                     httplib::Response& res) {
    if (op == "open-door" && call == 1) {
      FakeSkillEndpoint::Answer(res, "failed");
    } else if (op == "release-latch") {
      res.set_content("{\"outcome\": 42}", "application/json");
    } else {
      self->Stall();
      FakeSkillEndpoint::Answer(res, "succeeded");
    }
  });
  self = &endpoint;
  ExecutorOptions options;
  options.op_timeout = std::chrono::milliseconds(300);
  auto exec = HttpSkillExecutor::Create(endpoint.url(), options);
  ASSERT_TRUE(exec.ok());
  const EncounterReport report = Run(exec->get());
  ASSERT_GE(report.operations.size(), 3u);
  EXPECT_EQ(report.operations[0], (ExecutedOp{"open-door", Outcome::kFailed}));
  EXPECT_EQ(report.operations[1],
            (ExecutedOp{"release-latch", Outcome::kUnknown}));
  EXPECT_EQ(report.operations[2], (ExecutedOp{"open-door", Outcome::kUnknown}));
  ASSERT_EQ(report.delivery, Delivery::kDelivered) << report.post_error;
  EXPECT_EQ(Stored(report), report.operations);
}

TEST_F(RobotEncounterTest, EndlessFailuresEndTheEpisodeWhichIsStillPosted) {
  Connect(StartDaemon());
  FakeSkillEndpoint endpoint([](const std::string& op, int,
                                const nlohmann::json&, httplib::Response& res) {
    if (op == "open-door") {
      FakeSkillEndpoint::Answer(res, "failed");
    } else {
      res.set_content("not json", "text/plain");
    }
  });
  auto exec = HttpSkillExecutor::Create(endpoint.url(), {});
  ASSERT_TRUE(exec.ok());
  const EncounterReport report = Run(exec->get(), 8, /*max_ops=*/5);
  EXPECT_EQ(report.operations.size(), 5u);
  EXPECT_TRUE(report.timed_out);
  EXPECT_FALSE(report.goal_reached);
  ASSERT_EQ(report.delivery, Delivery::kDelivered) << report.post_error;
  EXPECT_EQ(Stored(report), report.operations);
  auto stored = client_->GetEncounter(report.posted->encounter_id);
  ASSERT_TRUE(stored.ok());
  EXPECT_FALSE(stored->success);
}

TEST_F(RobotEncounterTest, UnreachableSkillEndpointEndsBeforeAnyOp) {
  Connect(StartDaemon());
  const testing::RefusingPort nobody;
  auto exec = HttpSkillExecutor::Create(nobody.url() + "/skill", {});
  ASSERT_TRUE(exec.ok());
  const EncounterReport report = Run(exec->get());
  EXPECT_TRUE(report.operations.empty());
  EXPECT_FALSE(report.aborted.empty());
  EXPECT_EQ(report.delivery, Delivery::kNotPosted);
  EXPECT_EQ(SpoolSize(), 0u);
}

}  // namespace
}  // namespace iom::robot
