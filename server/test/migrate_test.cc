// `iomd migrate` as a user runs it (RunMigrate with real arguments and real
// SQLite directories): report and exit codes, re-run, mismatch, a target of
// a newer schema refused, passwords never printed.
#include "server/migrate.h"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "server/store/open_store.h"
#include "server/store/sqlite.h"

namespace iom::daemon {
namespace {

struct MigrateRun {
  int code = -1;
  std::string out, err;
};

MigrateRun Migrate(std::vector<std::string> args) {
  args.insert(args.begin(), "migrate");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  std::ostringstream out, err;
  MigrateRun run;
  run.code = RunMigrate(static_cast<int>(argv.size()), argv.data(), out, err);
  run.out = out.str();
  run.err = err.str();
  return run;
}

class MigrateTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ::unsetenv("IOM_DATABASE_URL");
    char tmpl[] = "/tmp/iom-migrate-test-XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    from_ = "sqlite:" + dir_ + "/from";
    to_ = "sqlite:" + dir_ + "/to";
    auto store = store::OpenStore({.database_url = from_});
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    Status s = (*store)->Write([](store::WriteTxn& txn) -> Status {
      IOM_ASSIGN_OR_RETURN(int64_t id, txn.CreateInstance("mug"));
      IOM_RETURN_IF_ERROR(txn.AddExplicitKey("object_key", "mug-7", id));
      IOM_RETURN_IF_ERROR(
          txn.AddKeyView(id, "desc", "\xff\xd8", std::nullopt).status());
      return txn.UpsertTask("door", "{}");
    });
    ASSERT_TRUE(s.ok()) << s.ToString();
  }
  void TearDown() override {
    ::unsetenv("IOM_DATABASE_URL");
    std::filesystem::remove_all(dir_);
  }

  std::string dir_, from_, to_;
};

TEST_F(MigrateTest, CopiesVerifiesAndReRunsAsANoOp) {
  MigrateRun first = Migrate({"--from", from_, "--to", to_});
  ASSERT_EQ(first.code, 0) << first.out << first.err;
  EXPECT_NE(first.out.find("instances"), std::string::npos) << first.out;
  EXPECT_NE(first.out.find("migrate: OK"), std::string::npos);
  EXPECT_EQ(first.out.find("MISMATCH"), std::string::npos);
  EXPECT_EQ(first.out.find(" 0 rows written"), std::string::npos);
  // --to from the environment, as a password-holding URL would come.
  ::setenv("IOM_DATABASE_URL", to_.c_str(), 1);
  MigrateRun again = Migrate({"--from", from_});
  ASSERT_EQ(again.code, 0) << again.out << again.err;
  EXPECT_NE(again.out.find(" 0 rows written"), std::string::npos) << again.out;
  MigrateRun verify = Migrate({"--from", from_, "--verify-only"});
  EXPECT_EQ(verify.code, 0) << verify.out << verify.err;
}

TEST_F(MigrateTest, ATargetRowTheSourceLacksIsAMismatchExitOne) {
  ASSERT_EQ(Migrate({"--from", from_, "--to", to_}).code, 0);
  {
    auto target = store::OpenStore({.database_url = to_});
    ASSERT_TRUE(target.ok());
    ASSERT_TRUE((*target)
                    ->Write([](store::WriteTxn& txn) {
                      return txn.UpsertTask("extra", "{}");
                    })
                    .ok());
  }
  MigrateRun run = Migrate({"--from", from_, "--to", to_});
  EXPECT_EQ(run.code, 1);
  EXPECT_NE(run.out.find("MISMATCH in tasks"), std::string::npos) << run.out;
}

TEST_F(MigrateTest, ATargetOfANewerSchemaIsRefusedAndLeftAlone) {
  std::filesystem::create_directories(dir_ + "/to");
  const std::string file = dir_ + "/to/iom.db";
  {
    ASSERT_TRUE(store::OpenStore({.database_url = to_}).ok());
    auto db = store::sqlite::Db::Open(file, store::sqlite::DbOptions{});
    ASSERT_TRUE(db.ok());
    ASSERT_TRUE((*db)->Exec("PRAGMA user_version = 999", "bump").ok());
  }
  MigrateRun run = Migrate({"--from", from_, "--to", to_});
  EXPECT_EQ(run.code, 1);
  EXPECT_NE(run.err.find("newer than this binary"), std::string::npos)
      << run.err;
  auto db = store::sqlite::Db::Open(file, store::sqlite::DbOptions{});
  ASSERT_TRUE(db.ok());
  EXPECT_EQ(*(*db)->PragmaInt("user_version"), 999);
}

TEST_F(MigrateTest, UsageErrorsExitTwoAndPasswordsAreNotPrinted) {
  EXPECT_EQ(Migrate({"--to", to_}).code, 2);      // no --from
  EXPECT_EQ(Migrate({"--from", from_}).code, 2);  // no --to
  EXPECT_EQ(Migrate({"--from", from_, "--to", from_}).code, 2);
  EXPECT_EQ(Migrate({"--from", "mysql://x", "--to", to_}).code, 1);
  // A source directory without a store is not created and "copied".
  MigrateRun missing =
      Migrate({"--from", "sqlite:" + dir_ + "/typo", "--to", to_});
  EXPECT_EQ(missing.code, 1);
  EXPECT_NE(missing.err.find("no store"), std::string::npos) << missing.err;
  EXPECT_FALSE(std::filesystem::exists(dir_ + "/typo"));
  // A target that cannot be opened: the error names it without its
  // password.
  MigrateRun run = Migrate(
      {"--from", from_, "--to", "postgresql://iom:s3cret@127.0.0.1:1/iom"});
  EXPECT_EQ(run.code, 1);
  EXPECT_NE(run.err.find("iom:<redacted>@127.0.0.1:1/iom"), std::string::npos)
      << run.err;
  EXPECT_EQ((run.out + run.err).find("s3cret"), std::string::npos);
}

}  // namespace
}  // namespace iom::daemon
