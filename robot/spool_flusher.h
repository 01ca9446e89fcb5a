// SpoolFlusher: a background thread that re-sends spooled encounters while
// the robot goes on working, so what piled up during a daemon outage is
// delivered once the daemon is back, without waiting for the next run.
//
// Ownership: borrows the spool and the client; both must outlive it.
// Thread-safety: Start/Stop/Nudge from one controlling thread; Totals
// from any thread.
#ifndef IOM_ROBOT_SPOOL_FLUSHER_H_
#define IOM_ROBOT_SPOOL_FLUSHER_H_

#include <iom/client.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "robot/spool.h"

namespace iom::robot {

class SpoolFlusher {
 public:
  // Tries a flush every `interval` while anything is pending.
  SpoolFlusher(Spool* spool, client::Client* client,
               std::chrono::milliseconds interval);
  ~SpoolFlusher();  // Stop()
  SpoolFlusher(const SpoolFlusher&) = delete;
  SpoolFlusher& operator=(const SpoolFlusher&) = delete;

  void Start();
  // Wakes the thread for a flush now.
  void Nudge();
  // Ends the thread, after the post in progress, if any.
  void Stop();
  // Sums over every flush so far (kept: the last flush's).
  FlushStats Totals() const;

 private:
  void Loop();

  Spool* spool_;
  client::Client* client_;
  std::chrono::milliseconds interval_;
  mutable std::mutex mu_;
  std::condition_variable wake_;
  bool stop_ = false;    // guarded by mu_
  bool nudged_ = false;  // guarded by mu_
  FlushStats totals_;    // guarded by mu_
  std::thread thread_;
};

}  // namespace iom::robot

#endif  // IOM_ROBOT_SPOOL_FLUSHER_H_
