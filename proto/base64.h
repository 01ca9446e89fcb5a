// Strict standard base64 (RFC 4648 §4), the encoding of images on the wire.
#ifndef IOM_PROTO_BASE64_H_
#define IOM_PROTO_BASE64_H_

#include <string>
#include <string_view>

#include "proto/status.h"

namespace iom {

std::string Base64Encode(std::string_view bytes);

// Accepts padded or unpadded input and ignores ASCII whitespace (line-wrapped
// output of `base64`); anything else outside the alphabet is
// kInvalidArgument. Also accepts a "data:<mime>;base64," prefix.
StatusOr<std::string> Base64Decode(std::string_view text);

}  // namespace iom

#endif  // IOM_PROTO_BASE64_H_
