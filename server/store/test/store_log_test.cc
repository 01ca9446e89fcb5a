// Store: encounters (with idempotency keys and frames), recalls and the
// durable job queue.
#include <gtest/gtest.h>

#include <cmath>

#include "server/store/store.h"
#include "server/store/test/backends.h"
#include "server/store/test/test_util.h"

namespace iom::store {
namespace {

using ::iom::store::testing::MakeEncounter;

class StoreLogTest : public testing::BackendTest {
 protected:
  int64_t Insert(const EncounterRecord& e,
                 const std::vector<std::string>& frames = {}) {
    int64_t id = 0;
    EXPECT_OK(store_->Write([&](WriteTxn& txn) -> Status {
      IOM_ASSIGN_OR_RETURN(id, txn.InsertEncounter(e, frames));
      return Status::Ok();
    }));
    return id;
  }

  int64_t NewInstance() {
    int64_t id = 0;
    EXPECT_OK(store_->Write([&](WriteTxn& txn) -> Status {
      IOM_ASSIGN_OR_RETURN(id, txn.CreateInstance(std::nullopt));
      return Status::Ok();
    }));
    return id;
  }
};

TEST_P(StoreLogTest, EncounterRoundTrip) {
  int64_t instance = NewInstance();
  EncounterRecord e = MakeEncounter("microwave", "req-1");
  e.recall_id = 5;
  e.instance_id = instance;
  e.distillation = DistillationState::kDone;
  e.procedure = Procedure{"release-latch", "open-door"};
  e.detail = "rule distiller";
  e.frame_count = 99;  // ignored: the store counts the frames it keeps
  const std::string jpeg("\xff\xd8\xff\x00\x01", 5);
  int64_t id = Insert(e, {jpeg, "second", ""});
  EXPECT_OK(store_->Read([&](ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(EncounterRecord got, txn.GetEncounter(id));
    EXPECT_EQ(got.id, id);
    EXPECT_EQ(got.idempotency_key, "req-1");
    EXPECT_EQ(got.task, "microwave");
    EXPECT_EQ(got.robot_id, "robot-1");
    EXPECT_EQ(got.recall_id, 5);
    EXPECT_EQ(got.instance_id, instance);
    EXPECT_EQ(got.body, e.body);
    EXPECT_EQ(got.distillation, DistillationState::kDone);
    EXPECT_EQ(got.procedure, e.procedure);
    EXPECT_EQ(got.detail, "rule distiller");
    EXPECT_EQ(got.frame_count, 3);
    EXPECT_EQ(got.created_at, clock_.NowMs());
    EXPECT_EQ(got.updated_at, clock_.NowMs());
    IOM_ASSIGN_OR_RETURN(auto frames, txn.GetEncounterFrames(id));
    EXPECT_EQ(frames, std::vector<std::string>({jpeg, "second", ""}));
    IOM_ASSIGN_OR_RETURN(auto found,
                         txn.FindEncounterByIdempotencyKey("req-1"));
    EXPECT_EQ(found->id, id);
    EXPECT_FALSE(txn.FindEncounterByIdempotencyKey("req-2")->has_value());
    EXPECT_EQ(txn.GetEncounter(id + 1).status().code(), StatusCode::kNotFound);
    EXPECT_TRUE(txn.GetEncounterFrames(id + 1)->empty());
    return Status::Ok();
  }));
}

TEST_P(StoreLogTest, DuplicateIdempotencyKeyConflictsAndWritesNothing) {
  int64_t first = Insert(MakeEncounter("door", "same"), {"a"});
  Status status = store_->Write([&](WriteTxn& txn) -> Status {
    IOM_RETURN_IF_ERROR(txn.CreateInstance("side effect").status());
    return txn.InsertEncounter(MakeEncounter("door", "same"), {"b"}).status();
  });
  EXPECT_EQ(status.code(), StatusCode::kConflict);
  EXPECT_NE(status.message().find(std::to_string(first)), std::string::npos);
  // Encounters without a key never collide.
  Insert(MakeEncounter("door"));
  Insert(MakeEncounter("door"));
  EXPECT_OK(store_->Read([&](ReadTxn& txn) -> Status {
    EXPECT_TRUE(txn.ListInstances({})->instances.empty());
    EXPECT_EQ(*txn.GetEncounterFrames(first), std::vector<std::string>{"a"});
    EXPECT_EQ(txn.GetEncounter(first + 3).status().code(),
              StatusCode::kNotFound);
    return Status::Ok();
  }));
}

TEST_P(StoreLogTest, EncounterUpdates) {
  int64_t instance = NewInstance();
  int64_t id = Insert(MakeEncounter("door"));
  clock_.AdvanceMs(250);
  ASSERT_OK(store_->Write([&](WriteTxn& txn) -> Status {
    IOM_RETURN_IF_ERROR(txn.SetEncounterInstance(id, instance));
    return txn.UpdateEncounterDistillation(id, DistillationState::kFailed,
                                           std::nullopt, "vlm timeout");
  }));
  EXPECT_OK(store_->Read([&](ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(EncounterRecord got, txn.GetEncounter(id));
    EXPECT_EQ(got.instance_id, instance);
    EXPECT_EQ(got.distillation, DistillationState::kFailed);
    EXPECT_FALSE(got.procedure.has_value());
    EXPECT_EQ(got.detail, "vlm timeout");
    EXPECT_EQ(got.updated_at, clock_.NowMs());
    EXPECT_LT(got.created_at, got.updated_at);
    return Status::Ok();
  }));
  ASSERT_OK(store_->Write([&](WriteTxn& txn) {
    return txn.UpdateEncounterDistillation(id, DistillationState::kDone,
                                           Procedure{"push"}, "");
  }));
  EXPECT_OK(store_->Read([&](ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(EncounterRecord got, txn.GetEncounter(id));
    EXPECT_EQ(got.procedure, Procedure{"push"});
    return Status::Ok();
  }));
  EXPECT_OK(store_->Write([&](WriteTxn& txn) -> Status {
    EXPECT_EQ(txn.SetEncounterInstance(id, instance + 1).code(),
              StatusCode::kNotFound);
    EXPECT_EQ(txn.SetEncounterInstance(id + 1, instance).code(),
              StatusCode::kNotFound);
    EXPECT_EQ(txn.UpdateEncounterDistillation(id + 1, DistillationState::kDone,
                                              std::nullopt, "")
                  .code(),
              StatusCode::kNotFound);
    EncounterRecord orphan = MakeEncounter("door");
    orphan.instance_id = instance + 1;
    EXPECT_EQ(txn.InsertEncounter(orphan, {}).status().code(),
              StatusCode::kNotFound);
    EXPECT_EQ(txn.InsertEncounter(MakeEncounter(""), {}).status().code(),
              StatusCode::kInvalidArgument);
    return txn.SetEncounterInstance(id, std::nullopt);
  }));
}

TEST_P(StoreLogTest, ListAndCountEncountersOfAnInstance) {
  int64_t a = NewInstance();
  int64_t b = NewInstance();
  std::vector<int64_t> ids;
  for (int i = 0; i < 4; ++i) {
    EncounterRecord e = MakeEncounter(i % 2 ? "door" : "microwave");
    e.instance_id = a;
    ids.push_back(Insert(e));
  }
  EncounterRecord other = MakeEncounter("door");
  other.instance_id = b;
  Insert(other);
  EXPECT_OK(store_->Read([&](ReadTxn& txn) -> Status {
    EXPECT_EQ(*txn.CountEncounters(a), 4);
    EXPECT_EQ(*txn.CountEncounters(b), 1);
    EXPECT_EQ(*txn.CountEncounters(b + 1), 0);
    IOM_ASSIGN_OR_RETURN(auto recent, txn.ListEncounters(a, 3));
    TXN_ASSERT(recent.size() == 3u);
    EXPECT_EQ(recent[0].id, ids[3]);  // newest first
    EXPECT_EQ(recent[2].id, ids[1]);
    return Status::Ok();
  }));
}

TEST_P(StoreLogTest, RecallRoundTrip) {
  RecallRecord r;
  r.task = "bottle";
  r.robot_id = "arm-2";
  r.instance_id = 17;
  r.hit = true;
  r.kind = RecallKind::kRecalled;
  r.procedure = {"rotate-cap", "rotate-cap", "lift-cap"};
  r.confidence = 0.875;
  r.candidates = {{17, 0.875}, {4, 0.5}};
  r.detail = "verified 42 inliers";
  int64_t hit = 0, miss = 0;
  ASSERT_OK(store_->Write([&](WriteTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(hit, txn.InsertRecall(r));
    RecallRecord probe;
    probe.task = "bottle";
    probe.procedure = {"rotate-cap"};
    probe.candidates = {{3, std::nan("")}};
    IOM_ASSIGN_OR_RETURN(miss, txn.InsertRecall(probe));
    return Status::Ok();
  }));
  EXPECT_OK(store_->Read([&](ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(RecallRecord got, txn.GetRecall(hit));
    EXPECT_EQ(got.id, hit);
    EXPECT_EQ(got.task, "bottle");
    EXPECT_EQ(got.robot_id, "arm-2");
    EXPECT_EQ(got.instance_id, 17);
    EXPECT_TRUE(got.hit);
    EXPECT_EQ(got.kind, RecallKind::kRecalled);
    EXPECT_EQ(got.procedure, r.procedure);
    EXPECT_DOUBLE_EQ(got.confidence, 0.875);
    TXN_ASSERT(got.candidates.size() == 2u);
    EXPECT_EQ(got.candidates[1].instance_id, 4);
    EXPECT_DOUBLE_EQ(got.candidates[1].score, 0.5);
    EXPECT_EQ(got.detail, r.detail);
    EXPECT_EQ(got.created_at, clock_.NowMs());
    IOM_ASSIGN_OR_RETURN(RecallRecord probe, txn.GetRecall(miss));
    EXPECT_FALSE(probe.hit);
    EXPECT_EQ(probe.kind, RecallKind::kProbe);
    EXPECT_FALSE(probe.instance_id.has_value());
    EXPECT_TRUE(std::isnan(probe.candidates[0].score));
    EXPECT_EQ(txn.GetRecall(miss + 1).status().code(), StatusCode::kNotFound);
    return Status::Ok();
  }));
}

TEST_P(StoreLogTest, JobsAreClaimedWhenDueInOrder) {
  int64_t e1 = Insert(MakeEncounter("door"));
  int64_t e2 = Insert(MakeEncounter("door"));
  const int64_t now = clock_.NowMs();
  int64_t later = 0, soon = 0, sooner = 0;
  ASSERT_OK(store_->Write([&](WriteTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(later, txn.EnqueueJob("distill", e1, now + 1000));
    IOM_ASSIGN_OR_RETURN(soon, txn.EnqueueJob("distill", e2, now));
    IOM_ASSIGN_OR_RETURN(sooner, txn.EnqueueJob("distill", e1, now - 5));
    EXPECT_EQ(txn.EnqueueJob("distill", e2 + 1, now).status().code(),
              StatusCode::kNotFound);
    EXPECT_EQ(txn.EnqueueJob("", e2, now).status().code(),
              StatusCode::kInvalidArgument);
    return Status::Ok();
  }));
  std::vector<int64_t> claimed;
  ASSERT_OK(store_->Write([&](WriteTxn& txn) -> Status {
    for (;;) {
      IOM_ASSIGN_OR_RETURN(std::optional<JobRecord> job, txn.ClaimNextJob(now));
      if (!job) return Status::Ok();
      EXPECT_EQ(job->state, JobState::kRunning);
      EXPECT_EQ(job->attempts, 1);
      EXPECT_EQ(job->kind, "distill");
      claimed.push_back(job->id);
    }
  }));
  EXPECT_EQ(claimed, std::vector<int64_t>({sooner, soon}));
  EXPECT_OK(store_->Read([&](ReadTxn& txn) -> Status {
    EXPECT_EQ(*txn.CountJobs(JobState::kRunning), 2);
    EXPECT_EQ(*txn.CountJobs(JobState::kQueued), 1);
    IOM_ASSIGN_OR_RETURN(auto latest, txn.FindJobForEncounter(e1));
    EXPECT_EQ(latest->id, sooner);
    EXPECT_FALSE(txn.FindJobForEncounter(e2 + 1)->has_value());
    IOM_ASSIGN_OR_RETURN(JobRecord job, txn.GetJob(later));
    EXPECT_EQ(job.state, JobState::kQueued);
    EXPECT_EQ(job.next_run_at, now + 1000);
    EXPECT_EQ(job.encounter_id, e1);
    EXPECT_EQ(job.created_at, now);
    EXPECT_EQ(txn.GetJob(later + 10).status().code(), StatusCode::kNotFound);
    return Status::Ok();
  }));
}

TEST_P(StoreLogTest, JobsAreClaimedByKindAndKeepTheirProgress) {
  int64_t e1 = Insert(MakeEncounter("door"));
  const int64_t now = clock_.NowMs();
  int64_t distill = 0, views = 0;
  ASSERT_OK(store_->Write([&](WriteTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(distill, txn.EnqueueJob("distill", e1, now - 5));
    IOM_ASSIGN_OR_RETURN(views, txn.EnqueueJob("key_views", e1, now));
    return Status::Ok();
  }));
  ASSERT_OK(store_->Write([&](WriteTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(std::optional<JobRecord> job,
                         txn.ClaimNextJob(now, {"key_views"}));
    EXPECT_EQ(job->id, views);
    EXPECT_EQ(job->progress, 0);
    IOM_RETURN_IF_ERROR(txn.SetJobProgress(views, 4));
    EXPECT_FALSE(txn.ClaimNextJob(now, {"key_views"})->has_value());
    // Another kind's runner restarting leaves this one's job running.
    IOM_ASSIGN_OR_RETURN(int64_t requeued, txn.RequeueRunningJobs({"distill"}));
    EXPECT_EQ(requeued, 0);
    IOM_ASSIGN_OR_RETURN(requeued, txn.RequeueRunningJobs({"key_views"}));
    EXPECT_EQ(requeued, 1);
    return Status::Ok();
  }));
  EXPECT_OK(store_->Read([&](ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(JobRecord job, txn.GetJob(views));
    EXPECT_EQ(job.progress, 4);
    EXPECT_EQ(job.state, JobState::kQueued);
    IOM_ASSIGN_OR_RETURN(auto found, txn.FindJobForEncounter(e1, "distill"));
    EXPECT_EQ(found->id, distill);
    IOM_ASSIGN_OR_RETURN(found, txn.FindJobForEncounter(e1));
    EXPECT_EQ(found->id, views);
    return Status::Ok();
  }));
}

TEST_P(StoreLogTest, JobsRescheduleFinishAndRequeue) {
  int64_t e = Insert(MakeEncounter("door"));
  const int64_t now = clock_.NowMs();
  int64_t a = 0, b = 0;
  ASSERT_OK(store_->Write([&](WriteTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(a, txn.EnqueueJob("distill", e, now));
    IOM_ASSIGN_OR_RETURN(b, txn.EnqueueJob("distill", e, now));
    IOM_RETURN_IF_ERROR(txn.ClaimNextJob(now).status());
    IOM_RETURN_IF_ERROR(txn.RescheduleJob(a, now + 500, "vlm 503"));
    // Not due yet: the next claim takes b.
    IOM_ASSIGN_OR_RETURN(auto next, txn.ClaimNextJob(now));
    EXPECT_EQ(next->id, b);
    EXPECT_FALSE(txn.ClaimNextJob(now + 499)->has_value());
    IOM_ASSIGN_OR_RETURN(auto retry, txn.ClaimNextJob(now + 500));
    EXPECT_EQ(retry->id, a);
    EXPECT_EQ(retry->attempts, 2);
    EXPECT_EQ(retry->last_error, "vlm 503");
    return txn.FinishJob(a, JobState::kDone, "");
  }));
  // b is left running, as if the daemon had crashed; restart requeues it.
  ASSERT_OK(Reopen());
  int64_t requeued = 0;
  ASSERT_OK(store_->Write([&](WriteTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(requeued, txn.RequeueRunningJobs());
    EXPECT_EQ(txn.FinishJob(b, JobState::kQueued, "").code(),
              StatusCode::kInvalidArgument);
    EXPECT_EQ(txn.FinishJob(b + 9, JobState::kFailed, "").code(),
              StatusCode::kNotFound);
    EXPECT_EQ(txn.RescheduleJob(b + 9, now, "").code(), StatusCode::kNotFound);
    return Status::Ok();
  }));
  EXPECT_EQ(requeued, 1);
  EXPECT_OK(store_->Read([&](ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(JobRecord done, txn.GetJob(a));
    EXPECT_EQ(done.state, JobState::kDone);
    IOM_ASSIGN_OR_RETURN(JobRecord back, txn.GetJob(b));
    EXPECT_EQ(back.state, JobState::kQueued);
    EXPECT_EQ(back.attempts, 1);
    EXPECT_EQ(*txn.CountJobs(JobState::kRunning), 0);
    return Status::Ok();
  }));
  ASSERT_OK(store_->Write([&](WriteTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(auto job, txn.ClaimNextJob(now));
    EXPECT_EQ(job->id, b);
    EXPECT_EQ(job->attempts, 2);
    return txn.FinishJob(b, JobState::kFailed, "gave up");
  }));
  EXPECT_OK(store_->Read([&](ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(JobRecord failed, txn.GetJob(b));
    EXPECT_EQ(failed.state, JobState::kFailed);
    EXPECT_EQ(failed.last_error, "gave up");
    return Status::Ok();
  }));
}

TEST(Records, EnumNamesRoundTrip) {
  for (auto v : {ProcedureSource::kRule, ProcedureSource::kVlm,
                 ProcedureSource::kManual}) {
    EXPECT_EQ(*ParseProcedureSource(ToString(v)), v);
  }
  for (auto v : {DistillationState::kDone, DistillationState::kPending,
                 DistillationState::kFailed, DistillationState::kSkipped}) {
    EXPECT_EQ(*ParseDistillationState(ToString(v)), v);
  }
  for (auto v : {JobState::kQueued, JobState::kRunning, JobState::kDone,
                 JobState::kFailed}) {
    EXPECT_EQ(*ParseJobState(ToString(v)), v);
  }
  EXPECT_EQ(*ParseRecallKind("probe"), RecallKind::kProbe);
  EXPECT_EQ(ToString(RecallKind::kRecalled), "recalled");
  EXPECT_EQ(ParseJobState("paused").status().code(),
            StatusCode::kInvalidArgument);
}

IOM_INSTANTIATE_FOR_ALL_BACKENDS(StoreLogTest);

}  // namespace
}  // namespace iom::store
