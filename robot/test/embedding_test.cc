// The library as a controller embeds it (robot/iom_robot.h): its own camera
// and skills behind FrameSource and SkillExecutor, a spool and a
// SpoolFlusher. The daemon is down for the first encounter, which runs the
// built-in task's probe and is spooled; the flusher delivers it once the
// daemon is up, and the next encounter recalls what it taught.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "robot/durable_file.h"
#include "robot/iom_robot.h"
#include "robot/test/robot_fixture.h"

namespace iom::robot {
namespace {

// The controller's camera: COIL-100 photographs of object 14, as PNG.
class PhotoCamera final : public FrameSource {
 public:
  StatusOr<std::string> Capture(const FrameSpec&) override {
    static const char* const kViews[] = {"0", "10", "350"};
    return ReadWholeFile(std::string(IOM_SOURCE_DIR) +
                         "/tests/data/coil/obj14__" + kViews[next_++ % 3] +
                         ".png");
  }
  std::string Describe() const override { return "photos"; }

 private:
  int next_ = 0;
};

// The controller's skills: a latched microwave door.
class LatchedDoor final : public SkillExecutor {
 public:
  void BeginEncounter(const Task&) override { latched_ = true; }
  SkillResult Run(const SkillRequest& request) override {
    SkillResult result;
    if (request.op == "release-latch") {
      latched_ = false;
      result.outcome = Outcome::kSucceeded;
    } else {
      result.outcome = latched_ ? Outcome::kFailed : Outcome::kSucceeded;
      result.goal_reached = !latched_;
    }
    return result;
  }
  std::string Describe() const override { return "latched door"; }

 private:
  bool latched_ = true;
};

std::vector<std::string> Names(const std::vector<ExecutedOp>& ops) {
  std::vector<std::string> out;
  for (const ExecutedOp& op : ops) {
    out.push_back(op.op + ":" + std::string(OutcomeName(op.outcome)));
  }
  return out;
}

class RobotEmbeddingTest : public testing::RobotTest {
 protected:
  StatusOr<EncounterReport> RunOnce(client::Client* client, const Task& task) {
    PhotoCamera camera;
    LatchedDoor skills;
    RunnerOptions options;
    options.robot_id = "arm-2";
    options.max_frames = 2;
    EncounterRunner runner(options, client, &skills, &camera, spool_.get());
    return runner.RunEncounter(task);
  }

  // Runs a SpoolFlusher until it delivered something (bounded wait; no
  // assertion on how long it took).
  FlushStats FlushInBackground(client::Client* client) {
    SpoolFlusher flusher(spool_.get(), client, std::chrono::milliseconds(20));
    flusher.Start();
    for (int i = 0; i < 3000 && flusher.Totals().delivered == 0; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    flusher.Stop();
    return flusher.Totals();
  }

  std::unique_ptr<Spool> spool_;
};

TEST_F(RobotEmbeddingTest, OutageThenFlusherDeliversAndTheNextRecalls) {
  auto spool = Spool::Open(Path("spool"));
  ASSERT_TRUE(spool.ok()) << spool.status().ToString();
  spool_ = std::move(spool).value();
  const testing::RefusingPort nobody;
  std::unique_ptr<client::Client> down = ClientFor(nobody.url());
  auto task = LoadTask(down.get(), "microwave", Path("tasks"));
  ASSERT_TRUE(task.ok()) << task.status().ToString();
  EXPECT_EQ(task->origin, "builtin");

  StatusOr<EncounterReport> first = RunOnce(down.get(), task->task);
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  EXPECT_FALSE(first->recall.has_value());
  EXPECT_EQ(
      Names(first->operations),
      (std::vector<std::string>{"open-door:failed", "release-latch:succeeded",
                                "open-door:succeeded"}));
  EXPECT_EQ(first->delivery, Delivery::kSpooled);
  ASSERT_EQ(spool_->Pending()->size(), 1u);

  std::unique_ptr<client::Client> up = ClientFor(StartDaemon());
  const FlushStats flushed = FlushInBackground(up.get());
  EXPECT_EQ(flushed.delivered, 1) << flushed.last_error;
  EXPECT_EQ(flushed.kept, 0);
  EXPECT_TRUE(spool_->Pending()->empty());

  StatusOr<EncounterReport> second = RunOnce(up.get(), task->task);
  ASSERT_TRUE(second.ok()) << second.status().ToString();
  ASSERT_TRUE(second->recall.has_value()) << second->recall_error;
  EXPECT_EQ(second->recall->kind, "recalled");
  EXPECT_EQ(Names(second->operations),
            (std::vector<std::string>{"release-latch:succeeded",
                                      "open-door:succeeded"}));
  EXPECT_EQ(second->delivery, Delivery::kDelivered);
  // Two encounters stored, on one instance.
  auto instances = up->ListInstances();
  ASSERT_TRUE(instances.ok());
  ASSERT_EQ(instances->data.size(), 1u);
  EXPECT_EQ(up->GetInstance(instances->data[0].instance_id)->encounters, 2);
}

}  // namespace
}  // namespace iom::robot
