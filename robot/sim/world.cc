#include "robot/sim/world.h"

namespace iom::sim {

uint64_t MixSeed(uint64_t seed, uint64_t a, uint64_t b, uint64_t c) {
  // splitmix64 over the inputs: well-spread, stable across platforms.
  uint64_t x = seed;
  for (uint64_t v : {a, b, c}) {
    x += 0x9e3779b97f4a7c15ULL + v;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
    x ^= x >> 31;
  }
  return x;
}

std::vector<SimInstance> MakeWorld(const Task& task,
                                   const WorldConfig& config) {
  std::mt19937_64 rng(MixSeed(config.seed, std::hash<std::string>{}(task.name())));
  const auto& states = task.hidden_states();
  std::vector<double> prior = config.prior;
  if (prior.size() != states.size()) prior.assign(states.size(), 1.0);
  std::discrete_distribution<size_t> draw_state(prior.begin(), prior.end());
  std::uniform_real_distribution<double> unit(0, 1);
  std::vector<SimInstance> world;
  for (int i = 0; i < config.instances; ++i) {
    SimInstance inst;
    inst.index = i;
    inst.start = states[draw_state(rng)];
    const bool alias = i > 0 && unit(rng) < config.lookalike_share;
    if (alias) {
      inst.looks_like = static_cast<int>(rng() % static_cast<uint64_t>(i));
      inst.appearance = LookAlike(world[inst.looks_like].appearance, rng());
    } else {
      inst.appearance = RandomAppearance(task.name(), MixSeed(config.seed, 77, i));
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
               double slip_rate, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0, 1);
  if (unit(rng) < slip_rate) return false;
  const std::optional<int> index = task.OpIndex(op);
  return index && task.Apply(*index, state);
}

}  // namespace iom::sim
