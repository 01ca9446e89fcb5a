// The simulated world of one task: instances with hidden states drawn from a
// prior, each with its own appearance, and the execution environment that
// plays an op against an instance's true state (with execution noise).
//
// Thread-safety: value types and pure functions.
#ifndef IOM_ROBOT_SIM_WORLD_H_
#define IOM_ROBOT_SIM_WORLD_H_

#include <cstdint>
#include <string>
#include <vector>

#include "proto/task.h"
#include "robot/sim/render/appearance.h"
#include "robot/sim/render/render.h"
#include "robot/sim/render/rng.h"

namespace iom::sim {

struct WorldConfig {
  int instances = 40;
  uint64_t seed = 1;
  // Share of instances that look like an earlier instance (LookAlike) while
  // having an independently drawn hidden state: perceptual aliasing.
  double lookalike_share = 0.0;
  // Probability of each hidden state; empty = uniform.
  std::vector<double> prior;
};

struct SimInstance {
  int index = 0;
  WorldState start;     // s(x): the instance's start state
  Appearance appearance;
  int looks_like = -1;  // index of the instance it aliases, or -1
};

std::vector<SimInstance> MakeWorld(const Task& task, const WorldConfig& config);

// Seeds are derived per (purpose, indices) with MixSeed (rng.h), so runs
// are reproducible and variants see the same draws.

// How the object's parts look in `state` (for rendering frames).
RenderState RenderStateOf(const Task& task, const WorldState& state);

// Runs `op` on the true state: it fails by execution noise (a slipped grasp:
// no change) with probability `slip_rate`, else as the task model says.
bool ExecuteOp(const Task& task, const std::string& op, WorldState& state,
               double slip_rate, Rng& rng);

}  // namespace iom::sim

#endif  // IOM_ROBOT_SIM_WORLD_H_
