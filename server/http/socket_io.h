// Socket I/O for the HTTP server, independent of the HTTP library.
//
// ConnIo is one accepted connection: a read buffer kept for the whole
// connection (so pipelined requests are not lost between requests), with
// the limits the library lacks: the request head (request line and headers)
// must arrive within a deadline and within a byte and line budget, the body
// within its own deadline, and every single read or write within its
// timeout. A violated limit makes Read() fail and is reported by failure().
//
// LingerCloser closes connections the server refuses while the client may
// still be sending (a 413 before the body, a canned 503): close() on a
// socket with unread input makes the kernel send RST, and the client may
// then lose the response before reading it. So the write side is shut down
// at once (the client sees the response, then EOF) and a background thread
// discards input until the client closes or `linger` passes.
//
// Thread-safety: a ConnIo is used by one thread at a time. LingerCloser is
// safe to call from any thread.
#ifndef IOM_SERVER_HTTP_SOCKET_IO_H_
#define IOM_SERVER_HTTP_SOCKET_IO_H_

#include <sys/types.h>

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace iom::http {

using SteadyTime = std::chrono::steady_clock::time_point;

class ConnIo {
 public:
  enum class Failure { kNone, kTimeout, kTooLarge, kClosed, kError };

  // Does not own `fd`.
  ConnIo(int fd, std::chrono::milliseconds read_timeout,
         std::chrono::milliseconds write_timeout);
  ConnIo(const ConnIo&) = delete;
  ConnIo& operator=(const ConnIo&) = delete;

  // Waits for the first byte of the next request (buffered or arriving) up
  // to `timeout`. Returns false on timeout, EOF, error, when `stop_fd`
  // becomes readable, or when `give_up` (checked every `slice`) says so.
  bool WaitForRequest(std::chrono::milliseconds timeout, int stop_fd,
                      std::chrono::milliseconds slice,
                      const std::function<bool()>& give_up);

  // The request head must be read by `deadline`, in at most max_bytes bytes
  // and max_lines lines (request line, headers and the blank line).
  void BeginHead(SteadyTime deadline, size_t max_bytes, size_t max_lines);
  // The body must be read by `deadline`.
  void BeginBody(SteadyTime deadline);
  // The response must be written by `deadline` (a client that reads a byte
  // now and then must not hold a worker forever). Cleared by BeginHead().
  void BeginResponse(SteadyTime deadline) { write_deadline_ = deadline; }

  // >0: bytes read; 0: the peer closed; -1: failure() says why.
  ssize_t Read(char* buf, size_t n);
  // Appends exactly n body bytes to *out, growing it as data arrives (not
  // up front: a declared length costs memory only once it is sent).
  bool ReadBody(size_t n, std::string* out);
  // Writes all n bytes, or returns -1.
  ssize_t Write(const char* buf, size_t n);
  // True when the next Read() would not block (buffered data).
  bool HasBuffered() const { return buf_pos_ < buf_end_; }
  // Bytes the event loop read before this ConnIo existed (a whole head and
  // whatever followed it); read before anything from the socket. Call
  // before the first Read().
  void Preload(const std::string& bytes);
  // The bytes read from the socket and not consumed (a pipelined request),
  // for the event loop to keep while the connection waits.
  std::string TakeBuffered();

  Failure failure() const { return failure_; }
  // Bytes consumed by Read()/ReadBody() and written, since construction.
  uint64_t bytes_read() const { return bytes_read_; }
  uint64_t bytes_written() const { return bytes_written_; }
  int fd() const { return fd_; }
  const std::string& peer_ip() const { return peer_ip_; }
  int peer_port() const { return peer_port_; }
  const std::string& local_ip() const { return local_ip_; }
  int local_port() const { return local_port_; }

 private:
  bool Fill();  // reads more into the buffer; false on EOF/failure
  // min(per_op, time left until `deadline`), never negative.
  static int PollTimeoutMs(std::chrono::milliseconds per_op,
                           SteadyTime deadline);

  const int fd_;
  const std::chrono::milliseconds read_timeout_, write_timeout_;
  std::vector<char> buf_;
  size_t buf_pos_ = 0, buf_end_ = 0;
  bool in_head_ = false;
  SteadyTime deadline_;
  SteadyTime write_deadline_;
  size_t head_bytes_left_ = 0, head_lines_left_ = 0;
  Failure failure_ = Failure::kNone;
  bool eof_ = false;
  uint64_t bytes_read_ = 0, bytes_written_ = 0;
  std::string peer_ip_, local_ip_;
  int peer_port_ = -1, local_port_ = -1;
};

class LingerCloser {
 public:
  // Keeps at most max_sockets lingering; beyond that, sockets are closed at
  // once (their clients may then see a reset).
  LingerCloser(std::chrono::milliseconds linger, size_t max_sockets);
  ~LingerCloser();  // closes whatever still lingers
  LingerCloser(const LingerCloser&) = delete;
  LingerCloser& operator=(const LingerCloser&) = delete;

  // Takes ownership of `fd`: shuts its write side down now, closes it later.
  void Close(int fd);
  size_t lingering() const;

 private:
  struct Entry {
    int fd;
    SteadyTime deadline;
    size_t discarded;
  };
  void Run();
  // Drains one socket; false when it is done (EOF, error, too much input).
  static bool Drain(Entry& e);

  const std::chrono::milliseconds linger_;
  const size_t max_sockets_;
  int wake_fd_;
  mutable std::mutex mu_;
  std::vector<Entry> entries_;
  bool stopping_ = false;
  std::thread thread_;
};

// Writes `data` without blocking (what fits in the socket buffer), for the
// canned response to connections over the limit. Returns bytes written.
size_t WriteNonBlocking(int fd, const std::string& data);

}  // namespace iom::http

#endif  // IOM_SERVER_HTTP_SOCKET_IO_H_
