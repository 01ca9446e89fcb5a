// multipart/form-data uploads of POST /v1/recall (curl -F image=@frame.jpg).
// The input's first line is the Content-Type header value, the rest the
// body, so the fuzzer varies the boundary parameter and the parts together.
#include <string_view>

#include "server/http/multipart.h"
#include "tests/fuzz/fuzz_targets.h"

namespace iom::fuzz {

int FuzzMultipart(const uint8_t* data, size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  const size_t eol = input.find('\n');
  const std::string_view type =
      eol == std::string_view::npos ? input : input.substr(0, eol);
  const std::string_view body = eol == std::string_view::npos
                                    ? std::string_view()
                                    : input.substr(eol + 1);
  (void)http::IsMultipartFormData(type);
  (void)http::MultipartBoundary(type);
  http::MultipartLimits limits;
  limits.max_parts = 4;
  limits.max_part_header_bytes = 512;
  for (const http::MultipartLimits& l : {http::MultipartLimits(), limits}) {
    StatusOr<std::vector<http::MultipartPart>> parts =
        http::ParseMultipart(type, body, l);
    if (!parts.ok()) continue;
    IOM_FUZZ_CHECK(!parts->empty() && parts->size() <= l.max_parts);
    size_t total = 0;
    for (const http::MultipartPart& p : *parts) total += p.data.size();
    IOM_FUZZ_CHECK(total <= body.size());
  }
  return 0;
}

}  // namespace iom::fuzz

IOM_FUZZ_ENTRY(FuzzMultipart)
