#include "server/http/socket_io.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace iom::http {
namespace {

using std::chrono::milliseconds;
using Steady = std::chrono::steady_clock;

constexpr size_t kReadBuffer = 16 * 1024;
constexpr size_t kBodyChunk = 256 * 1024;
constexpr size_t kMaxDiscard = 4 * 1024 * 1024;

void AddressOf(const sockaddr_storage& addr, std::string* ip, int* port) {
  char text[INET6_ADDRSTRLEN] = {};
  if (addr.ss_family == AF_INET) {
    const auto* a = reinterpret_cast<const sockaddr_in*>(&addr);
    inet_ntop(AF_INET, &a->sin_addr, text, sizeof(text));
    *port = ntohs(a->sin_port);
  } else if (addr.ss_family == AF_INET6) {
    const auto* a = reinterpret_cast<const sockaddr_in6*>(&addr);
    inet_ntop(AF_INET6, &a->sin6_addr, text, sizeof(text));
    *port = ntohs(a->sin6_port);
  }
  *ip = text;
}

// poll() on one descriptor, restarting on EINTR with the time left.
int PollOne(int fd, short events, int timeout_ms) {
  const auto end = Steady::now() + milliseconds(timeout_ms);
  for (;;) {
    pollfd p{fd, events, 0};
    int r = ::poll(&p, 1, timeout_ms);
    if (r >= 0 || errno != EINTR) return r;
    auto left = std::chrono::duration_cast<milliseconds>(end - Steady::now());
    timeout_ms = std::max<int>(0, int(left.count()));
  }
}

}  // namespace

ConnIo::ConnIo(int fd, milliseconds read_timeout, milliseconds write_timeout)
    : fd_(fd),
      read_timeout_(read_timeout),
      write_timeout_(write_timeout),
      buf_(kReadBuffer),
      deadline_(SteadyTime::max()),
      write_deadline_(SteadyTime::max()) {
  sockaddr_storage addr{};
  socklen_t len = sizeof(addr);
  if (::getpeername(fd, reinterpret_cast<sockaddr*>(&addr), &len) == 0) {
    AddressOf(addr, &peer_ip_, &peer_port_);
  }
  len = sizeof(addr);
  if (::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) == 0) {
    AddressOf(addr, &local_ip_, &local_port_);
  }
}

bool ConnIo::WaitForRequest(milliseconds timeout, int stop_fd,
                            milliseconds slice,
                            const std::function<bool()>& give_up) {
  if (HasBuffered()) return true;
  const auto end = Steady::now() + timeout;
  for (;;) {
    if (give_up && give_up()) return false;
    auto left = std::chrono::duration_cast<milliseconds>(end - Steady::now());
    if (left.count() <= 0) return false;
    pollfd p[2] = {{fd_, POLLIN, 0}, {stop_fd, POLLIN, 0}};
    int r = ::poll(p, stop_fd >= 0 ? 2 : 1, int(std::min(left, slice).count()));
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) return false;
    // Input wins over stop: a request that already arrived is answered
    // (with Connection: close) rather than dropped.
    if (p[0].revents) return true;
    if (stop_fd >= 0 && p[1].revents) return false;
  }
}

void ConnIo::Preload(const std::string& bytes) {
  if (bytes.size() > buf_.size()) buf_.resize(bytes.size());
  std::memcpy(buf_.data(), bytes.data(), bytes.size());
  buf_pos_ = 0;
  buf_end_ = bytes.size();
}

std::string ConnIo::TakeBuffered() {
  std::string rest(buf_.data() + buf_pos_, buf_end_ - buf_pos_);
  buf_pos_ = buf_end_ = 0;
  return rest;
}

void ConnIo::BeginHead(SteadyTime deadline, size_t max_bytes,
                       size_t max_lines) {
  in_head_ = true;
  deadline_ = deadline;
  write_deadline_ = SteadyTime::max();
  head_bytes_left_ = max_bytes;
  head_lines_left_ = max_lines;
  failure_ = Failure::kNone;
}

void ConnIo::BeginBody(SteadyTime deadline) {
  in_head_ = false;
  deadline_ = deadline;
}

int ConnIo::PollTimeoutMs(milliseconds per_op, SteadyTime deadline) {
  auto left =
      deadline == SteadyTime::max()
          ? per_op
          : std::chrono::duration_cast<milliseconds>(deadline - Steady::now());
  return int(std::max<int64_t>(0, std::min(per_op, left).count()));
}

bool ConnIo::Fill() {
  if (eof_ || failure_ != Failure::kNone) return false;
  for (;;) {
    int timeout = PollTimeoutMs(read_timeout_, deadline_);
    int r = timeout > 0 ? PollOne(fd_, POLLIN, timeout) : 0;
    if (r == 0) {
      failure_ = Failure::kTimeout;
      return false;
    }
    if (r < 0) {
      failure_ = Failure::kError;
      return false;
    }
    ssize_t n = ::recv(fd_, buf_.data(), buf_.size(), 0);
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    if (n <= 0) {
      if (n == 0) {
        eof_ = true;
      } else {
        failure_ = Failure::kError;
      }
      return false;
    }
    buf_pos_ = 0;
    buf_end_ = size_t(n);
    return true;
  }
}

ssize_t ConnIo::Read(char* buf, size_t n) {
  if (failure_ != Failure::kNone) return -1;
  if (!HasBuffered() && !Fill()) return failure_ == Failure::kNone ? 0 : -1;
  size_t take = std::min(n, buf_end_ - buf_pos_);
  if (in_head_) {
    take = std::min(take, head_bytes_left_);
    const char* begin = buf_.data() + buf_pos_;
    size_t lines = size_t(std::count(begin, begin + take, '\n'));
    if (take == 0 || lines > head_lines_left_) {
      failure_ = Failure::kTooLarge;
      return -1;
    }
    head_bytes_left_ -= take;
    head_lines_left_ -= lines;
  }
  std::memcpy(buf, buf_.data() + buf_pos_, take);
  buf_pos_ += take;
  bytes_read_ += take;
  return ssize_t(take);
}

bool ConnIo::ReadBody(size_t n, std::string* out) {
  size_t take = std::min(n, buf_end_ - buf_pos_);
  out->append(buf_.data() + buf_pos_, take);
  buf_pos_ += take;
  bytes_read_ += take;
  n -= take;
  while (n > 0) {
    if (failure_ != Failure::kNone || eof_) return false;
    int timeout = PollTimeoutMs(read_timeout_, deadline_);
    int r = timeout > 0 ? PollOne(fd_, POLLIN, timeout) : 0;
    if (r <= 0) {
      failure_ = r == 0 ? Failure::kTimeout : Failure::kError;
      return false;
    }
    const size_t old = out->size();
    const size_t chunk = std::min(n, kBodyChunk);
    out->resize(old + chunk);
    ssize_t got = ::recv(fd_, out->data() + old, chunk, 0);
    out->resize(old + size_t(std::max<ssize_t>(0, got)));
    if (got < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    if (got <= 0) {
      if (got == 0) {
        eof_ = true;
      } else {
        failure_ = Failure::kError;
      }
      return false;
    }
    bytes_read_ += uint64_t(got);
    n -= size_t(got);
  }
  return true;
}

ssize_t ConnIo::Write(const char* buf, size_t n) {
  size_t done = 0;
  while (done < n) {
    int timeout = PollTimeoutMs(write_timeout_, write_deadline_);
    int r = timeout > 0 ? PollOne(fd_, POLLOUT, timeout) : 0;
    if (r <= 0) return -1;
    ssize_t sent = ::send(fd_, buf + done, n - done, MSG_NOSIGNAL);
    if (sent < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    if (sent <= 0) return -1;
    done += size_t(sent);
    bytes_written_ += uint64_t(sent);
  }
  return ssize_t(n);
}

LingerCloser::LingerCloser(milliseconds linger, size_t max_sockets)
    : linger_(linger),
      max_sockets_(max_sockets),
      wake_fd_(::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC)) {
  thread_ = std::thread([this] { Run(); });
}

LingerCloser::~LingerCloser() {
  {
    std::lock_guard lock(mu_);
    stopping_ = true;
  }
  uint64_t one = 1;
  (void)!::write(wake_fd_, &one, sizeof(one));
  thread_.join();
  for (const Entry& e : entries_) ::close(e.fd);
  if (wake_fd_ >= 0) ::close(wake_fd_);
}

void LingerCloser::Close(int fd) {
  ::shutdown(fd, SHUT_WR);
  {
    std::lock_guard lock(mu_);
    if (!stopping_ && wake_fd_ >= 0 && entries_.size() < max_sockets_) {
      entries_.push_back({fd, Steady::now() + linger_, 0});
      fd = -1;
    }
  }
  if (fd >= 0) {
    ::close(fd);
    return;
  }
  uint64_t one = 1;
  (void)!::write(wake_fd_, &one, sizeof(one));
}

size_t LingerCloser::lingering() const {
  std::lock_guard lock(mu_);
  return entries_.size();
}

bool LingerCloser::Drain(Entry& e) {
  thread_local std::vector<char> buf(64 * 1024);
  for (;;) {
    ssize_t n = ::recv(e.fd, buf.data(), buf.size(), MSG_DONTWAIT);
    if (n > 0) {
      e.discarded += size_t(n);
      if (e.discarded > kMaxDiscard) return false;
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    return n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK);
  }
}

void LingerCloser::Run() {
  std::vector<pollfd> pfds;
  for (;;) {
    int timeout_ms = 1000;
    {
      std::lock_guard lock(mu_);
      if (stopping_) return;
      pfds.clear();
      const auto now = Steady::now();
      for (const Entry& e : entries_) {
        pfds.push_back({e.fd, POLLIN, 0});
        auto left = std::chrono::duration_cast<milliseconds>(e.deadline - now);
        timeout_ms = std::clamp<int>(int(left.count()) + 1, 0, timeout_ms);
      }
      pfds.push_back({wake_fd_, POLLIN, 0});
    }
    if (::poll(pfds.data(), pfds.size(), timeout_ms) < 0 && errno != EINTR) {
      continue;
    }
    uint64_t drained;
    if (pfds.back().revents) (void)!::read(wake_fd_, &drained, sizeof(drained));
    // Entries only grow at the back while unlocked and only this thread
    // removes them, so the first pfds.size() - 1 entries are the polled ones.
    std::lock_guard lock(mu_);
    const auto now = Steady::now();
    size_t polled = pfds.size() - 1;
    std::vector<Entry> keep;
    for (size_t i = 0; i < entries_.size(); ++i) {
      Entry& e = entries_[i];
      bool alive = now < e.deadline;
      if (alive && i < polled && pfds[i].revents) alive = Drain(e);
      if (alive) {
        keep.push_back(e);
      } else {
        ::close(e.fd);
      }
    }
    entries_.swap(keep);
  }
}

size_t WriteNonBlocking(int fd, const std::string& data) {
  size_t done = 0;
  while (done < data.size()) {
    ssize_t n = ::send(fd, data.data() + done, data.size() - done,
                       MSG_DONTWAIT | MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    done += size_t(n);
  }
  return done;
}

}  // namespace iom::http
