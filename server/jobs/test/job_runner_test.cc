#include "server/jobs/job_runner.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "server/store/sqlite_store.h"

namespace iom::jobs {
namespace {

class ScriptedHandler : public JobHandler {
 public:
  explicit ScriptedHandler(std::vector<Status> results)
      : results_(std::move(results)) {}
  Status Run(const store::JobRecord&) override {
    ++runs;
    Status s = results_.empty() ? Status::Ok() : results_.front();
    if (!results_.empty()) results_.erase(results_.begin());
    return s;
  }
  void GiveUp(const store::JobRecord&, const Status& last) override {
    gave_up_with = last;
  }
  int runs = 0;
  std::optional<Status> gave_up_with;

 private:
  std::vector<Status> results_;
};

class JobRunnerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("iom_jobs_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    store_ = *store::SqliteStore::Open(
        {.path = (dir_ / "iom.db").string(), .clock = &clock_});
    ASSERT_TRUE(
        store_
            ->Write([&](store::WriteTxn& txn) -> Status {
              store::EncounterRecord e;
              e.task = "microwave";
              e.body = "{}";
              IOM_ASSIGN_OR_RETURN(encounter_, txn.InsertEncounter(e, {}));
              IOM_ASSIGN_OR_RETURN(
                  job_, txn.EnqueueJob("distill", encounter_, clock_.NowMs()));
              return Status::Ok();
            })
            .ok());
  }
  void TearDown() override {
    store_.reset();
    std::filesystem::remove_all(dir_);
  }
  store::JobRecord Job() {
    store::JobRecord out;
    EXPECT_TRUE(store_
                    ->Read([&](store::ReadTxn& txn) -> Status {
                      IOM_ASSIGN_OR_RETURN(out, txn.GetJob(job_));
                      return Status::Ok();
                    })
                    .ok());
    return out;
  }

  FakeClock clock_;
  std::filesystem::path dir_;
  std::unique_ptr<store::Store> store_;
  int64_t encounter_ = 0;
  int64_t job_ = 0;
};

TEST_F(JobRunnerTest, RetryableFailuresBackOffThenSucceed) {
  auto handler = std::make_unique<ScriptedHandler>(
      std::vector<Status>{Unavailable("vlm down"), Unavailable("vlm down")});
  ScriptedHandler* h = handler.get();
  JobRunner runner(store_.get(), &clock_,
                   {.max_attempts = 5, .backoff_initial_ms = 1000});
  runner.Register("distill", std::move(handler));
  EXPECT_TRUE(*runner.RunOnce());
  EXPECT_EQ(Job().state, store::JobState::kQueued);
  EXPECT_FALSE(*runner.RunOnce());  // not due before the backoff
  clock_.AdvanceMs(1000);
  EXPECT_TRUE(*runner.RunOnce());
  clock_.AdvanceMs(1999);
  EXPECT_FALSE(*runner.RunOnce());  // backoff doubled
  clock_.AdvanceMs(1);
  EXPECT_TRUE(*runner.RunOnce());
  EXPECT_EQ(Job().state, store::JobState::kDone);
  EXPECT_EQ(h->runs, 3);
  EXPECT_EQ(runner.retried(), 2);
}

TEST_F(JobRunnerTest, GivesUpAfterMaxAttemptsAndTellsTheHandler) {
  auto handler = std::make_unique<ScriptedHandler>(
      std::vector<Status>(5, Status(StatusCode::kDeadlineExceeded, "slow")));
  ScriptedHandler* h = handler.get();
  JobRunner runner(store_.get(), &clock_,
                   {.max_attempts = 3, .backoff_initial_ms = 10});
  runner.Register("distill", std::move(handler));
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(*runner.RunOnce());
    clock_.AdvanceMs(1000);
  }
  EXPECT_FALSE(*runner.RunOnce());
  EXPECT_EQ(Job().state, store::JobState::kFailed);
  ASSERT_TRUE(h->gave_up_with.has_value());
  EXPECT_EQ(h->gave_up_with->code(), StatusCode::kDeadlineExceeded);
}

TEST_F(JobRunnerTest, PermanentErrorsAreGivenUpAtOnce) {
  auto handler = std::make_unique<ScriptedHandler>(
      std::vector<Status>{InvalidArgument("bad frames")});
  ScriptedHandler* h = handler.get();
  JobRunner runner(store_.get(), &clock_, {});
  runner.Register("distill", std::move(handler));
  EXPECT_TRUE(*runner.RunOnce());
  EXPECT_EQ(Job().state, store::JobState::kFailed);
  EXPECT_TRUE(h->gave_up_with.has_value());
}

TEST_F(JobRunnerTest, InterruptedJobsResumeAtStart) {
  // A crash mid-job leaves it running; Start() puts it back in the queue and
  // the worker threads run it.
  ASSERT_TRUE(store_
                  ->Write([&](store::WriteTxn& txn) -> Status {
                    return txn.ClaimNextJob(clock_.NowMs()).status();
                  })
                  .ok());
  ASSERT_EQ(Job().state, store::JobState::kRunning);
  auto handler = std::make_unique<ScriptedHandler>(std::vector<Status>{});
  JobRunner runner(store_.get(), &clock_, {.poll_interval_ms = 10});
  runner.Register("distill", std::move(handler));
  ASSERT_TRUE(runner.Start().ok());
  for (int i = 0; i < 500 && Job().state != store::JobState::kDone; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  runner.Stop();
  EXPECT_EQ(Job().state, store::JobState::kDone);
  EXPECT_EQ(Job().attempts, 2);
}

}  // namespace
}  // namespace iom::jobs
