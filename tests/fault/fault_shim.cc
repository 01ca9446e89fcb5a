// libiom_fault_shim.so: an LD_PRELOAD library that makes writes and syncs
// of files under one directory fail, the way a full disk or a failing
// device does, while a control file exists. No root and no special
// filesystem needed, and it can be switched on and off while the daemon
// runs ("space returns").
//
// Environment (read once, at the first intercepted call):
//   IOM_FAULT_PATH     only files whose path starts with this are affected
//                      (the data dir: logs, sockets and pipes never fail)
//   IOM_FAULT_CONTROL  the control file; faults are on while it exists
// Control file contents, whitespace-separated words, all optional:
//   ENOSPC | EIO | EDQUOT   the errno to fail with (default ENOSPC)
//   write | sync            fail only writes (write, pwrite, writev, ...) or
//                           only syncs (fsync, fdatasync); default both
//   after=N                 let N matching calls through first, counted
//                           from when the control file (re)appeared
//   short                   the first failing write writes half its bytes
//                           and reports that, as a filling disk does
// A count of the calls failed so far is written to <control>.count when the
// control file is removed or rewritten (for the test's report).
#include <dlfcn.h>
#include <fcntl.h>
#include <stdio.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/uio.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <string>

namespace {

enum class Kind { kWrite, kSync };

struct Config {
  std::string prefix;
  std::string control;
};

const Config& GetConfig() {
  static const Config config = [] {
    Config c;
    if (const char* p = std::getenv("IOM_FAULT_PATH")) c.prefix = p;
    if (const char* f = std::getenv("IOM_FAULT_CONTROL")) c.control = f;
    return c;
  }();
  return config;
}

// The parsed control file, re-read when it changes (inode or mtime).
struct State {
  std::mutex mu;
  bool present = false;
  ino_t ino = 0;
  timespec mtime{};
  int err = ENOSPC;
  bool writes = true, syncs = true, partial = false;
  long after = 0;
  long seen = 0;      // matching calls since the file appeared
  long injected = 0;  // calls failed since then
  bool short_done = false;
};

State& GetState() {
  static State* state = new State();  // never destroyed: used until exit
  return *state;
}

template <typename Fn>
Fn Next(const char* name) {
  return reinterpret_cast<Fn>(dlsym(RTLD_NEXT, name));
}

using WriteFn = ssize_t (*)(int, const void*, size_t);
using PwriteFn = ssize_t (*)(int, const void*, size_t, off_t);
using WritevFn = ssize_t (*)(int, const iovec*, int);
using PwritevFn = ssize_t (*)(int, const iovec*, int, off_t);
using SyncFn = int (*)(int);
using ReadFn = ssize_t (*)(int, void*, size_t);

void WriteCount(const std::string& control, long injected) {
  const std::string path = control + ".count";
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) return;
  const std::string text = std::to_string(injected) + "\n";
  static const WriteFn real_write = Next<WriteFn>("write");
  (void)real_write(fd, text.data(), text.size());
  ::close(fd);
}

void Reload(State& s, const std::string& control) {
  struct stat st {};
  const bool present = ::stat(control.c_str(), &st) == 0;
  if (present && s.present && st.st_ino == s.ino &&
      st.st_mtim.tv_sec == s.mtime.tv_sec &&
      st.st_mtim.tv_nsec == s.mtime.tv_nsec) {
    return;
  }
  if (s.present) WriteCount(control, s.injected);
  s.present = present;
  s.seen = 0;
  s.injected = 0;
  s.short_done = false;
  if (!present) return;
  s.ino = st.st_ino;
  s.mtime = st.st_mtim;
  s.err = ENOSPC;
  s.writes = s.syncs = true;
  s.partial = false;
  s.after = 0;
  char buf[256] = {};
  const int fd = ::open(control.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd >= 0) {
    static const ReadFn real_read = Next<ReadFn>("read");
    (void)real_read(fd, buf, sizeof(buf) - 1);
    ::close(fd);
  }
  bool only_write = false, only_sync = false;
  char* save = nullptr;
  for (char* w = strtok_r(buf, " \t\r\n", &save); w != nullptr;
       w = strtok_r(nullptr, " \t\r\n", &save)) {
    if (std::strcmp(w, "EIO") == 0) s.err = EIO;
    if (std::strcmp(w, "EDQUOT") == 0) s.err = EDQUOT;
    if (std::strcmp(w, "ENOSPC") == 0) s.err = ENOSPC;
    if (std::strcmp(w, "write") == 0) only_write = true;
    if (std::strcmp(w, "sync") == 0) only_sync = true;
    if (std::strcmp(w, "short") == 0) s.partial = true;
    if (std::strncmp(w, "after=", 6) == 0) s.after = std::atol(w + 6);
  }
  if (only_write != only_sync) {
    s.writes = only_write;
    s.syncs = only_sync;
  }
}

bool UnderPrefix(int fd, const std::string& prefix) {
  char link[64];
  std::snprintf(link, sizeof(link), "/proc/self/fd/%d", fd);
  char path[4096];
  const ssize_t n = ::readlink(link, path, sizeof(path) - 1);
  if (n <= 0) return false;
  return static_cast<size_t>(n) >= prefix.size() &&
         std::memcmp(path, prefix.data(), prefix.size()) == 0;
}

// 0: pass the call through; otherwise the errno to fail with. For a write
// that should be cut short, *half is set instead.
int Decide(int fd, Kind kind, bool* half) {
  *half = false;
  const Config& c = GetConfig();
  if (c.control.empty() || c.prefix.empty()) return 0;
  // Cheap test first: most calls happen with no control file at all.
  if (::access(c.control.c_str(), F_OK) != 0) {
    State& s = GetState();
    std::lock_guard<std::mutex> lock(s.mu);
    if (s.present) Reload(s, c.control);
    return 0;
  }
  if (!UnderPrefix(fd, c.prefix)) return 0;
  State& s = GetState();
  std::lock_guard<std::mutex> lock(s.mu);
  Reload(s, c.control);
  if (!s.present) return 0;
  if ((kind == Kind::kWrite && !s.writes) ||
      (kind == Kind::kSync && !s.syncs)) {
    return 0;
  }
  if (s.seen++ < s.after) return 0;
  if (kind == Kind::kWrite && s.partial && !s.short_done) {
    s.short_done = true;
    *half = true;
    return 0;
  }
  ++s.injected;
  return s.err;
}

}  // namespace

extern "C" {

ssize_t write(int fd, const void* buf, size_t n) {
  static const WriteFn real = Next<WriteFn>("write");
  bool half = false;
  if (const int err = Decide(fd, Kind::kWrite, &half)) {
    errno = err;
    return -1;
  }
  return real(fd, buf, half && n > 1 ? n / 2 : n);
}

ssize_t pwrite(int fd, const void* buf, size_t n, off_t off) {
  static const PwriteFn real = Next<PwriteFn>("pwrite");
  bool half = false;
  if (const int err = Decide(fd, Kind::kWrite, &half)) {
    errno = err;
    return -1;
  }
  return real(fd, buf, half && n > 1 ? n / 2 : n, off);
}

ssize_t pwrite64(int fd, const void* buf, size_t n, off_t off) {
  static const PwriteFn real = Next<PwriteFn>("pwrite64");
  bool half = false;
  if (const int err = Decide(fd, Kind::kWrite, &half)) {
    errno = err;
    return -1;
  }
  return real(fd, buf, half && n > 1 ? n / 2 : n, off);
}

ssize_t writev(int fd, const iovec* iov, int count) {
  static const WritevFn real = Next<WritevFn>("writev");
  bool half = false;
  if (const int err = Decide(fd, Kind::kWrite, &half)) {
    errno = err;
    return -1;
  }
  return real(fd, iov, count);
}

ssize_t pwritev(int fd, const iovec* iov, int count, off_t off) {
  static const PwritevFn real = Next<PwritevFn>("pwritev");
  bool half = false;
  if (const int err = Decide(fd, Kind::kWrite, &half)) {
    errno = err;
    return -1;
  }
  return real(fd, iov, count, off);
}

int fsync(int fd) {
  static const SyncFn real = Next<SyncFn>("fsync");
  bool half = false;
  if (const int err = Decide(fd, Kind::kSync, &half)) {
    errno = err;
    return -1;
  }
  return real(fd);
}

int fdatasync(int fd) {
  static const SyncFn real = Next<SyncFn>("fdatasync");
  bool half = false;
  if (const int err = Decide(fd, Kind::kSync, &half)) {
    errno = err;
    return -1;
  }
  return real(fd);
}

}  // extern "C"
