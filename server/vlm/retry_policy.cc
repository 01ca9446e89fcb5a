#include "server/vlm/retry_policy.h"

#include <algorithm>
#include <charconv>
#include <ctime>
#include <string>

namespace iom::vlm {
namespace {

std::optional<int64_t> ParseNonNegative(std::string_view s) {
  int64_t v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size() || v < 0) {
    return std::nullopt;
  }
  return v;
}

// IMF-fixdate, e.g. "Sun, 06 Nov 1994 08:49:37 GMT".
std::optional<int64_t> ParseHttpDateMs(std::string_view s) {
  std::tm tm{};
  const std::string text(s);
  const char* end = strptime(text.c_str(), "%a, %d %b %Y %H:%M:%S GMT", &tm);
  if (end == nullptr || *end != '\0') return std::nullopt;
  const time_t t = timegm(&tm);
  if (t == static_cast<time_t>(-1)) return std::nullopt;
  return static_cast<int64_t>(t) * 1000;
}

}  // namespace

bool IsRetryableKind(FailureKind kind) {
  switch (kind) {
    case FailureKind::kConnect:
    case FailureKind::kTimeout:
    case FailureKind::kStalled:
    case FailureKind::kTruncated:
    case FailureKind::kHttp429:
    case FailureKind::kHttp5xx:
      return true;
    default:
      return false;
  }
}

int64_t BackoffDelayMs(int retry, int64_t initial_ms, int64_t max_ms,
                       double jitter01) {
  int64_t d = std::max<int64_t>(initial_ms, 0);
  for (int i = 0; i < retry && d < max_ms; ++i) d *= 2;
  d = std::min(d, max_ms);
  const double j = std::clamp(jitter01, 0.0, 1.0);
  return d / 2 + static_cast<int64_t>(static_cast<double>(d - d / 2) * j);
}

std::optional<int64_t> ParseRetryAfterMs(std::string_view retry_after,
                                         std::string_view retry_after_ms,
                                         int64_t now_ms) {
  if (!retry_after_ms.empty()) {
    if (auto ms = ParseNonNegative(retry_after_ms)) return ms;
  }
  if (retry_after.empty()) return std::nullopt;
  if (auto seconds = ParseNonNegative(retry_after)) {
    return std::min<int64_t>(*seconds, INT64_MAX / 1000) * 1000;
  }
  if (auto at = ParseHttpDateMs(retry_after)) {
    return std::max<int64_t>(0, *at - now_ms);
  }
  return std::nullopt;
}

}  // namespace iom::vlm
