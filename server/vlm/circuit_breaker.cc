#include "server/vlm/circuit_breaker.h"

#include <spdlog/spdlog.h>

#include <algorithm>

namespace iom::vlm {

CircuitBreaker::CircuitBreaker(int failure_threshold, int64_t open_ms,
                               const Clock& clock)
    : failure_threshold_(std::max(failure_threshold, 1)),
      open_ms_(std::max<int64_t>(open_ms, 0)),
      clock_(clock) {}

bool CircuitBreaker::Allow() {
  std::lock_guard<std::mutex> lock(mu_);
  switch (state_) {
    case BreakerState::kClosed:
      return true;
    case BreakerState::kOpen:
      if (clock_.NowMs() < open_until_ms_) return false;
      state_ = BreakerState::kHalfOpen;
      trial_in_flight_ = true;
      spdlog::info("vlm: circuit half-open, sending one trial request");
      return true;
    case BreakerState::kHalfOpen:
      if (trial_in_flight_) return false;
      trial_in_flight_ = true;
      return true;
  }
  return false;
}

void CircuitBreaker::RecordSuccess() {
  std::lock_guard<std::mutex> lock(mu_);
  if (state_ != BreakerState::kClosed) {
    spdlog::info("vlm: circuit closed after a successful trial");
  }
  state_ = BreakerState::kClosed;
  consecutive_failures_ = 0;
  trial_in_flight_ = false;
}

void CircuitBreaker::RecordFailure() {
  std::lock_guard<std::mutex> lock(mu_);
  const int64_t now = clock_.NowMs();
  switch (state_) {
    case BreakerState::kClosed:
      if (++consecutive_failures_ >= failure_threshold_) OpenLocked(now);
      break;
    case BreakerState::kHalfOpen:
      OpenLocked(now);
      break;
    case BreakerState::kOpen:
      // An attempt allowed before the breaker opened finished late; the
      // open period already runs.
      break;
  }
}

void CircuitBreaker::OpenLocked(int64_t now_ms) {
  state_ = BreakerState::kOpen;
  open_until_ms_ = now_ms + open_ms_;
  trial_in_flight_ = false;
  ++times_opened_;
  spdlog::warn("vlm: circuit open for {} ms (opened {} times so far)", open_ms_,
               times_opened_);
  consecutive_failures_ = 0;
}

BreakerState CircuitBreaker::state() const {
  std::lock_guard<std::mutex> lock(mu_);
  if (state_ == BreakerState::kOpen && clock_.NowMs() >= open_until_ms_) {
    return BreakerState::kHalfOpen;
  }
  return state_;
}

uint64_t CircuitBreaker::times_opened() const {
  std::lock_guard<std::mutex> lock(mu_);
  return times_opened_;
}

int64_t CircuitBreaker::RemainingOpenMs() const {
  std::lock_guard<std::mutex> lock(mu_);
  if (state_ != BreakerState::kOpen) return 0;
  return std::max<int64_t>(0, open_until_ms_ - clock_.NowMs());
}

}  // namespace iom::vlm
