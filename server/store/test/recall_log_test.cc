// Store: the recall log for the operator's view (evidence kept, newest
// first, filtered, paginated, with what the following encounter resolved
// to) and instance labels and label search.
#include <gtest/gtest.h>

#include "server/store/store.h"
#include "server/store/test/backends.h"
#include "server/store/test/test_util.h"

namespace iom::store {
namespace {

using ::iom::store::testing::MakeEncounter;

class RecallLogTest : public testing::BackendTest {
 protected:
  int64_t Write(const std::function<StatusOr<int64_t>(WriteTxn&)>& fn) {
    int64_t id = 0;
    EXPECT_OK(store_->Write([&](WriteTxn& txn) -> Status {
      IOM_ASSIGN_OR_RETURN(id, fn(txn));
      return Status::Ok();
    }));
    return id;
  }

  int64_t Recall(std::optional<int64_t> hit_on, std::string evidence = "{}") {
    RecallRecord r;
    r.task = "microwave";
    r.hit = hit_on.has_value();
    r.instance_id = hit_on;
    r.kind = hit_on ? RecallKind::kRecalled : RecallKind::kProbe;
    r.procedure = {"open-door"};
    r.confidence = hit_on ? 0.9 : 0.1;
    r.candidates = {{7, 0.9}, {8, 0.2}};
    r.evidence = std::move(evidence);
    return Write([&](WriteTxn& txn) { return txn.InsertRecall(r); });
  }
};

TEST_P(RecallLogTest, EvidenceRoundTrips) {
  const int64_t id = Recall(std::nullopt, R"({"key_source":"appearance"})");
  EXPECT_OK(store_->Read([&](ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(RecallRecord got, txn.GetRecall(id));
    EXPECT_EQ(got.evidence, R"({"key_source":"appearance"})");
    EXPECT_EQ(got.candidates.size(), 2u);
    EXPECT_FALSE(got.hit);
    return Status::Ok();
  }));
}

TEST_P(RecallLogTest, NewestFirstPagedAndFiltered) {
  const int64_t a = Write([](WriteTxn& t) { return t.CreateInstance("a"); });
  std::vector<int64_t> ids;
  for (int i = 0; i < 5; ++i) {
    ids.push_back(
        Recall(i % 2 == 0 ? std::optional<int64_t>(a) : std::nullopt));
  }
  EXPECT_OK(store_->Read([&](ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(RecallPage first, txn.ListRecalls({.limit = 2}));
    TXN_ASSERT(first.recalls.size() == 2u);
    EXPECT_EQ(first.recalls[0].recall.id, ids[4]);
    EXPECT_EQ(first.recalls[1].recall.id, ids[3]);
    TXN_ASSERT(first.next_cursor.has_value());
    IOM_ASSIGN_OR_RETURN(
        RecallPage rest,
        txn.ListRecalls({.limit = 10, .before_id = *first.next_cursor}));
    TXN_ASSERT(rest.recalls.size() == 3u);
    EXPECT_EQ(rest.recalls[0].recall.id, ids[2]);
    EXPECT_FALSE(rest.next_cursor.has_value());
    IOM_ASSIGN_OR_RETURN(RecallPage misses,
                         txn.ListRecalls({.limit = 10, .hit = false}));
    EXPECT_EQ(misses.recalls.size(), 2u);
    for (const auto& e : misses.recalls) EXPECT_FALSE(e.recall.hit);
    return Status::Ok();
  }));
}

TEST_P(RecallLogTest, ShowsWhatTheFollowingEncounterResolvedTo) {
  const int64_t a = Write([](WriteTxn& t) { return t.CreateInstance("a"); });
  const int64_t b = Write([](WriteTxn& t) { return t.CreateInstance("b"); });
  const int64_t recall = Recall(a);  // a hit on a ...
  EncounterRecord e = MakeEncounter("microwave");
  e.recall_id = recall;
  e.instance_id = b;  // ... that the robot's encounter put on b
  const int64_t enc =
      Write([&](WriteTxn& txn) { return txn.InsertEncounter(e, {}); });
  const int64_t unfollowed = Recall(std::nullopt);
  EXPECT_OK(store_->Read([&](ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(RecallLogEntry got, txn.GetRecallLogEntry(recall));
    EXPECT_EQ(got.recall.instance_id, a);
    EXPECT_EQ(got.encounter_id, enc);
    EXPECT_EQ(got.resolved_instance_id, b);
    IOM_ASSIGN_OR_RETURN(RecallLogEntry none,
                         txn.GetRecallLogEntry(unfollowed));
    EXPECT_FALSE(none.encounter_id.has_value());
    // Filtering by instance finds the recall by its answer and by its
    // resolution.
    IOM_ASSIGN_OR_RETURN(RecallPage on_b,
                         txn.ListRecalls({.limit = 10, .instance_id = b}));
    TXN_ASSERT(on_b.recalls.size() == 1u);
    EXPECT_EQ(on_b.recalls[0].recall.id, recall);
    EXPECT_EQ(txn.GetRecallLogEntry(9999).status().code(),
              StatusCode::kNotFound);
    return Status::Ok();
  }));
}

TEST_P(RecallLogTest, LabelsAreSetClearedAndSearched) {
  const int64_t mug =
      Write([](WriteTxn& t) { return t.CreateInstance(std::nullopt); });
  const int64_t door =
      Write([](WriteTxn& t) { return t.CreateInstance("Front door"); });
  EXPECT_OK(store_->Write([&](WriteTxn& txn) {
    return txn.SetInstanceLabel(mug, std::string("Blue MUG"));
  }));
  EXPECT_OK(store_->Read([&](ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(InstancePage page,
                         txn.ListInstances({.label_contains = "mug"}));
    TXN_ASSERT(page.instances.size() == 1u);
    EXPECT_EQ(page.instances[0].id, mug);
    EXPECT_EQ(page.instances[0].label, "Blue MUG");
    IOM_ASSIGN_OR_RETURN(InstancePage all, txn.ListInstances({}));
    EXPECT_EQ(all.instances.size(), 2u);
    return Status::Ok();
  }));
  EXPECT_OK(store_->Write(
      [&](WriteTxn& txn) { return txn.SetInstanceLabel(door, std::nullopt); }));
  EXPECT_OK(store_->Read([&](ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(InstanceRecord got, txn.GetInstance(door));
    EXPECT_FALSE(got.label.has_value());
    return Status::Ok();
  }));
  Status missing = store_->Write(
      [&](WriteTxn& txn) { return txn.SetInstanceLabel(9999, "x"); });
  EXPECT_EQ(missing.code(), StatusCode::kNotFound);
}

IOM_INSTANTIATE_FOR_ALL_BACKENDS(RecallLogTest);

}  // namespace
}  // namespace iom::store
