// The simulated robot's body for one encounter: a camera that renders the
// object in front of it and a skill executor that acts on the object's true
// state. iom-sim hands both to robot::EncounterRunner, the loop iom-robot
// runs (recall, soft-bias sequencer over the executor, frames, post), so
// the evaluation exercises the product's loop, not a copy of it.
//
//   SimulatedObject object{&task, &appearance, view, start, slip, &rng};
//   SimCamera camera(&object);
//   SimExecutor executor(&object);
//   robot::EncounterRunner runner(options, client, &executor, &camera);
//
// Ownership: the camera and executor borrow the object, which borrows the
// task, the appearance and the generator; all outlive the encounter.
// Thread-safety: one encounter, one thread.
#ifndef IOM_ROBOT_SIM_SIM_ROBOT_H_
#define IOM_ROBOT_SIM_SIM_ROBOT_H_

#include <string>

#include "proto/task.h"
#include "robot/camera.h"
#include "robot/executor.h"
#include "robot/sim/render/appearance.h"
#include "robot/sim/render/render.h"
#include "robot/sim/render/rng.h"

namespace iom::sim {

// One instance as the robot meets it: what it is, how it is seen this
// encounter, its true state (changed by the ops), and the execution noise.
struct SimulatedObject {
  const Task* task = nullptr;
  const Appearance* appearance = nullptr;
  ViewConditions view;
  WorldState state;
  double slip_rate = 0;
  Rng* rng = nullptr;  // the encounter's draws, in order
};

class SimCamera final : public robot::FrameSource {
 public:
  explicit SimCamera(const SimulatedObject* object) : object_(object) {}
  // The object in its present state under the encounter's view, 640x480,
  // JPEG at the view's quality: the simulated lens and compression vary
  // with the difficulty, so `spec` (a real camera's downscale and quality)
  // is not applied.
  StatusOr<std::string> Capture(const robot::FrameSpec& spec) override;
  std::string Describe() const override { return "sim:render"; }

 private:
  const SimulatedObject* object_;
};

class SimExecutor final : public robot::SkillExecutor {
 public:
  explicit SimExecutor(SimulatedObject* object) : object_(object) {}
  // Plays the op on the true state (ExecuteOp: it slips with the object's
  // slip_rate) and senses whether the goal now holds.
  robot::SkillResult Run(const robot::SkillRequest& request) override;
  std::string Describe() const override { return "sim:world"; }

 private:
  SimulatedObject* object_;
};

}  // namespace iom::sim

#endif  // IOM_ROBOT_SIM_SIM_ROBOT_H_
