// The SQLite adapter: error mapping, statement cache, transactions.
#include "server/store/sqlite.h"

#include <gtest/gtest.h>

#include <fstream>
#include <stdexcept>
#include <string>

#include "server/store/test/test_util.h"

namespace iom::store::sqlite {
namespace {

using ::iom::store::testing::TempDir;

class SqliteTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto db = Db::Open(dir_.File("t.db"), DbOptions{});
    ASSERT_OK(db.status());
    db_ = std::move(db).value();
    ASSERT_OK(db_->Exec("CREATE TABLE t (k TEXT UNIQUE, v BLOB)", "create"));
  }

  int64_t Count() {
    auto st = db_->Prepare("SELECT count(*) FROM t", "count");
    EXPECT_OK(st.status());
    auto row = st->Step();
    EXPECT_TRUE(row.ok() && *row);
    return st->Int(0);
  }

  Status Insert(const std::string& key) {
    IOM_ASSIGN_OR_RETURN(Statement st, db_->Prepare("INSERT INTO t (k) "
                                                    "VALUES (?1)",
                                                    "insert row"));
    st.BindText(1, key);
    return st.Run();
  }

  TempDir dir_;
  std::unique_ptr<Db> db_;
};

TEST_F(SqliteTest, UniqueViolationIsConflictNamingTheOperation) {
  ASSERT_OK(Insert("a"));
  Status status = Insert("a");
  EXPECT_EQ(status.code(), StatusCode::kConflict);
  EXPECT_NE(status.message().find("store: insert row: UNIQUE"),
            std::string::npos)
      << status.message();
  EXPECT_NE(status.message().find("[sqlite 2067]"), std::string::npos);
}

TEST_F(SqliteTest, FullDatabaseIsRetryableStorageFull) {
  ASSERT_OK(db_->Exec("PRAGMA max_page_count = 8", "limit pages"));
  auto st = db_->Prepare("INSERT INTO t (v) VALUES (?1)", "insert blob");
  ASSERT_OK(st.status());
  st->BindBlob(1, std::string(1 << 20, 'x'));
  Status status = st->Run();
  EXPECT_EQ(status.code(), StatusCode::kStorageFull) << status.ToString();
  EXPECT_TRUE(IsRetryable(status.code()));
}

TEST_F(SqliteTest, HeldWriteLockIsUnavailableAfterTimeout) {
  auto other = Db::Open(dir_.File("t.db"), DbOptions{.busy_timeout_ms = 20});
  ASSERT_OK(other.status());
  ASSERT_OK(db_->Begin(TxnMode::kImmediate));
  Status status = (*other)->Begin(TxnMode::kImmediate);
  EXPECT_EQ(status.code(), StatusCode::kUnavailable) << status.ToString();
  EXPECT_FALSE((*other)->InTransaction());
  db_->Rollback();
  EXPECT_OK((*other)->Begin(TxnMode::kImmediate));
  (*other)->Rollback();
}

TEST(SqliteErrors, GarbageFileIsDataLoss) {
  TempDir dir;
  std::ofstream(dir.File("bad.db")) << std::string(4096, 'z');
  auto db = Db::Open(dir.File("bad.db"), DbOptions{});
  Status status =
      db.ok() ? (*db)->PragmaInt("user_version").status() : db.status();
  EXPECT_EQ(status.code(), StatusCode::kDataLoss) << status.ToString();
}

TEST(SqliteErrors, MissingDirectoryIsFailedPrecondition) {
  TempDir dir;
  auto db = Db::Open(dir.File("no/such/dir/x.db"), DbOptions{});
  ASSERT_FALSE(db.ok());
  EXPECT_EQ(db.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(db.status().message().find("no/such/dir"), std::string::npos);
}

TEST(SqliteErrors, MapErrorCoversTheCodeFamilies) {
  EXPECT_EQ(MapError(10, "op", nullptr).code(), StatusCode::kStorageFull);
  EXPECT_EQ(MapError(10 | (4 << 8), "op", nullptr).code(),  // IOERR_SHORT_READ
            StatusCode::kStorageFull);
  EXPECT_EQ(MapError(5, "op", nullptr).code(), StatusCode::kUnavailable);
  EXPECT_EQ(MapError(6, "op", nullptr).code(), StatusCode::kUnavailable);
  EXPECT_EQ(MapError(11, "op", nullptr).code(), StatusCode::kDataLoss);
  EXPECT_EQ(MapError(26, "op", nullptr).code(), StatusCode::kDataLoss);
  EXPECT_EQ(MapError(19, "op", nullptr).code(), StatusCode::kConflict);
  EXPECT_EQ(MapError(1, "op", nullptr).code(), StatusCode::kInternal);
  EXPECT_EQ(
      MapError(1, "do thing", nullptr).message().rfind("store: do thing", 0),
      0u);
}

TEST_F(SqliteTest, SameStatementCanNestWhileBorrowed) {
  ASSERT_OK(Insert("a"));
  ASSERT_OK(Insert("b"));
  auto outer = db_->Prepare("SELECT k FROM t ORDER BY k", "scan");
  ASSERT_OK(outer.status());
  int rows = 0;
  for (;;) {
    auto row = outer->Step();
    ASSERT_OK(row.status());
    if (!*row) break;
    ++rows;
    auto inner = db_->Prepare("SELECT k FROM t ORDER BY k", "scan");
    ASSERT_OK(inner.status());
    auto inner_row = inner->Step();
    ASSERT_TRUE(inner_row.ok() && *inner_row);
    EXPECT_EQ(inner->Text(0), "a");
  }
  EXPECT_EQ(rows, 2);
}

TEST_F(SqliteTest, CachedStatementComesBackReset) {
  ASSERT_OK(Insert("a"));
  for (int i = 0; i < 3; ++i) {
    auto st = db_->Prepare("SELECT k FROM t WHERE k = ?1", "lookup");
    ASSERT_OK(st.status());
    if (i != 1) st->BindText(1, "a");
    auto row = st->Step();
    ASSERT_OK(row.status());
    // An unbound parameter is NULL: bindings do not leak between uses.
    EXPECT_EQ(*row, i != 1);
  }
}

TEST_F(SqliteTest, BadBindIsReportedByStep) {
  auto st = db_->Prepare("SELECT ?1", "bind");
  ASSERT_OK(st.status());
  st->BindInt(7, 1);
  EXPECT_EQ(st->Step().status().code(), StatusCode::kInternal);
}

TEST_F(SqliteTest, SyntaxErrorIsInternal) {
  EXPECT_EQ(db_->Prepare("SELEC 1", "typo").status().code(),
            StatusCode::kInternal);
  // The failed text does not poison the cache.
  EXPECT_EQ(db_->Prepare("SELEC 1", "typo").status().code(),
            StatusCode::kInternal);
}

TEST_F(SqliteTest, EmptyBlobIsNotNull) {
  auto ins = db_->Prepare("INSERT INTO t (k, v) VALUES ('e', ?1)", "insert");
  ASSERT_OK(ins.status());
  ins->BindBlob(1, "");
  ASSERT_OK(ins->Run());
  auto st = db_->Prepare("SELECT v IS NULL, length(v) FROM t", "read");
  ASSERT_OK(st.status());
  ASSERT_TRUE(*st->Step());
  EXPECT_EQ(st->Int(0), 0);
  EXPECT_EQ(st->Int(1), 0);
}

TEST_F(SqliteTest, TransactionCommitsOnOk) {
  ASSERT_OK(
      RunTransaction(*db_, TxnMode::kImmediate, [&] { return Insert("a"); }));
  EXPECT_FALSE(db_->InTransaction());
  EXPECT_EQ(Count(), 1);
}

TEST_F(SqliteTest, TransactionRollsBackOnError) {
  Status status = RunTransaction(*db_, TxnMode::kImmediate, [&]() -> Status {
    IOM_RETURN_IF_ERROR(Insert("a"));
    return NotFound("changed my mind");
  });
  EXPECT_EQ(status.code(), StatusCode::kNotFound);
  EXPECT_FALSE(db_->InTransaction());
  EXPECT_EQ(Count(), 0);
}

TEST_F(SqliteTest, TransactionRollsBackOnException) {
  Status status = RunTransaction(*db_, TxnMode::kImmediate, [&]() -> Status {
    IOM_RETURN_IF_ERROR(Insert("a"));
    throw std::runtime_error("boom");
  });
  EXPECT_EQ(status.code(), StatusCode::kInternal);
  EXPECT_NE(status.message().find("boom"), std::string::npos);
  EXPECT_EQ(Count(), 0);
}

}  // namespace
}  // namespace iom::store::sqlite
