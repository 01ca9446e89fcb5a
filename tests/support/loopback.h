// Loopback sockets for tests and benchmarks that need more than an HTTP
// client: raw connections (bad framing, trickled bytes, many source
// addresses) and ports nothing listens on.
//
// Thread-safety: free functions are reentrant; a RefusingPort is owned by
// one thread.
#ifndef IOM_TESTS_SUPPORT_LOOPBACK_H_
#define IOM_TESTS_SUPPORT_LOOPBACK_H_

#include <string>

namespace iom::testing {

// A TCP connection to 127.0.0.1:`port`, its descriptor (the caller closes
// it), or -1. `from` binds the source address first (127.0.0.x, to act as
// another host; empty: the kernel's choice). `nonblocking` returns at once
// with the connect in progress.
int ConnectLoopback(int port, const std::string& from = "",
                    bool nonblocking = false);

// A loopback port nothing listens on while the object lives (connections
// are refused): the socket stays bound without listening, so no other test
// running in parallel can take the port.
class RefusingPort {
 public:
  RefusingPort();
  ~RefusingPort();
  RefusingPort(const RefusingPort&) = delete;
  RefusingPort& operator=(const RefusingPort&) = delete;
  int port() const { return port_; }  // 0 if no port could be bound
  std::string url() const {
    return "http://127.0.0.1:" + std::to_string(port_);
  }

 private:
  int fd_ = -1;
  int port_ = 0;
};

// A loopback port that was free a moment ago (bound, then released); -1 if
// none. Another process may take it: prefer RefusingPort when the port must
// stay closed.
int UnusedLoopbackPort();

}  // namespace iom::testing

#endif  // IOM_TESTS_SUPPORT_LOOPBACK_H_
