#include "tests/mock_vlm/mock_config.h"

#include <algorithm>
#include <functional>
#include <map>

namespace iom::mock {
namespace {

using nlohmann::json;
using Setter = std::function<std::string(const json&, MockConfig&)>;

std::string Rate(const json& v, double* out) {
  if (!v.is_number() || v.get<double>() < 0 || v.get<double>() > 1) {
    return "must be a number in [0, 1]";
  }
  *out = v.get<double>();
  return "";
}

template <typename T>
std::string NonNegative(const json& v, T* out) {
  if (!v.is_number_integer() || v.get<int64_t>() < 0) {
    return "must be a non-negative integer";
  }
  *out = static_cast<T>(v.get<int64_t>());
  return "";
}

const std::map<std::string, Setter>& Setters() {
  static const auto* setters = new std::map<std::string, Setter>{
      {"latency_ms",
       [](const json& v, MockConfig& c) {
         return NonNegative(v, &c.latency_ms);
       }},
      {"error_rate",
       [](const json& v, MockConfig& c) { return Rate(v, &c.error_rate); }},
      {"http_status",
       [](const json& v, MockConfig& c) -> std::string {
         if (!v.is_number_integer() || v.get<int>() < 100 ||
             v.get<int>() > 599) {
           return "must be an HTTP status";
         }
         c.http_status = v.get<int>();
         return "";
       }},
      {"retry_after",
       [](const json& v, MockConfig& c) -> std::string {
         if (!v.is_number_integer() || v.get<int>() < -1)
           return "must be >= -1";
         c.retry_after_s = v.get<int>();
         return "";
       }},
      {"fail_next", [](const json& v,
                       MockConfig& c) { return NonNegative(v, &c.fail_next); }},
      {"malformed_rate",
       [](const json& v, MockConfig& c) { return Rate(v, &c.malformed_rate); }},
      {"truncate_rate",
       [](const json& v, MockConfig& c) { return Rate(v, &c.truncate_rate); }},
      {"oversize_rate",
       [](const json& v, MockConfig& c) { return Rate(v, &c.oversize_rate); }},
      {"oversize_bytes",
       [](const json& v, MockConfig& c) {
         return NonNegative(v, &c.oversize_bytes);
       }},
      {"wrong_rate",
       [](const json& v, MockConfig& c) { return Rate(v, &c.wrong_rate); }},
      {"trickle", [](const json& v,
                     MockConfig& c) { return NonNegative(v, &c.trickle_ms); }},
      {"fence",
       [](const json& v, MockConfig& c) -> std::string {
         if (!v.is_boolean()) return "must be a boolean";
         c.fence = v.get<bool>();
         return "";
       }},
      {"match_threshold",
       [](const json& v, MockConfig& c) -> std::string {
         if (!v.is_number() || v.get<double>() < 0) return "must be >= 0";
         c.match_threshold = v.get<double>();
         return "";
       }},
      {"api_key",
       [](const json& v, MockConfig& c) -> std::string {
         if (!v.is_string()) return "must be a string";
         c.api_key = v.get<std::string>();
         return "";
       }},
      {"model",
       [](const json& v, MockConfig& c) -> std::string {
         if (!v.is_string() || v.get<std::string>().empty())
           return "must be a name";
         c.model = v.get<std::string>();
         return "";
       }},
      {"seed",
       [](const json& v, MockConfig& c) { return NonNegative(v, &c.seed); }},
  };
  return *setters;
}

}  // namespace

std::string ApplyConfigJson(const json& patch, MockConfig* config) {
  if (!patch.is_object()) return "config must be a JSON object";
  MockConfig next = *config;
  for (const auto& [raw_key, value] : patch.items()) {
    std::string key = raw_key;
    std::replace(key.begin(), key.end(), '-', '_');
    if (key == "retry_after_s") key = "retry_after";
    if (key == "trickle_ms") key = "trickle";
    const auto it = Setters().find(key);
    if (it == Setters().end()) return "unknown switch '" + raw_key + "'";
    const std::string error = it->second(value, next);
    if (!error.empty()) return "'" + raw_key + "' " + error;
  }
  *config = next;
  return "";
}

json ConfigToJson(const MockConfig& c) {
  return {{"latency_ms", c.latency_ms},
          {"error_rate", c.error_rate},
          {"http_status", c.http_status},
          {"retry_after", c.retry_after_s},
          {"fail_next", c.fail_next},
          {"malformed_rate", c.malformed_rate},
          {"truncate_rate", c.truncate_rate},
          {"oversize_rate", c.oversize_rate},
          {"oversize_bytes", c.oversize_bytes},
          {"wrong_rate", c.wrong_rate},
          {"trickle", c.trickle_ms},
          {"fence", c.fence},
          {"match_threshold", c.match_threshold},
          {"api_key_set", !c.api_key.empty()},
          {"model", c.model},
          {"seed", c.seed}};
}

}  // namespace iom::mock
