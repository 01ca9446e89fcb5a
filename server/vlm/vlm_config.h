// Configuration of the VLM client: endpoint, credentials, timeouts, retry
// and circuit-breaker policy, and how the request is shaped for the server.
//
// The caller fills it (from the daemon's config file and the environment);
// the API key is a secret: it is sent only as "Authorization: Bearer" and
// ToString() prints whether it is set, never its value.
//
// Thread-safety: plain value type.
#ifndef IOM_SERVER_VLM_VLM_CONFIG_H_
#define IOM_SERVER_VLM_VLM_CONFIG_H_

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "proto/status.h"

namespace iom::vlm {

// How the answer space is enforced on the server. kJsonSchema is the
// default and works with OpenAI, vLLM, Ollama and llama.cpp's server;
// kJsonObject / kNone are for servers without structured outputs (the
// client still rejects any answer outside the candidates).
enum class ResponseFormat { kJsonSchema, kJsonObject, kNone };

struct VlmConfig {
  // Up to and including the API version, e.g. "https://api.openai.com/v1",
  // "http://127.0.0.1:8000/v1" (vLLM), "http://127.0.0.1:11434/v1" (Ollama).
  std::string base_url;
  std::string model;
  std::string api_key;  // secret; empty sends no Authorization header

  // Per attempt. Every call is further bounded by its own deadline.
  int64_t connect_timeout_ms = 3000;
  int64_t request_timeout_ms = 60000;
  // Abort an attempt whose transfer stays below low_speed_limit_bytes per
  // second for low_speed_time_s seconds. Off (0) by default: a non-streamed
  // completion sends nothing while the model generates.
  int64_t low_speed_limit_bytes = 1;
  int64_t low_speed_time_s = 0;

  // Retries on connection errors, stalls, truncated bodies, 429 and 5xx.
  int max_retries = 2;
  int64_t backoff_initial_ms = 250;
  int64_t backoff_max_ms = 4000;
  int64_t retry_after_cap_ms = 10000;  // a server's Retry-After is capped here

  size_t max_response_bytes = 1u << 20;  // the transfer is aborted beyond it
  int max_concurrency = 4;               // calls in flight; others queue

  int breaker_failure_threshold = 5;  // consecutive failed attempts
  int64_t breaker_open_ms = 30000;    // then one half-open trial

  uint64_t seed = 0x10de5eed;  // retry jitter

  ResponseFormat response_format = ResponseFormat::kJsonSchema;
  std::optional<double> temperature = 0.0;  // unset: server default
  int max_tokens = 64;                      // 0: not sent
  // Send max_tokens as "max_completion_tokens" (newer OpenAI models).
  bool use_max_completion_tokens = false;
  // A JSON object merged into the request body's top level (e.g.
  // {"reasoning_effort": "low"} or vLLM/Ollama-specific options).
  std::string extra_body_json;

  // Unset: libcurl's default (the *_proxy environment variables); empty:
  // no proxy at all; otherwise the proxy URL.
  std::optional<std::string> proxy;
  std::string ca_file;  // extra CA bundle for TLS, empty: system default

  // kInvalidArgument naming the first bad field.
  Status Validate() const;
  // One line, for logs; the API key is shown as "<set>" or "<unset>".
  std::string ToString() const;
};

std::string_view ResponseFormatName(ResponseFormat format);
// Accepts "json_schema", "json_object", "none".
StatusOr<ResponseFormat> ParseResponseFormat(std::string_view name);

}  // namespace iom::vlm

#endif  // IOM_SERVER_VLM_VLM_CONFIG_H_
