// The REST API v1 (docs/api.md): binds HTTP routes to the memory service.
// Parses and validates bodies (400/413/415 before the service sees them),
// maps Status to HTTP once (through http::HttpResponse::Error), and shapes
// the answers. No domain logic here.
#ifndef IOM_SERVER_API_ROUTES_H_
#define IOM_SERVER_API_ROUTES_H_

#include <functional>
#include <string>

#include "proto/clock.h"
#include "server/http/http_server.h"
#include "server/memory/memory_service.h"
#include "server/metrics/metrics.h"
#include "server/store/store.h"

namespace iom::api {

struct ApiContext {
  memory::MemoryService* memory = nullptr;
  store::Store* store = nullptr;
  metrics::Registry* registry = nullptr;
  const Clock* clock = nullptr;
  std::string backup_dir;  // where POST /v1/admin/backup writes
  // /readyz: db open, migrations applied, index loaded, not shutting down.
  std::function<bool()> ready;
  // Why /readyz says not ready ("" or unset: no detail), e.g. the
  // recognition index still rebuilding.
  std::function<std::string()> not_ready_reason;
  nlohmann::json version;  // GET /v1/version
  size_t max_image_body_bytes = 64 << 20;
  RequestLimits request_limits;  // recall and encounter bodies
};

// Registers every route on `server`; `ctx` pointers must outlive it.
void RegisterRoutes(http::HttpServer& server, const ApiContext& ctx);

}  // namespace iom::api

#endif  // IOM_SERVER_API_ROUTES_H_
