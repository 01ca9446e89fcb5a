// Bounded JSON parsing for bytes from outside: nlohmann's parser recurses,
// so nesting depth is capped before a hostile body can exhaust the stack.
#ifndef IOM_PROTO_JSON_UTIL_H_
#define IOM_PROTO_JSON_UTIL_H_

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "proto/status.h"

namespace iom {

// kInvalidArgument for malformed JSON (with the byte offset), invalid UTF-8,
// a key repeated within one object, or nesting deeper than `max_depth`.
StatusOr<nlohmann::json> ParseJsonBounded(std::string_view text,
                                          int max_depth = 32);

// Typed field readers that name the field in their errors. Absent optional
// fields yield nullopt; present fields of the wrong type are errors.
StatusOr<std::optional<std::string>> OptionalString(const nlohmann::json& obj,
                                                    const char* field,
                                                    size_t max_size);
StatusOr<std::string> RequiredString(const nlohmann::json& obj,
                                     const char* field, size_t max_size);
StatusOr<std::optional<int64_t>> OptionalId(const nlohmann::json& obj,
                                            const char* field);
// Rejects fields outside `known` (typos must not pass silently).
Status CheckFields(const nlohmann::json& obj,
                   std::initializer_list<const char*> known,
                   std::string_view where);

}  // namespace iom

#endif  // IOM_PROTO_JSON_UTIL_H_
