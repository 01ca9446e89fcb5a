#include "policy/labeller.h"

#include "policy/encoding.h"
#include "proto/api.h"
#include "proto/json_util.h"

namespace iom::policy {

using json = nlohmann::json;

StatusOr<json> LabelEpisode(const std::map<std::string, Task>& tasks,
                            const json& episode) {
  if (!episode.is_object()) return InvalidArgument("episode: expected object");
  IOM_ASSIGN_OR_RETURN(std::string task_name,
                       RequiredString(episode, "task", 256));
  auto task_it = tasks.find(task_name);
  if (task_it == tasks.end()) {
    return NotFound("task '" + task_name + "' is not in the catalog");
  }
  const Task& task = task_it->second;
  // The encounter parser already validates op logs; reuse it.
  json as_encounter = {{"task", task_name},
                       {"success", true},
                       {"object_key", "labeller"},
                       {"operations", episode.value("operations", json())}};
  IOM_ASSIGN_OR_RETURN(EncounterRequest parsed,
                       ParseEncounterRequest(as_encounter, RequestLimits{}));
  Procedure sequence;
  for (const ExecutedOp& step : parsed.operations) sequence.push_back(step.op);
  IOM_RETURN_IF_ERROR(task.ValidateProcedure(sequence, "operations"));

  Procedure prefix;
  for (const ExecutedOp& step : parsed.operations) {
    prefix.push_back(step.op);
    if (step.outcome == Outcome::kFailed) break;
  }
  const std::vector<Procedure> conditions =
      task.training_conditions(parsed.operations);
  json encodings = json::array();
  for (const Procedure& k : conditions) {
    encodings.push_back(
        {{"text", CanonicalText(k)}, {"one_hot", OneHot(task, k)}});
  }
  json label = {{"task", task_name},
                {"sequence", sequence},
                {"pre_retry_prefix", prefix},
                {"training_conditions", conditions},
                {"encodings", encodings}};
  if (episode.contains("id")) label["id"] = episode["id"];
  return label;
}

LabelStats LabelStream(const std::map<std::string, Task>& tasks,
                       std::istream& in, std::ostream& out,
                       std::ostream& errors) {
  LabelStats stats;
  std::string line;
  for (size_t number = 1; std::getline(in, line); ++number) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    StatusOr<json> episode = ParseJsonBounded(line);
    StatusOr<json> label =
        episode.ok() ? LabelEpisode(tasks, *episode) : episode.status();
    if (!label.ok()) {
      errors << "line " << number << ": " << label.status().ToString() << "\n";
      ++stats.rejected;
      continue;
    }
    out << label->dump() << "\n";
    ++stats.labelled;
  }
  return stats;
}

}  // namespace iom::policy
