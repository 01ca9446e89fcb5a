#include "policy/sequencer.h"

#include <algorithm>
#include <limits>

#include "proto/rule_distiller.h"

namespace iom::policy {
namespace {

constexpr double kUnreachable = 1e6;

bool Trusted(ProcedureOrigin source) {
  return source == ProcedureOrigin::kRecalled ||
         source == ProcedureOrigin::kOracle;
}

// Indices of every failed entry: the fallback reading when the log
// contradicts every state, i.e. that each failure was noise.
std::vector<size_t> AllFailures(const std::vector<ExecutedOp>& log) {
  std::vector<size_t> out;
  for (size_t i = 0; i < log.size(); ++i) {
    if (log[i].outcome == Outcome::kFailed) out.push_back(i);
  }
  return out;
}

}  // namespace

SoftBiasSequencer::SoftBiasSequencer(const Task& task, Procedure procedure,
                                     ProcedureOrigin source,
                                     SequencerOptions options,
                                     std::vector<WorldState> start_candidates)
    : task_(task),
      procedure_(std::move(procedure)),
      source_(source),
      options_(options),
      start_candidates_(std::move(start_candidates)) {
  if (start_candidates_.empty()) start_candidates_ = task_.hidden_states();
}

std::vector<WorldState> SoftBiasSequencer::Belief() const {
  for (const std::vector<size_t>& skip :
       {NoiseFailures(log_), AllFailures(log_)}) {
    std::vector<WorldState> belief;
    for (const WorldState& s : start_candidates_) {
      if (ConsistentWith(task_, s, log_, skip)) belief.push_back(s);
    }
    if (!belief.empty()) return belief;
  }
  return start_candidates_;
}

SoftBiasSequencer::WeightedStates SoftBiasSequencer::CurrentStates() const {
  std::vector<size_t> skip = NoiseFailures(log_);
  std::map<WorldState, int> counts;
  for (const WorldState& start : Belief()) {
    WorldState state = start;
    for (size_t i = 0; i < log_.size(); ++i) {
      if (std::find(skip.begin(), skip.end(), i) != skip.end()) continue;
      if (log_[i].outcome == Outcome::kFailed) continue;
      if (auto op = task_.OpIndex(log_[i].op)) task_.Apply(*op, state);
    }
    ++counts[state];
  }
  return WeightedStates(counts.begin(), counts.end());
}

std::optional<std::string> SoftBiasSequencer::Next() {
  if (done()) return std::nullopt;
  if (!deviated_ && position_ < procedure_.size()) {
    return procedure_[position_];
  }
  return PlanNextOp();
}

void SoftBiasSequencer::Report(const std::string& op, Outcome outcome,
                               std::optional<bool> goal_observed) {
  const bool following = !deviated_ && position_ < procedure_.size() &&
                         procedure_[position_] == op;
  log_.push_back({op, outcome});
  memo_.clear();
  if (following) {
    if (outcome != Outcome::kFailed) {
      ++position_;
      retried_ = false;
    } else if (Trusted(source_) && options_.retry_trusted_failure &&
               !retried_) {
      retried_ = true;  // Next() offers the same op once more
    } else if (RemainderCanReachGoal()) {
      ++position_;  // a failure K allows for (a probe's): keep following K
      retried_ = false;
    } else {
      deviated_ = true;
    }
  }
  if (goal_observed) {
    goal_reached_ = *goal_observed;
  } else {
    const WeightedStates now = CurrentStates();
    goal_reached_ = std::all_of(now.begin(), now.end(), [&](const auto& s) {
      return task_.GoalHolds(s.first);
    });
  }
}

// Whether the rest of K, run from a state the log still allows, reaches the
// goal. An uncovering probe expects some of its ops to fail; abandoning it
// at the first failure for the cheapest plan can run an op that hides the
// state (unlocking a window that was perhaps never locked), so the encounter
// would no longer reveal what the next one needs.
bool SoftBiasSequencer::RemainderCanReachGoal() const {
  for (const auto& [start, weight] : CurrentStates()) {
    WorldState state = start;
    for (size_t i = position_ + 1; i < procedure_.size(); ++i) {
      const std::optional<int> op = task_.OpIndex(procedure_[i]);
      if (!op) break;
      task_.Apply(*op, state);
      if (task_.GoalHolds(state)) return true;
    }
  }
  return false;
}

// The expected ops to the goal of running `op` next under a uniform belief,
// observing its outcome and whether the goal then holds. `useless` is set
// when the op can change nothing and tells nothing.
double SoftBiasSequencer::CostOf(const WeightedStates& belief, int op,
                                 int depth, bool* useless) const {
  std::map<std::pair<bool, bool>, std::map<WorldState, int>> branches;
  int total = 0;
  bool changes = false;
  for (const auto& [state, w] : belief) {
    WorldState next = state;
    const bool ok = task_.Apply(op, next);
    changes = changes || next != state;
    branches[{ok, task_.GoalHolds(next)}][next] += w;
    total += w;
  }
  *useless = !changes && branches.size() == 1;
  double cost = 1;
  for (const auto& [observed, states] : branches) {
    if (observed.second) continue;  // the goal holds: the episode ends
    int weight = 0;
    for (const auto& entry : states) weight += entry.second;
    cost +=
        static_cast<double>(weight) / total *
        ExpectedCost(WeightedStates(states.begin(), states.end()), depth - 1);
  }
  return cost;
}

double SoftBiasSequencer::ExpectedCost(const WeightedStates& belief,
                                       int depth) const {
  if (depth <= 0) return kUnreachable;
  auto key = std::make_pair(belief, depth);
  if (auto it = memo_.find(key); it != memo_.end()) return it->second;
  double best = kUnreachable;
  for (int op = 0; op < static_cast<int>(task_.operations().size()); ++op) {
    bool useless = false;
    const double cost = CostOf(belief, op, depth, &useless);
    if (!useless) best = std::min(best, cost);
  }
  memo_[key] = best;
  return best;
}

std::string SoftBiasSequencer::PlanNextOp() const {
  const WeightedStates belief = CurrentStates();
  // Ties go to what K suggests next, then to declaration order.
  std::vector<int> order;
  if (position_ < procedure_.size()) {
    if (auto op = task_.OpIndex(procedure_[position_])) order.push_back(*op);
  }
  for (int op = 0; op < static_cast<int>(task_.operations().size()); ++op) {
    order.push_back(op);
  }
  double best_cost = std::numeric_limits<double>::infinity();
  int best_op = order.front();
  for (int op : order) {
    bool useless = false;
    const double cost = CostOf(belief, op, options_.planning_depth, &useless);
    if (!useless && cost < best_cost - 1e-9) {
      best_cost = cost;
      best_op = op;
    }
  }
  return task_.operations()[best_op].name;
}

}  // namespace iom::policy
