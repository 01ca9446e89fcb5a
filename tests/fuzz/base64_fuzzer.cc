// Base64 image fields ({"data": "<base64>"}, data: URLs, wrapped lines).
// Properties: decoding is total (a Status, never a crash), and whatever
// bytes come out encode to a string that decodes back to them.
#include <string_view>

#include "proto/base64.h"
#include "tests/fuzz/fuzz_targets.h"

namespace iom::fuzz {

int FuzzBase64(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  StatusOr<std::string> decoded = Base64Decode(text);
  if (decoded.ok()) {
    IOM_FUZZ_CHECK(decoded->size() <= size);
    StatusOr<std::string> again = Base64Decode(Base64Encode(*decoded));
    IOM_FUZZ_CHECK(again.ok() && *again == *decoded);
  }
  StatusOr<std::string> round = Base64Decode(Base64Encode(text));
  IOM_FUZZ_CHECK(round.ok() && *round == text);
  return 0;
}

}  // namespace iom::fuzz

IOM_FUZZ_ENTRY(FuzzBase64)
