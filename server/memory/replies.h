// What the memory's flows answer, as typed values; server/api (and
// server/mcp beside it) render them as the JSON of docs/api.md
// (server/replies/reply_json.h).
//
// Thread-safety: value types.
#ifndef IOM_SERVER_MEMORY_REPLIES_H_
#define IOM_SERVER_MEMORY_REPLIES_H_

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "proto/procedure.h"
#include "server/store/records.h"

namespace iom::memory {

// POST /v1/recall.
struct RecallReply {
  int64_t recall_id = 0;
  std::string task;
  bool hit = false;
  std::optional<int64_t> instance_id;  // set on a hit
  Procedure procedure;                 // the stored procedure, or the probe
  store::RecallKind kind = store::RecallKind::kProbe;
  double confidence = 0;
  std::vector<store::RecallCandidate> candidates;
  std::string key_source;  // object_key | qr | appearance | none
  int64_t frames = 0;      // frames the recall carried
  bool ambiguous = false;
  std::string reason;
  // The VLM verifier's report ({"used", "status", "choice"|"detail"}), the
  // same document the recall's stored evidence keeps (recall_log.h), so it
  // stays a JSON blob rather than a struct rendered twice; null when not
  // used. The one nlohmann type in a memory reply.
  nlohmann::json verifier;
};

struct SelfCorrectionReply {
  Procedure previous;
  bool replaced = false;  // false: contradiction recorded, procedure kept
  std::string reason;
};

// POST /v1/encounters.
struct EncounterReply {
  int64_t encounter_id = 0;
  std::optional<int64_t> instance_id;
  store::DistillationState distillation = store::DistillationState::kSkipped;
  std::optional<Procedure> procedure;  // set when distillation is done
  std::string detail;
  // An idempotent replay of an earlier post (HTTP 200, not 201): only the
  // fields above are known; the ones below are not part of its answer.
  bool replayed = false;
  bool created_instance = false;
  std::string resolved_by;  // instance_id | recall | object_key | qr | ...
  bool key_view_added = false;
  int64_t key_views_pending = 0;
  std::optional<SelfCorrectionReply> self_correction;
  bool ambiguous = false;

  bool created() const { return !replayed; }
};

}  // namespace iom::memory

#endif  // IOM_SERVER_MEMORY_REPLIES_H_
