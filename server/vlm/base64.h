// Standard base64 (RFC 4648, with padding), for image data URLs.
//
// Thread-safety: pure functions.
#ifndef IOM_SERVER_VLM_BASE64_H_
#define IOM_SERVER_VLM_BASE64_H_

#include <optional>
#include <string>
#include <string_view>

namespace iom::vlm {

std::string Base64Encode(std::string_view bytes);

// Strict: padding required, no whitespace; nullopt on any invalid input.
std::optional<std::string> Base64Decode(std::string_view text);

}  // namespace iom::vlm

#endif  // IOM_SERVER_VLM_BASE64_H_
