#include "server/store/migrations.h"

#include <string>

namespace iom::store {
namespace {

// PRAGMA application_id written by 0001_initial.sql ('IOM1').
constexpr int64_t kApplicationId = 0x494F4D31;

// A file with user_version 0 is only ours to initialise if it is empty;
// anything else is some other application's database.
Status CheckOwnership(sqlite::Db& db, int64_t user_version) {
  IOM_ASSIGN_OR_RETURN(int64_t app_id, db.PragmaInt("application_id"));
  if (app_id != 0 && app_id != kApplicationId) {
    return FailedPrecondition("store: " + db.path() +
                              " belongs to another application (id " +
                              std::to_string(app_id) + ")");
  }
  if (user_version != 0) return Status::Ok();
  IOM_ASSIGN_OR_RETURN(
      sqlite::Statement st,
      db.Prepare("SELECT count(*) FROM sqlite_schema", "inspect schema"));
  IOM_ASSIGN_OR_RETURN(bool row, st.Step());
  if (row && st.Int(0) != 0) {
    return FailedPrecondition("store: " + db.path() +
                              " has tables but no IOM schema version");
  }
  return Status::Ok();
}

Status ApplyOne(sqlite::Db& db, const Migration& migration) {
  return sqlite::RunTransaction(
      db, sqlite::TxnMode::kImmediate, [&]() -> Status {
        // Another process may have migrated while we waited for the lock.
        IOM_ASSIGN_OR_RETURN(int64_t now, db.PragmaInt("user_version"));
        if (now >= migration.version) return Status::Ok();
        if (now != migration.version - 1) {
          return Internal("store: migration " + std::string(migration.name) +
                          " found user_version " + std::to_string(now));
        }
        Status status = db.Exec(migration.sql, "apply migration");
        if (!status.ok()) return status.WithContext(migration.name);
        std::string bump =
            "PRAGMA user_version = " + std::to_string(migration.version);
        return db.Exec(bump.c_str(), "set schema version");
      });
}

}  // namespace

int LatestSchemaVersion() { return EmbeddedMigrations().back().version; }

Status ValidateMigrations(std::span<const Migration> migrations) {
  if (migrations.empty()) return Internal("store: no migrations embedded");
  for (size_t i = 0; i < migrations.size(); ++i) {
    if (migrations[i].version != static_cast<int>(i) + 1) {
      return Internal("store: migration " + std::string(migrations[i].name) +
                      " should be version " + std::to_string(i + 1));
    }
  }
  return Status::Ok();
}

StatusOr<int> ApplyMigrations(sqlite::Db& db,
                              std::span<const Migration> migrations) {
  IOM_RETURN_IF_ERROR(ValidateMigrations(migrations));
  const int latest = migrations.back().version;
  IOM_ASSIGN_OR_RETURN(int64_t current, db.PragmaInt("user_version"));
  if (current > latest) {
    return FailedPrecondition("store: " + db.path() + " has schema version " +
                              std::to_string(current) +
                              ", newer than this binary's " +
                              std::to_string(latest) + "; refusing to open it");
  }
  IOM_RETURN_IF_ERROR(CheckOwnership(db, current));
  // Only now that the file is known to be ours is its journal mode changed.
  IOM_RETURN_IF_ERROR(db.SetWalMode());
  for (const Migration& migration : migrations) {
    if (migration.version <= current) continue;
    IOM_RETURN_IF_ERROR(ApplyOne(db, migration));
  }
  IOM_ASSIGN_OR_RETURN(int64_t version, db.PragmaInt("user_version"));
  return static_cast<int>(version);
}

}  // namespace iom::store
