// Retry policy of the VLM client: which failures are worth another attempt,
// how long to back off, and how to read a server's Retry-After.
//
// Thread-safety: pure functions.
#ifndef IOM_SERVER_VLM_RETRY_POLICY_H_
#define IOM_SERVER_VLM_RETRY_POLICY_H_

#include <cstdint>
#include <optional>
#include <string_view>

#include "server/vlm/stats.h"

namespace iom::vlm {

// Transient kinds: connection errors, stalls, truncated bodies, 429, 5xx.
// Oversized and garbage answers are not retried within a call (the caller's
// job queue may try again later); timeouts are retried only when the
// attempt's own timeout, not the call's deadline, ran out (decided by the
// client).
bool IsRetryableKind(FailureKind kind);

// Exponential backoff with "equal jitter": the delay before retry number
// `retry` (0-based) is uniform in [d/2, d], d = min(max, initial * 2^retry).
// `jitter01` is a uniform draw in [0, 1).
int64_t BackoffDelayMs(int retry, int64_t initial_ms, int64_t max_ms,
                       double jitter01);

// The server's requested delay in milliseconds, from "retry-after-ms" (a
// number) or "Retry-After" (delta-seconds or an HTTP-date, RFC 9110),
// relative to `now_ms` (Unix epoch milliseconds). nullopt when absent or
// unparsable; never negative.
std::optional<int64_t> ParseRetryAfterMs(std::string_view retry_after,
                                         std::string_view retry_after_ms,
                                         int64_t now_ms);

}  // namespace iom::vlm

#endif  // IOM_SERVER_VLM_RETRY_POLICY_H_
