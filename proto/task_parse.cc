// Task file parsing and validation: JSON → Task, every error naming the
// field it is about. Derivation of 𝒦 and 𝒰 lives in task_derive.cc.
#include <algorithm>
#include <nlohmann/json.hpp>
#include <set>

#include "proto/task.h"
#include "proto/task_derive.h"

namespace iom {
namespace {

using json = nlohmann::ordered_json;

constexpr size_t kMaxVariables = 16;
constexpr size_t kMaxDomain = 64;
constexpr size_t kMaxOperations = 32;
constexpr size_t kMaxHiddenStates = 4096;
constexpr size_t kMaxSequenceLength = 32;
constexpr size_t kMaxListed = 256;
constexpr size_t kMaxText = 4096;

bool ValidName(const std::string& s) {
  if (s.empty() || s.size() > 64) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-' ||
           c == '_';
  });
}

Status Bad(const std::string& field, const std::string& why) {
  return InvalidArgument(field + ": " + why);
}
Status Wrong(const std::string& field, const std::string& why) {
  return Unprocessable(field + ": " + why);
}

StatusOr<std::string> OptionalText(const json& j, const char* key) {
  auto it = j.find(key);
  if (it == j.end()) return std::string();
  if (!it->is_string()) return Bad(key, "expected a string");
  std::string s = it->get<std::string>();
  if (s.size() > kMaxText) return Bad(key, "longer than 4096 bytes");
  return s;
}

StatusOr<bool> ParsePersistence(const json& j, const std::string& field) {
  if (!j.is_string()) return Bad(field, "expected \"reset\" or \"persist\"");
  const std::string s = j.get<std::string>();
  if (s == "reset") return false;
  if (s == "persist") return true;
  return Bad(field, "expected \"reset\" or \"persist\", got \"" + s + "\"");
}

}  // namespace

// Builds a Task field by field; a friend of Task so the result stays
// immutable to everyone else.
class TaskBuilder {
 public:
  StatusOr<Task> Build(const json& j) {
    if (!j.is_object()) return Bad("task", "expected a JSON object");
    IOM_RETURN_IF_ERROR(CheckKnownFields(j));
    IOM_RETURN_IF_ERROR(ParseHeader(j));
    IOM_RETURN_IF_ERROR(ParseVariables(j));
    IOM_RETURN_IF_ERROR(ParsePersistDefault(j));
    IOM_RETURN_IF_ERROR(ParseOperations(j));
    IOM_RETURN_IF_ERROR(ParseGoal(j));
    IOM_RETURN_IF_ERROR(EnumerateHiddenStates());
    IOM_RETURN_IF_ERROR(CheckGoalReachable());
    IOM_RETURN_IF_ERROR(ParseOrDeriveProcedures(j));
    IOM_RETURN_IF_ERROR(ParseOrDeriveProbes(j));
    return std::move(task_);
  }

 private:
  Status CheckKnownFields(const json& j) {
    static const std::set<std::string> kKnown = {
        "name",      "instruction",        "hints",  "description",
        "variables", "operations",         "goal",   "procedures",
        "probes",    "between_encounters", "version"};
    for (const auto& [key, value] : j.items()) {
      if (!kKnown.count(key)) return Bad(key, "unknown field");
    }
    return Status::Ok();
  }

  Status ParseHeader(const json& j) {
    auto name = j.find("name");
    if (name == j.end() || !name->is_string()) {
      return Bad("name", "required string");
    }
    task_.name_ = name->get<std::string>();
    if (!ValidName(task_.name_)) {
      return Bad("name", "use 1-64 of [a-z0-9_-]");
    }
    auto instruction = j.find("instruction");
    if (instruction == j.end() || !instruction->is_string() ||
        instruction->get<std::string>().empty()) {
      return Bad("instruction", "required non-empty string");
    }
    IOM_ASSIGN_OR_RETURN(task_.instruction_, OptionalText(j, "instruction"));
    IOM_ASSIGN_OR_RETURN(task_.hints_, OptionalText(j, "hints"));
    IOM_ASSIGN_OR_RETURN(std::string unused, OptionalText(j, "description"));
    (void)unused;
    return Status::Ok();
  }

  StatusOr<std::vector<int>> ParseDomain(const json& spec,
                                         const std::string& field,
                                         VariableKind* kind) {
    std::vector<int> values;
    if (auto range = spec.find("range"); range != spec.end()) {
      if (!range->is_array() || range->size() != 2 ||
          !(*range)[0].is_number_integer() ||
          !(*range)[1].is_number_integer()) {
        return Bad(field + ".range", "expected [min, max] integers");
      }
      const int64_t lo = (*range)[0].get<int64_t>();
      const int64_t hi = (*range)[1].get<int64_t>();
      if (lo > hi || hi - lo + 1 > static_cast<int64_t>(kMaxDomain) ||
          lo < -1'000'000 || hi > 1'000'000) {
        return Bad(field + ".range", "need min <= max, at most 64 values");
      }
      *kind = VariableKind::kInt;
      for (int64_t v = lo; v <= hi; ++v) values.push_back(static_cast<int>(v));
      return values;
    }
    auto list = spec.find("values");
    if (list == spec.end() || !list->is_array() || list->empty() ||
        list->size() > kMaxDomain) {
      return Bad(field + ".values", "expected 1-64 values (or a range)");
    }
    const bool booleans = (*list)[0].is_boolean();
    *kind = booleans ? VariableKind::kBool : VariableKind::kInt;
    for (size_t i = 0; i < list->size(); ++i) {
      const json& v = (*list)[i];
      const std::string at = field + ".values[" + std::to_string(i) + "]";
      if (booleans && v.is_boolean()) {
        values.push_back(v.get<bool>() ? 1 : 0);
      } else if (!booleans && v.is_number_integer() &&
                 std::abs(v.get<int64_t>()) <= 1'000'000) {
        values.push_back(static_cast<int>(v.get<int64_t>()));
      } else {
        return Bad(at, "values must be all booleans or all small integers");
      }
      if (std::count(values.begin(), values.end(), values.back()) > 1) {
        return Bad(at, "duplicate value");
      }
    }
    return values;
  }

  StatusOr<int> ParseLiteral(const json& v, const Variable& var,
                             const std::string& field, bool must_be_in_domain) {
    int value = 0;
    if (var.kind == VariableKind::kBool && v.is_boolean()) {
      value = v.get<bool>() ? 1 : 0;
    } else if (var.kind == VariableKind::kInt && v.is_number_integer() &&
               std::abs(v.get<int64_t>()) <= 1'000'000) {
      value = static_cast<int>(v.get<int64_t>());
    } else {
      return Bad(field,
                 std::string("expected a ") +
                     (var.kind == VariableKind::kBool ? "boolean" : "integer") +
                     " for '" + var.name + "'");
    }
    if (must_be_in_domain && std::find(var.values.begin(), var.values.end(),
                                       value) == var.values.end()) {
      return Wrong(field, "value not in the domain of '" + var.name + "'");
    }
    return value;
  }

  Status ParseVariable(const std::string& name, const json& spec) {
    const std::string field = "variables." + name;
    if (!ValidName(name)) return Bad(field, "use 1-64 of [a-z0-9_-]");
    if (!spec.is_object()) return Bad(field, "expected an object");
    for (const auto& [key, value] : spec.items()) {
      if (key != "values" && key != "range" && key != "hidden" &&
          key != "initial" && key != "between_encounters" &&
          key != "description") {
        return Bad(field + "." + key, "unknown field");
      }
    }
    Variable var;
    var.name = name;
    IOM_ASSIGN_OR_RETURN(var.values, ParseDomain(spec, field, &var.kind));
    if (auto hidden = spec.find("hidden"); hidden != spec.end()) {
      if (!hidden->is_boolean()) return Bad(field + ".hidden", "expected bool");
      var.hidden = hidden->get<bool>();
    }
    var.initial = var.values.front();
    if (auto initial = spec.find("initial"); initial != spec.end()) {
      IOM_ASSIGN_OR_RETURN(
          var.initial, ParseLiteral(*initial, var, field + ".initial", true));
    }
    if (auto p = spec.find("between_encounters"); p != spec.end()) {
      IOM_ASSIGN_OR_RETURN(var.persists,
                           ParsePersistence(*p, field + ".between_encounters"));
      explicit_persistence_.insert(name);
    }
    task_.variables_.push_back(std::move(var));
    return Status::Ok();
  }

  Status ParseVariables(const json& j) {
    auto vars = j.find("variables");
    if (vars == j.end() || !vars->is_object() || vars->empty()) {
      return Bad("variables", "required non-empty object");
    }
    if (vars->size() > kMaxVariables) return Bad("variables", "more than 16");
    for (const auto& [name, spec] : vars->items()) {
      IOM_RETURN_IF_ERROR(ParseVariable(name, spec));
    }
    return Status::Ok();
  }

  Status ParsePersistDefault(const json& j) {
    auto p = j.find("between_encounters");
    if (p == j.end()) return Status::Ok();
    IOM_ASSIGN_OR_RETURN(bool persists,
                         ParsePersistence(*p, "between_encounters"));
    for (Variable& var : task_.variables_) {
      if (!explicit_persistence_.count(var.name)) var.persists = persists;
    }
    return Status::Ok();
  }

  StatusOr<int> VariableRef(const std::string& name, const std::string& field) {
    const std::optional<int> index = task_.VariableIndex(name);
    if (!index) return Wrong(field, "unknown variable '" + name + "'");
    return *index;
  }

  StatusOr<Operand> ParseOperand(const json& v, const Variable& lhs,
                                 const std::string& field, bool in_domain) {
    Operand operand;
    if (v.is_string()) {
      IOM_ASSIGN_OR_RETURN(operand.variable,
                           VariableRef(v.get<std::string>(), field));
      if (task_.variables_[operand.variable].kind != lhs.kind) {
        return Wrong(field, "compares variables of different kinds");
      }
      return operand;
    }
    IOM_ASSIGN_OR_RETURN(operand.literal,
                         ParseLiteral(v, lhs, field, in_domain));
    return operand;
  }

  StatusOr<std::vector<Requirement>> ParseConditions(const json& spec,
                                                     const std::string& field) {
    if (!spec.is_object()) return Bad(field, "expected an object");
    std::vector<Requirement> out;
    for (const auto& [name, cond] : spec.items()) {
      const std::string at = field + "." + name;
      Requirement req;
      IOM_ASSIGN_OR_RETURN(req.variable, VariableRef(name, at));
      const Variable& var = task_.variables_[req.variable];
      if (!cond.is_object()) {
        IOM_ASSIGN_OR_RETURN(req.rhs, ParseOperand(cond, var, at, true));
        out.push_back(req);
        continue;
      }
      static const std::pair<const char*, Requirement::Kind> kKinds[] = {
          {"equals", Requirement::Kind::kEquals},
          {"not", Requirement::Kind::kNotEquals},
          {"at_least", Requirement::Kind::kAtLeast},
          {"at_most", Requirement::Kind::kAtMost}};
      if (cond.size() != 1) return Bad(at, "expected one comparison");
      bool known = false;
      for (const auto& [key, kind] : kKinds) {
        if (!cond.contains(key)) continue;
        known = true;
        req.kind = kind;
        const bool ordered = kind == Requirement::Kind::kAtLeast ||
                             kind == Requirement::Kind::kAtMost;
        if (ordered && var.kind != VariableKind::kInt) {
          return Wrong(at, std::string(key) + " needs an integer variable");
        }
        IOM_ASSIGN_OR_RETURN(
            req.rhs, ParseOperand(cond[key], var, at + "." + key, !ordered));
      }
      if (!known) return Bad(at, "expected equals, not, at_least or at_most");
      out.push_back(req);
    }
    return out;
  }

  StatusOr<std::vector<Effect>> ParseEffects(const json& spec,
                                             const std::string& field) {
    if (!spec.is_object() || spec.empty()) {
      return Wrong(field, "the operation changes nothing (no effects)");
    }
    std::vector<Effect> out;
    for (const auto& [name, value] : spec.items()) {
      const std::string at = field + "." + name;
      Effect effect;
      IOM_ASSIGN_OR_RETURN(effect.variable, VariableRef(name, at));
      const Variable& var = task_.variables_[effect.variable];
      if (value.is_object()) {
        if (value.size() != 1 || !value.contains("add")) {
          return Bad(at, "expected {\"add\": n}");
        }
        if (var.kind != VariableKind::kInt) {
          return Wrong(at, "add needs an integer variable");
        }
        effect.kind = Effect::Kind::kAdd;
        IOM_ASSIGN_OR_RETURN(
            effect.amount, ParseOperand(value["add"], var, at + ".add", false));
        if (effect.amount.variable < 0 && effect.amount.literal == 0) {
          return Wrong(at + ".add", "adding 0 changes nothing");
        }
      } else {
        IOM_ASSIGN_OR_RETURN(effect.amount, ParseOperand(value, var, at, true));
      }
      out.push_back(effect);
    }
    return out;
  }

  Status ParseOperations(const json& j) {
    auto ops = j.find("operations");
    if (ops == j.end() || !ops->is_object() || ops->empty()) {
      return Bad("operations", "required non-empty object");
    }
    if (ops->size() > kMaxOperations) return Bad("operations", "more than 32");
    for (const auto& [name, spec] : ops->items()) {
      const std::string field = "operations." + name;
      if (!ValidName(name)) return Bad(field, "use 1-64 of [a-z0-9_-]");
      if (!spec.is_object()) return Bad(field, "expected an object");
      for (const auto& [key, value] : spec.items()) {
        if (key != "requires" && key != "effects" && key != "description") {
          return Bad(field + "." + key, "unknown field");
        }
      }
      Operation op;
      op.name = name;
      IOM_ASSIGN_OR_RETURN(op.description, OptionalText(spec, "description"));
      if (spec.contains("requires")) {
        IOM_ASSIGN_OR_RETURN(
            op.preconditions,
            ParseConditions(spec["requires"], field + ".requires"));
      }
      IOM_ASSIGN_OR_RETURN(
          op.effects,
          ParseEffects(spec.value("effects", json()), field + ".effects"));
      task_.operations_.push_back(std::move(op));
    }
    return Status::Ok();
  }

  Status ParseGoal(const json& j) {
    auto goal = j.find("goal");
    if (goal == j.end() || !goal->is_object() || goal->empty()) {
      return Bad("goal", "required non-empty object");
    }
    IOM_ASSIGN_OR_RETURN(task_.goal_, ParseConditions(*goal, "goal"));
    return Status::Ok();
  }

  Status EnumerateHiddenStates() {
    WorldState start;
    size_t count = 1;
    for (const Variable& var : task_.variables_) {
      start.push_back(var.initial);
      if (var.hidden) count *= var.values.size();
      if (count > kMaxHiddenStates) {
        return Wrong("variables", "more than 4096 hidden states");
      }
    }
    std::vector<WorldState> states{start};
    for (size_t v = 0; v < task_.variables_.size(); ++v) {
      if (!task_.variables_[v].hidden) continue;
      std::vector<WorldState> expanded;
      for (const WorldState& partial : states) {
        for (int value : task_.variables_[v].values) {
          WorldState s = partial;
          s[v] = value;
          expanded.push_back(std::move(s));
        }
      }
      states = std::move(expanded);
    }
    task_.hidden_states_ = std::move(states);
    return Status::Ok();
  }

  Status CheckGoalReachable() {
    for (const WorldState& state : task_.hidden_states_) {
      if (ShortestCompletions(task_, state, 1).empty()) {
        return Wrong("goal", "unreachable from hidden state " +
                                 task_.DescribeState(state).dump());
      }
    }
    return Status::Ok();
  }

  StatusOr<std::vector<Procedure>> ParseSequences(const json& list,
                                                  const std::string& field) {
    if (!list.is_array() || list.empty() || list.size() > kMaxListed) {
      return Bad(field, "expected a non-empty array of op lists");
    }
    std::vector<Procedure> out;
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string at = field + "[" + std::to_string(i) + "]";
      const json& seq = list[i];
      if (!seq.is_array() || seq.empty() || seq.size() > kMaxSequenceLength) {
        return Bad(at, "expected a non-empty array of at most 32 op names");
      }
      Procedure s;
      for (const json& op : seq) {
        if (!op.is_string()) return Bad(at, "op names must be strings");
        s.push_back(op.get<std::string>());
      }
      IOM_RETURN_IF_ERROR(task_.ValidateProcedure(s, at));
      if (std::find(out.begin(), out.end(), s) != out.end()) {
        return Wrong(at, "listed twice");
      }
      out.push_back(std::move(s));
    }
    return out;
  }

  Status ParseOrDeriveProcedures(const json& j) {
    if (!j.contains("procedures")) {
      task_.procedures_ = DeriveProcedures(task_);
      return Status::Ok();
    }
    IOM_ASSIGN_OR_RETURN(task_.procedures_,
                         ParseSequences(j["procedures"], "procedures"));
    for (size_t i = 0; i < task_.procedures_.size(); ++i) {
      const bool works_somewhere = std::any_of(
          task_.hidden_states_.begin(), task_.hidden_states_.end(),
          [&](const WorldState& s) {
            const Execution run = task_.Execute(s, task_.procedures_[i]);
            return run.reached_goal && run.failures == 0;
          });
      if (!works_somewhere) {
        return Wrong("procedures[" + std::to_string(i) + "]",
                     "fails from every hidden state");
      }
    }
    for (const WorldState& state : task_.hidden_states_) {
      if (task_.optimal_for(state).empty()) {
        return Wrong("procedures", "no listed procedure is optimal for " +
                                       task_.DescribeState(state).dump());
      }
    }
    return Status::Ok();
  }

  Status ParseOrDeriveProbes(const json& j) {
    if (!j.contains("probes")) {
      task_.probes_ = DeriveProbes(task_);
      return Status::Ok();
    }
    IOM_ASSIGN_OR_RETURN(task_.probes_, ParseSequences(j["probes"], "probes"));
    for (size_t i = 0; i < task_.probes_.size(); ++i) {
      if (!task_.IsUncovering(task_.probes_[i])) {
        return Wrong("probes[" + std::to_string(i) + "]",
                     "does not uncover the hidden state");
      }
    }
    return Status::Ok();
  }

  Task task_;
  std::set<std::string> explicit_persistence_;
};

StatusOr<Task> Task::FromJson(const nlohmann::ordered_json& json) {
  return TaskBuilder().Build(json);
}

StatusOr<Task> Task::FromJsonText(std::string_view text) {
  json parsed = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (parsed.is_discarded()) return InvalidArgument("task: not valid JSON");
  return FromJson(parsed);
}

StatusOr<Task> Task::FromJson(const nlohmann::json& json) {
  return FromJsonText(json.dump());
}

}  // namespace iom
