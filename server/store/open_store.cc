#include "server/store/open_store.h"

#include <filesystem>
#include <utility>
#include <vector>

#include "server/store/pg/open.h"
#include "server/store/sqlite_store.h"

namespace iom::store {
namespace {

constexpr std::string_view kSqlitePrefix = "sqlite:";
constexpr std::string_view kRedacted = "<redacted>";

bool StartsWith(std::string_view s, std::string_view prefix) {
  return s.substr(0, prefix.size()) == prefix;
}

// "a=1&password=x&b=2" with every password value redacted.
std::string RedactQuery(std::string_view query) {
  std::string out;
  size_t start = 0;
  while (start <= query.size()) {
    size_t end = query.find('&', start);
    if (end == std::string_view::npos) end = query.size();
    std::string_view param = query.substr(start, end - start);
    if (!out.empty() || start > 0) out += '&';
    if (StartsWith(param, "password=")) {
      out.append("password=").append(kRedacted);
    } else {
      out.append(param);
    }
    start = end + 1;
  }
  return out;
}

}  // namespace

StatusOr<DatabaseUrl> ParseDatabaseUrl(std::string_view url) {
  DatabaseUrl parsed;
  parsed.url = std::string(url);
  if (StartsWith(url, kSqlitePrefix)) {
    parsed.kind = DatabaseUrl::Kind::kSqlite;
    parsed.sqlite_dir = std::string(url.substr(kSqlitePrefix.size()));
    if (parsed.sqlite_dir.empty()) {
      return InvalidArgument(
          "database-url: sqlite: needs a directory, e.g. sqlite:./data");
    }
    return parsed;
  }
  if (StartsWith(url, "postgresql://") || StartsWith(url, "postgres://")) {
    parsed.kind = DatabaseUrl::Kind::kPostgresql;
    return parsed;
  }
  return InvalidArgument(
      "database-url: expected sqlite:DIR or "
      "postgresql://..., got '" +
      RedactDatabaseUrl(url) + "'");
}

std::string RedactDatabaseUrl(std::string_view url) {
  const size_t scheme_end = url.find("://");
  if (scheme_end == std::string_view::npos) return std::string(url);
  const size_t rest_at = scheme_end + 3;
  std::string_view rest = url.substr(rest_at);
  const size_t q = rest.find('?');
  std::string_view head = rest.substr(0, q);
  std::string out(url.substr(0, rest_at));
  // The last '@' ends the user info: a raw '@' in a password must be
  // %-encoded, so only a database name could hold one, and redacting up to
  // it errs on the side of hiding too much.
  const size_t at = head.rfind('@');
  if (at != std::string_view::npos) {
    std::string_view user_info = head.substr(0, at);
    const size_t colon = user_info.find(':');
    if (colon != std::string_view::npos) {
      out.append(user_info.substr(0, colon + 1)).append(kRedacted);
    } else {
      out.append(user_info);
    }
    out.append(head.substr(at));
  } else {
    out.append(head);
  }
  if (q != std::string_view::npos) {
    out.append("?").append(RedactQuery(rest.substr(q + 1)));
  }
  return out;
}

StatusOr<std::unique_ptr<Store>> OpenStore(const StoreConfig& config) {
  IOM_ASSIGN_OR_RETURN(DatabaseUrl url, ParseDatabaseUrl(config.database_url));
  if (url.kind == DatabaseUrl::Kind::kPostgresql) {
    return pg::OpenPgStore(url.url, config.clock);  // server/store/pg/open.h
  }
  std::error_code ec;
  std::filesystem::create_directories(url.sqlite_dir, ec);
  if (ec) {
    return FailedPrecondition("database-url: " + url.sqlite_dir + ": " +
                              ec.message());
  }
  IOM_ASSIGN_OR_RETURN(
      std::unique_ptr<SqliteStore> store,
      SqliteStore::Open(
          {.path = url.sqlite_dir + "/" + std::string(kSqliteFileName),
           .synchronous_full = config.synchronous_full,
           .clock = config.clock}));
  return std::unique_ptr<Store>(std::move(store));
}

}  // namespace iom::store
