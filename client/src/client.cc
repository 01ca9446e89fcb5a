#include "iom/client.h"

#include <random>

#include "client/src/codec.h"
#include "client/src/transport.h"

namespace iom::client {

using internal::HttpAnswer;
using internal::HttpCall;

std::string Error::ToString() const {
  std::string out = code.empty() ? "error" : code;
  if (http_status) out += " (" + std::to_string(http_status) + ")";
  out += ": " + message;
  if (!request_id.empty()) out += " [request " + request_id + "]";
  return out;
}

class Client::Impl {
 public:
  explicit Impl(ClientOptions options)
      : options_(options), transport_(std::move(options)) {}

  const ClientOptions& options() const { return options_; }

  template <typename T>
  Result<T> Call(const HttpCall& call,
                 Result<T> (*decode)(const std::string& body)) {
    Result<HttpAnswer> answer = transport_.Send(call);
    if (!answer.ok()) return answer.error();
    Result<T> decoded = decode(answer->body);
    if (!decoded.ok()) {
      Error e = decoded.error();
      e.http_status = answer->status;
      e.request_id = answer->request_id;
      return e;
    }
    return decoded;
  }

  Result<HttpAnswer> Raw(const HttpCall& call) { return transport_.Send(call); }

 private:
  const ClientOptions options_;
  internal::Transport transport_;
};

namespace {

const char kJson[] = "application/json";

HttpCall Get(std::string path) {
  return {"GET", std::move(path), "", "", true, true};
}

HttpCall WithJson(std::string method, std::string path, std::string body,
                  bool idempotent) {
  return {std::move(method), std::move(path),
          std::move(body),   kJson,
          idempotent,        true};
}

std::string InstancePath(int64_t id) {
  return "/v1/instances/" + std::to_string(id);
}

// 128 random bits: unique enough that two robots never collide.
std::string NewIdempotencyKey() {
  thread_local std::mt19937_64 rng{std::random_device{}()};
  static constexpr char kHex[] = "0123456789abcdef";
  std::string key = "iomc-";
  for (int word = 0; word < 2; ++word) {
    uint64_t bits = rng();
    for (int i = 0; i < 16; ++i, bits >>= 4) key += kHex[bits & 15];
  }
  return key;
}

}  // namespace

Client::Client(ClientOptions options)
    : impl_(std::make_unique<Impl>(std::move(options))) {}
Client::Client(std::string base_url, std::string token)
    : Client([&] {
        ClientOptions o;
        o.base_url = std::move(base_url);
        o.token = std::move(token);
        return o;
      }()) {}
Client::~Client() = default;
Client::Client(Client&&) noexcept = default;
Client& Client::operator=(Client&&) noexcept = default;

const ClientOptions& Client::options() const { return impl_->options(); }

Result<RecallResult> Client::Recall(const RecallRequest& request) {
  // A repeated recall only records one more recall: safe to retry.
  return impl_->Call(WithJson("POST", "/v1/recall",
                              internal::EncodeRecallRequest(request), true),
                     internal::DecodeRecallResult);
}

Result<EncounterResult> Client::PostEncounter(const EncounterRequest& request) {
  const std::string key = request.idempotency_key.value_or(NewIdempotencyKey());
  Result<EncounterResult> result = impl_->Call(
      WithJson("POST", "/v1/encounters",
               internal::EncodeEncounterRequest(request, key), true),
      internal::DecodeEncounterResult);
  if (result.ok()) result->idempotency_key = key;
  return result;
}

Result<Encounter> Client::GetEncounter(int64_t encounter_id) {
  return impl_->Call(Get("/v1/encounters/" + std::to_string(encounter_id)),
                     internal::DecodeEncounter);
}

Result<InstancePage> Client::ListInstances(const std::string& task, int limit,
                                           const std::string& cursor) {
  std::string query;
  auto add = [&](const char* name, const std::string& value) {
    query += (query.empty() ? "?" : "&") + std::string(name) + "=" +
             internal::PercentEncode(value);
  };
  if (!task.empty()) add("task", task);
  if (limit != 0) add("limit", std::to_string(limit));
  if (!cursor.empty()) add("cursor", cursor);
  return impl_->Call(Get("/v1/instances" + query),
                     internal::DecodeInstancePage);
}

Result<Instance> Client::GetInstance(int64_t instance_id) {
  return impl_->Call(Get(InstancePath(instance_id)), internal::DecodeInstance);
}

Result<Image> Client::GetInstanceImage(int64_t instance_id) {
  Result<HttpAnswer> answer =
      impl_->Raw(Get(InstancePath(instance_id) + "/image"));
  if (!answer.ok()) return answer.error();
  return Image{answer->content_type, std::move(answer->body)};
}

Result<History> Client::GetHistory(int64_t instance_id,
                                   const std::string& task) {
  std::string path = InstancePath(instance_id) + "/history";
  if (!task.empty()) path += "?task=" + internal::PercentEncode(task);
  return impl_->Call(Get(path), internal::DecodeHistory);
}

Result<StoredProcedure> Client::OverrideProcedure(int64_t instance_id,
                                                  const std::string& task,
                                                  const Procedure& procedure) {
  return impl_->Call(
      WithJson("PUT",
               InstancePath(instance_id) + "/procedures/" +
                   internal::PercentEncode(task),
               internal::EncodeProcedureOverride(procedure), true),
      internal::DecodeStoredProcedure);
}

Result<void> Client::DeleteInstance(int64_t instance_id) {
  Result<HttpAnswer> answer =
      impl_->Raw({"DELETE", InstancePath(instance_id), "", "", true, true});
  if (!answer.ok()) return answer.error();
  return {};
}

Result<TaskList> Client::ListTasks() {
  return impl_->Call(Get("/v1/tasks"), internal::DecodeTaskList);
}

Result<TaskDocument> Client::GetTask(const std::string& name) {
  return impl_->Call(Get("/v1/tasks/" + internal::PercentEncode(name)),
                     internal::DecodeTaskDocument);
}

Result<TaskDocument> Client::PutTask(const std::string& name,
                                     const std::string& task_json) {
  Result<void> checked = internal::CheckJsonObject(task_json, "task_json");
  if (!checked.ok()) return checked.error();
  return impl_->Call(
      WithJson("PUT", "/v1/tasks/" + internal::PercentEncode(name), task_json,
               true),
      internal::DecodeTaskDocument);
}

Result<ProbeStatus> Client::Health() {
  return impl_->Call(Get("/healthz"), internal::DecodeProbeStatus);
}

Result<ProbeStatus> Client::Ready() {
  HttpCall call = Get("/readyz");
  call.retry = false;  // "not ready" (503) is the answer, not a hiccup
  return impl_->Call(call, internal::DecodeProbeStatus);
}

Result<VersionInfo> Client::Version() {
  return impl_->Call(Get("/v1/version"), internal::DecodeVersionInfo);
}

Result<std::string> Client::Metrics() {
  Result<HttpAnswer> answer = impl_->Raw(Get("/metrics"));
  if (!answer.ok()) return answer.error();
  return std::move(answer->body);
}

Result<BackupResult> Client::Backup() {
  // Each backup writes a new file: not repeated once it may have started.
  return impl_->Call(WithJson("POST", "/v1/admin/backup", "{}", false),
                     internal::DecodeBackupResult);
}

}  // namespace iom::client
