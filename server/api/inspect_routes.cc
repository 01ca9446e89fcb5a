#include "server/api/inspect_routes.h"

#include <cerrno>
#include <cstdlib>

#include "proto/json_util.h"
#include "server/replies/view_json.h"
#include "server/ui/ui_assets.h"

namespace iom::api {
namespace {

using json = nlohmann::json;
using http::HttpRequest;
using http::HttpResponse;
using http::Scope;

constexpr size_t kMaxLabelBytes = 256;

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

HttpResponse Jpeg(StatusOr<std::string> jpeg, const HttpRequest& req) {
  if (!jpeg.ok()) return Fail(jpeg.status(), req);
  HttpResponse res;
  res.content_type = "image/jpeg";
  res.body = std::move(jpeg).value();
  // A view's image never changes under its id (a replaced view keeps its id
  // but the operator reloads): let the browser keep it briefly, privately.
  res.headers.emplace_back("Cache-Control", "private, max-age=60");
  return res;
}

StatusOr<int64_t> NumericId(const std::string& what, const std::string& text) {
  char* end = nullptr;
  errno = 0;
  const long long id = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || errno == ERANGE || id <= 0) {
    return InvalidArgument(what + ": '" + text.substr(0, 32) +
                           "' is not a numeric id");
  }
  return static_cast<int64_t>(id);
}

StatusOr<int64_t> PathParamId(const HttpRequest& req, const std::string& name) {
  return NumericId(name, req.path_params.at(name));
}

StatusOr<int> Limit(const HttpRequest& req, int fallback) {
  std::optional<std::string> text = req.query_param("limit");
  if (!text) return fallback;
  char* end = nullptr;
  const long value = std::strtol(text->c_str(), &end, 10);
  if (text->empty() || *end != '\0' || value < 1 || value > 1000) {
    return InvalidArgument("limit: expected 1..1000");
  }
  return static_cast<int>(value);
}

// {"label": "text"} sets, {"label": null} clears; nothing else is editable.
StatusOr<std::optional<std::string>> ParseLabelPatch(const HttpRequest& req) {
  if (std::optional<std::string> type = req.header("Content-Type")) {
    if (type->find("json") == std::string::npos) {
      return Status(StatusCode::kUnsupportedMedia,
                    "Content-Type: expected application/json");
    }
  }
  if (req.body.empty()) return InvalidArgument("body: empty");
  IOM_ASSIGN_OR_RETURN(json body, ParseJsonBounded(req.body, 4));
  if (!body.is_object()) return InvalidArgument("body: expected an object");
  for (const auto& [key, value] : body.items()) {
    if (key != "label") {
      return InvalidArgument("body." + key.substr(0, 64) +
                             ": unknown field (only label is editable)");
    }
  }
  if (!body.contains("label")) return InvalidArgument("label: required");
  const json& label = body["label"];
  if (label.is_null()) return std::optional<std::string>();
  if (!label.is_string()) return InvalidArgument("label: expected a string");
  const std::string text = label.get<std::string>();
  if (text.empty() || text.size() > kMaxLabelBytes) {
    return InvalidArgument("label: expected 1.." +
                           std::to_string(kMaxLabelBytes) +
                           " bytes (null clears it)");
  }
  return std::optional<std::string>(text);
}

void InstanceEditRoutes(http::HttpServer& server, memory::MemoryService* m) {
  server.Route("PATCH", "/v1/instances/{id}",
               {.scope = Scope::kWrite, .max_body_bytes = 16 << 10},
               [m](const HttpRequest& req) {
                 StatusOr<int64_t> id = PathParamId(req, "id");
                 if (!id.ok()) return Fail(id.status(), req);
                 auto label = ParseLabelPatch(req);
                 if (!label.ok()) return Fail(label.status(), req);
                 return Answer(m->SetLabel(*id, *label),
                               replies::InstanceViewJson, req);
               });
  server.Route("GET", "/v1/instances/{id}/key_views", {.heavy = false},
               [m](const HttpRequest& req) {
                 StatusOr<int64_t> id = PathParamId(req, "id");
                 if (!id.ok()) return Fail(id.status(), req);
                 return Answer(m->ListKeyViews(*id), replies::KeyViewPageJson,
                               req);
               });
  server.Route("GET", "/v1/instances/{id}/key_views/{view}/image",
               {.heavy = false}, [m](const HttpRequest& req) {
                 StatusOr<int64_t> id = PathParamId(req, "id");
                 if (!id.ok()) return Fail(id.status(), req);
                 StatusOr<int64_t> view = PathParamId(req, "view");
                 if (!view.ok()) return Fail(view.status(), req);
                 return Jpeg(m->GetKeyViewImage(*id, *view), req);
               });
}

void RecallLogRoutes(http::HttpServer& server, memory::MemoryService* m) {
  server.Route(
      "GET", "/v1/recalls", {.heavy = false}, [m](const HttpRequest& req) {
        StatusOr<int> limit = Limit(req, 50);
        if (!limit.ok()) return Fail(limit.status(), req);
        std::optional<bool> hit;
        if (auto text = req.query_param("hit")) {
          if (*text != "true" && *text != "false") {
            return Fail(InvalidArgument("hit: expected true|false"), req);
          }
          hit = *text == "true";
        }
        std::optional<int64_t> instance;
        if (auto text = req.query_param("instance_id")) {
          StatusOr<int64_t> id = NumericId("instance_id", *text);
          if (!id.ok()) return Fail(id.status(), req);
          instance = *id;
        }
        return Answer(
            m->ListRecalls(hit, instance, *limit, req.query_param("cursor")),
            replies::RecallPageJson, req);
      });
  server.Route("GET", "/v1/recalls/{id}", {.heavy = false},
               [m](const HttpRequest& req) {
                 StatusOr<int64_t> id = PathParamId(req, "id");
                 if (!id.ok()) return Fail(id.status(), req);
                 return Answer(m->GetRecall(*id), replies::RecallLogJson, req);
               });
}

}  // namespace

void RegisterInspectRoutes(http::HttpServer& server, const ApiContext& ctx) {
  memory::MemoryService* memory = ctx.memory;
  InstanceEditRoutes(server, memory);
  RecallLogRoutes(server, memory);
  auto ready = ctx.ready;
  server.Route("GET", "/v1/overview", {.heavy = false},
               [memory, ready](const HttpRequest& req) {
                 StatusOr<memory::DaemonOverview> out = memory->Overview();
                 if (!out.ok()) return Fail(out.status(), req);
                 json body = replies::OverviewJson(*out);
                 body["ready"] = ready ? ready() : false;
                 return HttpResponse::Json(200, body);
               });
  ui::RegisterUiRoutes(server);
}

}  // namespace iom::api
