// WorkerPool: a fixed set of threads running submitted jobs in order.
// The HTTP server gives it connections whose request head is complete
// (event_loop.h), so a worker never waits for a slow client's head.
//
// Thread-safety: Submit() from any thread; Shutdown() from one controlling
// thread (it runs the jobs still queued, then joins).
#ifndef IOM_SERVER_HTTP_WORKER_POOL_H_
#define IOM_SERVER_HTTP_WORKER_POOL_H_

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace iom::http {

class WorkerPool {
 public:
  explicit WorkerPool(size_t threads);
  ~WorkerPool();  // Shutdown()
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  void Submit(std::function<void()> job);
  void Shutdown();

 private:
  void Loop();

  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<std::function<void()>> jobs_;  // guarded by mu_
  bool shutdown_ = false;                   // guarded by mu_
  std::vector<std::thread> threads_;
};

}  // namespace iom::http

#endif  // IOM_SERVER_HTTP_WORKER_POOL_H_
