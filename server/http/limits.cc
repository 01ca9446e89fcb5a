#include "server/http/limits.h"

#include <algorithm>
#include <cmath>

namespace iom::http {

AuthFailureLimiter::AuthFailureLimiter(int failures_per_minute,
                                       size_t max_addresses, const Clock* clock)
    : per_minute_(failures_per_minute),
      max_addresses_(max_addresses),
      clock_(clock) {}

void AuthFailureLimiter::Refill(Bucket& bucket, int64_t now_ms) const {
  if (now_ms <= bucket.updated_ms) return;  // wall clock stepped back
  double refill = double(now_ms - bucket.updated_ms) * per_minute_ / 60000.0;
  bucket.tokens = std::min<double>(per_minute_, bucket.tokens + refill);
  bucket.updated_ms = now_ms;
}

void AuthFailureLimiter::Sweep(int64_t now_ms) {
  for (auto it = buckets_.begin(); it != buckets_.end();) {
    Refill(it->second, now_ms);
    if (it->second.tokens >= per_minute_) {
      it = buckets_.erase(it);
    } else {
      ++it;
    }
  }
}

int AuthFailureLimiter::RetryAfterSeconds(const std::string& address) {
  if (per_minute_ <= 0) return 0;
  std::lock_guard lock(mu_);
  auto it = buckets_.find(address);
  if (it == buckets_.end()) return 0;
  const int64_t now = clock_->NowMs();
  Refill(it->second, now);
  if (it->second.tokens >= 1.0) return 0;
  double missing_ms = (1.0 - it->second.tokens) * 60000.0 / per_minute_;
  return std::max(1, int(std::ceil(missing_ms / 1000.0)));
}

void AuthFailureLimiter::RecordFailure(const std::string& address) {
  if (per_minute_ <= 0) return;
  std::lock_guard lock(mu_);
  const int64_t now = clock_->NowMs();
  auto it = buckets_.find(address);
  if (it == buckets_.end()) {
    // At most one O(n) sweep a second, however hard a flood hits.
    if (buckets_.size() >= max_addresses_ && now - last_sweep_ms_ >= 1000) {
      last_sweep_ms_ = now;
      Sweep(now);
    }
    if (buckets_.size() >= max_addresses_) return;
    it = buckets_.emplace(address, Bucket{double(per_minute_), now}).first;
  }
  Refill(it->second, now);
  it->second.tokens = std::max(0.0, it->second.tokens - 1.0);
}

size_t AuthFailureLimiter::tracked() const {
  std::lock_guard lock(mu_);
  return buckets_.size();
}

WorkLimiter::WorkLimiter(size_t max_inflight, size_t max_queued,
                         metrics::Gauge* inflight_gauge,
                         metrics::Gauge* queue_gauge)
    : max_inflight_(std::max<size_t>(1, max_inflight)),
      max_queued_(max_queued),
      inflight_gauge_(inflight_gauge),
      queue_gauge_(queue_gauge) {}

void WorkLimiter::Publish() {
  if (inflight_gauge_) inflight_gauge_->Set(double(inflight_));
  if (queue_gauge_) queue_gauge_->Set(double(queued_));
}

bool WorkLimiter::WouldAdmit() const {
  std::lock_guard lock(mu_);
  return inflight_ < max_inflight_ || queued_ < max_queued_;
}

WorkLimiter::Result WorkLimiter::Acquire(std::chrono::milliseconds max_wait) {
  std::unique_lock lock(mu_);
  if (inflight_ < max_inflight_) {
    ++inflight_;
    Publish();
    return Result::kAdmitted;
  }
  if (queued_ >= max_queued_) return Result::kQueueFull;
  ++queued_;
  Publish();
  bool got = slot_free_.wait_for(lock, max_wait,
                                 [&] { return inflight_ < max_inflight_; });
  --queued_;
  if (got) ++inflight_;
  Publish();
  return got ? Result::kAdmitted : Result::kTimedOut;
}

void WorkLimiter::Release() {
  {
    std::lock_guard lock(mu_);
    --inflight_;
    Publish();
  }
  slot_free_.notify_one();
}

size_t WorkLimiter::inflight() const {
  std::lock_guard lock(mu_);
  return inflight_;
}

size_t WorkLimiter::queued() const {
  std::lock_guard lock(mu_);
  return queued_;
}

}  // namespace iom::http
