// What the memory's read and administration queries answer (docs/api.md,
// docs/ui.md), as typed values: store records where they already are the
// shape, small page and overview structs otherwise. server/replies/
// view_json.h renders them as JSON for server/api and server/mcp.
//
// Thread-safety: value types.
#ifndef IOM_SERVER_MEMORY_VIEWS_H_
#define IOM_SERVER_MEMORY_VIEWS_H_

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "proto/procedure.h"
#include "server/memory/task_catalog.h"
#include "server/store/records.h"

namespace iom::memory {

// GET /v1/encounters/{id}: the stored encounter and its jobs.
struct EncounterView {
  store::EncounterRecord record;
  std::optional<store::JobRecord> distill_job;
  std::optional<store::JobRecord> key_view_job;
};

// One row of GET /v1/instances.
struct InstanceSummary {
  store::InstanceRecord instance;
  std::vector<store::ProcedureRecord> procedures;
  int64_t encounters = 0;
};

struct InstanceList {
  std::vector<InstanceSummary> data;
  std::optional<int64_t> next_cursor;
};

// A stored procedure as GET /v1/instances/{id} shows it: with what a recall
// would answer for it, when its task is known.
struct ProcedureView {
  store::ProcedureRecord record;
  std::optional<Procedure> recalled;
};

// GET /v1/instances/{id}.
struct InstanceView {
  store::InstanceRecord instance;
  std::vector<ProcedureView> procedures;
  int64_t encounters = 0;
  std::vector<int64_t> recent_encounters;  // newest first
  int64_t key_views = 0;
  std::vector<store::ExplicitKeyRecord> explicit_keys;
};

// GET /v1/instances/{id}/history.
struct HistoryPage {
  int64_t instance_id = 0;
  std::vector<store::HistoryRecord> data;
};

// GET /v1/instances/{id}/key_views (without images).
struct KeyViewPage {
  int64_t instance_id = 0;
  std::vector<store::KeyViewRecord> data;
};

// GET /v1/recalls answers a store::RecallPage, GET /v1/recalls/{id} a
// store::RecallLogEntry, PUT .../procedures/{task} a store::ProcedureRecord.

// The VLM client's state in the overview; configured == false: no client.
struct VlmOverview {
  bool configured = false;
  std::string model;
  std::string breaker;
  uint64_t breaker_opened = 0;
  uint64_t calls = 0;
  uint64_t successes = 0;
  uint64_t attempts = 0;
  uint64_t retries = 0;
  int64_t in_flight = 0;
  int64_t waiting = 0;
  std::map<std::string, uint64_t> failures;  // by failure kind name
};

// A snapshot of the MemoryStats counters the overview shows.
struct CounterSnapshot {
  int64_t recall_hits = 0;
  int64_t recall_misses = 0;
  int64_t recall_vlm_fallbacks = 0;
  int64_t encounters = 0;
  int64_t instances_created = 0;
  int64_t key_views_added = 0;
  int64_t distill_done = 0;
  int64_t distill_pending = 0;
  int64_t distill_failed = 0;
  int64_t self_corrections = 0;
  int64_t ambiguous_marked = 0;
};

// GET /v1/admin/overview.
struct DaemonOverview {
  std::map<std::string, int64_t> jobs;  // by job state name
  int64_t store_bytes = 0;
  int64_t schema_version = 0;
  int64_t instances_indexed = 0;
  int64_t tasks = 0;
  VlmOverview vlm;
  CounterSnapshot counters;
};

// GET /v1/tasks.
using TaskList = std::vector<TaskCatalog::Entry>;

}  // namespace iom::memory

#endif  // IOM_SERVER_MEMORY_VIEWS_H_
