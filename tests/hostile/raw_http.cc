#include "tests/hostile/raw_http.h"

#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdlib>
#include <thread>

#include "tests/support/loopback.h"

namespace iom::testing {
namespace {

// True when `bytes` holds one whole response (head plus Content-Length).
bool OneResponse(const std::string& bytes) {
  const size_t head_end = bytes.find("\r\n\r\n");
  if (head_end == std::string::npos) return false;
  size_t length = 0;
  const std::string head = bytes.substr(0, head_end);
  for (const char* name : {"Content-Length: ", "content-length: "}) {
    const size_t at = head.find(name);
    if (at != std::string::npos) {
      length =
          std::strtoul(head.c_str() + at + std::char_traits<char>::length(name),
                       nullptr, 10);
    }
  }
  return bytes.size() >= head_end + 4 + length;
}

int CountResponses(const std::string& bytes) {
  int n = 0;
  for (size_t at = bytes.find("HTTP/1.1 "); at != std::string::npos;
       at = bytes.find("HTTP/1.1 ", at + 1)) {
    ++n;
  }
  return n;
}

}  // namespace

RawReply RawExchange(int port, const std::vector<std::string>& chunks,
                     std::chrono::milliseconds gap,
                     std::chrono::milliseconds read_for,
                     bool stop_after_first) {
  RawReply out;
  const int fd = ConnectLoopback(port);
  if (fd < 0) return out;
  const int one = 1;
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
  timeval send_timeout{10, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &send_timeout,
               sizeof(send_timeout));
  char buf[65536];
  auto drain = [&](int timeout_ms) {
    pollfd p{fd, POLLIN, 0};
    while (::poll(&p, 1, timeout_ms) > 0) {
      const ssize_t n = ::recv(fd, buf, sizeof(buf), 0);
      if (n <= 0) return false;  // closed (or reset)
      out.bytes.append(buf, static_cast<size_t>(n));
      timeout_ms = 0;
    }
    return true;
  };
  bool open = true;
  for (size_t i = 0; i < chunks.size() && open; ++i) {
    if (i > 0 && gap.count() > 0) std::this_thread::sleep_for(gap);
    size_t sent = 0;
    while (sent < chunks[i].size()) {
      const ssize_t n = ::send(fd, chunks[i].data() + sent,
                               chunks[i].size() - sent, MSG_NOSIGNAL);
      if (n <= 0) {
        open = false;  // the server stopped reading and closed
        break;
      }
      sent += static_cast<size_t>(n);
    }
    open = open && drain(0);
  }
  const auto deadline = std::chrono::steady_clock::now() + read_for;
  while (std::chrono::steady_clock::now() < deadline) {
    if (stop_after_first && OneResponse(out.bytes)) break;
    if (!drain(50)) break;
  }
  ::close(fd);
  out.responses = CountResponses(out.bytes);
  if (out.bytes.rfind("HTTP/1.1 ", 0) == 0 && out.bytes.size() >= 12) {
    out.status = std::atoi(out.bytes.substr(9, 3).c_str());
  }
  return out;
}

int ConnectFrom(const std::string& from, int port) {
  return ConnectLoopback(port, from);
}

bool SendAll(int fd, const std::string& data) {
  return fd >= 0 && ::send(fd, data.data(), data.size(), MSG_NOSIGNAL) ==
                        static_cast<ssize_t>(data.size());
}

std::string ReadSome(int fd) {
  std::string out;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (fd >= 0 && !OneResponse(out) &&
         std::chrono::steady_clock::now() < end) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    char buf[4096];
    const ssize_t n = ::recv(fd, buf, sizeof(buf), 0);
    if (n <= 0) break;
    out.append(buf, static_cast<size_t>(n));
  }
  return out;
}

int FirstStatusOf(const std::string& raw) {
  if (raw.rfind("HTTP/1.1 ", 0) != 0 || raw.size() < 12) return 0;
  return std::atoi(raw.substr(9, 3).c_str());
}

}  // namespace iom::testing
