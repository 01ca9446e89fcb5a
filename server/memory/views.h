// JSON renderings of store records for the REST API (docs/api.md).
#ifndef IOM_SERVER_MEMORY_VIEWS_H_
#define IOM_SERVER_MEMORY_VIEWS_H_

#include <nlohmann/json.hpp>
#include <optional>

#include "server/store/records.h"

namespace iom::memory {

// ISO-8601 UTC with milliseconds, "2026-12-13T23:13:41.123Z".
std::string IsoTime(int64_t unix_ms);

nlohmann::json ProcedureJson(const store::ProcedureRecord& record);
nlohmann::json HistoryJson(const store::HistoryRecord& record);
nlohmann::json EncounterJson(const store::EncounterRecord& record,
                             const std::optional<store::JobRecord>& job);
nlohmann::json CandidatesJson(const std::vector<store::RecallCandidate>& c);

}  // namespace iom::memory

#endif  // IOM_SERVER_MEMORY_VIEWS_H_
