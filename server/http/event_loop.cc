#include "server/http/event_loop.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <malloc.h>
#include <netinet/in.h>
#include <spdlog/spdlog.h>
#include <sys/epoll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace iom::http {
namespace {

using Steady = std::chrono::steady_clock;
constexpr int kTickMs = 50;  // deadline resolution
constexpr size_t kReadChunk = 4096;
constexpr auto kTrimAfterIdle = std::chrono::seconds(2);

std::string IpOf(const sockaddr_storage& addr) {
  char text[INET6_ADDRSTRLEN] = {};
  if (addr.ss_family == AF_INET) {
    inet_ntop(AF_INET, &reinterpret_cast<const sockaddr_in*>(&addr)->sin_addr,
              text, sizeof(text));
  } else if (addr.ss_family == AF_INET6) {
    inet_ntop(AF_INET6,
              &reinterpret_cast<const sockaddr_in6*>(&addr)->sin6_addr, text,
              sizeof(text));
  }
  return text;
}

}  // namespace

EventLoop::EventLoop(const ServerOptions& options, Connections* conns,
                     DispatchFn dispatch)
    : options_(options), conns_(conns), dispatch_(std::move(dispatch)) {}

EventLoop::~EventLoop() { Stop(); }

Status EventLoop::Start(int listen_fd) {
  listen_fd_ = listen_fd;
  epoll_fd_ = ::epoll_create1(EPOLL_CLOEXEC);
  wake_fd_ = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  const int flags = ::fcntl(listen_fd_, F_GETFL);
  if (epoll_fd_ < 0 || wake_fd_ < 0 || flags < 0 ||
      ::fcntl(listen_fd_, F_SETFL, flags | O_NONBLOCK) < 0) {
    return Internal(std::string("http: event loop setup failed: ") +
                    std::strerror(errno));
  }
  epoll_event ev{};
  ev.events = EPOLLIN;
  ev.data.fd = listen_fd_;
  ::epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, listen_fd_, &ev);
  ev.data.fd = wake_fd_;
  ::epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, wake_fd_, &ev);
  thread_ = std::thread([this] { Run(); });
  return Status::Ok();
}

void EventLoop::Wake() {
  uint64_t one = 1;
  if (wake_fd_ >= 0) (void)!::write(wake_fd_, &one, sizeof(one));
}

void EventLoop::Resume(std::unique_ptr<PendingConn> conn) {
  {
    std::lock_guard lock(mu_);
    if (!closed_) {
      resumed_.push_back(std::move(conn));
      conn = nullptr;
    }
  }
  if (conn) {
    conns_->Close(std::move(conn), false);
    return;
  }
  Wake();
}

void EventLoop::BeginStop() {
  stop_ = true;
  Wake();
}

void EventLoop::Stop() {
  if (thread_.joinable()) {
    quit_ = true;
    Wake();
    thread_.join();
  }
  std::vector<std::unique_ptr<PendingConn>> left;
  {
    std::lock_guard lock(mu_);
    closed_ = true;
    left.swap(resumed_);
  }
  for (auto& c : left) conns_->Close(std::move(c), false);
  for (auto& [fd, c] : conns_here_) conns_->Close(std::move(c), false);
  conns_here_.clear();
  if (listen_fd_ >= 0) ::close(listen_fd_);
  if (wake_fd_ >= 0) ::close(wake_fd_);
  if (epoll_fd_ >= 0) ::close(epoll_fd_);
  listen_fd_ = wake_fd_ = epoll_fd_ = -1;
}

void EventLoop::Run() {
  epoll_event events[128];
  auto next_tick = Steady::now();
  while (!quit_) {
    const int n = ::epoll_wait(epoll_fd_, events, 128, kTickMs);
    for (int i = 0; i < n; ++i) {
      const int fd = events[i].data.fd;
      if (fd == listen_fd_) {
        AcceptAll();
      } else if (fd == wake_fd_) {
        uint64_t count;
        (void)!::read(wake_fd_, &count, sizeof(count));
      } else {
        OnReadable(fd);
      }
    }
    TakeResumed();
    if (stop_ && !stop_seen_) CloseIdle();
    const auto now = Steady::now();
    if (now >= next_tick) {
      next_tick = now + std::chrono::milliseconds(kTickMs);
      Expire();
    }
  }
}

void EventLoop::AcceptAll() {
  if (listen_fd_ < 0 || stop_) return;
  for (;;) {
    sockaddr_storage addr{};
    socklen_t len = sizeof(addr);
    const int fd = ::accept4(listen_fd_, reinterpret_cast<sockaddr*>(&addr),
                             &len, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) {
      if (errno == EINTR || errno == ECONNABORTED) continue;
      if (errno == EMFILE || errno == ENFILE) {
        // Level-triggered: stop watching until the next tick, or the loop
        // would spin on the pending connection.
        spdlog::warn("http: accept failed: {}", std::strerror(errno));
        ::epoll_ctl(epoll_fd_, EPOLL_CTL_DEL, listen_fd_, nullptr);
        accept_paused_ = true;
      }
      return;
    }
    auto conn = conns_->Admit(fd, IpOf(addr));
    if (!conn) continue;
    const auto now = Steady::now();
    conn->head_start = now;
    conn->deadline = now + options_.header_timeout;
    Watch(std::move(conn));
  }
}

void EventLoop::Watch(std::unique_ptr<PendingConn> conn) {
  epoll_event ev{};
  ev.events = EPOLLIN | EPOLLRDHUP;
  ev.data.fd = conn->fd;
  const int fd = conn->fd;
  if (::epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, fd, &ev) < 0) {
    conns_->Close(std::move(conn), false);
    return;
  }
  conns_here_[fd] = std::move(conn);
}

EventLoop::Scan EventLoop::ScanHead(const PendingConn& conn) const {
  const std::string& b = conn.buffered;
  // What the parser needs to decide, at once: a whole head, a head past
  // its byte or line budget (431), or a request line that is blank (400).
  if (b.find("\r\n\r\n") != std::string::npos) return Scan::kComplete;
  if (b.size() >= options_.max_header_bytes) return Scan::kComplete;
  if (b.size() >= 2 && b[0] == '\r' && b[1] == '\n') return Scan::kComplete;
  const size_t lines = size_t(std::count(b.begin(), b.end(), '\n'));
  if (lines > options_.max_header_count + 2) return Scan::kComplete;
  return Scan::kIncomplete;
}

void EventLoop::OnReadable(int fd) {
  auto it = conns_here_.find(fd);
  if (it == conns_here_.end()) return;
  PendingConn& conn = *it->second;
  char buf[kReadChunk];
  for (;;) {
    const ssize_t n = ::recv(fd, buf, sizeof(buf), 0);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return;
    if (n <= 0) {
      // Closed or reset: nothing to answer unless a head was under way,
      // which the parser answers (400) as it did when it read the socket.
      if (n == 0 && !conn.buffered.empty()) {
        Dispatch(fd);
      } else {
        Drop(fd);
      }
      return;
    }
    if (conn.buffered.empty() && conn.served > 0) {
      // A keep-alive connection starts its next head.
      conns_->BeginHead(conn);
      conn.head_start = Steady::now();
      conn.deadline = conn.head_start + options_.header_timeout;
    } else if (conn.buffered.empty()) {
      // The first byte of the first request: the head deadline starts.
      conn.head_start = Steady::now();
      conn.deadline = conn.head_start + options_.header_timeout;
    }
    conn.buffered.append(buf, size_t(n));
    if (ScanHead(conn) == Scan::kComplete) {
      Dispatch(fd);
      return;
    }
  }
}

void EventLoop::Dispatch(int fd) {
  auto it = conns_here_.find(fd);
  std::unique_ptr<PendingConn> conn = std::move(it->second);
  conns_here_.erase(it);
  ::epoll_ctl(epoll_fd_, EPOLL_CTL_DEL, fd, nullptr);
  conns_->EndHead(*conn);
  trim_due_ = true;
  last_dispatch_ = Steady::now();
  if (!conns_->Forward(conn)) return;
  dispatch_(std::move(conn));
}

void EventLoop::Drop(int fd) {
  auto it = conns_here_.find(fd);
  std::unique_ptr<PendingConn> conn = std::move(it->second);
  conns_here_.erase(it);
  ::epoll_ctl(epoll_fd_, EPOLL_CTL_DEL, fd, nullptr);
  conns_->Close(std::move(conn), false);
}

void EventLoop::TakeResumed() {
  std::vector<std::unique_ptr<PendingConn>> back;
  {
    std::lock_guard lock(mu_);
    back.swap(resumed_);
  }
  const auto now = Steady::now();
  for (auto& conn : back) {
    if (stop_) {
      conns_->Close(std::move(conn), false);
      continue;
    }
    const int fd = conn->fd;
    if (conn->buffered.empty()) {
      conn->deadline = now + options_.keep_alive_timeout;
      Watch(std::move(conn));
      continue;
    }
    // Pipelined bytes: the next head started when they arrived.
    conns_->BeginHead(*conn);
    conn->head_start = now;
    conn->deadline = now + options_.header_timeout;
    const bool complete = ScanHead(*conn) == Scan::kComplete;
    Watch(std::move(conn));
    if (complete && conns_here_.count(fd)) Dispatch(fd);
  }
}

void EventLoop::Expire() {
  if (accept_paused_ && listen_fd_ >= 0 && !stop_) {
    epoll_event ev{};
    ev.events = EPOLLIN;
    ev.data.fd = listen_fd_;
    accept_paused_ =
        ::epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, listen_fd_, &ev) < 0;
  }
  const auto now = Steady::now();
  if (trim_due_ && options_.trim_memory_when_idle &&
      now - last_dispatch_ >= kTrimAfterIdle) {
    trim_due_ = false;
    ::malloc_trim(0);
  }
  std::vector<int> overdue;
  for (const auto& [fd, conn] : conns_here_) {
    if (now >= conn->deadline) overdue.push_back(fd);
  }
  for (int fd : overdue) {
    // Silent or idle: close. Part way into a head: the parser answers 408.
    if (conns_here_[fd]->buffered.empty()) {
      Drop(fd);
    } else {
      Dispatch(fd);
    }
  }
}

void EventLoop::CloseIdle() {
  stop_seen_ = true;
  if (listen_fd_ >= 0) {
    ::epoll_ctl(epoll_fd_, EPOLL_CTL_DEL, listen_fd_, nullptr);
    ::close(listen_fd_);
    listen_fd_ = -1;
  }
  std::vector<int> idle;
  for (const auto& [fd, conn] : conns_here_) {
    if (conn->buffered.empty()) idle.push_back(fd);
  }
  for (int fd : idle) Drop(fd);
}

}  // namespace iom::http
