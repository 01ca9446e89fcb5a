#include "server/http/request_id.h"

#include <algorithm>
#include <random>

namespace iom::http {

bool IsValidRequestId(std::string_view id) {
  return !id.empty() && id.size() <= 64 &&
         std::all_of(id.begin(), id.end(), [](char c) {
           return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                  (c >= '0' && c <= '9') || c == '.' || c == '_' || c == '-';
         });
}

std::string GenerateRequestId() {
  // Unique, not secret: a per-thread generator seeded once from the OS.
  thread_local std::mt19937_64 rng([] {
    std::random_device rd;
    std::seed_seq seq{rd(), rd(), rd(), rd()};
    return std::mt19937_64(seq);
  }());
  static constexpr char kHex[] = "0123456789abcdef";
  std::string id(32, '0');
  for (int half = 0; half < 2; ++half) {
    uint64_t bits = rng();
    for (int i = 0; i < 16; ++i, bits >>= 4)
      id[half * 16 + i] = kHex[bits & 15];
  }
  return id;
}

std::string ChooseRequestId(std::optional<std::string_view> client_id) {
  if (client_id && IsValidRequestId(*client_id)) return std::string(*client_id);
  return GenerateRequestId();
}

}  // namespace iom::http
