// OpenStore: opens the Store a database URL names, so iomd and `iomd
// migrate` pick a backend from one setting (--database-url /
// IOM_DATABASE_URL, docs/operations.md#database-url):
//   sqlite:DIR               the SQLite file DIR/iom.db (DIR is created)
//   postgresql://... or postgres://...
//                            a PostgreSQL database (libpq URI)
//
// A URL may carry a password (postgresql://user:secret@host/db). Never log
// or print a URL as given: RedactDatabaseUrl() first.
//
// Thread-safety: the functions are pure (OpenStore touches the database).
#ifndef IOM_SERVER_STORE_OPEN_STORE_H_
#define IOM_SERVER_STORE_OPEN_STORE_H_

#include <memory>
#include <string>
#include <string_view>

#include "proto/clock.h"
#include "proto/status.h"
#include "server/store/store.h"

namespace iom::store {

// The file a sqlite:DIR URL stores into, inside DIR.
inline constexpr std::string_view kSqliteFileName = "iom.db";

struct DatabaseUrl {
  enum class Kind { kSqlite, kPostgresql };
  Kind kind = Kind::kSqlite;
  std::string sqlite_dir;  // kSqlite: DIR of sqlite:DIR
  std::string url;         // the URL as given (may hold a password)
};

// kInvalidArgument, naming the option "database-url", when `url` is empty,
// has another scheme, or is sqlite: without a directory.
StatusOr<DatabaseUrl> ParseDatabaseUrl(std::string_view url);

// `url` with its password, in the user-info part or as a password=
// parameter, replaced by "<redacted>"; everything else kept, so a log says
// which database without giving its credentials away.
std::string RedactDatabaseUrl(std::string_view url);

struct StoreConfig {
  std::string database_url;  // as ParseDatabaseUrl takes it
  // SQLite: fsync every commit (false: survive crashes, not power loss).
  bool synchronous_full = true;
  const Clock* clock = &SystemClock::Get();
};

// Opens (creating and migrating as needed) the store `config` names.
// kInvalidArgument for a bad URL; the backend's errors otherwise (a schema
// newer than this binary is kFailedPrecondition).
StatusOr<std::unique_ptr<Store>> OpenStore(const StoreConfig& config);

}  // namespace iom::store

#endif  // IOM_SERVER_STORE_OPEN_STORE_H_
