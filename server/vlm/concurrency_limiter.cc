#include "server/vlm/concurrency_limiter.h"

#include <algorithm>

namespace iom::vlm {

ConcurrencyLimiter::ConcurrencyLimiter(int limit)
    : limit_(std::max(limit, 1)) {}

bool ConcurrencyLimiter::AcquireUntil(TimePoint deadline) {
  std::unique_lock<std::mutex> lock(mu_);
  ++waiting_;
  const bool got =
      cv_.wait_until(lock, deadline, [this] { return in_flight_ < limit_; });
  --waiting_;
  if (got) ++in_flight_;
  return got;
}

void ConcurrencyLimiter::Release() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    --in_flight_;
  }
  cv_.notify_one();
}

int64_t ConcurrencyLimiter::in_flight() const {
  std::lock_guard<std::mutex> lock(mu_);
  return in_flight_;
}

int64_t ConcurrencyLimiter::waiting() const {
  std::lock_guard<std::mutex> lock(mu_);
  return waiting_;
}

}  // namespace iom::vlm
