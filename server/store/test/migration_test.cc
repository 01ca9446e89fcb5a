// Migrations: applied at open, in order, each atomically; never downgraded.
#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "server/store/migrations.h"
#include "server/store/sqlite_store.h"
#include "server/store/test/test_util.h"

namespace iom::store {
namespace {

using ::iom::store::testing::TempDir;

std::unique_ptr<sqlite::Db> OpenRaw(const std::string& path) {
  auto db = sqlite::Db::Open(path, sqlite::DbOptions{});
  EXPECT_OK(db.status());
  return db.ok() ? std::move(db).value() : nullptr;
}

int64_t TableCount(sqlite::Db& db, const std::string& name) {
  auto st = db.Prepare("SELECT count(*) FROM sqlite_schema WHERE name = ?1",
                       "find table");
  EXPECT_OK(st.status());
  st->BindText(1, name);
  EXPECT_TRUE(*st->Step());
  return st->Int(0);
}

TEST(Migrations, EmbeddedOnesAreNumberedWithoutGaps) {
  auto migrations = EmbeddedMigrations();
  ASSERT_FALSE(migrations.empty());
  EXPECT_OK(ValidateMigrations(migrations));
  EXPECT_STREQ(migrations[0].name, "0001_initial");
  EXPECT_NE(std::string(migrations[0].sql).find("CREATE TABLE encounters"),
            std::string::npos);
  EXPECT_EQ(LatestSchemaVersion(), static_cast<int>(migrations.size()));
}

TEST(Migrations, ValidationRejectsGaps) {
  const Migration gap[] = {{1, "0001_a", "SELECT 1"},
                           {3, "0003_c", "SELECT 1"}};
  EXPECT_EQ(ValidateMigrations(gap).code(), StatusCode::kInternal);
}

TEST(Migrations, EmptyFileGetsTheWholeSchemaInWalMode) {
  TempDir dir;
  auto store = SqliteStore::Open({.path = dir.File("iom.db")});
  ASSERT_OK(store.status());
  EXPECT_EQ((*store)->schema_version(), LatestSchemaVersion());
  auto db = OpenRaw(dir.File("iom.db"));
  for (const char* table :
       {"tasks", "instances", "instance_keys", "instance_key_images",
        "explicit_keys", "procedures", "procedure_history", "encounters",
        "encounter_frames", "recalls", "jobs"}) {
    EXPECT_EQ(TableCount(*db, table), 1) << table;
  }
  EXPECT_EQ(*db->PragmaInt("user_version"), LatestSchemaVersion());
  EXPECT_EQ(*db->PragmaInt("application_id"), 0x494F4D31);
  auto mode = db->Prepare("PRAGMA journal_mode", "journal mode");
  ASSERT_TRUE(*mode->Step());
  EXPECT_EQ(mode->Text(0), "wal");
}

TEST(Migrations, ReopeningKeepsDataAndVersion) {
  TempDir dir;
  int64_t id = 0;
  {
    auto store = SqliteStore::Open({.path = dir.File("iom.db")});
    ASSERT_OK(store.status());
    ASSERT_OK((*store)->Write([&](WriteTxn& txn) -> Status {
      IOM_ASSIGN_OR_RETURN(id, txn.CreateInstance("mug"));
      return Status::Ok();
    }));
  }
  auto store = SqliteStore::Open({.path = dir.File("iom.db")});
  ASSERT_OK(store.status());
  EXPECT_EQ((*store)->schema_version(), LatestSchemaVersion());
  EXPECT_OK((*store)->Read([&](ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(InstanceRecord instance, txn.GetInstance(id));
    EXPECT_EQ(instance.label, "mug");
    return Status::Ok();
  }));
}

TEST(Migrations, NewerDatabaseIsRefusedAndLeftAlone) {
  TempDir dir;
  const int newer = LatestSchemaVersion() + 1;
  {
    auto db = OpenRaw(dir.File("iom.db"));
    std::string sql = "PRAGMA user_version = " + std::to_string(newer);
    ASSERT_OK(db->Exec(sql.c_str(), "set version"));
  }
  auto store = SqliteStore::Open({.path = dir.File("iom.db")});
  ASSERT_FALSE(store.ok());
  EXPECT_EQ(store.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(store.status().message().find("newer"), std::string::npos);
  auto db = OpenRaw(dir.File("iom.db"));
  EXPECT_EQ(*db->PragmaInt("user_version"), newer);
  EXPECT_EQ(TableCount(*db, "instances"), 0);
}

TEST(Migrations, ForeignDatabaseIsRefused) {
  TempDir dir;
  {
    auto db = OpenRaw(dir.File("other.db"));
    ASSERT_OK(db->Exec("CREATE TABLE photos (id INTEGER)", "create"));
  }
  auto store = SqliteStore::Open({.path = dir.File("other.db")});
  EXPECT_EQ(store.status().code(), StatusCode::kFailedPrecondition);
  {
    auto db = OpenRaw(dir.File("app.db"));
    ASSERT_OK(db->Exec("PRAGMA application_id = 42", "set id"));
  }
  store = SqliteStore::Open({.path = dir.File("app.db")});
  EXPECT_EQ(store.status().code(), StatusCode::kFailedPrecondition);
}

TEST(Migrations, GarbageFileIsDataLoss) {
  TempDir dir;
  std::ofstream(dir.File("iom.db")) << std::string(8192, '\x7f');
  auto store = SqliteStore::Open({.path = dir.File("iom.db")});
  EXPECT_EQ(store.status().code(), StatusCode::kDataLoss)
      << store.status().ToString();
}

TEST(Migrations, EachMigrationIsAtomic) {
  TempDir dir;
  auto db = OpenRaw(dir.File("m.db"));
  const Migration migrations[] = {
      {1, "0001_a", "CREATE TABLE a (x INTEGER);"},
      {2, "0002_b",
       "CREATE TABLE b (x INTEGER); INSERT INTO nowhere VALUES(1);"},
  };
  auto result = ApplyMigrations(*db, migrations);
  EXPECT_EQ(result.status().code(), StatusCode::kInternal);
  EXPECT_NE(result.status().message().find("0002_b"), std::string::npos);
  EXPECT_EQ(*db->PragmaInt("user_version"), 1);
  EXPECT_EQ(TableCount(*db, "a"), 1);
  EXPECT_EQ(TableCount(*db, "b"), 0);
  // Fixed, the next open continues from version 1.
  const Migration fixed[] = {
      {1, "0001_a", "CREATE TABLE a (x INTEGER);"},
      {2, "0002_b", "CREATE TABLE b (x INTEGER);"},
  };
  auto again = ApplyMigrations(*db, fixed);
  ASSERT_OK(again.status());
  EXPECT_EQ(*again, 2);
  EXPECT_EQ(TableCount(*db, "b"), 1);
}

// A database of schema 2 with a recall in it opens at the latest version;
// the old recall reads back with empty evidence.
TEST(RecallEvidenceMigration, OldRecallsGetEmptyEvidence) {
  TempDir dir;
  const std::string path = dir.File("iom.db");
  {
    auto db = sqlite::Db::Open(path, sqlite::DbOptions{});
    ASSERT_OK(db.status());
    auto v2 = EmbeddedMigrations().subspan(0, 2);
    auto applied = ApplyMigrations(**db, v2);
    ASSERT_OK(applied.status());
    ASSERT_EQ(*applied, 2);
    ASSERT_OK((*db)->Exec(
        "INSERT INTO recalls (task, hit, kind, procedure, confidence, "
        "created_at) VALUES ('door', 0, 'probe', '[\"push\"]', 0.2, 1)",
        "old recall"));
  }
  auto store = SqliteStore::Open({.path = path});
  ASSERT_OK(store.status());
  EXPECT_EQ((*store)->schema_version(), LatestSchemaVersion());
  EXPECT_OK((*store)->Read([&](ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(RecallPage page, txn.ListRecalls({}));
    TXN_ASSERT(page.recalls.size() == 1u);
    EXPECT_EQ(page.recalls[0].recall.evidence, "{}");
    EXPECT_EQ(page.recalls[0].recall.procedure, Procedure{"push"});
    return Status::Ok();
  }));
}

}  // namespace
}  // namespace iom::store
