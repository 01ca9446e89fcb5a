#include "proto/task.h"

#include <algorithm>
#include <map>
#include <nlohmann/json.hpp>

namespace iom {

bool Task::any_variable_persists() const {
  return std::any_of(variables_.begin(), variables_.end(),
                     [](const Variable& v) { return v.persists; });
}

std::optional<int> Task::OpIndex(std::string_view op) const {
  for (size_t i = 0; i < operations_.size(); ++i) {
    if (operations_[i].name == op) return static_cast<int>(i);
  }
  return std::nullopt;
}

std::optional<int> Task::VariableIndex(std::string_view name) const {
  for (size_t i = 0; i < variables_.size(); ++i) {
    if (variables_[i].name == name) return static_cast<int>(i);
  }
  return std::nullopt;
}

Status Task::ValidateProcedure(const Procedure& seq,
                               std::string_view field) const {
  for (size_t i = 0; i < seq.size(); ++i) {
    if (!OpIndex(seq[i])) {
      return Unprocessable(std::string(field) + "[" + std::to_string(i) +
                           "]: task '" + name_ + "' has no operation '" +
                           seq[i] + "'");
    }
  }
  return Status::Ok();
}

int Task::Value(const Operand& operand, const WorldState& state) const {
  return operand.variable >= 0 ? state[operand.variable] : operand.literal;
}

bool Task::Holds(const Requirement& req, const WorldState& state) const {
  const int lhs = state[req.variable];
  const int rhs = Value(req.rhs, state);
  switch (req.kind) {
    case Requirement::Kind::kEquals:
      return lhs == rhs;
    case Requirement::Kind::kNotEquals:
      return lhs != rhs;
    case Requirement::Kind::kAtLeast:
      return lhs >= rhs;
    case Requirement::Kind::kAtMost:
      return lhs <= rhs;
  }
  return false;
}

bool Task::GoalHolds(const WorldState& state) const {
  return std::all_of(goal_.begin(), goal_.end(),
                     [&](const Requirement& r) { return Holds(r, state); });
}

bool Task::Apply(int op_index, WorldState& state) const {
  const Operation& op = operations_[op_index];
  for (const Requirement& req : op.preconditions) {
    if (!Holds(req, state)) return false;
  }
  // Effects read the state before any of them applies.
  const WorldState before = state;
  for (const Effect& effect : op.effects) {
    const Variable& var = variables_[effect.variable];
    int value = Value(effect.amount, before);
    if (effect.kind == Effect::Kind::kAdd) value += before[effect.variable];
    // An integer counter saturates at the ends of its domain (a cap turned
    // past its stop stays at the stop).
    const auto [lo, hi] =
        std::minmax_element(var.values.begin(), var.values.end());
    state[effect.variable] = std::clamp(value, *lo, *hi);
  }
  return true;
}

Execution Task::Execute(const WorldState& start, const Procedure& seq) const {
  Execution run;
  run.final_state = start;
  run.reached_goal = GoalHolds(start);
  for (const std::string& name : seq) {
    if (run.reached_goal) break;
    const std::optional<int> op = OpIndex(name);
    const bool ok = op && Apply(*op, run.final_state);
    run.outcomes.push_back(ok ? Outcome::kSucceeded : Outcome::kFailed);
    if (!ok) ++run.failures;
    run.reached_goal = GoalHolds(run.final_state);
  }
  return run;
}

// The fewest ops of `ops` (kept in order) that complete the task from
// `state`: a dynamic programme over (position, world state). Keeping a
// failing op never helps, since it changes nothing.
std::optional<int> Task::MinCompletion(const std::vector<int>& ops,
                                       const WorldState& state) const {
  if (GoalHolds(state)) return 0;
  std::map<WorldState, int> frontier{{state, 0}};
  std::optional<int> best;
  for (int op : ops) {
    std::map<WorldState, int> next = frontier;  // skipping the op
    for (const auto& [from, kept] : frontier) {
      WorldState to = from;
      if (!Apply(op, to)) continue;
      if (GoalHolds(to)) {
        if (!best || kept + 1 < *best) best = kept + 1;
        continue;
      }
      auto it = next.find(to);
      if (it == next.end() || kept + 1 < it->second) next[to] = kept + 1;
    }
    frontier = std::move(next);
  }
  return best;
}

std::optional<int> Task::redundancy(const Procedure& seq,
                                    const WorldState& state) const {
  std::vector<int> ops;
  for (const std::string& name : seq) {
    const std::optional<int> op = OpIndex(name);
    if (!op) return std::nullopt;
    ops.push_back(*op);
  }
  const std::optional<int> kept = MinCompletion(ops, state);
  if (!kept) return std::nullopt;
  return static_cast<int>(ops.size()) - *kept;
}

std::vector<Procedure> Task::optimal_for(const WorldState& state) const {
  std::vector<Procedure> result;
  for (const Procedure& candidate : procedures_) {
    const Execution run = Execute(state, candidate);
    if (run.failures > 0 || !run.reached_goal ||
        run.outcomes.size() != candidate.size()) {
      continue;
    }
    if (redundancy(candidate, state) == 0) result.push_back(candidate);
  }
  return result;
}

std::vector<Procedure> Task::training_conditions(
    const std::vector<ExecutedOp>& log) const {
  Procedure prefix;
  for (const ExecutedOp& step : log) {
    prefix.push_back(step.op);
    if (step.outcome == Outcome::kFailed) break;
  }
  std::vector<Procedure> result;
  for (const Procedure& candidate : procedures_) {
    if (candidate.size() >= prefix.size() &&
        std::equal(prefix.begin(), prefix.end(), candidate.begin())) {
      result.push_back(candidate);
    }
  }
  return result;
}

bool Task::IsUncovering(const Procedure& seq) const {
  // Hidden states with the same outcome signature must share κ.
  std::map<std::vector<Outcome>, std::vector<Procedure>> kappa_by_signature;
  for (const WorldState& state : hidden_states_) {
    const Execution run = Execute(state, seq);
    const std::vector<Procedure> kappa = optimal_for(state);
    auto [it, inserted] = kappa_by_signature.emplace(run.outcomes, kappa);
    if (!inserted && it->second != kappa) return false;
  }
  return true;
}

WorldState Task::StateAfter(const WorldState& start,
                            const std::vector<ExecutedOp>& log) const {
  WorldState state = start;
  for (const ExecutedOp& step : log) {
    const std::optional<int> op = OpIndex(step.op);
    if (!op || step.outcome == Outcome::kFailed) continue;
    WorldState trial = state;
    // A reported success the model cannot explain leaves the state as is.
    if (Apply(*op, trial)) state = std::move(trial);
  }
  return state;
}

WorldState Task::NextEncounterStart(const WorldState& instance_start,
                                    const WorldState& left) const {
  WorldState next = instance_start;
  for (size_t i = 0; i < variables_.size(); ++i) {
    if (variables_[i].persists) next[i] = left[i];
  }
  return next;
}

nlohmann::json Task::DescribeState(const WorldState& state, bool all) const {
  nlohmann::json out = nlohmann::json::object();
  for (size_t i = 0; i < variables_.size() && i < state.size(); ++i) {
    const Variable& var = variables_[i];
    if (!all && !var.hidden) continue;
    if (var.kind == VariableKind::kBool) {
      out[var.name] = state[i] != 0;
    } else {
      out[var.name] = state[i];
    }
  }
  return out;
}

StatusOr<WorldState> Task::ParseState(const nlohmann::json& json) const {
  if (!json.is_object()) return InvalidArgument("state: expected an object");
  WorldState state;
  for (const Variable& var : variables_) {
    auto it = json.find(var.name);
    if (it == json.end()) {
      return InvalidArgument("state." + var.name + ": missing");
    }
    int value = 0;
    if (var.kind == VariableKind::kBool && it->is_boolean()) {
      value = it->get<bool>() ? 1 : 0;
    } else if (var.kind == VariableKind::kInt && it->is_number_integer()) {
      value = it->get<int>();
    } else {
      return InvalidArgument("state." + var.name + ": wrong type");
    }
    if (std::find(var.values.begin(), var.values.end(), value) ==
        var.values.end()) {
      return InvalidArgument("state." + var.name + ": value not in domain");
    }
    state.push_back(value);
  }
  return state;
}

}  // namespace iom
