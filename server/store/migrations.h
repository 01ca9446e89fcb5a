// Schema migrations: the schema/sql/NNNN_name.sql files, embedded into the
// library at build time (embed_sql.cmake), and the code that applies them.
//
// Migration N brings a database from user_version N-1 to N. Each runs in
// its own BEGIN IMMEDIATE transaction together with its user_version bump,
// so a crash leaves the database at a whole version. Databases never go
// down: a user_version above the newest embedded migration is refused.
//
// Thread-safety: EmbeddedMigrations() is immutable data. ApplyMigrations
// uses the given connection and follows its rules; several processes may
// race to migrate the same file (the version is re-read under the lock).
#ifndef IOM_SERVER_STORE_MIGRATIONS_H_
#define IOM_SERVER_STORE_MIGRATIONS_H_

#include <span>

#include "proto/status.h"
#include "server/store/sqlite.h"

namespace iom::store {

struct Migration {
  int version;       // NNNN from the file name
  const char* name;  // the file name without ".sql"
  const char* sql;   // the file's text
};

// All migrations, in version order. Defined in the generated
// migrations_data.cc.
std::span<const Migration> EmbeddedMigrations();

// The schema version this binary brings databases to.
int LatestSchemaVersion();

// Checks that `migrations` are numbered 1, 2, 3, ... without gaps.
Status ValidateMigrations(std::span<const Migration> migrations);

// Refuses files that are not IOM databases or are newer than `migrations`,
// switches the file to WAL, then applies the missing migrations in order.
// Returns the resulting user_version. Expects no open transaction on `db`.
StatusOr<int> ApplyMigrations(sqlite::Db& db,
                              std::span<const Migration> migrations);

}  // namespace iom::store

#endif  // IOM_SERVER_STORE_MIGRATIONS_H_
