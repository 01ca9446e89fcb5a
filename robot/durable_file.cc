#include "robot/durable_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace iom::robot {
namespace {

Status Errno(const std::string& what, const std::string& path) {
  return Status(StatusCode::kStorageFull,
                what + " " + path + ": " + std::strerror(errno));
}

std::string ParentOf(const std::string& path) {
  std::string parent = std::filesystem::path(path).parent_path().string();
  return parent.empty() ? "." : parent;
}

// A rename or unlink is durable only once the directory entry is flushed.
Status SyncDirectory(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return Errno("open directory", dir);
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) return Errno("fsync directory", dir);
  return Status::Ok();
}

Status WriteAll(int fd, const std::string& bytes, const std::string& path) {
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return Errno("write", path);
    done += static_cast<size_t>(n);
  }
  return Status::Ok();
}

}  // namespace

Status EnsureDirectory(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    return Status(StatusCode::kStorageFull,
                  "create directory " + dir + ": " + ec.message());
  }
  return Status::Ok();
}

Status WriteFileDurably(const std::string& path, const std::string& bytes) {
  static std::atomic<uint64_t> counter{0};
  const std::string dir = ParentOf(path);
  const std::string tmp = dir + "/.tmp-" + std::to_string(::getpid()) + "-" +
                          std::to_string(counter.fetch_add(1)) + "-" +
                          std::filesystem::path(path).filename().string();
  const int fd =
      ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (fd < 0) return Errno("create", tmp);
  Status written = WriteAll(fd, bytes, tmp);
  if (written.ok() && ::fsync(fd) != 0) written = Errno("fsync", tmp);
  if (::close(fd) != 0 && written.ok()) written = Errno("close", tmp);
  if (written.ok() && ::rename(tmp.c_str(), path.c_str()) != 0) {
    written = Errno("rename to", path);
  }
  if (!written.ok()) {
    ::unlink(tmp.c_str());
    return written;
  }
  return SyncDirectory(dir);
}

Status RemoveFileDurably(const std::string& path) {
  if (::unlink(path.c_str()) != 0) {
    if (errno == ENOENT) return Status::Ok();
    return Errno("remove", path);
  }
  return SyncDirectory(ParentOf(path));
}

Status RenameDurably(const std::string& from, const std::string& to) {
  if (::rename(from.c_str(), to.c_str()) != 0) {
    if (errno == ENOENT) return NotFound("rename: " + from + " is gone");
    return Errno("rename " + from + " to", to);
  }
  IOM_RETURN_IF_ERROR(SyncDirectory(ParentOf(to)));
  if (ParentOf(to) != ParentOf(from)) {
    IOM_RETURN_IF_ERROR(SyncDirectory(ParentOf(from)));
  }
  return Status::Ok();
}

StatusOr<std::string> ReadWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (!std::filesystem::exists(path))
      return NotFound(path + ": no such file");
    return Unavailable("cannot read " + path + ": " + std::strerror(errno));
  }
  std::ostringstream out;
  out << in.rdbuf();
  if (in.bad()) return Unavailable("read error on " + path);
  return out.str();
}

}  // namespace iom::robot
