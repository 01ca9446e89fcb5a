// The migrations of the PostgreSQL backend: schema/pg/NNNN_name.sql,
// embedded at build time (embed_pg_sql.cmake), and the code applying them.
//
// The version lives in the one-row table iom_schema (application 'iom').
// Migration N brings a database from version N-1 to N, in one transaction
// with the version bump, under a transaction-scoped advisory lock so that
// replicas starting together migrate once. A database whose version is
// newer than this binary's latest is refused (kFailedPrecondition), as is
// one holding other tables but no iom_schema (someone else's database).
// Everything lives in the connection's current schema (search_path).
//
// Thread-safety: PgMigrations() is immutable; ApplyPgMigrations uses the
// given connection only.
#ifndef IOM_SERVER_STORE_PG_MIGRATIONS_H_
#define IOM_SERVER_STORE_PG_MIGRATIONS_H_

#include <span>

#include "proto/status.h"
#include "server/store/pg/conn.h"

namespace iom::store::pg {

struct PgMigration {
  int version;
  const char* name;
  const char* sql;
};

// All migrations in version order (generated pg_migrations_data.cc).
std::span<const PgMigration> PgMigrations();

// The schema version of the database on `conn`; 0 when it has none yet.
StatusOr<int> PgSchemaVersion(Conn& conn);

// Applies the missing `migrations`; returns the resulting version.
StatusOr<int> ApplyPgMigrations(Conn& conn,
                                std::span<const PgMigration> migrations);

}  // namespace iom::store::pg

#endif  // IOM_SERVER_STORE_PG_MIGRATIONS_H_
