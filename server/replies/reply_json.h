// The JSON of the memory's typed replies (docs/api.md): what POST
// /v1/recall and POST /v1/encounters answer, over REST and as the MCP
// tools' results. The one place these bodies are rendered.
//
// Thread-safety: pure functions.
#ifndef IOM_SERVER_REPLIES_REPLY_JSON_H_
#define IOM_SERVER_REPLIES_REPLY_JSON_H_

#include <nlohmann/json.hpp>

#include "server/memory/replies.h"

namespace iom::replies {

nlohmann::json RecallReplyJson(const memory::RecallReply& reply);
// A replay's body is the short one of docs/api.md (with "replayed": true).
nlohmann::json EncounterReplyJson(const memory::EncounterReply& reply);

}  // namespace iom::replies

#endif  // IOM_SERVER_REPLIES_REPLY_JSON_H_
