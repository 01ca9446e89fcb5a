// OpenStore and the database URL: parsing, redaction, and opening the
// SQLite backend by URL.
#include "server/store/open_store.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "server/store/test/test_util.h"

namespace iom::store {
namespace {

using ::iom::store::testing::TempDir;

TEST(DatabaseUrl, ParsesBothSchemes) {
  ASSERT_OK_AND_ASSIGN(DatabaseUrl sqlite, ParseDatabaseUrl("sqlite:./data"));
  EXPECT_EQ(sqlite.kind, DatabaseUrl::Kind::kSqlite);
  EXPECT_EQ(sqlite.sqlite_dir, "./data");
  for (const char* url : {"postgresql://iom@db:5432/iom", "postgres://db/x"}) {
    ASSERT_OK_AND_ASSIGN(DatabaseUrl pg, ParseDatabaseUrl(url));
    EXPECT_EQ(pg.kind, DatabaseUrl::Kind::kPostgresql);
    EXPECT_EQ(pg.url, url);
  }
}

TEST(DatabaseUrl, BadUrlsNameTheOptionAndHideThePassword) {
  for (const char* url :
       {"", "sqlite:", "./data", "mysql://u:hunter2@db/iom", "sqlite"}) {
    auto parsed = ParseDatabaseUrl(url);
    ASSERT_EQ(parsed.status().code(), StatusCode::kInvalidArgument) << url;
    EXPECT_NE(parsed.status().message().find("database-url"),
              std::string::npos);
    EXPECT_EQ(parsed.status().message().find("hunter2"), std::string::npos);
  }
}

TEST(DatabaseUrl, RedactsPasswordsOnly) {
  EXPECT_EQ(RedactDatabaseUrl("postgresql://iom:s3cret@db:5432/iom"),
            "postgresql://iom:<redacted>@db:5432/iom");
  EXPECT_EQ(RedactDatabaseUrl("postgresql://iom@db/iom?sslmode=require"),
            "postgresql://iom@db/iom?sslmode=require");
  EXPECT_EQ(RedactDatabaseUrl(
                "postgresql://db/iom?user=iom&password=s3cret&sslmode=off"),
            "postgresql://db/iom?user=iom&password=<redacted>&sslmode=off");
  EXPECT_EQ(RedactDatabaseUrl("postgres://a:p%40ss@h1,h2:6543/d?password=x"),
            "postgres://a:<redacted>@h1,h2:6543/d?password=<redacted>");
  // An unencoded '@' in the password: the whole user info up to the last
  // '@' counts as the password.
  EXPECT_EQ(RedactDatabaseUrl("postgresql://u:p@ss@db/iom"),
            "postgresql://u:<redacted>@db/iom");
  EXPECT_EQ(RedactDatabaseUrl("sqlite:/var/lib/iom"), "sqlite:/var/lib/iom");
}

TEST(OpenStore, SqliteUrlCreatesTheDirectoryAndReopensTheSameFile) {
  TempDir dir;
  const std::string data = dir.File("nested/data");
  FakeClock clock;
  int64_t id = 0;
  {
    ASSERT_OK_AND_ASSIGN(
        std::unique_ptr<Store> store,
        OpenStore({.database_url = "sqlite:" + data, .clock = &clock}));
    ASSERT_OK(store->Write([&](WriteTxn& txn) -> Status {
      IOM_ASSIGN_OR_RETURN(id, txn.CreateInstance("mug"));
      return Status::Ok();
    }));
  }
  EXPECT_TRUE(std::filesystem::exists(data + "/iom.db"));
  ASSERT_OK_AND_ASSIGN(
      std::unique_ptr<Store> store,
      OpenStore({.database_url = "sqlite:" + data, .clock = &clock}));
  EXPECT_OK(store->Read([&](ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(InstanceRecord instance, txn.GetInstance(id));
    EXPECT_EQ(instance.label, "mug");
    return Status::Ok();
  }));
}

TEST(OpenStore, BadUrlIsInvalidArgument) {
  EXPECT_EQ(OpenStore({.database_url = "file:/tmp/x"}).status().code(),
            StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace iom::store
