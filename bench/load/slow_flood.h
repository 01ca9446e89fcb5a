// A slow-head flood for iom-slow-load: `connections` sockets spread over
// `addresses` source addresses (127.0.0.2, 127.0.0.3, ...; loopback only),
// each sending a request head one header line per second and never
// finishing it (slowloris). A socket the server closes (a 503 refusal, a
// 408 at the head deadline) is reopened a second later, so the flood keeps
// its size for the whole run. Bounded: it stops at Stop() or after
// `max_seconds`.
//
// Thread-safety: Start()/Stop()/stats() from one thread; the flood runs on
// its own thread.
#ifndef IOM_BENCH_LOAD_SLOW_FLOOD_H_
#define IOM_BENCH_LOAD_SLOW_FLOOD_H_

#include <atomic>
#include <cstddef>
#include <thread>

namespace iom::load {

struct FloodStats {
  size_t opened = 0;     // connections made (reopens included)
  size_t refused = 0;    // answered 503 at once
  size_t timed_out = 0;  // answered otherwise (408) or closed later
  size_t open_now = 0;   // open at the last tick
};

class SlowFlood {
 public:
  SlowFlood(int port, int connections, int addresses, double max_seconds);
  ~SlowFlood();
  void Start();
  void Stop();
  FloodStats stats() const;

 private:
  void Run();

  const int port_, connections_, addresses_;
  const double max_seconds_;
  std::atomic<bool> stop_{false};
  std::atomic<size_t> opened_{0}, refused_{0}, timed_out_{0}, open_now_{0};
  std::thread thread_;
};

}  // namespace iom::load

#endif  // IOM_BENCH_LOAD_SLOW_FLOOD_H_
