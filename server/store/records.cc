#include "server/store/records.h"

#include <array>
#include <string>
#include <utility>

namespace iom::store {
namespace {

template <typename Enum, size_t N>
StatusOr<Enum> Parse(
    const std::array<std::pair<Enum, std::string_view>, N>& names,
    std::string_view name, std::string_view what) {
  for (const auto& [value, text] : names) {
    if (text == name) return value;
  }
  return InvalidArgument("unknown " + std::string(what) + " '" +
                         std::string(name) + "'");
}

template <typename Enum, size_t N>
std::string_view Name(
    const std::array<std::pair<Enum, std::string_view>, N>& names, Enum value) {
  for (const auto& [v, text] : names) {
    if (v == value) return text;
  }
  return "unknown";
}

constexpr std::array<std::pair<ProcedureSource, std::string_view>, 3> kSources =
    {{{ProcedureSource::kRule, "rule"},
      {ProcedureSource::kVlm, "vlm"},
      {ProcedureSource::kManual, "manual"}}};
constexpr std::array<std::pair<DistillationState, std::string_view>, 4>
    kDistillations = {{{DistillationState::kDone, "done"},
                       {DistillationState::kPending, "pending"},
                       {DistillationState::kFailed, "failed"},
                       {DistillationState::kSkipped, "skipped"}}};
constexpr std::array<std::pair<RecallKind, std::string_view>, 2> kKinds = {
    {{RecallKind::kRecalled, "recalled"}, {RecallKind::kProbe, "probe"}}};
constexpr std::array<std::pair<JobState, std::string_view>, 4> kJobStates = {
    {{JobState::kQueued, "queued"},
     {JobState::kRunning, "running"},
     {JobState::kDone, "done"},
     {JobState::kFailed, "failed"}}};

}  // namespace

std::string_view ToString(ProcedureSource v) { return Name(kSources, v); }
std::string_view ToString(DistillationState v) {
  return Name(kDistillations, v);
}
std::string_view ToString(RecallKind v) { return Name(kKinds, v); }
std::string_view ToString(JobState v) { return Name(kJobStates, v); }

StatusOr<ProcedureSource> ParseProcedureSource(std::string_view name) {
  return Parse(kSources, name, "procedure source");
}
StatusOr<DistillationState> ParseDistillationState(std::string_view name) {
  return Parse(kDistillations, name, "distillation state");
}
StatusOr<RecallKind> ParseRecallKind(std::string_view name) {
  return Parse(kKinds, name, "recall kind");
}
StatusOr<JobState> ParseJobState(std::string_view name) {
  return Parse(kJobStates, name, "job state");
}

}  // namespace iom::store
