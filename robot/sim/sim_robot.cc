#include "robot/sim/sim_robot.h"

#include "robot/sim/world.h"

namespace iom::sim {

StatusOr<std::string> SimCamera::Capture(const robot::FrameSpec& spec) {
  (void)spec;
  const SimulatedObject& o = *object_;
  return EncodeJpeg(
      Render(*o.appearance, o.view, RenderStateOf(*o.task, o.state)),
      o.view.jpeg_quality);
}

robot::SkillResult SimExecutor::Run(const robot::SkillRequest& request) {
  SimulatedObject& o = *object_;
  robot::SkillResult result;
  const bool ok =
      ExecuteOp(*o.task, request.op, o.state, o.slip_rate, *o.rng);
  result.outcome = ok ? Outcome::kSucceeded : Outcome::kFailed;
  result.goal_reached = o.task->GoalHolds(o.state);
  result.detail = ok ? "applied" : "slipped or not applicable";
  return result;
}

}  // namespace iom::sim
