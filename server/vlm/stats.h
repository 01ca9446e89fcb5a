// Counters of the VLM client, for the daemon's /metrics.
//
// Failures are counted per attempt (kConnect ... kGarbage) or per rejected
// call (kBreakerOpen, kQueueTimeout), by kind, so an operator can tell a
// dead endpoint from a slow one from a model that answers garbage.
//
// Thread-safety: ClientStats is a snapshot value; the live counters behind
// it are atomics inside VlmClient.
#ifndef IOM_SERVER_VLM_STATS_H_
#define IOM_SERVER_VLM_STATS_H_

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace iom::vlm {

enum class FailureKind {
  kConnect,       // refused, unresolvable, connect timeout
  kTimeout,       // attempt ran into its timeout or the call's deadline
  kStalled,       // transfer below the low-speed limit
  kTruncated,     // connection closed mid-response
  kOversize,      // response over max_response_bytes
  kHttp429,       // rate limited
  kHttp5xx,       // server error
  kHttp4xx,       // other client error (401, 404 model, 400 ...)
  kGarbage,       // 2xx but not a valid answer (not JSON, not in the enum)
  kBreakerOpen,   // call rejected: circuit open
  kQueueTimeout,  // call's deadline passed waiting for a concurrency slot
  kCount,
};
inline constexpr size_t kFailureKindCount =
    static_cast<size_t>(FailureKind::kCount);

// Stable snake_case label ("connect", "http_5xx", ...).
std::string_view FailureKindName(FailureKind kind);

enum class BreakerState { kClosed, kOpen, kHalfOpen };
std::string_view BreakerStateName(BreakerState state);

struct ClientStats {
  uint64_t calls = 0;      // Choose() invocations
  uint64_t successes = 0;  // calls that returned a Choice
  uint64_t attempts = 0;   // HTTP requests sent
  uint64_t retries = 0;    // attempts after the first within a call
  std::array<uint64_t, kFailureKindCount> failures{};
  BreakerState breaker_state = BreakerState::kClosed;
  uint64_t breaker_opened = 0;  // times the breaker went to open
  int64_t in_flight = 0;        // calls holding a concurrency slot
  int64_t waiting = 0;          // calls queued for a slot

  uint64_t failures_of(FailureKind kind) const {
    return failures[static_cast<size_t>(kind)];
  }
};

}  // namespace iom::vlm

#endif  // IOM_SERVER_VLM_STATS_H_
