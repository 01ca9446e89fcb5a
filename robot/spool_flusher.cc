#include "robot/spool_flusher.h"

namespace iom::robot {

SpoolFlusher::SpoolFlusher(Spool* spool, client::Client* client,
                           std::chrono::milliseconds interval)
    : spool_(spool), client_(client), interval_(interval) {}

SpoolFlusher::~SpoolFlusher() { Stop(); }

void SpoolFlusher::Start() {
  if (thread_.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = false;
  }
  thread_ = std::thread([this] { Loop(); });
}

void SpoolFlusher::Nudge() {
  std::lock_guard<std::mutex> lock(mu_);
  nudged_ = true;
  wake_.notify_all();
}

void SpoolFlusher::Stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
    wake_.notify_all();
  }
  if (thread_.joinable()) thread_.join();
}

FlushStats SpoolFlusher::Totals() const {
  std::lock_guard<std::mutex> lock(mu_);
  return totals_;
}

void SpoolFlusher::Loop() {
  std::unique_lock<std::mutex> lock(mu_);
  while (!stop_) {
    nudged_ = false;
    lock.unlock();
    StatusOr<std::vector<std::string>> pending = spool_->Pending();
    if (pending.ok() && !pending->empty()) {
      const FlushStats round = spool_->Flush(*client_);
      lock.lock();
      totals_.delivered += round.delivered;
      totals_.rejected += round.rejected;
      totals_.kept = round.kept;
      if (!round.last_error.empty()) totals_.last_error = round.last_error;
      totals_.auth_failed = round.auth_failed;
    } else {
      lock.lock();
    }
    wake_.wait_for(lock, interval_, [this] { return stop_ || nudged_; });
  }
}

}  // namespace iom::robot
