#include "robot/scripted_executor.h"

#include <spdlog/spdlog.h>

#include "robot/durable_file.h"

namespace iom::robot {
namespace {

StatusOr<Outcome> OutcomeField(const nlohmann::json& value,
                               const std::string& field) {
  if (value.is_string()) {
    if (auto o = ParseOutcome(value.get<std::string>())) return *o;
  }
  return InvalidArgument("script: " + field +
                         ": expected \"succeeded\", \"failed\" or \"unknown\"");
}

StatusOr<int> VariableValue(const Variable& v, const nlohmann::json& value) {
  int x = 0;
  if (value.is_boolean() && v.kind == VariableKind::kBool) {
    x = value.get<bool>() ? 1 : 0;
  } else if (value.is_number_integer()) {
    x = value.get<int>();
  } else {
    return InvalidArgument("state." + v.name + ": wrong type");
  }
  for (int allowed : v.values) {
    if (allowed == x) return x;
  }
  return InvalidArgument("state." + v.name + ": value out of its domain");
}

}  // namespace

StatusOr<Script> ParseScript(const std::string& json_text) {
  const nlohmann::json doc = nlohmann::json::parse(json_text, nullptr, false);
  if (!doc.is_object()) return InvalidArgument("script: not a JSON object");
  Script script;
  for (const auto& [key, value] : doc.items()) {
    if (key == "state") {
      if (!value.is_object()) return InvalidArgument("script: state: object");
      script.state = value;
    } else if (key == "outcomes") {
      if (!value.is_object()) {
        return InvalidArgument("script: outcomes: expected {op: [outcome]}");
      }
      for (const auto& [op, list] : value.items()) {
        if (!list.is_array()) {
          return InvalidArgument("script: outcomes." + op +
                                 ": expected a list");
        }
        for (const nlohmann::json& o : list) {
          IOM_ASSIGN_OR_RETURN(Outcome outcome,
                               OutcomeField(o, "outcomes." + op));
          script.overrides[op].push_back(outcome);
        }
      }
    } else if (key == "default") {
      IOM_ASSIGN_OR_RETURN(script.default_outcome,
                           OutcomeField(value, "default"));
    } else if (key != "comment") {
      return InvalidArgument("script: unknown field '" + key + "'");
    }
  }
  return script;
}

StatusOr<WorldState> StartStateFor(const Task& task,
                                   const nlohmann::json& state) {
  for (const auto& [name, value] : state.items()) {
    if (!task.VariableIndex(name)) {
      return InvalidArgument("state." + name + ": task " + task.name() +
                             " has no such variable");
    }
  }
  WorldState start;
  for (const Variable& v : task.variables()) {
    if (!state.contains(v.name)) {
      if (v.hidden) {
        return InvalidArgument("state: hidden variable " + v.name +
                               " must be given");
      }
      start.push_back(v.initial);
      continue;
    }
    IOM_ASSIGN_OR_RETURN(int x, VariableValue(v, state[v.name]));
    start.push_back(x);
  }
  return start;
}

ScriptedExecutor::ScriptedExecutor(Script script, std::string source)
    : script_(std::move(script)), source_(std::move(source)) {}

StatusOr<std::unique_ptr<ScriptedExecutor>> ScriptedExecutor::FromFile(
    const std::string& path) {
  StatusOr<std::string> text = ReadWholeFile(path);
  if (!text.ok()) {
    return InvalidArgument("script " + path + ": " + text.status().message());
  }
  StatusOr<Script> script = ParseScript(*text);
  if (!script.ok()) {
    return InvalidArgument(path + ": " + script.status().message());
  }
  return std::make_unique<ScriptedExecutor>(std::move(script).value(), path);
}

void ScriptedExecutor::BeginEncounter(const Task& task) {
  const bool same_task = task_ && task_->name() == task.name();
  task_ = &task;
  bad_state_ = false;
  if (script_.state.is_null()) {
    world_.reset();
    return;
  }
  if (!same_task || !start_) {
    StatusOr<WorldState> start = StartStateFor(task, script_.state);
    if (!start.ok()) {
      spdlog::error("robot: script {}: {}", source_, start.status().message());
      bad_state_ = true;
      start_.reset();
      world_.reset();
      return;
    }
    start_ = *start;
    world_ = *start;
    return;
  }
  world_ = task.NextEncounterStart(*start_, *world_);
}

SkillResult ScriptedExecutor::Run(const SkillRequest& request) {
  SkillResult result;
  if (bad_state_) {
    result.detail = "script state does not fit the task";
    return result;
  }
  const std::optional<int> op =
      task_ ? task_->OpIndex(request.op) : std::nullopt;
  const std::optional<WorldState> before = world_;
  const bool model_ok = world_ && op && task_->Apply(*op, *world_);
  auto it = script_.overrides.find(request.op);
  if (it != script_.overrides.end() && !it->second.empty()) {
    result.outcome = it->second.front();
    it->second.pop_front();
    result.detail = "scripted";
    // A scripted failure is a slip: the object did not move.
    if (result.outcome == Outcome::kFailed) world_ = before;
  } else if (world_ && op) {
    result.outcome = model_ok ? Outcome::kSucceeded : Outcome::kFailed;
    result.detail = "model";
  } else {
    result.outcome = script_.default_outcome;
    result.detail = "default";
  }
  if (world_) result.goal_reached = task_->GoalHolds(*world_);
  return result;
}

}  // namespace iom::robot
