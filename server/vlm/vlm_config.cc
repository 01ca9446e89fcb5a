#include "server/vlm/vlm_config.h"

#include <nlohmann/json.hpp>

namespace iom::vlm {

std::string_view ResponseFormatName(ResponseFormat format) {
  switch (format) {
    case ResponseFormat::kJsonSchema:
      return "json_schema";
    case ResponseFormat::kJsonObject:
      return "json_object";
    case ResponseFormat::kNone:
      return "none";
  }
  return "json_schema";
}

StatusOr<ResponseFormat> ParseResponseFormat(std::string_view name) {
  if (name == "json_schema") return ResponseFormat::kJsonSchema;
  if (name == "json_object") return ResponseFormat::kJsonObject;
  if (name == "none") return ResponseFormat::kNone;
  return InvalidArgument("vlm: unknown response_format '" + std::string(name) +
                         "' (json_schema, json_object, none)");
}

Status VlmConfig::Validate() const {
  if (base_url.rfind("http://", 0) != 0 && base_url.rfind("https://", 0) != 0) {
    return InvalidArgument("vlm: base_url must start with http:// or https://");
  }
  if (model.empty()) return InvalidArgument("vlm: model is empty");
  if (api_key.find_first_of("\r\n") != std::string::npos) {
    return InvalidArgument("vlm: api_key contains a line break");
  }
  if (connect_timeout_ms <= 0 || request_timeout_ms <= 0) {
    return InvalidArgument("vlm: timeouts must be positive");
  }
  if (low_speed_limit_bytes < 0 || low_speed_time_s < 0) {
    return InvalidArgument("vlm: low-speed limit/time must not be negative");
  }
  if (max_retries < 0 || backoff_initial_ms < 0 ||
      backoff_max_ms < backoff_initial_ms || retry_after_cap_ms < 0) {
    return InvalidArgument("vlm: bad retry/backoff settings");
  }
  if (max_response_bytes < 1024) {
    return InvalidArgument("vlm: max_response_bytes below 1024");
  }
  if (max_concurrency < 1) return InvalidArgument("vlm: max_concurrency < 1");
  if (breaker_failure_threshold < 1 || breaker_open_ms < 0) {
    return InvalidArgument("vlm: bad circuit-breaker settings");
  }
  if (max_tokens < 0) return InvalidArgument("vlm: max_tokens < 0");
  if (!extra_body_json.empty()) {
    const auto extra = nlohmann::json::parse(extra_body_json, nullptr, false);
    if (!extra.is_object()) {
      return InvalidArgument("vlm: extra_body_json is not a JSON object");
    }
  }
  return Status::Ok();
}

namespace {

// "http://user:secret@host/v1" -> "http://<redacted>@host/v1".
std::string RedactUserInfo(const std::string& url) {
  const size_t scheme = url.find("://");
  if (scheme == std::string::npos) return url;
  const size_t host_end = url.find('/', scheme + 3);
  const size_t at = url.rfind('@', host_end);
  if (at == std::string::npos || at < scheme) return url;
  return url.substr(0, scheme + 3) + "<redacted>" + url.substr(at);
}

}  // namespace

std::string VlmConfig::ToString() const {
  std::string s = "base_url=" + RedactUserInfo(base_url) + " model=" + model +
                  " api_key=" + (api_key.empty() ? "<unset>" : "<set>");
  s += " connect_timeout_ms=" + std::to_string(connect_timeout_ms);
  s += " request_timeout_ms=" + std::to_string(request_timeout_ms);
  s += " max_retries=" + std::to_string(max_retries);
  s += " max_response_bytes=" + std::to_string(max_response_bytes);
  s += " max_concurrency=" + std::to_string(max_concurrency);
  s += " breaker=" + std::to_string(breaker_failure_threshold) + "/" +
       std::to_string(breaker_open_ms) + "ms";
  s += " response_format=" + std::string(ResponseFormatName(response_format));
  return s;
}

}  // namespace iom::vlm
