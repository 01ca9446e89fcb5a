// iom::client::Client: a typed C++ client for iomd's REST API v1
// (docs/api.md). One method per route; every method returns a Result<T>
// (iom/status.h) and never throws.
//
//   iom::client::Client client("http://127.0.0.1:8080", token);
//   iom::client::RecallRequest req;
//   req.task = "microwave";
//   req.image = jpeg_bytes;
//   auto recall = client.Recall(req);
//   if (!recall.ok()) { log(recall.error().ToString()); return; }
//   Run(recall->procedure);
//
// Connections: HTTP/1.1 keep-alive with TCP_NODELAY (without it every
// request waits ~40 ms for a delayed ACK). Each call borrows a connection
// from a small pool and returns it afterwards, so a Client opens as many
// connections as calls run at once and keeps up to max_idle_connections.
//
// Retries (up to max_retries, exponential backoff with jitter, or the
// daemon's Retry-After when it gives one, capped at max_retry_after):
//  - on 429 and 503 answers, for every call: the daemon answers these only
//    for work it did not do;
//  - on a failed connect (nothing was sent), for every call;
//  - on a connection lost or timed out after the request may have reached
//    the daemon, only for calls that are safe to repeat: GET, PUT, DELETE,
//    Recall (a repeat only adds a recall record) and PostEncounter (always
//    sent with an idempotency key: the given one or one the client
//    generates, the same for every retry of that call). Backup is not
//    retried then.
// A DELETE whose first attempt reached the daemon but whose answer was lost
// reports the retry's 404. Ready() is never retried.
//
// Thread-safety: a Client may be shared by any number of threads; calls run
// concurrently, each on its own connection. The options are fixed at
// construction. Destroying a Client while calls run is undefined.
#ifndef IOM_CLIENT_CLIENT_H_
#define IOM_CLIENT_CLIENT_H_

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "iom/status.h"
#include "iom/types.h"

namespace iom::client {

struct ClientOptions {
  // scheme://host[:port][/prefix]; http or https. A path prefix (behind a
  // reverse proxy) is prepended to every route.
  std::string base_url = "http://127.0.0.1:8080";
  // Sent as "Authorization: Bearer <token>"; empty sends none.
  std::string token;
  std::chrono::milliseconds connect_timeout{3000};
  std::chrono::milliseconds read_timeout{30000};
  std::chrono::milliseconds write_timeout{30000};
  int max_retries = 3;  // attempts after the first; 0 disables retries
  std::chrono::milliseconds initial_backoff{100};
  std::chrono::milliseconds max_backoff{5000};
  std::chrono::milliseconds max_retry_after{30000};
  std::string user_agent = "iom-client/0.1.0";
  size_t max_idle_connections = 8;
};

class Client {
 public:
  explicit Client(ClientOptions options = {});
  // The default options with this base_url and token.
  explicit Client(std::string base_url, std::string token = "");
  ~Client();
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;
  // A moved-from Client may only be destroyed or assigned to.
  Client(Client&&) noexcept;
  Client& operator=(Client&&) noexcept;

  const ClientOptions& options() const;

  // POST /v1/recall (JSON body, image base64-encoded).
  Result<RecallResult> Recall(const RecallRequest& request);
  // POST /v1/encounters. 201 for a new encounter, 200 (replayed) for a
  // repeated idempotency key.
  Result<EncounterResult> PostEncounter(const EncounterRequest& request);
  // GET /v1/encounters/{id}.
  Result<Encounter> GetEncounter(int64_t encounter_id);

  // GET /v1/instances. Empty `task` lists every instance, else those with a
  // procedure for it; limit 0 is the daemon's default (100), else 1..1000;
  // `cursor` is a previous page's next_cursor.
  Result<InstancePage> ListInstances(const std::string& task = "",
                                     int limit = 0,
                                     const std::string& cursor = "");
  // GET /v1/instances/{id}.
  Result<Instance> GetInstance(int64_t instance_id);
  // GET /v1/instances/{id}/image: the first key view.
  Result<Image> GetInstanceImage(int64_t instance_id);
  // GET /v1/instances/{id}/history[?task=].
  Result<History> GetHistory(int64_t instance_id, const std::string& task = "");
  // PUT /v1/instances/{id}/procedures/{task}: a manual override, validated
  // against the task (422 for an op the task lacks).
  Result<StoredProcedure> OverrideProcedure(int64_t instance_id,
                                            const std::string& task,
                                            const Procedure& procedure);
  // DELETE /v1/instances/{id} (admin scope).
  Result<void> DeleteInstance(int64_t instance_id);

  // GET /v1/tasks.
  Result<TaskList> ListTasks();
  // GET /v1/tasks/{name}.
  Result<TaskDocument> GetTask(const std::string& name);
  // PUT /v1/tasks/{name} (admin scope). `task_json` is the task model's
  // JSON text (docs/tasks.md); its "name", if any, must equal `name`.
  Result<TaskDocument> PutTask(const std::string& name,
                               const std::string& task_json);

  // GET /healthz: the process answers.
  Result<ProbeStatus> Health();
  // GET /readyz: the store is open and serving (503 "unavailable" if not).
  // Never retried: it reports the daemon's state at the time of the call.
  Result<ProbeStatus> Ready();
  // GET /v1/version.
  Result<VersionInfo> Version();
  // GET /metrics: Prometheus text exposition.
  Result<std::string> Metrics();
  // POST /v1/admin/backup (admin scope): the path is on the daemon's host.
  Result<BackupResult> Backup();

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace iom::client

#endif  // IOM_CLIENT_CLIENT_H_
