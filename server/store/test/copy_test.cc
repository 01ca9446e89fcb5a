// CopyStore (iomd migrate): a SQLite memory with every kind of row, copied
// into a fresh store of each backend, verified, re-run as a no-op, and a
// changed or extra target row reported as a mismatch.
#include "server/store/copy.h"

#include <gtest/gtest.h>

#include <map>
#include <string>

#include "server/store/sqlite_store.h"
#include "server/store/test/backends.h"
#include "server/store/test/test_util.h"

namespace iom::store {
namespace {

using ::iom::store::testing::MakeEncounter;
using ::iom::store::testing::TempDir;

struct Ids {
  int64_t mug = 0, box = 0, gone = 0;
  int64_t view = 0, encounter = 0, recall = 0, job = 0;
};

// Every table gets rows; the last instance is deleted so that the id
// sequence runs past the largest id left.
Status Populate(Store& store, Ids* ids) {
  return store.Write([&](WriteTxn& txn) -> Status {
    *ids = Ids{};
    IOM_RETURN_IF_ERROR(txn.UpsertTask("door", R"({"ops":["push"]})"));
    IOM_RETURN_IF_ERROR(txn.UpsertTask("Drawer", R"({"ops":["pull"]})"));
    IOM_ASSIGN_OR_RETURN(ids->mug, txn.CreateInstance("mug"));
    IOM_ASSIGN_OR_RETURN(ids->box, txn.CreateInstance(std::nullopt));
    IOM_ASSIGN_OR_RETURN(ids->gone, txn.CreateInstance("gone"));
    IOM_RETURN_IF_ERROR(txn.AddExplicitKey("object_key", "mug-7", ids->mug));
    IOM_RETURN_IF_ERROR(txn.AddExplicitKey("qr", "Zz-1", ids->box));
    EncounterRecord e = MakeEncounter("door", "idem-1");
    e.instance_id = ids->mug;
    IOM_ASSIGN_OR_RETURN(ids->encounter,
                         txn.InsertEncounter(e, {"\xff\xd8jpeg0", "frame1"}));
    IOM_RETURN_IF_ERROR(
        txn.InsertEncounter(MakeEncounter("door"), {}).status());
    IOM_ASSIGN_OR_RETURN(ids->view,
                         txn.AddKeyView(ids->mug, std::string("d\0esc", 5),
                                        "\xff\xd8view", ids->encounter, 0));
    IOM_RETURN_IF_ERROR(
        txn.AddKeyView(ids->box, "d2", "", std::nullopt).status());
    IOM_RETURN_IF_ERROR(
        txn.AddKeyView(ids->gone, "d3", "", std::nullopt).status());
    ProcedureChange change;
    change.task = "door";
    change.procedure = {"push"};
    IOM_RETURN_IF_ERROR(txn.SetProcedure(ids->mug, change).status());
    change.procedure = {"pull", "push"};
    change.reason = "self-correction";
    change.encounter_id = ids->encounter;
    IOM_RETURN_IF_ERROR(txn.SetProcedure(ids->mug, change).status());
    ProcedureFlags flags;
    flags.contradictions = 1;
    flags.state = R"({"locked":1})";
    IOM_RETURN_IF_ERROR(txn.UpdateProcedureFlags(ids->mug, "door", flags));
    RecallRecord recall;
    recall.task = "door";
    recall.instance_id = ids->mug;
    recall.hit = true;
    recall.kind = RecallKind::kRecalled;
    recall.procedure = {"push"};
    recall.confidence = 0.7312345678901234;
    recall.candidates = {{ids->mug, 0.73}, {ids->box, 0.1}};
    IOM_ASSIGN_OR_RETURN(ids->recall, txn.InsertRecall(recall));
    IOM_ASSIGN_OR_RETURN(ids->job,
                         txn.EnqueueJob("distill", ids->encounter, 5));
    IOM_RETURN_IF_ERROR(txn.ClaimNextJob(10).status());
    return txn.DeleteInstance(ids->gone);
  });
}

CopyOptions VerifyOnly() {
  CopyOptions options;
  options.verify_only = true;
  return options;
}

CopyOptions OneRowBatches() {
  CopyOptions options;
  options.batch_rows = 1;
  return options;
}

class CopyTest : public testing::BackendTest {
 protected:
  void SetUp() override {
    BackendTest::SetUp();
    ASSERT_OK_AND_ASSIGN(source_,
                         SqliteStore::Open({.path = dir_.File("src.db"),
                                            .synchronous_full = false,
                                            .clock = &clock_}));
    ASSERT_OK(Populate(*source_, &ids_));
  }

  static std::map<std::string, TableReport> ByTable(const CopyReport& r) {
    std::map<std::string, TableReport> out;
    for (const TableReport& t : r.tables) out[t.table] = t;
    return out;
  }

  TempDir dir_;
  std::unique_ptr<SqliteStore> source_;
  Ids ids_;
};

TEST_P(CopyTest, CopiesEveryTableKeepingIdsAndVerifies) {
  ASSERT_OK_AND_ASSIGN(CopyReport report, CopyStore(*source_, *store_));
  EXPECT_TRUE(report.ok()) << FormatCopyReport(report);
  ASSERT_EQ(report.tables.size(), CopyTables().size());
  for (const TableReport& t : report.tables) {
    EXPECT_GT(t.source_rows, 0) << t.table;
    EXPECT_EQ(t.source_sha256.size(), 64u);
  }
  auto by = ByTable(report);
  EXPECT_EQ(by["instances"].source_rows, 2);
  EXPECT_EQ(by["instances"].written_rows, 2);
  EXPECT_EQ(by["encounter_frames"].source_rows, 2);
  EXPECT_EQ(by["procedure_history"].source_rows, 2);
  EXPECT_NE(FormatCopyReport(report).find("migrate: OK"), std::string::npos);

  int64_t source_seq = 0;
  ASSERT_OK(source_->Read([&](ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(source_seq, txn.KeyViewChangeSeq());
    return Status::Ok();
  }));
  EXPECT_OK(store_->Read([&](ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(InstanceRecord mug, txn.GetInstance(ids_.mug));
    EXPECT_EQ(mug.label, "mug");
    EXPECT_EQ(*txn.FindInstanceByExplicitKey("qr", "Zz-1"), ids_.box);
    EXPECT_EQ(*txn.GetKeyViewJpeg(ids_.view), "\xff\xd8view");
    IOM_ASSIGN_OR_RETURN(auto views, txn.ListKeyViews(ids_.mug));
    TXN_ASSERT(views.size() == 1u);
    EXPECT_EQ(views[0].descriptor, std::string("d\0esc", 5));
    EXPECT_EQ(views[0].frame_index, 0);
    IOM_ASSIGN_OR_RETURN(auto history, txn.GetHistory(ids_.mug, std::nullopt));
    TXN_ASSERT(history.size() == 2u);
    EXPECT_EQ(history[1].previous, Procedure({"push"}));
    IOM_ASSIGN_OR_RETURN(auto procedure, txn.GetProcedure(ids_.mug, "door"));
    TXN_ASSERT(procedure.has_value());
    EXPECT_EQ(procedure->contradictions, 1);
    IOM_ASSIGN_OR_RETURN(auto e, txn.FindEncounterByIdempotencyKey("idem-1"));
    TXN_ASSERT(e.has_value());
    EXPECT_EQ(e->id, ids_.encounter);
    EXPECT_EQ(*txn.GetEncounterFrames(e->id),
              std::vector<std::string>({"\xff\xd8jpeg0", "frame1"}));
    IOM_ASSIGN_OR_RETURN(RecallRecord recall, txn.GetRecall(ids_.recall));
    EXPECT_EQ(recall.confidence, 0.7312345678901234);
    EXPECT_EQ(recall.candidates.size(), 2u);
    IOM_ASSIGN_OR_RETURN(JobRecord job, txn.GetJob(ids_.job));
    EXPECT_EQ(job.state, JobState::kRunning);
    EXPECT_EQ(*txn.KeyViewChangeSeq(), source_seq);
    EXPECT_EQ(txn.GetInstance(ids_.gone).status().code(),
              StatusCode::kNotFound);
    return Status::Ok();
  }));
  // The id sequence came along: the deleted instance's id is not reused.
  int64_t next = 0;
  ASSERT_OK(store_->Write([&](WriteTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(next, txn.CreateInstance("new"));
    return Status::Ok();
  }));
  EXPECT_GT(next, ids_.gone);
}

TEST_P(CopyTest, ReRunWritesNothingAndStillVerifies) {
  ASSERT_OK_AND_ASSIGN(CopyReport first, CopyStore(*source_, *store_));
  ASSERT_TRUE(first.ok()) << FormatCopyReport(first);
  ASSERT_OK_AND_ASSIGN(CopyReport again, CopyStore(*source_, *store_));
  EXPECT_TRUE(again.ok()) << FormatCopyReport(again);
  for (const TableReport& t : again.tables) {
    EXPECT_EQ(t.written_rows, 0) << t.table;
    EXPECT_EQ(t.target_sha256, ByTable(first)[t.table].target_sha256);
  }
  // Small batches make many target transactions; still nothing to write.
  ASSERT_OK_AND_ASSIGN(CopyReport batched,
                       CopyStore(*source_, *store_, OneRowBatches()));
  EXPECT_TRUE(batched.ok());
}

TEST_P(CopyTest, ChangedOrExtraTargetRowsAreMismatches) {
  ASSERT_OK_AND_ASSIGN(CopyReport first, CopyStore(*source_, *store_));
  ASSERT_TRUE(first.ok());
  ASSERT_OK(store_->Write([&](WriteTxn& txn) {
    return txn.SetInstanceLabel(ids_.mug, "tampered");
  }));
  ASSERT_OK_AND_ASSIGN(CopyReport verify,
                       CopyStore(*source_, *store_, VerifyOnly()));
  EXPECT_FALSE(verify.ok());
  auto by = ByTable(verify);
  EXPECT_FALSE(by["instances"].ok());
  EXPECT_EQ(by["instances"].source_rows, by["instances"].target_rows);
  EXPECT_EQ(by["instances"].written_rows, 0);
  EXPECT_TRUE(by["tasks"].ok());
  EXPECT_NE(FormatCopyReport(verify).find("MISMATCH in instances"),
            std::string::npos)
      << FormatCopyReport(verify);
  // A copy puts the changed row back...
  ASSERT_OK_AND_ASSIGN(CopyReport repaired, CopyStore(*source_, *store_));
  EXPECT_TRUE(repaired.ok()) << FormatCopyReport(repaired);
  EXPECT_EQ(ByTable(repaired)["instances"].written_rows, 1);
  // ...but never deletes: a row only the target has stays a mismatch.
  ASSERT_OK(store_->Write(
      [](WriteTxn& txn) { return txn.UpsertTask("extra", "{}"); }));
  ASSERT_OK_AND_ASSIGN(CopyReport extra, CopyStore(*source_, *store_));
  EXPECT_FALSE(extra.ok());
  EXPECT_EQ(ByTable(extra)["tasks"].target_rows,
            ByTable(extra)["tasks"].source_rows + 1);
}

IOM_INSTANTIATE_FOR_ALL_BACKENDS(CopyTest);

}  // namespace
}  // namespace iom::store
