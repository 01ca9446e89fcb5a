#include "server/store/pg/migrations.h"

#include <string>

namespace iom::store::pg {
namespace {

// The advisory lock key of schema changes: 'IOM1'.
constexpr const char* kLock = "SELECT pg_advisory_xact_lock(1229933873)";

// The version inside an open transaction; refuses foreign databases.
StatusOr<int> ReadVersion(Conn& conn) {
  IOM_ASSIGN_OR_RETURN(
      Result r, conn.Exec("SELECT to_regclass('iom_schema') IS NOT NULL, "
                          "(SELECT count(*) FROM information_schema.tables "
                          " WHERE table_schema = current_schema())",
                          {}, "inspect schema"));
  if (!r.Bool(0, 0)) {
    if (r.Int(0, 1) != 0) {
      return FailedPrecondition(
          "store: postgresql: the database has tables but no IOM schema "
          "version (iom_schema); refusing to use it");
    }
    return 0;
  }
  IOM_ASSIGN_OR_RETURN(Result v,
                       conn.Exec("SELECT application, version FROM iom_schema "
                                 "WHERE id = 1",
                                 {}, "read schema version"));
  if (v.rows() != 1 || v.Text(0, 0) != "iom") {
    return FailedPrecondition(
        "store: postgresql: iom_schema does not name an IOM database");
  }
  return static_cast<int>(v.Int(0, 1));
}

Status Rollback(Conn& conn, Status status) {
  (void)conn.Run("ROLLBACK", "rollback");
  return status;
}

Status ApplyOne(Conn& conn, const PgMigration& m) {
  IOM_RETURN_IF_ERROR(conn.Run("BEGIN", "begin migration"));
  StatusOr<Result> locked = conn.Exec(kLock, {}, "lock schema");
  if (!locked.ok()) return Rollback(conn, locked.status());
  StatusOr<int> now = ReadVersion(conn);
  if (!now.ok()) return Rollback(conn, now.status());
  if (*now >= m.version) return conn.Run("COMMIT", "commit migration");
  if (*now != m.version - 1) {
    return Rollback(
        conn, Internal("store: postgresql: migration " + std::string(m.name) +
                       " found version " + std::to_string(*now)));
  }
  Status applied = conn.Run(m.sql, m.name);
  if (!applied.ok()) return Rollback(conn, applied);
  StatusOr<Result> bump =
      conn.Exec("UPDATE iom_schema SET version = $1::integer WHERE id = 1",
                {Param::Int(m.version)}, "set schema version");
  if (!bump.ok()) return Rollback(conn, bump.status());
  return conn.Run("COMMIT", "commit migration");
}

}  // namespace

StatusOr<int> PgSchemaVersion(Conn& conn) { return ReadVersion(conn); }

StatusOr<int> ApplyPgMigrations(Conn& conn,
                                std::span<const PgMigration> migrations) {
  for (size_t i = 0; i < migrations.size(); ++i) {
    if (migrations[i].version != static_cast<int>(i) + 1) {
      return Internal("store: postgresql: migration " +
                      std::string(migrations[i].name) + " should be version " +
                      std::to_string(i + 1));
    }
  }
  if (migrations.empty()) return Internal("store: postgresql: no migrations");
  const int latest = migrations.back().version;
  IOM_ASSIGN_OR_RETURN(int current, ReadVersion(conn));
  if (current > latest) {
    return FailedPrecondition(
        "store: postgresql: the database has schema version " +
        std::to_string(current) + ", newer than this binary's " +
        std::to_string(latest) + "; refusing to open it");
  }
  for (const PgMigration& m : migrations) {
    if (m.version <= current) continue;
    IOM_RETURN_IF_ERROR(ApplyOne(conn, m));
  }
  return ReadVersion(conn);
}

}  // namespace iom::store::pg
