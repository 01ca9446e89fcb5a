#include "proto/json_util.h"

#include <algorithm>
#include <cstring>
#include <set>
#include <string>
#include <vector>

namespace iom {

using json = nlohmann::json;

StatusOr<json> ParseJsonBounded(std::string_view text, int max_depth) {
  bool too_deep = false;
  // Keys seen in each open object: a duplicate key is refused rather than
  // letting the last one win (two parsers could read different requests).
  std::vector<std::set<std::string>> keys;
  std::string duplicate;
  auto check = [&](int depth, json::parse_event_t event, json& parsed) {
    using Event = json::parse_event_t;
    if ((event == Event::object_start || event == Event::array_start) &&
        depth > max_depth) {
      too_deep = true;
    }
    if (event == Event::object_start) keys.emplace_back();
    if (event == Event::object_end && !keys.empty()) keys.pop_back();
    if (event == Event::key && !keys.empty() && duplicate.empty() &&
        !keys.back().insert(parsed.get<std::string>()).second) {
      duplicate = parsed.get<std::string>();
    }
    return !too_deep && duplicate.empty();
  };
  const auto too_deep_error = [&] {
    return InvalidArgument("JSON nested deeper than " +
                           std::to_string(max_depth) + " levels");
  };
  try {
    json parsed = json::parse(text.begin(), text.end(), check);
    if (too_deep) return too_deep_error();
    if (!duplicate.empty()) {
      return InvalidArgument("duplicate key '" + duplicate.substr(0, 64) +
                             "' in JSON object");
    }
    return parsed;
  } catch (const json::parse_error& e) {
    if (too_deep) return too_deep_error();
    return InvalidArgument("malformed JSON at byte " + std::to_string(e.byte));
  } catch (const json::exception& e) {
    return InvalidArgument(std::string("malformed JSON: ") + e.what());
  }
}

StatusOr<std::optional<std::string>> OptionalString(const json& obj,
                                                    const char* field,
                                                    size_t max_size) {
  auto it = obj.find(field);
  if (it == obj.end() || it->is_null()) return std::optional<std::string>();
  if (!it->is_string()) {
    return InvalidArgument(std::string(field) + ": expected a string");
  }
  const std::string& s = it->get_ref<const std::string&>();
  if (s.size() > max_size) {
    return InvalidArgument(std::string(field) + ": longer than " +
                           std::to_string(max_size) + " bytes");
  }
  return std::optional<std::string>(s);
}

StatusOr<std::string> RequiredString(const json& obj, const char* field,
                                     size_t max_size) {
  IOM_ASSIGN_OR_RETURN(std::optional<std::string> s,
                       OptionalString(obj, field, max_size));
  if (!s || s->empty()) {
    return InvalidArgument(std::string(field) + ": required");
  }
  return *s;
}

StatusOr<std::optional<int64_t>> OptionalId(const json& obj,
                                            const char* field) {
  auto it = obj.find(field);
  if (it == obj.end() || it->is_null()) return std::optional<int64_t>();
  if (!it->is_number_integer() ||
      (it->is_number_unsigned() &&
       it->get<uint64_t>() > static_cast<uint64_t>(INT64_MAX)) ||
      it->get<int64_t>() <= 0) {
    return InvalidArgument(std::string(field) +
                           ": expected a positive integer id");
  }
  return std::optional<int64_t>(it->get<int64_t>());
}

Status CheckFields(const json& obj, std::initializer_list<const char*> known,
                   std::string_view where) {
  for (const auto& item : obj.items()) {
    // A named copy: clang 14 cannot capture a structured binding.
    const std::string& key = item.key();
    const bool ok = std::any_of(known.begin(), known.end(),
                                [&](const char* k) { return key == k; });
    if (!ok) {
      return InvalidArgument(std::string(where) + "." + key +
                             ": unknown field");
    }
  }
  return Status::Ok();
}

}  // namespace iom
