#include "bench/load/slow_flood.h"

#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <vector>

#include "tests/support/loopback.h"

namespace iom::load {
namespace {

using Clock = std::chrono::steady_clock;

struct Slot {
  int fd = -1;
  std::string from;
  int lines = 0;
  Clock::time_point next;  // next line, or reopen when fd < 0
};

}  // namespace

SlowFlood::SlowFlood(int port, int connections, int addresses,
                     double max_seconds)
    : port_(port),
      connections_(connections),
      addresses_(addresses < 1 ? 1 : addresses),
      max_seconds_(max_seconds) {}

SlowFlood::~SlowFlood() { Stop(); }

void SlowFlood::Start() { thread_ = std::thread([this] { Run(); }); }

void SlowFlood::Stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

FloodStats SlowFlood::stats() const {
  return {opened_.load(), refused_.load(), timed_out_.load(),
          open_now_.load()};
}

void SlowFlood::Run() {
  const auto end = Clock::now() + std::chrono::milliseconds(
                                      int64_t(max_seconds_ * 1000));
  std::vector<Slot> slots(static_cast<size_t>(connections_));
  for (int i = 0; i < connections_; ++i) {
    slots[size_t(i)].from = "127.0.0." + std::to_string(2 + i % addresses_);
    slots[size_t(i)].next = Clock::now();
  }
  std::vector<pollfd> pfds;
  while (!stop_ && Clock::now() < end) {
    const auto now = Clock::now();
    size_t open = 0;
    for (Slot& s : slots) {
      if (s.fd < 0 && now >= s.next) {
        s.fd = iom::testing::ConnectLoopback(port_, s.from, /*nonblocking=*/true);
        s.lines = 0;
        s.next = now;
        if (s.fd >= 0) ++opened_;
      }
      if (s.fd >= 0 && now >= s.next) {
        const std::string line =
            s.lines == 0 ? "GET /healthz HTTP/1.1\r\n"
                         : "X-Slow-" + std::to_string(s.lines) + ": y\r\n";
        ::send(s.fd, line.data(), line.size(), MSG_NOSIGNAL);
        ++s.lines;
        s.next = now + std::chrono::seconds(1);
      }
      if (s.fd >= 0) ++open;
    }
    open_now_ = open;
    pfds.clear();
    for (const Slot& s : slots) {
      if (s.fd >= 0) pfds.push_back({s.fd, POLLIN, 0});
    }
    ::poll(pfds.data(), pfds.size(), 100);
    for (const pollfd& p : pfds) {
      if (!p.revents) continue;
      char buf[512];
      const ssize_t n = ::recv(p.fd, buf, sizeof(buf), MSG_DONTWAIT);
      if (n < 0 && errno == EAGAIN) continue;
      const std::string got(buf, n > 0 ? size_t(n) : 0);
      (got.find(" 503 ") != std::string::npos ? refused_ : timed_out_)++;
      for (Slot& s : slots) {
        if (s.fd != p.fd) continue;
        ::close(s.fd);
        s.fd = -1;
        s.next = Clock::now() + std::chrono::seconds(1);
      }
    }
  }
  for (Slot& s : slots) {
    if (s.fd >= 0) ::close(s.fd);
  }
  open_now_ = 0;
}

}  // namespace iom::load
