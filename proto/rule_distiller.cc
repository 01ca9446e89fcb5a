#include "proto/rule_distiller.h"

#include <algorithm>
#include <nlohmann/json.hpp>

namespace iom {

std::vector<size_t> NoiseFailures(const std::vector<ExecutedOp>& log) {
  std::vector<size_t> noise;
  for (size_t i = 0; i < log.size(); ++i) {
    if (log[i].outcome != Outcome::kFailed) continue;
    for (size_t j = i + 1; j < log.size(); ++j) {
      if (log[j].op == log[i].op && log[j].outcome == Outcome::kSucceeded) {
        noise.push_back(i);
        break;
      }
      // Anything other than a failure may have changed the state.
      if (log[j].outcome != Outcome::kFailed) break;
    }
  }
  return noise;
}

bool ConsistentWith(const Task& task, const WorldState& start,
                    const std::vector<ExecutedOp>& log,
                    const std::vector<size_t>& skip) {
  WorldState state = start;
  for (size_t i = 0; i < log.size(); ++i) {
    if (std::find(skip.begin(), skip.end(), i) != skip.end()) continue;
    const std::optional<int> op = task.OpIndex(log[i].op);
    if (!op) return false;
    const bool succeeded = task.Apply(*op, state);
    if (log[i].outcome == Outcome::kUnknown) continue;
    if (succeeded != (log[i].outcome == Outcome::kSucceeded)) return false;
  }
  return true;
}

RuleDistillation DistillOutcomes(
    const Task& task, const std::vector<ExecutedOp>& log,
    const std::vector<WorldState>& start_candidates) {
  RuleDistillation result;
  result.noise = NoiseFailures(log);
  for (const WorldState& start : start_candidates) {
    if (ConsistentWith(task, start, log, result.noise)) {
      result.consistent.push_back(start);
    }
  }
  if (result.consistent.empty()) {
    result.reason = "outcomes contradict every hidden state";
    return result;
  }
  result.optimal = task.optimal_for(result.consistent.front());
  for (const WorldState& s : result.consistent) {
    if (task.optimal_for(s) != result.optimal) {
      result.optimal.clear();
      result.reason = std::to_string(result.consistent.size()) +
                      " hidden states remain with different procedures";
      return result;
    }
  }
  if (result.optimal.empty()) {
    result.reason = "no candidate procedure is optimal for the revealed state";
    return result;
  }
  result.revealed = true;
  result.procedure = result.optimal.front();
  result.reason =
      result.consistent.size() == 1
          ? "revealed " + task.DescribeState(result.consistent.front()).dump()
          : "the remaining hidden states share their procedure";
  return result;
}

}  // namespace iom
