#include "server/store/pg/open.h"

#include <charconv>
#include <cstdlib>
#include <string_view>
#include <utility>

namespace iom::store::pg {
namespace {

// The integer in environment variable `name`, or `fallback` when unset.
Status EnvInt(const char* name, int min, int& value) {
  const char* text = std::getenv(name);
  if (text == nullptr || *text == '\0') return Status::Ok();
  std::string_view s(text);
  int parsed = 0;
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), parsed);
  if (ec != std::errc() || end != s.data() + s.size() || parsed < min) {
    return InvalidArgument(std::string(name) + ": expected an integer >= " +
                           std::to_string(min) + ", got '" + text + "'");
  }
  value = parsed;
  return Status::Ok();
}

}  // namespace

StatusOr<PgStoreOptions> PgStoreOptionsFromEnv(const std::string& url,
                                               const Clock* clock) {
  PgStoreOptions options;
  options.conn.url = url;
  options.clock = clock;
  if (const char* file = std::getenv("IOM_DATABASE_PASSWORD_FILE")) {
    options.conn.password_file = file;
  }
  IOM_RETURN_IF_ERROR(EnvInt("IOM_DATABASE_POOL_SIZE", 1, options.pool_size));
  IOM_RETURN_IF_ERROR(
      EnvInt("IOM_DATABASE_POOL_WAIT_MS", 0, options.pool_wait_ms));
  IOM_RETURN_IF_ERROR(EnvInt("IOM_DATABASE_STATEMENT_TIMEOUT_MS", 0,
                             options.conn.statement_timeout_ms));
  IOM_RETURN_IF_ERROR(EnvInt("IOM_DATABASE_CONNECT_TIMEOUT_S", 1,
                             options.conn.connect_timeout_s));
  if (const char* id = std::getenv("IOM_REPLICA_ID")) {
    options.lease.replica_id = id;
  }
  return options;
}

StatusOr<std::unique_ptr<Store>> OpenPgStore(const std::string& url,
                                             const Clock* clock) {
  IOM_ASSIGN_OR_RETURN(PgStoreOptions options,
                       PgStoreOptionsFromEnv(url, clock));
  IOM_ASSIGN_OR_RETURN(std::unique_ptr<PgStore> store,
                       PgStore::Open(std::move(options)));
  return std::unique_ptr<Store>(std::move(store));
}

}  // namespace iom::store::pg
