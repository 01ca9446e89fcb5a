#include "robot/sim/world.h"

namespace iom::sim {
namespace {

// Salts of the seeds derived here, so that each purpose draws its own
// stream (the value is arbitrary; changing it reseeds the worlds).
constexpr uint64_t kAppearanceSalt = 77;

}  // namespace

std::vector<SimInstance> MakeWorld(const Task& task,
                                   const WorldConfig& config) {
  Rng rng(MixSeed(config.seed, NameSeed(task.name())));
  const auto& states = task.hidden_states();
  std::vector<double> prior = config.prior;
  if (prior.size() != states.size()) prior.assign(states.size(), 1.0);
  std::vector<SimInstance> world;
  for (int i = 0; i < config.instances; ++i) {
    SimInstance inst;
    inst.index = i;
    inst.start = states[rng.Weighted(prior)];
    const bool alias = i > 0 && rng.Chance(config.lookalike_share);
    if (alias) {
      inst.looks_like = rng.Int(0, i - 1);
      inst.appearance = LookAlike(world[inst.looks_like].appearance, rng.Next());
    } else {
      inst.appearance =
          RandomAppearance(task.name(), MixSeed(config.seed, kAppearanceSalt, i));
    }
    world.push_back(std::move(inst));
  }
  return world;
}

RenderState RenderStateOf(const Task& task, const WorldState& state) {
  RenderState out;
  for (size_t i = 0; i < task.variables().size(); ++i) {
    const Variable& var = task.variables()[i];
    const std::string& n = var.name;
    const int v = state[i];
    if (n == "open" || n == "lid_open") out.open = v ? 1.0 : 0.0;
    if (n == "cap_off" || n == "uncapped" || n == "lid_off") {
      out.lift = v ? 1.0 : 0.0;
    }
    if (n == "on") out.light_on = v != 0;
    if (n == "latched" || n == "locked" || n == "screwed" || n == "lid_held") {
      out.released = out.released || v == 0;
    }
    if (n == "handle_turned" && v) out.turn = 0.125;
    if (!var.hidden && var.kind == VariableKind::kInt) out.turn += v * 0.125;
  }
  return out;
}

bool ExecuteOp(const Task& task, const std::string& op, WorldState& state,
               double slip_rate, Rng& rng) {
  if (rng.Chance(slip_rate)) return false;
  const std::optional<int> index = task.OpIndex(op);
  return index && task.Apply(*index, state);
}

}  // namespace iom::sim
