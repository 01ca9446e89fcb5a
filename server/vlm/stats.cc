#include "server/vlm/stats.h"

namespace iom::vlm {

std::string_view FailureKindName(FailureKind kind) {
  switch (kind) {
    case FailureKind::kConnect:
      return "connect";
    case FailureKind::kTimeout:
      return "timeout";
    case FailureKind::kStalled:
      return "stalled";
    case FailureKind::kTruncated:
      return "truncated";
    case FailureKind::kOversize:
      return "oversize";
    case FailureKind::kHttp429:
      return "http_429";
    case FailureKind::kHttp5xx:
      return "http_5xx";
    case FailureKind::kHttp4xx:
      return "http_4xx";
    case FailureKind::kGarbage:
      return "garbage";
    case FailureKind::kBreakerOpen:
      return "breaker_open";
    case FailureKind::kQueueTimeout:
      return "queue_timeout";
    case FailureKind::kCount:
      break;
  }
  return "unknown";
}

std::string_view BreakerStateName(BreakerState state) {
  switch (state) {
    case BreakerState::kClosed:
      return "closed";
    case BreakerState::kOpen:
      return "open";
    case BreakerState::kHalfOpen:
      return "half_open";
  }
  return "unknown";
}

}  // namespace iom::vlm
