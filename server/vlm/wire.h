// The OpenAI-compatible wire format of a ChoiceRequest: the request body of
// POST /chat/completions, and parsing and validating the answer.
//
// The answer must be JSON {"choice": <index>} (or "none" where allowed).
// Parsing tolerates surrounding whitespace and a ```json fence, which some
// servers emit despite the schema, and rejects everything else with
// kUnavailable: a model that answers outside the candidates is treated like
// a failing dependency, never guessed at.
//
// Thread-safety: pure functions.
#ifndef IOM_SERVER_VLM_WIRE_H_
#define IOM_SERVER_VLM_WIRE_H_

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "proto/status.h"
#include "server/vlm/choice.h"
#include "server/vlm/vlm_config.h"

namespace iom::vlm {

// The JSON schema of the answer object for `request`.
nlohmann::json AnswerSchema(const ChoiceRequest& request);

// The chat-completions request body. kInvalidArgument when the request has
// no candidates or the config's extra_body_json is not an object.
StatusOr<std::string> BuildRequestBody(const ChoiceRequest& request,
                                       const VlmConfig& config);

// Validates the assistant message content against the request's answer
// space.
StatusOr<Choice> ParseChoiceContent(std::string_view content,
                                    const ChoiceRequest& request);

// Parses a whole chat-completions response body (choices[0].message.content)
// and validates the answer.
StatusOr<Choice> ParseCompletion(std::string_view body,
                                 const ChoiceRequest& request);

// A short, single-line description of an error response body
// ({"error": {"message": ...}} or the start of the text), for Status
// messages. Never longer than ~200 characters.
std::string DescribeErrorBody(std::string_view body);

}  // namespace iom::vlm

#endif  // IOM_SERVER_VLM_WIRE_H_
