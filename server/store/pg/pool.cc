#include "server/store/pg/pool.h"

#include <algorithm>
#include <chrono>
#include <utility>

namespace iom::store::pg {

Pool::Pool(PoolOptions options) : options_(std::move(options)) {}

Pool::Lease::~Lease() {
  if (pool_ != nullptr && conn_ != nullptr) pool_->Release(std::move(conn_));
}

StatusOr<Pool::Lease> Pool::Acquire() {
  const int size = std::max(1, options_.size);
  {
    std::unique_lock lock(mu_);
    const bool got =
        cv_.wait_for(lock, std::chrono::milliseconds(options_.wait_ms),
                     [&] { return !idle_.empty() || open_ < size; });
    if (!got) {
      return Unavailable("store: postgresql: all " + std::to_string(size) +
                         " connections busy for " +
                         std::to_string(options_.wait_ms) + " ms");
    }
    if (!idle_.empty()) {
      std::unique_ptr<Conn> conn = std::move(idle_.back());
      idle_.pop_back();
      return Lease(this, std::move(conn));
    }
    ++open_;  // reserve the slot; connect without holding the lock
  }
  StatusOr<std::unique_ptr<Conn>> conn = Conn::Open(options_.conn);
  if (!conn.ok()) {
    {
      std::lock_guard lock(mu_);
      --open_;
    }
    cv_.notify_one();
    return conn.status();
  }
  return Lease(this, std::move(*conn));
}

void Pool::Release(std::unique_ptr<Conn> conn) {
  {
    std::lock_guard lock(mu_);
    if (conn->healthy()) {
      idle_.push_back(std::move(conn));
    } else {
      --open_;  // closed below, outside the lock; the slot reopens lazily
    }
  }
  cv_.notify_one();
  conn.reset();
}

void Pool::DropIdle() {
  std::vector<std::unique_ptr<Conn>> dropped;
  {
    std::lock_guard lock(mu_);
    dropped.swap(idle_);
    open_ -= static_cast<int>(dropped.size());
  }
  cv_.notify_all();
}  // `dropped` closes here, outside the lock

int Pool::open_connections() {
  std::lock_guard lock(mu_);
  return open_;
}

}  // namespace iom::store::pg
