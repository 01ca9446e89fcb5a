// A strict multipart/form-data parser (RFC 7578 on RFC 2046 framing), for
// the one-file uploads curl users send (`curl -F image=@mug.jpg`).
//
// Strict means: the body must start with the first delimiter (no preamble),
// every delimiter line must end in CRLF, every part needs a
// Content-Disposition of type form-data with a name, part headers are
// bounded, and the closing delimiter must be present (an epilogue after it
// is ignored, as RFC 2046 requires). Every violation is kInvalidArgument
// with a message naming the part; a Content-Transfer-Encoding other than
// 7bit/8bit/binary is kUnsupportedMedia.
//
// Thread-safety: pure functions.
#ifndef IOM_SERVER_HTTP_MULTIPART_H_
#define IOM_SERVER_HTTP_MULTIPART_H_

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "proto/status.h"

namespace iom::http {

struct MultipartPart {
  std::string name;          // the form field name
  std::string filename;      // "" when the part is not a file
  std::string content_type;  // as sent; "" when absent
  std::string data;
};

struct MultipartLimits {
  size_t max_parts = 16;
  size_t max_part_header_bytes = 8 * 1024;  // all header lines of one part
};

// The boundary parameter of a multipart/form-data Content-Type.
StatusOr<std::string> MultipartBoundary(std::string_view content_type);

// Parses `body` sent with `content_type`. At least one part is required.
StatusOr<std::vector<MultipartPart>> ParseMultipart(
    std::string_view content_type, std::string_view body,
    const MultipartLimits& limits = {});

// True when `content_type` is multipart/form-data (any parameters).
bool IsMultipartFormData(std::string_view content_type);

}  // namespace iom::http

#endif  // IOM_SERVER_HTTP_MULTIPART_H_
