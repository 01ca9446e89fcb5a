// Task → canonical JSON (the form GET /v1/tasks/{name} serves).
#include <nlohmann/json.hpp>

#include "proto/task.h"

namespace iom {
namespace {

using json = nlohmann::ordered_json;

json Literal(const Variable& var, int value) {
  if (var.kind == VariableKind::kBool) return json(value != 0);
  return json(value);
}

json OperandJson(const Task& task, const Variable& lhs, const Operand& o) {
  if (o.variable >= 0) return json(task.variables()[o.variable].name);
  return Literal(lhs, o.literal);
}

json ConditionsJson(const Task& task, const std::vector<Requirement>& reqs) {
  json out = json::object();
  for (const Requirement& r : reqs) {
    const Variable& var = task.variables()[r.variable];
    json rhs = OperandJson(task, var, r.rhs);
    switch (r.kind) {
      case Requirement::Kind::kEquals:
        out[var.name] = rhs;
        break;
      case Requirement::Kind::kNotEquals:
        out[var.name] = {{"not", rhs}};
        break;
      case Requirement::Kind::kAtLeast:
        out[var.name] = {{"at_least", rhs}};
        break;
      case Requirement::Kind::kAtMost:
        out[var.name] = {{"at_most", rhs}};
        break;
    }
  }
  return out;
}

json VariableJson(const Variable& var) {
  json values = json::array();
  for (int v : var.values) values.push_back(Literal(var, v));
  json out = {{"values", values}, {"hidden", var.hidden}};
  if (!var.hidden) out["initial"] = Literal(var, var.initial);
  out["between_encounters"] = var.persists ? "persist" : "reset";
  return out;
}

}  // namespace

nlohmann::ordered_json Task::ToJson() const {
  json vars = json::object();
  for (const Variable& var : variables_) vars[var.name] = VariableJson(var);
  json ops = json::object();
  for (const Operation& op : operations_) {
    json effects = json::object();
    for (const Effect& e : op.effects) {
      const Variable& var = variables_[e.variable];
      json amount = OperandJson(*this, var, e.amount);
      effects[var.name] =
          e.kind == Effect::Kind::kAdd ? json{{"add", amount}} : amount;
    }
    json spec = {{"effects", effects}};
    if (!op.preconditions.empty()) {
      spec["requires"] = ConditionsJson(*this, op.preconditions);
    }
    if (!op.description.empty()) spec["description"] = op.description;
    ops[op.name] = spec;
  }
  json out = {{"name", name_},
              {"instruction", instruction_},
              {"variables", vars},
              {"operations", ops},
              {"goal", ConditionsJson(*this, goal_)},
              {"procedures", procedures_},
              {"probes", probes_}};
  if (!hints_.empty()) out["hints"] = hints_;
  return out;
}

}  // namespace iom
