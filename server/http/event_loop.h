// EventLoop: one thread that accepts connections and reads request heads
// with non-blocking sockets and epoll, so a connection holds a worker
// thread only while it has a complete request head to be answered. A slow
// or silent client (slowloris) costs a descriptor and a small buffer, not a
// worker; an idle keep-alive connection waits here too.
//
// The loop enforces the head deadline (header_timeout from the first byte;
// the same again for the first byte of a new connection, keep_alive_timeout
// for an idle keep-alive one) and stops reading a head once it exceeds the
// head byte or line budget. It then hands the connection with every byte
// read so far (the head, pipelined bytes after it) to `dispatch`, which
// runs it on a worker: the HTTP parser there answers an over-budget or
// overdue head with 431/408 exactly as before, at no wait. A connection
// that sent nothing by its deadline, or closed before sending anything, is
// closed here.
//
// Ownership: borrows Connections (admission, accounting, close), which must
// outlive it; owns the listening socket from Start() on. Thread-safety:
// Resume() and BeginStop() from any thread; Start()/Stop() from the
// controlling thread.
#ifndef IOM_SERVER_HTTP_EVENT_LOOP_H_
#define IOM_SERVER_HTTP_EVENT_LOOP_H_

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <unordered_map>
#include <vector>

#include "proto/status.h"
#include "server/http/connections.h"
#include "server/http/server_options.h"

namespace iom::http {

class EventLoop {
 public:
  using DispatchFn = std::function<void(std::unique_ptr<PendingConn>)>;

  EventLoop(const ServerOptions& options, Connections* conns,
            DispatchFn dispatch);
  ~EventLoop();  // Stop()
  EventLoop(const EventLoop&) = delete;
  EventLoop& operator=(const EventLoop&) = delete;

  // Takes ownership of the bound, listening `listen_fd` and starts the
  // loop thread.
  Status Start(int listen_fd);
  // A served connection comes back to wait for its next request (closed
  // instead once the loop is stopping).
  void Resume(std::unique_ptr<PendingConn> conn);
  // Closes the listener and every connection with no request bytes;
  // heads under way still complete (or time out) and are dispatched.
  void BeginStop();
  // Ends the thread and closes every connection still here.
  void Stop();

 private:
  enum class Scan { kIncomplete, kComplete };
  void Run();
  void AcceptAll();
  void OnReadable(int fd);
  void TakeResumed();
  void Expire();
  void CloseIdle();
  void Watch(std::unique_ptr<PendingConn> conn);
  void Dispatch(int fd);
  void Drop(int fd);
  Scan ScanHead(const PendingConn& conn) const;
  void Wake();

  const ServerOptions options_;
  Connections* const conns_;
  const DispatchFn dispatch_;
  int epoll_fd_ = -1;
  int wake_fd_ = -1;
  int listen_fd_ = -1;
  bool accept_paused_ = false;  // out of descriptors; retried on a tick
  std::thread thread_;
  // Loop thread only.
  std::unordered_map<int, std::unique_ptr<PendingConn>> conns_here_;
  bool stop_seen_ = false;
  bool trim_due_ = false;  // requests were dispatched since the last trim
  std::chrono::steady_clock::time_point last_dispatch_{};
  std::atomic<bool> stop_{false}, quit_{false};
  std::mutex mu_;
  std::vector<std::unique_ptr<PendingConn>> resumed_;  // guarded by mu_
  bool closed_ = false;                                // guarded by mu_
};

}  // namespace iom::http

#endif  // IOM_SERVER_HTTP_EVENT_LOOP_H_
