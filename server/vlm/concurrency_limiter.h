// ConcurrencyLimiter: a counting semaphore whose waits end at a deadline,
// bounding how many VLM calls are in flight at once. Waiting for a slot
// counts against the caller's deadline.
//
// Thread-safety: all methods may be called concurrently.
#ifndef IOM_SERVER_VLM_CONCURRENCY_LIMITER_H_
#define IOM_SERVER_VLM_CONCURRENCY_LIMITER_H_

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>

namespace iom::vlm {

class ConcurrencyLimiter {
 public:
  using TimePoint = std::chrono::steady_clock::time_point;

  explicit ConcurrencyLimiter(int limit);

  // Takes a slot, waiting at most until `deadline`. False if none came free.
  bool AcquireUntil(TimePoint deadline);
  void Release();

  int64_t in_flight() const;
  int64_t waiting() const;

  // Holds a slot for its lifetime (if acquired).
  class Permit {
   public:
    Permit(ConcurrencyLimiter& limiter, TimePoint deadline)
        : limiter_(limiter), held_(limiter.AcquireUntil(deadline)) {}
    ~Permit() {
      if (held_) limiter_.Release();
    }
    Permit(const Permit&) = delete;
    Permit& operator=(const Permit&) = delete;
    bool held() const { return held_; }

   private:
    ConcurrencyLimiter& limiter_;
    const bool held_;
  };

 private:
  const int64_t limit_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  int64_t in_flight_ = 0;  // guarded by mu_
  int64_t waiting_ = 0;    // guarded by mu_
};

}  // namespace iom::vlm

#endif  // IOM_SERVER_VLM_CONCURRENCY_LIMITER_H_
