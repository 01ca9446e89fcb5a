#include "proto/task_derive.h"

#include <algorithm>
#include <deque>
#include <map>
#include <set>

namespace iom {
namespace {

constexpr size_t kMaxSearchStates = 200'000;
constexpr size_t kMaxProbeLength = 10;

// Backtracks from the goal states through the BFS predecessor lists.
void CollectPaths(
    const Task& task,
    const std::map<WorldState, std::vector<std::pair<WorldState, int>>>& pred,
    const WorldState& at, const WorldState& start, Procedure& suffix,
    size_t max_count, std::vector<Procedure>& out) {
  if (out.size() >= max_count) return;
  if (at == start) {
    out.emplace_back(suffix.rbegin(), suffix.rend());
    return;
  }
  auto it = pred.find(at);
  if (it == pred.end()) return;
  for (const auto& [from, op] : it->second) {
    suffix.push_back(task.operations()[op].name);
    CollectPaths(task, pred, from, start, suffix, max_count, out);
    suffix.pop_back();
  }
}

}  // namespace

std::vector<Procedure> ShortestCompletions(const Task& task,
                                           const WorldState& state,
                                           size_t max_count) {
  if (task.GoalHolds(state)) return {};
  // Layered BFS keeping every predecessor at minimal depth.
  std::map<WorldState, int> depth{{state, 0}};
  std::map<WorldState, std::vector<std::pair<WorldState, int>>> pred;
  std::vector<WorldState> layer{state};
  std::vector<WorldState> goals;
  const int num_ops = static_cast<int>(task.operations().size());
  for (int d = 0; !layer.empty() && goals.empty(); ++d) {
    std::vector<WorldState> next;
    for (const WorldState& from : layer) {
      for (int op = 0; op < num_ops; ++op) {
        WorldState to = from;
        if (!task.Apply(op, to)) continue;
        auto [it, inserted] = depth.emplace(to, d + 1);
        if (!inserted && it->second != d + 1) continue;
        pred[to].emplace_back(from, op);
        if (!inserted) continue;
        if (task.GoalHolds(to)) {
          goals.push_back(to);
        } else {
          next.push_back(to);
        }
      }
      if (depth.size() > kMaxSearchStates) return {};
    }
    layer = std::move(next);
  }
  std::vector<Procedure> paths;
  Procedure suffix;
  for (const WorldState& goal : goals) {
    CollectPaths(task, pred, goal, state, suffix, max_count, paths);
  }
  std::sort(paths.begin(), paths.end(),
            [&](const Procedure& a, const Procedure& b) {
              return std::lexicographical_compare(
                  a.begin(), a.end(), b.begin(), b.end(),
                  [&](const std::string& x, const std::string& y) {
                    return *task.OpIndex(x) < *task.OpIndex(y);
                  });
            });
  return paths;
}

std::vector<Procedure> DeriveProcedures(const Task& task) {
  std::vector<Procedure> out;
  for (const WorldState& state : task.hidden_states()) {
    for (Procedure& seq : ShortestCompletions(task, state, 16)) {
      if (std::find(out.begin(), out.end(), seq) == out.end()) {
        out.push_back(std::move(seq));
      }
    }
  }
  return out;
}

namespace {

// What a probe prefix has done to every hidden state: where each stands,
// whether it already reached the goal (and stopped), and which outcome
// signature class it falls in.
struct ProbeNode {
  std::vector<WorldState> states;
  std::vector<int> done;
  std::vector<int> signature_class;
  Procedure seq;
};

// Renumbers classes by first appearance so equal partitions compare equal.
void Normalize(std::vector<int>& classes) {
  std::map<int, int> renumber;
  for (int& c : classes) {
    auto [it, inserted] =
        renumber.emplace(c, static_cast<int>(renumber.size()));
    c = it->second;
  }
}

bool Separates(const ProbeNode& node, const std::vector<int>& kappa_class) {
  std::map<int, int> kappa_of_signature;
  for (size_t i = 0; i < node.states.size(); ++i) {
    auto [it, inserted] =
        kappa_of_signature.emplace(node.signature_class[i], kappa_class[i]);
    if (!inserted && it->second != kappa_class[i]) return false;
  }
  return true;
}

ProbeNode Extend(const Task& task, const ProbeNode& node, int op) {
  ProbeNode next = node;
  next.seq.push_back(task.operations()[op].name);
  for (size_t i = 0; i < node.states.size(); ++i) {
    int outcome = 2;  // stopped: the goal was already reached
    if (!node.done[i]) {
      outcome = task.Apply(op, next.states[i]) ? 1 : 0;
      next.done[i] = task.GoalHolds(next.states[i]);
    }
    next.signature_class[i] = node.signature_class[i] * 3 + outcome;
  }
  Normalize(next.signature_class);
  return next;
}

// When no sequence uncovers the state, the best first attempt is the
// candidate that completes the task from the most hidden states.
Procedure SafestCandidate(const Task& task) {
  const Procedure* best = &task.procedures().front();
  size_t best_count = 0;
  for (const Procedure& candidate : task.procedures()) {
    size_t count = 0;
    for (const WorldState& s : task.hidden_states()) {
      const Execution run = task.Execute(s, candidate);
      if (run.reached_goal && run.failures == 0) ++count;
    }
    if (count > best_count) {
      best = &candidate;
      best_count = count;
    }
  }
  return *best;
}

}  // namespace

std::vector<Procedure> DeriveProbes(const Task& task) {
  std::vector<Procedure> probes;
  for (const Procedure& candidate : task.procedures()) {
    if (task.IsUncovering(candidate)) probes.push_back(candidate);
  }
  if (!probes.empty()) return probes;

  std::vector<int> kappa_class;
  std::map<std::vector<Procedure>, int> kappa_ids;
  ProbeNode root;
  for (const WorldState& s : task.hidden_states()) {
    auto [it, inserted] = kappa_ids.emplace(task.optimal_for(s),
                                            static_cast<int>(kappa_ids.size()));
    kappa_class.push_back(it->second);
    root.states.push_back(s);
    root.done.push_back(task.GoalHolds(s));
    root.signature_class.push_back(0);
  }
  std::set<
      std::tuple<std::vector<WorldState>, std::vector<int>, std::vector<int>>>
      seen;
  std::deque<ProbeNode> queue{root};
  const int num_ops = static_cast<int>(task.operations().size());
  while (!queue.empty() && seen.size() < kMaxSearchStates) {
    ProbeNode node = std::move(queue.front());
    queue.pop_front();
    if (node.seq.size() >= kMaxProbeLength) continue;
    for (int op = 0; op < num_ops; ++op) {
      ProbeNode next = Extend(task, node, op);
      if (!seen.emplace(next.states, next.done, next.signature_class).second) {
        continue;
      }
      if (Separates(next, kappa_class)) return {next.seq};
      queue.push_back(std::move(next));
    }
  }
  return {SafestCandidate(task)};
}

}  // namespace iom
