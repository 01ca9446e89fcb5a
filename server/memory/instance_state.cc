#include "server/memory/instance_state.h"

#include <nlohmann/json.hpp>

namespace iom::memory {

using json = nlohmann::json;

std::string EncodeInstanceState(const Task& task, const InstanceState& state) {
  json out = json::object();
  if (state.start) out["start"] = task.DescribeState(*state.start, true);
  if (state.left) out["left"] = task.DescribeState(*state.left, true);
  return out.empty() ? "" : out.dump();
}

InstanceState DecodeInstanceState(const Task& task, const std::string& text) {
  InstanceState state;
  if (text.empty()) return state;
  const json parsed = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (!parsed.is_object()) return state;
  for (const char* field : {"start", "left"}) {
    if (!parsed.contains(field)) continue;
    StatusOr<WorldState> ws = task.ParseState(parsed[field]);
    if (!ws.ok()) continue;
    (std::string(field) == "start" ? state.start : state.left) = *ws;
  }
  return state;
}

std::optional<WorldState> ExpectedStart(const Task& task,
                                        const InstanceState& state) {
  if (!state.start) return std::nullopt;
  if (!state.left || !task.any_variable_persists()) return state.start;
  return task.NextEncounterStart(*state.start, *state.left);
}

Procedure ProcedureToRecall(const Task& task,
                            const store::ProcedureRecord& record) {
  if (!task.any_variable_persists() ||
      record.source == store::ProcedureSource::kManual) {
    return record.procedure;
  }
  const std::optional<WorldState> next =
      ExpectedStart(task, DecodeInstanceState(task, record.state));
  if (!next) return record.procedure;
  const std::vector<Procedure> kappa = task.optimal_for(*next);
  return kappa.empty() ? record.procedure : kappa.front();
}

}  // namespace iom::memory
