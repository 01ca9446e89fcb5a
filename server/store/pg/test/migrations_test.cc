// The PostgreSQL migrations on a real database: a fresh one reaches the
// latest version, a re-run changes nothing, a newer or a foreign database is
// refused, and the change sequence moves like SQLite's 0004.
#include "server/store/pg/migrations.h"

#include <gtest/gtest.h>

#include "server/store/pg/test/pg_test_db.h"

namespace iom::store::pg {
namespace {

using testing::TestDatabase;

class PgMigrationsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    StatusOr<TestDatabase> db = TestDatabase::Create();
    ASSERT_TRUE(db.ok()) << db.status().ToString();
    db_.emplace(std::move(*db));
    StatusOr<std::unique_ptr<Conn>> conn = Conn::Open({.url = db_->url()});
    ASSERT_TRUE(conn.ok()) << conn.status().ToString();
    conn_ = std::move(*conn);
  }
  int64_t Seq() {
    StatusOr<Result> r =
        conn_->Exec("SELECT seq FROM key_view_change_seq", {}, "seq");
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    return r.ok() ? r->Int(0, 0) : -1;
  }

  std::optional<TestDatabase> db_;
  std::unique_ptr<Conn> conn_;
};

TEST_F(PgMigrationsTest, FreshDatabaseReachesLatestAndRerunIsNoOp) {
  const int latest = PgMigrations().back().version;
  EXPECT_EQ(PgSchemaVersion(*conn_).value(), 0);
  StatusOr<int> v = ApplyPgMigrations(*conn_, PgMigrations());
  ASSERT_TRUE(v.ok()) << v.status().ToString();
  EXPECT_EQ(*v, latest);
  ASSERT_TRUE(
      conn_->Run("INSERT INTO tasks VALUES ('door', '{}', 1)", "t").ok());
  StatusOr<int> again = ApplyPgMigrations(*conn_, PgMigrations());
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  EXPECT_EQ(*again, latest);
  StatusOr<Result> r = conn_->Exec("SELECT count(*) FROM tasks", {}, "count");
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->Int(0, 0), 1);
}

TEST_F(PgMigrationsTest, NewerDatabaseIsRefused) {
  ASSERT_TRUE(ApplyPgMigrations(*conn_, PgMigrations()).ok());
  ASSERT_TRUE(
      conn_->Run("UPDATE iom_schema SET version = version + 1", "pretend newer")
          .ok());
  StatusOr<int> v = ApplyPgMigrations(*conn_, PgMigrations());
  EXPECT_EQ(v.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(v.status().message().find("newer than this binary"),
            std::string::npos);
}

TEST_F(PgMigrationsTest, ForeignDatabaseIsRefused) {
  ASSERT_TRUE(conn_->Run("CREATE TABLE payroll (id int)", "foreign").ok());
  StatusOr<int> v = ApplyPgMigrations(*conn_, PgMigrations());
  EXPECT_EQ(v.status().code(), StatusCode::kFailedPrecondition);
  StatusOr<Result> r =
      conn_->Exec("SELECT to_regclass('instances') IS NULL", {}, "untouched");
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->Bool(0, 0));
}

TEST_F(PgMigrationsTest, ChangeSeqCountsInstanceAndKeyViewChanges) {
  ASSERT_TRUE(ApplyPgMigrations(*conn_, PgMigrations()).ok());
  EXPECT_EQ(Seq(), 0);
  ASSERT_TRUE(conn_
                  ->Run("INSERT INTO instances (id, created_at, updated_at) "
                        "VALUES (1, 0, 0)",
                        "instance")
                  .ok());
  ASSERT_TRUE(conn_
                  ->Run("INSERT INTO instance_keys (instance_id, descriptor, "
                        "created_at) VALUES (1, '\\x01', 0), (1, '\\x02', 0)",
                        "keys")
                  .ok());
  EXPECT_EQ(Seq(), 3);
  ASSERT_TRUE(conn_
                  ->Run("UPDATE instance_keys SET descriptor = '\\x03' "
                        "WHERE descriptor = '\\x01'",
                        "replace")
                  .ok());
  EXPECT_EQ(Seq(), 4);
  ASSERT_TRUE(
      conn_->Run("UPDATE instance_keys SET frame_index = 2", "other").ok());
  EXPECT_EQ(Seq(), 4);  // not a change the index sees
  ASSERT_TRUE(conn_->Run("DELETE FROM instances", "cascade").ok());
  EXPECT_EQ(Seq(), 7);  // the instance and its two views
}

}  // namespace
}  // namespace iom::store::pg
