// Store under concurrent use: many writer threads, readers alongside them,
// and competing job claimers.
#include <gtest/gtest.h>

#include <atomic>
#include <functional>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "server/store/store.h"
#include "server/store/test/backends.h"
#include "server/store/test/test_util.h"

namespace iom::store {
namespace {

using ::iom::store::testing::MakeEncounter;

constexpr int kWriters = 8;
constexpr int kPerWriter = 200;

std::string Key(int writer, int i) {
  return "w" + std::to_string(writer) + "-" + std::to_string(i);
}

// Every encounter is written with its frames in one transaction, so a
// reader must never see one without the other.
Status CheckSnapshot(ReadTxn& txn, int64_t instance, int64_t* last_count) {
  IOM_ASSIGN_OR_RETURN(int64_t count, txn.CountEncounters(instance));
  if (count < *last_count) return Internal("encounter count went backwards");
  *last_count = count;
  IOM_ASSIGN_OR_RETURN(auto recent, txn.ListEncounters(instance, 5));
  for (const EncounterRecord& e : recent) {
    IOM_ASSIGN_OR_RETURN(auto frames, txn.GetEncounterFrames(e.id));
    if (static_cast<int64_t>(frames.size()) != e.frame_count) {
      return Internal("encounter without its frames");
    }
  }
  return Status::Ok();
}

// One writer thread: kPerWriter encounters, each with its frames and a job.
void WriteEncounters(Store& store, int writer, int64_t instance,
                     std::atomic<int>* errors) {
  for (int i = 0; i < kPerWriter; ++i) {
    EncounterRecord e = MakeEncounter("door", Key(writer, i));
    e.instance_id = instance;
    Status s = store.Write([&](WriteTxn& txn) -> Status {
      IOM_ASSIGN_OR_RETURN(int64_t id,
                           txn.InsertEncounter(e, {"frame0", "frame1"}));
      return txn.EnqueueJob("distill", id, 0).status();
    });
    if (!s.ok()) {
      ADD_FAILURE() << s.ToString();
      ++*errors;
    }
  }
}

// One reader thread: snapshot checks until the writers are done (and at
// least a few reads happened overall).
void ReadWhileWriting(Store& store, int64_t instance,
                      const std::atomic<bool>& writing, std::atomic<int>* reads,
                      std::atomic<int>* errors) {
  int64_t last_count = 0;
  while (writing.load() || reads->load() < 3) {
    Status s = store.Read([&](ReadTxn& txn) {
      return CheckSnapshot(txn, instance, &last_count);
    });
    if (!s.ok()) {
      ADD_FAILURE() << s.ToString();
      ++*errors;
      return;
    }
    ++*reads;
  }
}

class StoreConcurrency : public testing::BackendTest {
 protected:
  // Fewer read connections than reader threads: reads also wait for one.
  void SetUp() override {
    options_.read_connections = 2;
    BackendTest::SetUp();
  }
};

TEST_P(StoreConcurrency, ManyWritersAndReaders) {
  Store& store = *store_;
  int64_t instance = 0;
  ASSERT_OK(store.Write([&](WriteTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(instance, txn.CreateInstance(std::nullopt));
    return Status::Ok();
  }));

  std::atomic<int> errors{0}, reads{0};
  std::atomic<bool> writing{true};
  std::vector<std::thread> writers, readers;
  for (int w = 0; w < kWriters; ++w) {
    writers.emplace_back(WriteEncounters, std::ref(store), w, instance,
                         &errors);
  }
  for (int r = 0; r < 3; ++r) {  // one more reader thread than connections
    readers.emplace_back(ReadWhileWriting, std::ref(store), instance,
                         std::cref(writing), &reads, &errors);
  }
  for (auto& t : writers) t.join();
  writing = false;
  for (auto& t : readers) t.join();

  EXPECT_EQ(errors.load(), 0);
  EXPECT_OK(store.Read([&](ReadTxn& txn) -> Status {
    EXPECT_EQ(*txn.CountEncounters(instance), kWriters * kPerWriter);
    EXPECT_EQ(*txn.CountJobs(JobState::kQueued), kWriters * kPerWriter);
    for (int w = 0; w < kWriters; ++w) {
      for (int i = 0; i < kPerWriter; ++i) {
        IOM_ASSIGN_OR_RETURN(auto e,
                             txn.FindEncounterByIdempotencyKey(Key(w, i)));
        if (!e) return NotFound("lost " + Key(w, i));
      }
    }
    return Status::Ok();
  }));
  EXPECT_EQ(*store.IntegrityCheck(), "ok");
}

TEST_P(StoreConcurrency, EachJobIsClaimedOnce) {
  Store& store = *store_;
  constexpr int kJobs = 200;
  ASSERT_OK(store.Write([&](WriteTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(int64_t e,
                         txn.InsertEncounter(MakeEncounter("door"), {}));
    for (int i = 0; i < kJobs; ++i) {
      IOM_RETURN_IF_ERROR(txn.EnqueueJob("distill", e, i).status());
    }
    return Status::Ok();
  }));
  std::mutex mu;
  std::vector<int64_t> claimed;
  std::vector<std::thread> workers;
  for (int w = 0; w < 4; ++w) {
    workers.emplace_back([&] {
      for (;;) {
        std::optional<JobRecord> job;
        Status s = store.Write([&](WriteTxn& txn) -> Status {
          IOM_ASSIGN_OR_RETURN(job, txn.ClaimNextJob(kJobs));
          if (!job) return Status::Ok();
          return txn.FinishJob(job->id, JobState::kDone, "");
        });
        if (!s.ok()) {
          ADD_FAILURE() << s.ToString();
          return;
        }
        if (!job) return;
        std::lock_guard lock(mu);
        claimed.push_back(job->id);
      }
    });
  }
  for (auto& t : workers) t.join();
  EXPECT_EQ(claimed.size(), static_cast<size_t>(kJobs));
  EXPECT_EQ(std::set<int64_t>(claimed.begin(), claimed.end()).size(),
            static_cast<size_t>(kJobs));
  EXPECT_OK(store.Read([&](ReadTxn& txn) -> Status {
    EXPECT_EQ(*txn.CountJobs(JobState::kDone), kJobs);
    return Status::Ok();
  }));
}

IOM_INSTANTIATE_FOR_ALL_BACKENDS(StoreConcurrency);

}  // namespace
}  // namespace iom::store
