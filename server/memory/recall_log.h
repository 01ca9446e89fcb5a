// The evidence a recall saw (docs/api.md#recalls), stored with the recall
// as a JSON document so an operator can examine a false hit afterwards.
// JSON here is the stored blob's format, not a reply: GET /v1/recalls
// renders the logged recall in server/replies/view_json.cc, which shows
// this document as the recall's "evidence" and "candidates".
//
// Thread-safety: pure functions.
#ifndef IOM_SERVER_MEMORY_RECALL_LOG_H_
#define IOM_SERVER_MEMORY_RECALL_LOG_H_

#include <nlohmann/json.hpp>
#include <string>

#include "server/recog/recognizer.h"
#include "server/store/records.h"

namespace iom::memory {

// {"key_source", "frames", "ambiguous", "reason", "verifier"?, "candidates":
// [{"instance_id", "score", "global_similarity", "inliers", "inlier_area",
// "hue_similarity"}]}.
nlohmann::json RecallEvidenceJson(const std::string& key_source,
                                  const recog::Recognition& recognition,
                                  const nlohmann::json& verifier, size_t frames,
                                  bool ambiguous);

}  // namespace iom::memory

#endif  // IOM_SERVER_MEMORY_RECALL_LOG_H_
