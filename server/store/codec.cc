#include "server/store/codec.h"

#include <limits>
#include <nlohmann/json.hpp>
#include <utility>

namespace iom::store::internal {
namespace {

using nlohmann::json;

std::string Dump(const json& value) {
  return value.dump(-1, ' ', false, json::error_handler_t::replace);
}

Status Damaged(std::string_view what, std::string_view text) {
  constexpr size_t kQuote = 80;
  return Status(StatusCode::kDataLoss,
                "store: stored " + std::string(what) + " is damaged: '" +
                    std::string(text.substr(0, kQuote)) + "'");
}

template <typename T>
StatusOr<T> Stored(StatusOr<T> parsed, std::string_view what,
                   std::string_view name) {
  if (parsed.ok()) return parsed;
  return Damaged(what, name);
}

}  // namespace

std::string EncodeProcedure(const Procedure& procedure) {
  return Dump(json(procedure));
}

StatusOr<Procedure> DecodeProcedure(std::string_view text) {
  json value = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (!value.is_array()) return Damaged("procedure", text);
  Procedure procedure;
  procedure.reserve(value.size());
  for (const json& op : value) {
    if (!op.is_string()) return Damaged("procedure", text);
    procedure.push_back(op.get<std::string>());
  }
  return procedure;
}

std::string EncodeCandidates(const std::vector<RecallCandidate>& candidates) {
  json array = json::array();
  for (const RecallCandidate& c : candidates) {
    array.push_back({{"instance_id", c.instance_id}, {"score", c.score}});
  }
  return Dump(array);
}

StatusOr<std::vector<RecallCandidate>> DecodeCandidates(std::string_view text) {
  json value = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (!value.is_array()) return Damaged("recall candidates", text);
  std::vector<RecallCandidate> candidates;
  for (const json& c : value) {
    if (!c.is_object() || !c.contains("instance_id") ||
        !c["instance_id"].is_number_integer() || !c.contains("score")) {
      return Damaged("recall candidates", text);
    }
    // A NaN score was written as null.
    const json& score = c["score"];
    candidates.push_back({c["instance_id"].get<int64_t>(),
                          score.is_number()
                              ? score.get<double>()
                              : std::numeric_limits<double>::quiet_NaN()});
  }
  return candidates;
}

StatusOr<ProcedureSource> StoredSource(std::string_view name) {
  return Stored(ParseProcedureSource(name), "procedure source", name);
}
StatusOr<DistillationState> StoredDistillation(std::string_view name) {
  return Stored(ParseDistillationState(name), "distillation state", name);
}
StatusOr<RecallKind> StoredRecallKind(std::string_view name) {
  return Stored(ParseRecallKind(name), "recall kind", name);
}
StatusOr<JobState> StoredJobState(std::string_view name) {
  return Stored(ParseJobState(name), "job state", name);
}

}  // namespace iom::store::internal
