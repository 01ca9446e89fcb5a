// The JSON of the memory's read and administration views (docs/api.md,
// docs/ui.md): encounters, instances, history, key views, the recall log,
// tasks and the overview, for the REST routes (server/api) and the MCP
// tools (server/mcp). The one place these bodies are rendered.
//
// Thread-safety: pure functions.
#ifndef IOM_SERVER_REPLIES_VIEW_JSON_H_
#define IOM_SERVER_REPLIES_VIEW_JSON_H_

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "proto/task.h"
#include "server/memory/views.h"
#include "server/store/records.h"

namespace iom::replies {

// ISO-8601 UTC with milliseconds, "2026-12-13T23:13:41.123Z".
std::string IsoTime(int64_t unix_ms);

nlohmann::json CandidatesJson(const std::vector<store::RecallCandidate>& c);
// A stored procedure (also PUT /v1/instances/{id}/procedures/{task}).
nlohmann::json ProcedureJson(const store::ProcedureRecord& record);

nlohmann::json EncounterViewJson(const memory::EncounterView& view);
nlohmann::json InstanceListJson(const memory::InstanceList& page);
nlohmann::json InstanceViewJson(const memory::InstanceView& view);
nlohmann::json HistoryPageJson(const memory::HistoryPage& page);
nlohmann::json KeyViewPageJson(const memory::KeyViewPage& page);
nlohmann::json RecallLogJson(const store::RecallLogEntry& entry);
nlohmann::json RecallPageJson(const store::RecallPage& page);
nlohmann::json OverviewJson(const memory::DaemonOverview& overview);
nlohmann::json TaskListJson(const memory::TaskList& tasks);
// A task's definition with its hidden states described.
nlohmann::json TaskJson(const Task& task);

}  // namespace iom::replies

#endif  // IOM_SERVER_REPLIES_VIEW_JSON_H_
