// ScriptedExecutor: a dry-run executor, no robot. Outcomes come from a
// script, or are derived from the task model and a given hidden state:
//
//   {"state": {"latched": true},             optional: simulate the object
//    "outcomes": {"open-door": ["failed"]},  optional: per-op overrides
//    "default": "succeeded"}                 optional, used without a state
//
// Each run of an op consumes that op's next override, in order over the
// executor's life (so a script is one timeline across encounters). Without
// an override the outcome follows the task model from `state` (and
// goal_reached is reported), or is `default`. An override is what the
// robot observed, not what the object did: a forced "failed" is a slip
// that changes nothing, a forced "succeeded" changes the simulated object
// only if the model lets the op succeed, and an "unknown" one changes it
// as the model says. The simulated object starts each
// encounter from `state` (persisting variables keep what the last
// encounter left, as the task model says); variables `state` omits start
// at their initial value, and every hidden one must be given.
//
// Thread-safety: Run may be called from one thread at a time.
#ifndef IOM_ROBOT_SCRIPTED_EXECUTOR_H_
#define IOM_ROBOT_SCRIPTED_EXECUTOR_H_

#include <deque>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "robot/executor.h"

namespace iom::robot {

struct Script {
  nlohmann::json state;  // null: no simulated object
  std::map<std::string, std::deque<Outcome>> overrides;
  Outcome default_outcome = Outcome::kSucceeded;
};

// Parses a script document (see above); kInvalidArgument names the field.
StatusOr<Script> ParseScript(const std::string& json_text);

class ScriptedExecutor final : public SkillExecutor {
 public:
  ScriptedExecutor(Script script, std::string source);
  // Reads and parses a script file.
  static StatusOr<std::unique_ptr<ScriptedExecutor>> FromFile(
      const std::string& path);

  // Resets the simulated object for `task`; a state that does not fit the
  // task makes every op of the encounter unknown (logged).
  void BeginEncounter(const Task& task) override;
  SkillResult Run(const SkillRequest& request) override;
  std::string Describe() const override { return "script:" + source_; }

 private:
  Script script_;
  std::string source_;
  const Task* task_ = nullptr;
  std::optional<WorldState> start_;  // the instance's start state
  std::optional<WorldState> world_;  // the simulated object now
  bool bad_state_ = false;
};

// The start state `state` describes for `task` (see above).
StatusOr<WorldState> StartStateFor(const Task& task,
                                   const nlohmann::json& state);

}  // namespace iom::robot

#endif  // IOM_ROBOT_SCRIPTED_EXECUTOR_H_
