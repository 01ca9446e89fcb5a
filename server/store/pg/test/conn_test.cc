// The libpq adapter against the real throwaway cluster: values round-trip,
// SQLSTATEs map to the documented Status codes, credentials come from a
// file or the environment, and the pool is bounded and reconnects.
#include "server/store/pg/conn.h"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "server/store/pg/pool.h"
#include "server/store/pg/test/pg_test_db.h"

namespace iom::store::pg {
namespace {

using testing::TestDatabase;

class PgConnTest : public ::testing::Test {
 protected:
  void SetUp() override {
    StatusOr<TestDatabase> db = TestDatabase::Create();
    ASSERT_TRUE(db.ok()) << db.status().ToString();
    db_.emplace(std::move(*db));
    StatusOr<std::unique_ptr<Conn>> conn = Conn::Open({.url = db_->url()});
    ASSERT_TRUE(conn.ok()) << conn.status().ToString();
    conn_ = std::move(*conn);
  }

  std::unique_ptr<Conn> Open(ConnOptions options) {
    StatusOr<std::unique_ptr<Conn>> conn = Conn::Open(options);
    EXPECT_TRUE(conn.ok()) << conn.status().ToString();
    return conn.ok() ? std::move(*conn) : nullptr;
  }

  std::optional<TestDatabase> db_;
  std::unique_ptr<Conn> conn_;
};

TEST_F(PgConnTest, ValuesRoundTripInBinary) {
  ASSERT_TRUE(conn_
                  ->Run("CREATE TABLE t (i bigint, d double precision, "
                        "s text, b bytea, n bigint, f bigint)",
                        "create")
                  .ok());
  const std::string bytes("\0\x01\xff\x00jpeg", 8);
  ASSERT_TRUE(conn_
                  ->Exec("INSERT INTO t VALUES ($1, $2, $3, $4, $5, $6)",
                         {Param::Int(-1234567890123), Param::Double(0.125),
                          Param::Text("h\xc3\xa9llo"), Param::Bytes(bytes),
                          Param::Null(), Param::Int(7)},
                         "insert")
                  .ok());
  StatusOr<Result> r =
      conn_->Exec("SELECT i, d, s, b, n, f::integer, count(*) OVER () FROM t",
                  {}, "select");
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->rows(), 1);
  EXPECT_EQ(r->Int(0, 0), -1234567890123);
  EXPECT_DOUBLE_EQ(r->Double(0, 1), 0.125);
  EXPECT_EQ(r->Text(0, 2), "h\xc3\xa9llo");
  EXPECT_EQ(r->BytesView(0, 3), bytes);
  EXPECT_TRUE(r->IsNull(0, 4));
  EXPECT_EQ(r->OptInt(0, 4), std::nullopt);
  EXPECT_EQ(r->Int(0, 5), 7);  // int4
  EXPECT_EQ(r->Int(0, 6), 1);  // count: int8
}

TEST_F(PgConnTest, UniqueViolationIsConflict) {
  ASSERT_TRUE(conn_->Run("CREATE TABLE u (k text PRIMARY KEY)", "create").ok());
  ASSERT_TRUE(
      conn_->Exec("INSERT INTO u VALUES ($1)", {Param::Text("a")}, "i").ok());
  StatusOr<Result> again =
      conn_->Exec("INSERT INTO u VALUES ($1)", {Param::Text("a")}, "insert");
  EXPECT_EQ(again.status().code(), StatusCode::kConflict)
      << again.status().ToString();
  EXPECT_NE(again.status().message().find("23505"), std::string::npos);
  EXPECT_TRUE(conn_->healthy());
}

TEST_F(PgConnTest, BadSqlIsInternal) {
  StatusOr<Result> r = conn_->Exec("SELEC 1", {}, "typo");
  EXPECT_EQ(r.status().code(), StatusCode::kInternal);
}

TEST_F(PgConnTest, StatementTimeoutIsDeadlineExceeded) {
  std::unique_ptr<Conn> quick =
      Open({.url = db_->url(), .statement_timeout_ms = 50});
  ASSERT_NE(quick, nullptr);
  StatusOr<Result> r = quick->Exec("SELECT pg_sleep(30)", {}, "sleep");
  EXPECT_EQ(r.status().code(), StatusCode::kDeadlineExceeded)
      << r.status().ToString();
  EXPECT_TRUE(quick->healthy());
}

TEST_F(PgConnTest, TerminatedSessionIsUnavailableAndPoolReconnects) {
  Pool pool({.conn = {.url = db_->url()}, .size = 1, .wait_ms = 2000});
  int pid = 0;
  {
    StatusOr<Pool::Lease> lease = pool.Acquire();
    ASSERT_TRUE(lease.ok()) << lease.status().ToString();
    pid = lease->conn().backend_pid();
    ASSERT_TRUE(conn_
                    ->Exec("SELECT pg_terminate_backend($1::integer)",
                           {Param::Int(pid)}, "terminate")
                    .ok());
    StatusOr<Result> r = lease->conn().Exec("SELECT 1", {}, "after kill");
    EXPECT_EQ(r.status().code(), StatusCode::kUnavailable)
        << r.status().ToString();
    EXPECT_FALSE(lease->conn().healthy());
  }
  EXPECT_EQ(pool.open_connections(), 0);  // the broken one was dropped
  StatusOr<Pool::Lease> fresh = pool.Acquire();
  ASSERT_TRUE(fresh.ok()) << fresh.status().ToString();
  EXPECT_NE(fresh->conn().backend_pid(), pid);
  EXPECT_TRUE(fresh->conn().Exec("SELECT 1", {}, "fresh").ok());
}

TEST_F(PgConnTest, PoolIsBoundedAndWaitsBounded) {
  Pool pool({.conn = {.url = db_->url()}, .size = 2, .wait_ms = 100});
  StatusOr<Pool::Lease> a = pool.Acquire();
  StatusOr<Pool::Lease> b = pool.Acquire();
  ASSERT_TRUE(a.ok() && b.ok());
  StatusOr<Pool::Lease> c = pool.Acquire();
  EXPECT_EQ(c.status().code(), StatusCode::kUnavailable);
  EXPECT_EQ(pool.open_connections(), 2);
  const int reused = a->conn().backend_pid();
  { Pool::Lease gone = std::move(*a); }
  StatusOr<Pool::Lease> d = pool.Acquire();
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->conn().backend_pid(), reused);  // idle connections are reused
}

TEST_F(PgConnTest, UnreachableServerIsUnavailable) {
  StatusOr<std::unique_ptr<Conn>> conn = Conn::Open(
      {.url = "postgresql://iom@/postgres?host=/nonexistent-iom-pg&port=1",
       .connect_timeout_s = 2});
  EXPECT_EQ(conn.status().code(), StatusCode::kUnavailable)
      << conn.status().ToString();
}

// A role that must log in with a password (pg_cluster.sh trusts only iom).
class PgCredentialsTest : public PgConnTest {
 protected:
  void SetUp() override {
    PgConnTest::SetUp();
    if (HasFatalFailure()) return;
    role_ = db_->name() + "_robot";
    ASSERT_TRUE(conn_
                    ->Run("CREATE ROLE " + role_ + " LOGIN PASSWORD '" +
                              std::string(kSecret) + "'",
                          "create role")
                    .ok());
    const std::string url = db_->url();
    role_url_ = "postgresql://" + role_ + url.substr(url.find('@'));
    dir_ = std::filesystem::temp_directory_path() / ("iom-pg-cred-" + role_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override {
    unsetenv("PGPASSWORD");
    std::filesystem::remove_all(dir_);
    if (conn_) (void)conn_->Run("DROP ROLE IF EXISTS " + role_, "drop role");
  }
  std::string WriteFile(const std::string& name, const std::string& text) {
    std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    std::filesystem::permissions(path, std::filesystem::perms::owner_read |
                                           std::filesystem::perms::owner_write);
    return path;
  }

  static constexpr const char* kSecret = "s3cret-Pa55";
  std::string role_;
  std::string role_url_;
  std::filesystem::path dir_;
};

TEST_F(PgCredentialsTest, WrongPasswordIsUnauthenticated) {
  StatusOr<std::unique_ptr<Conn>> conn = Conn::Open(
      {.url = role_url_, .password_file = WriteFile("bad", "wrong\n")});
  EXPECT_EQ(conn.status().code(), StatusCode::kUnauthenticated)
      << conn.status().ToString();
  EXPECT_EQ(conn.status().message().find(kSecret), std::string::npos);
  EXPECT_EQ(conn.status().message().find("wrong"), std::string::npos);
}

TEST_F(PgCredentialsTest, PasswordFromFile) {
  std::unique_ptr<Conn> conn =
      Open({.url = role_url_,
            .password_file = WriteFile("pw", std::string(kSecret) + "\n")});
  ASSERT_NE(conn, nullptr);
  StatusOr<Result> r = conn->Exec("SELECT current_user::text", {}, "who");
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->Text(0, 0), role_);
}

TEST_F(PgCredentialsTest, PasswordFromEnvironment) {
  setenv("PGPASSWORD", kSecret, 1);
  EXPECT_NE(Open({.url = role_url_}), nullptr);
}

TEST_F(PgCredentialsTest, MissingPasswordFileIsRefused) {
  StatusOr<std::unique_ptr<Conn>> conn = Conn::Open(
      {.url = role_url_, .password_file = (dir_ / "absent").string()});
  EXPECT_EQ(conn.status().code(), StatusCode::kFailedPrecondition);
}

TEST_F(PgConnTest, SerializationFailureIsRetryable) {
  ASSERT_TRUE(conn_
                  ->Run("CREATE TABLE s (k int PRIMARY KEY, v int);"
                        "INSERT INTO s VALUES (1, 0), (2, 0)",
                        "create")
                  .ok());
  std::unique_ptr<Conn> other = Open({.url = db_->url()});
  ASSERT_NE(other, nullptr);
  // Write skew: each reads the row the other writes.
  const char* kBegin = "BEGIN ISOLATION LEVEL SERIALIZABLE";
  ASSERT_TRUE(conn_->Run(kBegin, "begin").ok());
  ASSERT_TRUE(other->Run(kBegin, "begin").ok());
  ASSERT_TRUE(conn_->Run("SELECT v FROM s WHERE k = 2", "read").ok());
  ASSERT_TRUE(other->Run("SELECT v FROM s WHERE k = 1", "read").ok());
  ASSERT_TRUE(conn_->Run("UPDATE s SET v = 1 WHERE k = 1", "write").ok());
  ASSERT_TRUE(other->Run("UPDATE s SET v = 1 WHERE k = 2", "write").ok());
  ASSERT_TRUE(conn_->Run("COMMIT", "commit").ok());
  Status second = other->Run("COMMIT", "commit");
  EXPECT_EQ(second.code(), StatusCode::kUnavailable) << second.ToString();
  EXPECT_TRUE(IsRetryableTxn(second));
  EXPECT_TRUE(IsRetryableTxn(second.WithContext("store")));
  EXPECT_FALSE(IsRetryableTxn(Unavailable("store: connection failed")));
}

}  // namespace
}  // namespace iom::store::pg

namespace iom::store::pg {
namespace {

TEST_F(PgConnTest, SettingsInTheUrlWinOverTheDefaults) {
  std::unique_ptr<Conn> conn =
      Open({.url = db_->url() + "&options=-c%20statement_timeout%3D777",
            .statement_timeout_ms = 10000});
  ASSERT_NE(conn, nullptr);
  StatusOr<Result> r = conn->Exec("SHOW statement_timeout", {}, "show");
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->Text(0, 0), "777ms");
}

TEST_F(PgConnTest, MalformedUrlIsInvalidArgument) {
  StatusOr<std::unique_ptr<Conn>> conn =
      Conn::Open({.url = "postgresql://iom@/db?no_such_setting=1"});
  EXPECT_EQ(conn.status().code(), StatusCode::kInvalidArgument)
      << conn.status().ToString();
}

}  // namespace
}  // namespace iom::store::pg
