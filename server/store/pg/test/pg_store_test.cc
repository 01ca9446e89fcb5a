// PgStore behaviour that only a shared database has, on the real cluster:
// two stores on one database stand for two iomd replicas. The backend-
// agnostic guarantees are checked by the shared suite (server/store/test,
// the Postgresql backend entry).
#include <gtest/gtest.h>

#include <atomic>
#include <set>
#include <thread>
#include <vector>

#include "server/store/pg/store.h"
#include "server/store/pg/test/pg_test_db.h"
#include "server/store/test/test_util.h"

namespace iom::store::pg {
namespace {

using testing::TestDatabase;

class PgStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    StatusOr<TestDatabase> db = TestDatabase::Create();
    ASSERT_TRUE(db.ok()) << db.status().ToString();
    db_.emplace(std::move(*db));
    ASSERT_OK_AND_ASSIGN(a_, OpenReplica("replica-a"));
    ASSERT_OK_AND_ASSIGN(b_, OpenReplica("replica-b"));
  }

  StatusOr<std::unique_ptr<PgStore>> OpenReplica(const std::string& id) {
    return PgStore::Open({.conn = {.url = db_->url()},
                          .pool_size = 4,
                          .lease = {.replica_id = id, .lease_ms = 60'000},
                          .clock = &clock_});
  }

  // An encounter with a job of `kind`, through `store`.
  int64_t EnqueueOne(Store& store, const std::string& kind) {
    int64_t job = 0;
    EXPECT_OK(store.Write([&](WriteTxn& txn) -> Status {
      EncounterRecord e;
      e.task = "door";
      e.body = "{}";
      IOM_ASSIGN_OR_RETURN(int64_t id, txn.InsertEncounter(e, {}));
      IOM_ASSIGN_OR_RETURN(job, txn.EnqueueJob(kind, id, clock_.NowMs()));
      return Status::Ok();
    }));
    return job;
  }

  std::optional<JobRecord> Claim(Store& store) {
    std::optional<JobRecord> job;
    EXPECT_OK(store.Write([&](WriteTxn& txn) -> Status {
      IOM_ASSIGN_OR_RETURN(job, txn.ClaimNextJob(clock_.NowMs(), {}));
      return Status::Ok();
    }));
    return job;
  }

  int64_t Requeue(Store& store) {
    int64_t n = -1;
    EXPECT_OK(store.Write([&](WriteTxn& txn) -> Status {
      IOM_ASSIGN_OR_RETURN(n, txn.RequeueRunningJobs({}));
      return Status::Ok();
    }));
    return n;
  }

  FakeClock clock_;
  std::optional<TestDatabase> db_;
  std::unique_ptr<PgStore> a_;
  std::unique_ptr<PgStore> b_;
};

TEST_F(PgStoreTest, ARequeueDoesNotStealAJobALiveReplicaHolds) {
  const int64_t job = EnqueueOne(*a_, "distill");
  std::optional<JobRecord> claimed = Claim(*a_);
  ASSERT_TRUE(claimed.has_value());
  EXPECT_EQ(claimed->id, job);
  EXPECT_EQ(Requeue(*b_), 0);  // B restarting leaves A's job alone
  clock_.AdvanceMs(30'000);
  EXPECT_OK(a_->Write([&](WriteTxn& txn) {
    return txn.SetJobProgress(job, 1);  // renews A's lease
  }));
  clock_.AdvanceMs(45'000);  // past the first lease, within the renewed one
  EXPECT_EQ(Requeue(*b_), 0);
  clock_.AdvanceMs(20'000);  // A went silent: its lease ran out
  EXPECT_EQ(Requeue(*b_), 1);
  std::optional<JobRecord> again = Claim(*b_);
  ASSERT_TRUE(again.has_value());
  EXPECT_EQ(again->id, job);
  EXPECT_EQ(again->attempts, 2);
  EXPECT_EQ(again->progress, 1);
}

TEST_F(PgStoreTest, AReplicaRestartingRequeuesItsOwnJobsAtOnce) {
  EnqueueOne(*a_, "distill");
  ASSERT_TRUE(Claim(*a_).has_value());
  a_.reset();  // killed mid-job
  ASSERT_OK_AND_ASSIGN(a_, OpenReplica("replica-a"));
  EXPECT_EQ(Requeue(*a_), 1);
}

TEST_F(PgStoreTest, ConcurrentClaimsTakeEachJobOnce) {
  constexpr int kJobs = 12;
  for (int i = 0; i < kJobs; ++i) EnqueueOne(*a_, "distill");
  std::mutex mu;
  std::vector<int64_t> claimed;
  std::vector<std::thread> threads;
  for (PgStore* store : {a_.get(), b_.get(), a_.get(), b_.get()}) {
    threads.emplace_back([&, store] {
      for (;;) {
        std::optional<JobRecord> job = Claim(*store);
        if (!job) return;
        std::lock_guard lock(mu);
        claimed.push_back(job->id);
      }
    });
  }
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(claimed.size(), static_cast<size_t>(kJobs));
  EXPECT_EQ(std::set<int64_t>(claimed.begin(), claimed.end()).size(),
            static_cast<size_t>(kJobs));
}

// What server/memory does for a new object_key: look it up, else create
// the instance and name it. Two replicas racing end with one instance.
TEST_F(PgStoreTest, TwoReplicasCreatingTheSameInstanceEndWithOne) {
  constexpr int kRounds = 6;
  for (int round = 0; round < kRounds; ++round) {
    const std::string key = "mug-" + std::to_string(round);
    std::atomic<int> go{0};
    std::vector<int64_t> ids(2, 0);
    std::vector<Status> results(2);
    std::vector<std::thread> threads;
    std::vector<PgStore*> stores = {a_.get(), b_.get()};
    for (int r = 0; r < 2; ++r) {
      threads.emplace_back([&, r] {
        go.fetch_add(1);
        while (go.load() < 2) std::this_thread::yield();
        results[r] = stores[r]->Write([&](WriteTxn& txn) -> Status {
          ids[r] = 0;
          IOM_ASSIGN_OR_RETURN(
              std::optional<int64_t> found,
              txn.FindInstanceByExplicitKey("object_key", key));
          if (found) {
            ids[r] = *found;
            return Status::Ok();
          }
          IOM_ASSIGN_OR_RETURN(ids[r], txn.CreateInstance(std::nullopt));
          return txn.AddExplicitKey("object_key", key, ids[r]);
        });
      });
    }
    for (std::thread& t : threads) t.join();
    EXPECT_OK(results[0]);
    EXPECT_OK(results[1]);
    EXPECT_EQ(ids[0], ids[1]) << key;
  }
  EXPECT_OK(a_->Read([&](ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(InstancePage page, txn.ListInstances({}));
    EXPECT_EQ(page.instances.size(), static_cast<size_t>(kRounds));
    return Status::Ok();
  }));
}

TEST_F(PgStoreTest, IdempotencyKeysAreUniqueAcrossReplicas) {
  auto insert = [&](Store& store) {
    return store.Write([&](WriteTxn& txn) -> Status {
      EncounterRecord e;
      e.task = "door";
      e.body = "{}";
      e.idempotency_key = "robot-1:42";
      return txn.InsertEncounter(e, {"frame"}).status();
    });
  };
  EXPECT_OK(insert(*a_));
  EXPECT_EQ(insert(*b_).code(), StatusCode::kConflict);
}

TEST_F(PgStoreTest, ReadsAndWritesSurviveTerminatedConnections) {
  EXPECT_OK(
      a_->Write([&](WriteTxn& txn) { return txn.UpsertTask("door", "{}"); }));
  // Every session of the test database goes, as on a server restart: the
  // pooled connections are stale, and the next calls reconnect.
  StatusOr<std::unique_ptr<Conn>> admin = Conn::Open({.url = db_->admin_url()});
  ASSERT_TRUE(admin.ok()) << admin.status().ToString();
  ASSERT_TRUE((*admin)
                  ->Exec("SELECT pg_terminate_backend(pid) FROM "
                         "pg_stat_activity WHERE datname = $1::text",
                         {Param::Text(db_->name())}, "terminate")
                  .ok());
  EXPECT_OK(a_->Read([&](ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(TaskRecord task, txn.GetTask("door"));
    EXPECT_EQ(task.json, "{}");
    return Status::Ok();
  }));
  EXPECT_OK(a_->Write(
      [&](WriteTxn& txn) { return txn.UpsertTask("door", "{\"v\":2}"); }));
}

TEST_F(PgStoreTest, IgnoredStatementFailureIsNotReportedCommitted) {
  Status status = a_->Write([&](WriteTxn& txn) -> Status {
    IOM_RETURN_IF_ERROR(txn.CreateInstance(std::nullopt).status());
    // PostgreSQL refuses text that is not UTF-8, and aborts the
    // transaction; a callback ignoring that must not see OK.
    EXPECT_FALSE(txn.UpsertTask("bad\xff", "{}").ok());
    return Status::Ok();
  });
  EXPECT_EQ(status.code(), StatusCode::kInternal) << status.ToString();
  EXPECT_OK(a_->Read([&](ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(InstancePage page, txn.ListInstances({}));
    EXPECT_TRUE(page.instances.empty());
    return Status::Ok();
  }));
}

TEST_F(PgStoreTest, NewerSchemaIsRefused) {
  StatusOr<std::unique_ptr<Conn>> conn = Conn::Open({.url = db_->url()});
  ASSERT_TRUE(conn.ok());
  ASSERT_TRUE(
      (*conn)->Run("UPDATE iom_schema SET version = version + 1", "bump").ok());
  StatusOr<std::unique_ptr<PgStore>> store = OpenReplica("replica-c");
  EXPECT_EQ(store.status().code(), StatusCode::kFailedPrecondition);
}

TEST_F(PgStoreTest, BackupPointsToPgDump) {
  Status status = a_->Backup("/tmp/never-written");
  EXPECT_EQ(status.code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(status.message().find("pg_dump"), std::string::npos);
  EXPECT_EQ(a_->IntegrityCheck().value(), "ok");
  EXPECT_GT(a_->DatabaseSizeBytes(), 0);
}

}  // namespace
}  // namespace iom::store::pg
