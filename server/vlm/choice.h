// The model-facing request and answer types of the VLM client.
//
// A ChoiceRequest is a multiple-choice question for a vision-language model:
// a system prompt, a user message made of text and image parts, and the size
// of the answer space (candidate indices 0..num_candidates-1, plus "none"
// when allow_none). The client turns it into an OpenAI-compatible request
// whose response_format only admits those answers, and a Choice is the
// validated answer. Prompt builders (prompt_builder.h) produce ChoiceRequests;
// nothing here knows about tasks or encounters.
//
// Thread-safety: plain value types.
#ifndef IOM_SERVER_VLM_CHOICE_H_
#define IOM_SERVER_VLM_CHOICE_H_

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace iom::vlm {

// One part of a chat message: text, or an encoded image sent as a data URL.
struct ContentPart {
  enum class Kind { kText, kImage };

  static ContentPart Text(std::string text) {
    ContentPart p;
    p.kind = Kind::kText;
    p.text = std::move(text);
    return p;
  }
  // `bytes` is an encoded image; `mime_type` is "image/jpeg" or "image/png".
  static ContentPart Image(std::string bytes, std::string mime_type) {
    ContentPart p;
    p.kind = Kind::kImage;
    p.image = std::move(bytes);
    p.mime_type = std::move(mime_type);
    return p;
  }

  Kind kind = Kind::kText;
  std::string text;       // kText only
  std::string image;      // kImage only: encoded bytes, not base64
  std::string mime_type;  // kImage only
};

struct ChoiceRequest {
  // Names the json_schema ("iom_distillation", "iom_recall"); also used in
  // logs and counters, so it must be a short identifier.
  std::string schema_name;
  std::string system_prompt;
  std::vector<ContentPart> user_parts;
  int num_candidates = 0;   // answers 0..num_candidates-1 are valid
  bool allow_none = false;  // the answer may also be "none"
};

// A validated answer: a candidate index, or none (only if the request
// allowed it).
struct Choice {
  std::optional<int> index;

  bool is_none() const { return !index.has_value(); }
  static Choice None() { return Choice{}; }
  static Choice Index(int i) { return Choice{i}; }
  bool operator==(const Choice&) const = default;
};

}  // namespace iom::vlm

#endif  // IOM_SERVER_VLM_CHOICE_H_
