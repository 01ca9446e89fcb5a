#include "server/api/routes.h"

#include <filesystem>

#include "proto/json_util.h"
#include "server/api/inspect_routes.h"
#include "server/api/mcp_routes.h"
#include "server/api/metrics_bridge.h"
#include "server/replies/reply_json.h"
#include "server/replies/view_json.h"

namespace iom::api {
namespace {

using json = nlohmann::json;
using http::HttpRequest;
using http::HttpResponse;
using http::RouteOptions;
using http::Scope;

HttpResponse Fail(const Status& status, const HttpRequest& req) {
  return HttpResponse::Error(status, req.request_id);
}

// A memory query's answer rendered by its server/replies function.
template <typename T, typename Render>
HttpResponse Answer(const StatusOr<T>& result, Render render,
                    const HttpRequest& req) {
  if (!result.ok()) return Fail(result.status(), req);
  return HttpResponse::Json(200, render(*result));
}

json TaskBody(const std::shared_ptr<const Task>& task) {
  return replies::TaskJson(*task);
}

// PUT /v1/tasks/{name}: the body parsed by proto's task parser; a body
// without a name takes the path's, one naming another task is refused.
StatusOr<Task> ParseTaskBody(const std::string& name, json body) {
  if (body.is_object() && body.contains("name") && body["name"] != name) {
    if (!body["name"].is_string()) {
      return InvalidArgument("name: expected a string");
    }
    return Unprocessable("name: body names '" +
                         body["name"].get<std::string>() +
                         "' but the path names '" + name + "'");
  }
  if (body.is_object() && !body.contains("name")) body["name"] = name;
  return Task::FromJson(body);
}

StatusOr<int64_t> PathId(const HttpRequest& req) {
  const std::string& text = req.path_params.at("id");
  char* end = nullptr;
  errno = 0;
  const long long id = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || errno == ERANGE || id <= 0) {
    return InvalidArgument("id: '" + text.substr(0, 32) +
                           "' is not a numeric id");
  }
  return static_cast<int64_t>(id);
}

// JSON bodies must say so (or say nothing, for curl -d users).
StatusOr<json> JsonBody(const HttpRequest& req) {
  if (std::optional<std::string> type = req.header("Content-Type")) {
    if (type->find("application/json") == std::string::npos &&
        type->find("+json") == std::string::npos) {
      return Status(StatusCode::kUnsupportedMedia,
                    "Content-Type: expected application/json, got '" +
                        type->substr(0, 64) + "'");
    }
  }
  if (req.body.empty()) return InvalidArgument("body: empty");
  return ParseJsonBounded(req.body, 32);
}

// multipart/form-data recall for curl users: a file part "image", more
// frames as repeated file parts "images", a "region" form field holding the
// region's JSON, and the other fields as form fields. The parts' bytes go
// to the request as they are (proto's ParseRecallForm checks them).
StatusOr<RecallForm> MultipartRecallForm(const HttpRequest& req) {
  RecallForm form;
  for (const http::MultipartPart& part : req.parts) {
    if (part.name == "image") {
      form.image = part.data;
    } else if (part.name == "images" || part.name == "images[]") {
      form.images.push_back(part.data);
    } else if (part.name == "region") {
      StatusOr<json> region = ParseJsonBounded(part.data, 8);
      if (!region.ok()) return region.status().WithContext("region");
      form.fields["region"] = std::move(region).value();
    } else if (part.name == "task" || part.name == "robot_id" ||
               part.name == "object_key" || part.name == "qr") {
      form.fields[part.name] = part.data;
    } else {
      return InvalidArgument("form field '" + part.name.substr(0, 64) +
                             "': unknown");
    }
  }
  return form;
}

StatusOr<RecallRequest> RecallBody(const HttpRequest& req,
                                   const RequestLimits& limits) {
  if (!req.parts.empty()) {
    IOM_ASSIGN_OR_RETURN(RecallForm form, MultipartRecallForm(req));
    return ParseRecallForm(form, limits);
  }
  IOM_ASSIGN_OR_RETURN(json body, JsonBody(req));
  return ParseRecallRequest(body, limits);
}

StatusOr<EncounterRequest> EncounterBody(const HttpRequest& req,
                                         const RequestLimits& limits) {
  IOM_ASSIGN_OR_RETURN(json body, JsonBody(req));
  IOM_ASSIGN_OR_RETURN(EncounterRequest parsed,
                       ParseEncounterRequest(body, limits));
  if (std::optional<std::string> key = req.header("Idempotency-Key")) {
    IOM_RETURN_IF_ERROR(ApplyIdempotencyHeader(*key, limits, parsed));
  }
  return parsed;
}

int QueryLimit(const HttpRequest& req, Status* error) {
  std::optional<std::string> text = req.query_param("limit");
  if (!text) return 100;
  char* end = nullptr;
  const long value = std::strtol(text->c_str(), &end, 10);
  if (text->empty() || *end != '\0' || value < 1 || value > 1000) {
    *error = InvalidArgument("limit: expected 1..1000");
  }
  return static_cast<int>(value);
}

void RecallRoutes(http::HttpServer& server, const ApiContext& ctx) {
  memory::MemoryService* memory = ctx.memory;
  const RequestLimits limits = ctx.request_limits;
  server.Route("POST", "/v1/recall",
               {.scope = Scope::kWrite,
                .max_body_bytes = ctx.max_image_body_bytes,
                .accept_multipart = true},
               [memory, limits](const HttpRequest& req) {
                 StatusOr<RecallRequest> parsed = RecallBody(req, limits);
                 if (!parsed.ok()) return Fail(parsed.status(), req);
                 StatusOr<memory::RecallReply> reply = memory->Recall(*parsed);
                 if (!reply.ok()) return Fail(reply.status(), req);
                 return HttpResponse::Json(200,
                                           replies::RecallReplyJson(*reply));
               });
  server.Route(
      "POST", "/v1/encounters",
      {.scope = Scope::kWrite, .max_body_bytes = ctx.max_image_body_bytes},
      [memory, limits](const HttpRequest& req) {
        StatusOr<EncounterRequest> parsed = EncounterBody(req, limits);
        if (!parsed.ok()) return Fail(parsed.status(), req);
        auto reply = memory->PostEncounter(*parsed);
        if (!reply.ok()) return Fail(reply.status(), req);
        HttpResponse res = HttpResponse::Json(
            reply->created() ? 201 : 200, replies::EncounterReplyJson(*reply));
        res.headers.emplace_back(
            "Location",
            "/v1/encounters/" + std::to_string(reply->encounter_id));
        return res;
      });
  server.Route("GET", "/v1/encounters/{id}", {.heavy = false},
               [memory](const HttpRequest& req) {
                 StatusOr<int64_t> id = PathId(req);
                 if (!id.ok()) return Fail(id.status(), req);
                 return Answer(memory->GetEncounter(*id),
                               replies::EncounterViewJson, req);
               });
}

void InstanceRoutes(http::HttpServer& server, const ApiContext& ctx) {
  memory::MemoryService* memory = ctx.memory;
  server.Route("GET", "/v1/instances", {.heavy = false},
               [memory](const HttpRequest& req) {
                 Status error;
                 const int limit = QueryLimit(req, &error);
                 if (!error.ok()) return Fail(error, req);
                 return Answer(
                     memory->SearchInstances(req.query_param("task"),
                                             req.query_param("label"), limit,
                                             req.query_param("cursor")),
                     replies::InstanceListJson, req);
               });
  server.Route("GET", "/v1/instances/{id}", {.heavy = false},
               [memory](const HttpRequest& req) {
                 StatusOr<int64_t> id = PathId(req);
                 if (!id.ok()) return Fail(id.status(), req);
                 return Answer(memory->GetInstance(*id),
                               replies::InstanceViewJson, req);
               });
  server.Route("GET", "/v1/instances/{id}/image", {.heavy = false},
               [memory](const HttpRequest& req) {
                 StatusOr<int64_t> id = PathId(req);
                 if (!id.ok()) return Fail(id.status(), req);
                 StatusOr<std::string> jpeg = memory->GetInstanceImage(*id);
                 if (!jpeg.ok()) return Fail(jpeg.status(), req);
                 HttpResponse res;
                 res.content_type = "image/jpeg";
                 res.body = std::move(jpeg).value();
                 return res;
               });
  server.Route("GET", "/v1/instances/{id}/history", {.heavy = false},
               [memory](const HttpRequest& req) {
                 StatusOr<int64_t> id = PathId(req);
                 if (!id.ok()) return Fail(id.status(), req);
                 return Answer(memory->GetHistory(*id, req.query_param("task")),
                               replies::HistoryPageJson, req);
               });
  server.Route("PUT", "/v1/instances/{id}/procedures/{task}",
               {.scope = Scope::kWrite, .max_body_bytes = 64 << 10},
               [memory](const HttpRequest& req) {
                 StatusOr<int64_t> id = PathId(req);
                 if (!id.ok()) return Fail(id.status(), req);
                 StatusOr<json> body = JsonBody(req);
                 if (!body.ok()) return Fail(body.status(), req);
                 StatusOr<Procedure> procedure =
                     ParseProcedureOverride(*body, {});
                 if (!procedure.ok()) return Fail(procedure.status(), req);
                 return Answer(memory->OverrideProcedure(
                                   *id, req.path_params.at("task"), *procedure),
                               replies::ProcedureJson, req);
               });
  server.Route("DELETE", "/v1/instances/{id}", {.scope = Scope::kAdmin},
               [memory](const HttpRequest& req) {
                 StatusOr<int64_t> id = PathId(req);
                 if (!id.ok()) return Fail(id.status(), req);
                 Status deleted = memory->DeleteInstance(*id);
                 if (!deleted.ok()) return Fail(deleted, req);
                 HttpResponse res;
                 res.status = 204;
                 res.content_type.clear();
                 return res;
               });
}

void TaskRoutes(http::HttpServer& server, const ApiContext& ctx) {
  memory::MemoryService* memory = ctx.memory;
  server.Route("GET", "/v1/tasks", {.heavy = false},
               [memory](const HttpRequest&) {
                 return HttpResponse::Json(
                     200, replies::TaskListJson(memory->ListTasks()));
               });
  server.Route("GET", "/v1/tasks/{name}", {.heavy = false},
               [memory](const HttpRequest& req) {
                 return Answer(memory->GetTask(req.path_params.at("name")),
                               TaskBody, req);
               });
  server.Route("PUT", "/v1/tasks/{name}",
               {.scope = Scope::kAdmin, .max_body_bytes = 1 << 20},
               [memory](const HttpRequest& req) {
                 StatusOr<json> body = JsonBody(req);
                 if (!body.ok()) return Fail(body.status(), req);
                 const std::string& name = req.path_params.at("name");
                 StatusOr<Task> task = ParseTaskBody(name, std::move(*body));
                 if (!task.ok()) return Fail(task.status(), req);
                 return Answer(memory->PutTask(name, std::move(*task)),
                               TaskBody, req);
               });
}

void AdminRoutes(http::HttpServer& server, const ApiContext& ctx) {
  store::Store* store = ctx.store;
  const Clock* clock = ctx.clock;
  const std::string dir = ctx.backup_dir;
  server.Route("POST", "/v1/admin/backup",
               {.scope = Scope::kAdmin, .max_body_bytes = 4096},
               [store, clock, dir](const HttpRequest& req) {
                 std::error_code ec;
                 std::filesystem::create_directories(dir, ec);
                 const std::string path =
                     dir + "/iom-" + std::to_string(clock->NowMs()) + ".db";
                 Status backed_up = store->Backup(path);
                 if (!backed_up.ok()) return Fail(backed_up, req);
                 return HttpResponse::Json(
                     201, {{"path", path},
                           {"bytes", std::filesystem::file_size(path, ec)}});
               });
}

void ProbeRoutes(http::HttpServer& server, const ApiContext& ctx) {
  server.Route("GET", "/healthz", {.public_probe = true, .heavy = false},
               [](const HttpRequest&) {
                 return HttpResponse::Json(200, {{"status", "ok"}});
               });
  auto ready = ctx.ready;
  auto reason = ctx.not_ready_reason;
  server.Route(
      "GET", "/readyz", {.public_probe = true, .heavy = false},
      [ready, reason](const HttpRequest& req) {
        if (ready && ready()) {
          return HttpResponse::Json(200, {{"status", "ready"}});
        }
        const std::string why = reason ? reason() : "";
        return Fail(
            Unavailable(why.empty() ? "not ready" : "not ready: " + why), req);
      });
  const json version = ctx.version;
  server.Route("GET", "/v1/version", {.heavy = false},
               [version](const HttpRequest&) {
                 return HttpResponse::Json(200, version);
               });
  metrics::Registry* registry = ctx.registry;
  memory::MemoryService* memory = ctx.memory;
  auto bridge = std::make_shared<MetricsBridge>(registry, ctx.store, memory);
  server.Route("GET", "/metrics", {.heavy = false},
               [bridge, registry](const HttpRequest&) {
                 bridge->Sync();
                 HttpResponse res;
                 res.content_type = "text/plain; version=0.0.4";
                 res.body = registry->Render();
                 return res;
               });
}

// The Model Context Protocol endpoint (server/mcp, docs/api.md#mcp).
void McpRoutes(http::HttpServer& server, const ApiContext& ctx) {
  server.Route("POST", "/mcp", McpRouteOptions(ctx), McpHandler(ctx));
}

}  // namespace

void RegisterRoutes(http::HttpServer& server, const ApiContext& ctx) {
  RecallRoutes(server, ctx);
  InstanceRoutes(server, ctx);
  TaskRoutes(server, ctx);
  AdminRoutes(server, ctx);
  ProbeRoutes(server, ctx);
  McpRoutes(server, ctx);
  RegisterInspectRoutes(server, ctx);  // the operator's view and /ui/
}

}  // namespace iom::api
