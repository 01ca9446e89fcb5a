// Daemon: iomd assembled — store, recognizer, task catalog, optional VLM,
// memory service, job runner, HTTP server — started and stopped in order.
//
// Start() opens everything and binds; Shutdown() stops accepting, lets
// in-flight requests finish, stops the job runner and checkpoints the WAL
// (what SIGTERM triggers).
//
// Thread-safety: Start/Shutdown from the controlling thread only.
#ifndef IOM_SERVER_DAEMON_H_
#define IOM_SERVER_DAEMON_H_

#include <atomic>
#include <memory>

#include "proto/status.h"
#include "server/config.h"

namespace iom::daemon {

class Daemon {
 public:
  static StatusOr<std::unique_ptr<Daemon>> Start(const DaemonConfig& config);
  ~Daemon();
  int port() const;
  void Shutdown();

 private:
  struct Parts;
  Daemon();
  Status Open(const DaemonConfig& config);
  Status OpenAuth(const DaemonConfig& config, const std::string& host);
  Status OpenRecognition(const DaemonConfig& config);
  Status OpenVlm(const DaemonConfig& config);
  Status OpenMemory(const DaemonConfig& config);
  Status StartJobs(const DaemonConfig& config);
  Status OpenHttp(const DaemonConfig& config, const std::string& host,
                  int port);

  std::unique_ptr<Parts> parts_;
  std::atomic<bool> ready_{false};
  bool stopped_ = false;
};

}  // namespace iom::daemon

#endif  // IOM_SERVER_DAEMON_H_
