// MockConfig: the switches of the mock VLM, settable from the command line
// at start and at runtime through POST /_mock/config (same names, with '_'
// or '-'), so tests can change modes without restarting it.
//
// Thread-safety: plain value type; MockServer guards its copy.
#ifndef IOM_TESTS_MOCK_VLM_MOCK_CONFIG_H_
#define IOM_TESTS_MOCK_VLM_MOCK_CONFIG_H_

#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

namespace iom::mock {

struct MockConfig {
  int64_t latency_ms = 0;     // delay before every chat answer
  double error_rate = 0;      // answer http_status at this rate
  int http_status = 500;      // status of injected errors
  int retry_after_s = -1;     // Retry-After on injected errors, -1: none
  int64_t fail_next = 0;      // the next N chat requests fail, then normal
  double malformed_rate = 0;  // 200 with garbage (cycles through kinds)
  double truncate_rate = 0;   // connection closed halfway through the body
  double oversize_rate = 0;   // a body of oversize_bytes
  size_t oversize_bytes = 4u << 20;
  double wrong_rate = 0;        // a wrong (but valid) candidate
  int64_t trickle_ms = 0;       // body sent one byte per trickle_ms
  bool fence = false;           // wrap the answer in ```json fences
  double match_threshold = 40;  // recall: max mean abs thumbnail difference
  std::string api_key;          // non-empty: require "Bearer <api_key>"
  std::string model = "iom-mock-vlm";
  uint64_t seed = 1;  // fault-injection RNG
};

// Applies the keys of `patch` to `config`. Returns an error message (and
// leaves `config` unchanged) on an unknown key or a bad value.
std::string ApplyConfigJson(const nlohmann::json& patch, MockConfig* config);

// The current switches; the API key is reported as set or not, never shown.
nlohmann::json ConfigToJson(const MockConfig& config);

}  // namespace iom::mock

#endif  // IOM_TESTS_MOCK_VLM_MOCK_CONFIG_H_
