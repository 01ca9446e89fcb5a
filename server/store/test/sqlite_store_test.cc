// SqliteStore's own behaviour, beyond the shared suite: backup files, the
// WAL checkpoint, another process's lock, bad options.
#include "server/store/sqlite_store.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "server/store/test/test_util.h"

namespace iom::store {
namespace {

using ::iom::store::testing::MakeEncounter;
using ::iom::store::testing::TempDir;

class SqliteStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto store =
        SqliteStore::Open({.path = dir_.File("iom.db"), .clock = &clock_});
    ASSERT_OK(store.status());
    store_ = std::move(store).value();
  }

  int64_t NewInstance(std::optional<std::string> label = std::nullopt) {
    int64_t id = 0;
    EXPECT_OK(store_->Write([&](WriteTxn& txn) -> Status {
      IOM_ASSIGN_OR_RETURN(id, txn.CreateInstance(label));
      return Status::Ok();
    }));
    return id;
  }

  TempDir dir_;
  FakeClock clock_;
  std::unique_ptr<SqliteStore> store_;
};

TEST_F(SqliteStoreTest, BackupIsAReadableCopy) {
  int64_t a = NewInstance("mug");
  ASSERT_OK(store_->Write([&](WriteTxn& txn) -> Status {
    ProcedureChange change;
    change.task = "door";
    change.procedure = Procedure({"push"});
    change.reason = "distilled";
    IOM_RETURN_IF_ERROR(txn.SetProcedure(a, change).status());
    return txn.InsertEncounter(MakeEncounter("door", "idem"), {"f0", "f1"})
        .status();
  }));
  const std::string copy = dir_.File("backup.db");
  ASSERT_OK(store_->Backup(copy));
  EXPECT_EQ(store_->Backup(copy).code(), StatusCode::kConflict);
  EXPECT_EQ(store_->Backup("").code(), StatusCode::kInvalidArgument);
  auto restored = SqliteStore::Open({.path = copy});
  ASSERT_OK(restored.status());
  EXPECT_EQ((*restored)->schema_version(), store_->schema_version());
  EXPECT_EQ(*(*restored)->IntegrityCheck(), "ok");
  EXPECT_OK((*restored)->Read([&](ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(InstanceRecord instance, txn.GetInstance(a));
    EXPECT_EQ(instance.label, "mug");
    EXPECT_EQ((*txn.GetProcedure(a, "door"))->procedure, Procedure({"push"}));
    IOM_ASSIGN_OR_RETURN(auto e, txn.FindEncounterByIdempotencyKey("idem"));
    EXPECT_EQ(txn.GetEncounterFrames(e->id)->size(), 2u);
    return Status::Ok();
  }));
}

TEST_F(SqliteStoreTest, CheckpointTruncatesTheWal) {
  for (int i = 0; i < 20; ++i) NewInstance();
  const std::string wal = dir_.File("iom.db-wal");
  ASSERT_TRUE(std::filesystem::exists(wal));
  EXPECT_GT(std::filesystem::file_size(wal), 0u);
  EXPECT_GT(store_->DatabaseSizeBytes(), 0);
  ASSERT_OK(store_->Checkpoint());
  EXPECT_EQ(std::filesystem::file_size(wal), 0u);
  EXPECT_EQ(
      store_->DatabaseSizeBytes(),
      static_cast<int64_t>(std::filesystem::file_size(dir_.File("iom.db"))));
}

TEST(SqliteStoreLocking, WriteIsUnavailableWhileAnotherProcessHoldsTheLock) {
  TempDir dir;
  auto store =
      SqliteStore::Open({.path = dir.File("iom.db"), .busy_timeout_ms = 20});
  ASSERT_OK(store.status());
  // Another connection stands in for another process (iomctl, a second
  // daemon) holding the write lock.
  auto other = sqlite::Db::Open(dir.File("iom.db"), sqlite::DbOptions{});
  ASSERT_OK(other.status());
  ASSERT_OK((*other)->Begin(sqlite::TxnMode::kImmediate));
  auto create = [](WriteTxn& txn) {
    return txn.CreateInstance(std::nullopt).status();
  };
  Status busy = (*store)->Write(create);
  EXPECT_EQ(busy.code(), StatusCode::kUnavailable) << busy.ToString();
  EXPECT_TRUE(IsRetryable(busy.code()));
  // Reads go on meanwhile, and writes resume once the lock is released.
  EXPECT_OK((*store)->Read(
      [](ReadTxn& txn) { return txn.ListInstances({}).status(); }));
  (*other)->Rollback();
  EXPECT_OK((*store)->Write(create));
}

TEST_F(SqliteStoreTest, OpenRejectsBadOptions) {
  EXPECT_EQ(SqliteStore::Open({}).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(SqliteStore::Open({.path = dir_.File("x.db"), .clock = nullptr})
                .status()
                .code(),
            StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace iom::store
