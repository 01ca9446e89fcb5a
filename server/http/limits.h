// Request limits that do not depend on the HTTP library:
//
// AuthFailureLimiter: per remote address, at most N failed authentications
// per minute (a token bucket of N refilled over 60 s). While an address is
// limited every request from it that needs auth gets 429, even one with a
// valid token: otherwise a guessing client would still learn when it guessed
// right. Robots behind one NAT share the budget; a fleet that mistypes
// tokens that often has a configuration problem worth the noise.
//
// WorkLimiter: at most max_inflight heavy handlers run at once; up to
// max_queued more wait (bounded time) for a slot; beyond that, requests are
// refused (503) instead of piling up threads and memory.
//
// Thread-safety: both classes are safe to call concurrently.
#ifndef IOM_SERVER_HTTP_LIMITS_H_
#define IOM_SERVER_HTTP_LIMITS_H_

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <string>
#include <unordered_map>

#include "proto/clock.h"
#include "server/metrics/metrics.h"

namespace iom::http {

class AuthFailureLimiter {
 public:
  // failures_per_minute 0 disables the limiter. At most max_addresses are
  // tracked; when full, addresses that have recovered their whole budget are
  // forgotten, and if none has, new addresses are not tracked (fail open,
  // so that a flood of spoofed sources cannot lock out everyone). `clock`
  // must outlive the limiter.
  AuthFailureLimiter(int failures_per_minute, size_t max_addresses,
                     const Clock* clock);

  // Seconds until `address` may try again; 0 when it is not limited.
  int RetryAfterSeconds(const std::string& address);
  void RecordFailure(const std::string& address);
  size_t tracked() const;

 private:
  struct Bucket {
    double tokens;
    int64_t updated_ms;
  };
  void Refill(Bucket& bucket, int64_t now_ms) const;
  void Sweep(int64_t now_ms);

  const int per_minute_;
  const size_t max_addresses_;
  const Clock* const clock_;
  mutable std::mutex mu_;
  std::unordered_map<std::string, Bucket> buckets_;
  int64_t last_sweep_ms_ = 0;
};

class WorkLimiter {
 public:
  enum class Result { kAdmitted, kQueueFull, kTimedOut };

  // The gauges (nullable, owned by the caller's registry) follow the
  // number of running and waiting requests.
  WorkLimiter(size_t max_inflight, size_t max_queued,
              metrics::Gauge* inflight_gauge = nullptr,
              metrics::Gauge* queue_gauge = nullptr);

  // Cheap pre-check before a body is read: false when a request arriving
  // now would be refused (every slot busy and the queue full).
  bool WouldAdmit() const;
  // Takes a slot, waiting in the queue up to `max_wait`. kAdmitted must be
  // paired with Release().
  Result Acquire(std::chrono::milliseconds max_wait);
  void Release();

  size_t inflight() const;
  size_t queued() const;

 private:
  const size_t max_inflight_;
  const size_t max_queued_;
  metrics::Gauge* const inflight_gauge_;
  metrics::Gauge* const queue_gauge_;
  mutable std::mutex mu_;
  std::condition_variable slot_free_;
  size_t inflight_ = 0;
  size_t queued_ = 0;
  void Publish();  // under mu_
};

}  // namespace iom::http

#endif  // IOM_SERVER_HTTP_LIMITS_H_
