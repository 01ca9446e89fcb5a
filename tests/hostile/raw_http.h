// Raw HTTP over a fresh loopback connection, for requests no well-behaved
// client library would send (bad framing, header floods, trickled bytes).
#ifndef IOM_TESTS_HOSTILE_RAW_HTTP_H_
#define IOM_TESTS_HOSTILE_RAW_HTTP_H_

#include <chrono>
#include <string>
#include <vector>

namespace iom::testing {

struct RawReply {
  std::string bytes;  // everything read until the server closed or timeout
  int status = 0;     // of the first response; 0 when none came
  int responses = 0;  // "HTTP/1.1 NNN" status lines seen
};

// Sends `chunks` (each after `gap`), then reads until the server closes
// the connection, `read_for` passes, or (stop_after_first) one complete
// response has arrived.
RawReply RawExchange(
    int port, const std::vector<std::string>& chunks,
    std::chrono::milliseconds gap = std::chrono::milliseconds(0),
    std::chrono::milliseconds read_for = std::chrono::seconds(10),
    bool stop_after_first = true);
inline RawReply RawExchange(int port, const std::string& request) {
  return RawExchange(port, std::vector<std::string>{request});
}

// A blocking loopback connection from source address `from` (127.0.0.x,
// to act as another host); -1 on failure.
int ConnectFrom(const std::string& from, int port);
bool SendAll(int fd, const std::string& data);
// What arrives within 10 s, until the first response looks complete (its
// JSON body closed) or the peer closes.
std::string ReadSome(int fd);
// The status code of the first response in `raw`, or 0.
int FirstStatusOf(const std::string& raw);

}  // namespace iom::testing

#endif  // IOM_TESTS_HOSTILE_RAW_HTTP_H_
