// The task model: a task τ on an object class as a small state machine
// (docs/design.md#the-task-model). A Task is data loaded from
// schema/tasks/<name>.json; from it the paper's objects are computed rather
// than hand-coded:
//   κ(s)  optimal_for(state)        c(p)  redundancy(seq, state)
//   𝒦     procedures()              𝒰     probes()
//   K°(p) training_conditions(log)
//
// A world state assigns a value to every variable. Hidden variables take the
// instance's value at the start of an encounter; the others start at their
// `initial` value. An operation whose `requires` does not hold fails and
// changes nothing; otherwise it succeeds and applies its `effects`.
//
// Thread-safety: a Task is immutable after construction; share freely.
#ifndef IOM_PROTO_TASK_H_
#define IOM_PROTO_TASK_H_

#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "proto/procedure.h"
#include "proto/status.h"

namespace iom {

// Procedure, Outcome, ExecutedOp: proto/procedure.h.
// One value per variable, in Task::variables() order (bools are 0/1).
using WorldState = std::vector<int>;

enum class VariableKind { kBool, kInt };

struct Variable {
  std::string name;
  VariableKind kind = VariableKind::kBool;
  std::vector<int> values;  // the domain, in declared order
  bool hidden = false;
  int initial = 0;        // start value when not hidden
  bool persists = false;  // keeps its value between encounters
};

// The right-hand side of a comparison or an effect: a literal or the value
// of another variable (e.g. "turns" at_least "turns_needed").
struct Operand {
  int literal = 0;
  int variable = -1;  // >= 0: read this variable instead of the literal
};

struct Requirement {
  enum class Kind { kEquals, kNotEquals, kAtLeast, kAtMost };
  int variable = 0;
  Kind kind = Kind::kEquals;
  Operand rhs;
};

struct Effect {
  enum class Kind { kSet, kAdd };
  int variable = 0;
  Kind kind = Kind::kSet;
  Operand amount;
};

struct Operation {
  std::string name;
  std::string description;
  std::vector<Requirement> preconditions;  // the JSON "requires"
  std::vector<Effect> effects;
};

// What running a sequence from a state did. Execution stops when the goal
// holds: an encounter ends there.
struct Execution {
  std::vector<Outcome> outcomes;  // one per executed op (a prefix of the input)
  WorldState final_state;
  bool reached_goal = false;
  int failures = 0;
};

class Task {
 public:
  // Parses and validates a task file. Errors are kInvalidArgument (bad JSON
  // shape) or kUnprocessable (inconsistent model) with a message naming the
  // offending field, e.g. "operations.open-door.requires.latchd: unknown
  // variable".
  // Declaration order matters (it orders hidden states and derived
  // procedures), so parsing keeps it; the unordered overload sorts keys.
  static StatusOr<Task> FromJson(const nlohmann::ordered_json& json);
  static StatusOr<Task> FromJson(const nlohmann::json& json);
  static StatusOr<Task> FromJsonText(std::string_view text);
  // The canonical form, with derived procedures and probes filled in.
  nlohmann::ordered_json ToJson() const;

  const std::string& name() const { return name_; }
  const std::string& instruction() const { return instruction_; }
  const std::string& hints() const { return hints_; }
  const std::vector<Variable>& variables() const { return variables_; }
  const std::vector<Operation>& operations() const { return operations_; }
  // 𝒦: the de-redundified candidate procedures (listed or derived).
  const std::vector<Procedure>& procedures() const { return procedures_; }
  // 𝒰: sequences whose outcomes reveal κ(s) (listed or derived).
  const std::vector<Procedure>& probes() const { return probes_; }
  bool any_variable_persists() const;

  std::optional<int> OpIndex(std::string_view op) const;
  std::optional<int> VariableIndex(std::string_view name) const;
  // Checks that every op of `seq` belongs to the task (kUnprocessable
  // naming the first stranger, with `field` as the prefix).
  Status ValidateProcedure(const Procedure& seq, std::string_view field) const;

  // The start states of an encounter, one per assignment of the hidden
  // variables (the paper's hidden states s), in declaration order.
  const std::vector<WorldState>& hidden_states() const {
    return hidden_states_;
  }
  bool GoalHolds(const WorldState& state) const;
  // Applies op `op_index` to `state`; returns whether it succeeded.
  bool Apply(int op_index, WorldState& state) const;
  Execution Execute(const WorldState& start, const Procedure& seq) const;

  // κ(s): the candidates that reach the goal from `state` with no failure
  // and no droppable op.
  std::vector<Procedure> optimal_for(const WorldState& state) const;
  // c(p): how many ops of `seq` could be dropped while still completing the
  // task from `state`; nullopt if `seq` does not complete it.
  std::optional<int> redundancy(const Procedure& seq,
                                const WorldState& state) const;
  // K°(p): candidates that open with the log's ops up to and including its
  // first failure (its pre-retry prefix); the whole log when none failed.
  std::vector<Procedure> training_conditions(
      const std::vector<ExecutedOp>& log) const;
  // Whether running `seq` tells apart every pair of hidden states with
  // different κ (the paper's "uncovering").
  bool IsUncovering(const Procedure& seq) const;

  // The state a log leaves when started from `start`: the ops the log says
  // succeeded are applied (unknown outcomes follow the model).
  WorldState StateAfter(const WorldState& start,
                        const std::vector<ExecutedOp>& log) const;
  // The start state of the next encounter: persisting variables keep what
  // the last encounter left, the others return to `instance_start`.
  WorldState NextEncounterStart(const WorldState& instance_start,
                                const WorldState& left) const;

  // {"latched": true, ...} for the hidden variables (or all with `all`).
  nlohmann::json DescribeState(const WorldState& state, bool all = false) const;
  // Inverse of DescribeState(state, true); kInvalidArgument if malformed.
  StatusOr<WorldState> ParseState(const nlohmann::json& json) const;

 private:
  friend class TaskBuilder;
  Task() = default;

  int Value(const Operand& operand, const WorldState& state) const;
  bool Holds(const Requirement& req, const WorldState& state) const;
  std::optional<int> MinCompletion(const std::vector<int>& ops,
                                   const WorldState& state) const;

  std::string name_;
  std::string instruction_;
  std::string hints_;
  std::vector<Variable> variables_;
  std::vector<Operation> operations_;
  std::vector<Requirement> goal_;
  std::vector<Procedure> procedures_;
  std::vector<Procedure> probes_;
  std::vector<WorldState> hidden_states_;
};

}  // namespace iom

#endif  // IOM_PROTO_TASK_H_
