#include "server/vlm/wire.h"

#include <cctype>
#include <utility>

#include "proto/base64.h"
#include "server/vlm/prompt_format.h"

namespace iom::vlm {
namespace {

using nlohmann::json;

constexpr size_t kMaxDescribed = 200;

Status Garbage(std::string what) {
  return Unavailable("vlm: unusable answer: " + std::move(what));
}

json ContentJson(const ContentPart& part) {
  if (part.kind == ContentPart::Kind::kText) {
    return {{"type", "text"}, {"text", part.text}};
  }
  const std::string url =
      "data:" + part.mime_type + ";base64," + Base64Encode(part.image);
  return {{"type", "image_url"}, {"image_url", {{"url", url}}}};
}

json ResponseFormatJson(const ChoiceRequest& request, ResponseFormat format) {
  if (format == ResponseFormat::kJsonObject) return {{"type", "json_object"}};
  return {{"type", "json_schema"},
          {"json_schema",
           {{"name", request.schema_name},
            {"strict", true},
            {"schema", AnswerSchema(request)}}}};
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) {
    s.remove_prefix(1);
  }
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) {
    s.remove_suffix(1);
  }
  return s;
}

// "```json\n{...}\n```" -> "{...}"; anything else unchanged.
std::string_view StripFence(std::string_view s) {
  s = Trim(s);
  if (s.rfind("```", 0) != 0) return s;
  const size_t newline = s.find('\n');
  if (newline == std::string_view::npos) return s;
  std::string_view inner = s.substr(newline + 1);
  inner = Trim(inner);
  if (inner.size() < 3 || inner.substr(inner.size() - 3) != "```") return s;
  return Trim(inner.substr(0, inner.size() - 3));
}

std::string Describe(std::string_view text) {
  std::string out;
  for (char c : text.substr(0, kMaxDescribed)) {
    const auto u = static_cast<unsigned char>(c);
    out.push_back(u < 0x20 || u == 0x7f ? ' ' : c);
  }
  if (text.size() > kMaxDescribed) out += "...";
  return out;
}

}  // namespace

json AnswerSchema(const ChoiceRequest& request) {
  json indices = json::array();
  for (int i = 0; i < request.num_candidates; ++i) indices.push_back(i);
  json choice = {{"type", "integer"}, {"enum", indices}};
  if (request.allow_none) {
    choice = {
        {"anyOf", json::array({choice,
                               {{"type", "string"},
                                {"enum", {std::string(format::kNone)}}}})}};
  }
  const std::string field(format::kAnswerField);
  return {{"type", "object"},
          {"properties", {{field, choice}}},
          {"required", {field}},
          {"additionalProperties", false}};
}

StatusOr<std::string> BuildRequestBody(const ChoiceRequest& request,
                                       const VlmConfig& config) {
  if (request.num_candidates <= 0) {
    return InvalidArgument("vlm: request has no candidates");
  }
  json user = json::array();
  for (const ContentPart& part : request.user_parts) {
    user.push_back(ContentJson(part));
  }
  json body = {{"model", config.model},
               {"messages",
                {{{"role", "system"}, {"content", request.system_prompt}},
                 {{"role", "user"}, {"content", std::move(user)}}}},
               {"stream", false}};
  if (config.response_format != ResponseFormat::kNone) {
    body["response_format"] =
        ResponseFormatJson(request, config.response_format);
  }
  if (config.temperature.has_value()) body["temperature"] = *config.temperature;
  if (config.max_tokens > 0) {
    body[config.use_max_completion_tokens ? "max_completion_tokens"
                                          : "max_tokens"] = config.max_tokens;
  }
  if (!config.extra_body_json.empty()) {
    json extra = json::parse(config.extra_body_json, nullptr, false);
    if (!extra.is_object()) {
      return InvalidArgument("vlm: extra_body_json is not a JSON object");
    }
    body.update(extra);
  }
  // Invalid UTF-8 in a prompt must not throw out of the component.
  return body.dump(-1, ' ', false, json::error_handler_t::replace);
}

StatusOr<Choice> ParseChoiceContent(std::string_view content,
                                    const ChoiceRequest& request) {
  const json answer = json::parse(StripFence(content), nullptr, false);
  if (answer.is_discarded()) {
    return Garbage("content is not JSON: " + Describe(content));
  }
  if (!answer.is_object() || answer.size() != 1 ||
      !answer.contains(format::kAnswerField)) {
    return Garbage("expected {\"choice\": ...}, got " + Describe(content));
  }
  const json& choice = answer[std::string(format::kAnswerField)];
  if (choice.is_number_integer()) {
    const int64_t index = choice.get<int64_t>();
    if (index >= 0 && index < request.num_candidates) {
      return Choice::Index(static_cast<int>(index));
    }
    return Garbage("candidate " + std::to_string(index) + " out of range");
  }
  if (request.allow_none && choice.is_string() &&
      choice.get<std::string>() == format::kNone) {
    return Choice::None();
  }
  return Garbage("choice outside the allowed answers: " + Describe(content));
}

StatusOr<Choice> ParseCompletion(std::string_view body,
                                 const ChoiceRequest& request) {
  const json response = json::parse(body, nullptr, false);
  if (response.is_discarded() || !response.is_object()) {
    return Garbage("response body is not JSON: " + Describe(body));
  }
  const auto choices = response.find("choices");
  if (choices == response.end() || !choices->is_array() || choices->empty() ||
      !(*choices)[0].is_object()) {
    return Garbage("response has no choices");
  }
  const json& first = (*choices)[0];
  const auto finish = first.find("finish_reason");
  if (finish != first.end() && *finish == "length") {
    return Garbage("answer cut off at max_tokens");
  }
  const auto message = first.find("message");
  if (message == first.end() || !message->is_object()) {
    return Garbage("choice has no message");
  }
  const auto content = message->find("content");
  if (content == message->end() || !content->is_string()) {
    const auto refusal = message->find("refusal");
    if (refusal != message->end() && refusal->is_string()) {
      return Garbage("model refused: " + Describe(refusal->get<std::string>()));
    }
    return Garbage("message has no text content");
  }
  return ParseChoiceContent(content->get<std::string>(), request);
}

std::string DescribeErrorBody(std::string_view body) {
  const json parsed = json::parse(body, nullptr, false);
  if (parsed.is_object()) {
    const auto error = parsed.find("error");
    if (error != parsed.end()) {
      if (error->is_string()) return Describe(error->get<std::string>());
      if (error->is_object()) {
        const auto message = error->find("message");
        if (message != error->end() && message->is_string()) {
          return Describe(message->get<std::string>());
        }
      }
    }
  }
  return Describe(Trim(body));
}

}  // namespace iom::vlm
