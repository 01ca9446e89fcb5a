// CircuitBreaker: stops calling a VLM that keeps failing, so a dead or
// overloaded endpoint costs callers nothing instead of a timeout each.
//
// Closed: every attempt allowed; `failure_threshold` consecutive failures
// open it. Open: attempts rejected for `open_ms` (by the injected clock).
// Half-open: after that, exactly one trial attempt is allowed; its success
// closes the breaker, its failure re-opens it for another `open_ms`.
//
// Every Allow() that returned true must be followed by exactly one
// RecordSuccess() or RecordFailure().
//
// Thread-safety: all methods may be called concurrently. The clock is not
// owned and must outlive the breaker.
#ifndef IOM_SERVER_VLM_CIRCUIT_BREAKER_H_
#define IOM_SERVER_VLM_CIRCUIT_BREAKER_H_

#include <cstdint>
#include <mutex>

#include "proto/clock.h"
#include "server/vlm/stats.h"

namespace iom::vlm {

class CircuitBreaker {
 public:
  CircuitBreaker(int failure_threshold, int64_t open_ms, const Clock& clock);

  // True if an attempt may go out now (claims the trial when half-open).
  bool Allow();
  void RecordSuccess();
  void RecordFailure();

  // kHalfOpen once the open period is over, even before the trial starts.
  BreakerState state() const;
  uint64_t times_opened() const;
  // Milliseconds until an open breaker admits its trial; 0 otherwise.
  int64_t RemainingOpenMs() const;

 private:
  void OpenLocked(int64_t now_ms);

  const int failure_threshold_;
  const int64_t open_ms_;
  const Clock& clock_;

  mutable std::mutex mu_;
  BreakerState state_ = BreakerState::kClosed;  // guarded by mu_
  int consecutive_failures_ = 0;                // guarded by mu_
  int64_t open_until_ms_ = 0;                   // guarded by mu_
  bool trial_in_flight_ = false;                // guarded by mu_
  uint64_t times_opened_ = 0;                   // guarded by mu_
};

}  // namespace iom::vlm

#endif  // IOM_SERVER_VLM_CIRCUIT_BREAKER_H_
