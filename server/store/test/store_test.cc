// Store, on every backend: tasks, instances, keys, procedures and history,
// transactions.
#include "server/store/store.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <thread>

#include "server/store/test/backends.h"
#include "server/store/test/test_util.h"

namespace iom::store {
namespace {

using ::iom::store::testing::MakeEncounter;

class StoreTest : public testing::BackendTest {
 protected:
  int64_t NewInstance(std::optional<std::string> label = std::nullopt) {
    int64_t id = 0;
    EXPECT_OK(store_->Write([&](WriteTxn& txn) -> Status {
      IOM_ASSIGN_OR_RETURN(id, txn.CreateInstance(label));
      return Status::Ok();
    }));
    return id;
  }

  ProcedureChange Change(const std::string& task, Procedure procedure,
                         const std::string& reason = "distilled") {
    ProcedureChange change;
    change.task = task;
    change.procedure = std::move(procedure);
    change.reason = reason;
    return change;
  }
};

TEST_P(StoreTest, TasksRoundTrip) {
  ASSERT_OK(store_->Write([](WriteTxn& txn) -> Status {
    IOM_RETURN_IF_ERROR(txn.UpsertTask("microwave", R"({"v":1})"));
    return txn.UpsertTask("door", R"({"v":1})");
  }));
  clock_.AdvanceMs(10);
  ASSERT_OK(store_->Write(
      [](WriteTxn& txn) { return txn.UpsertTask("microwave", R"({"v":2})"); }));
  EXPECT_OK(store_->Read([&](ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(TaskRecord task, txn.GetTask("microwave"));
    EXPECT_EQ(task.json, R"({"v":2})");
    EXPECT_EQ(task.updated_at, clock_.NowMs());
    IOM_ASSIGN_OR_RETURN(std::vector<TaskRecord> all, txn.ListTasks());
    EXPECT_EQ(all.size(), 2u);
    EXPECT_EQ(all[0].name, "door");
    EXPECT_EQ(txn.GetTask("lamp").status().code(), StatusCode::kNotFound);
    return Status::Ok();
  }));
}

TEST_P(StoreTest, InstancesRoundTrip) {
  const int64_t start = clock_.NowMs();
  int64_t a = NewInstance("red mug");
  int64_t b = NewInstance();
  EXPECT_LT(a, b);
  EXPECT_OK(store_->Read([&](ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(InstanceRecord ra, txn.GetInstance(a));
    EXPECT_EQ(ra.label, "red mug");
    EXPECT_EQ(ra.created_at, start);
    EXPECT_EQ(ra.updated_at, start);
    IOM_ASSIGN_OR_RETURN(InstanceRecord rb, txn.GetInstance(b));
    EXPECT_FALSE(rb.label.has_value());
    EXPECT_EQ(txn.GetInstance(b + 100).status().code(), StatusCode::kNotFound);
    return Status::Ok();
  }));
}

TEST_P(StoreTest, ListInstancesPagesAndFiltersByTask) {
  std::vector<int64_t> ids;
  for (int i = 0; i < 5; ++i) ids.push_back(NewInstance());
  ASSERT_OK(store_->Write([&](WriteTxn& txn) -> Status {
    IOM_RETURN_IF_ERROR(
        txn.SetProcedure(ids[1], Change("door", {"open-door"})).status());
    EncounterRecord e = MakeEncounter("door");
    e.instance_id = ids[3];
    IOM_RETURN_IF_ERROR(txn.InsertEncounter(e, {}).status());
    e = MakeEncounter("microwave");
    e.instance_id = ids[4];
    return txn.InsertEncounter(e, {}).status();
  }));
  EXPECT_OK(store_->Read([&](ReadTxn& txn) -> Status {
    std::vector<int64_t> seen;
    InstanceQuery query{.limit = 2};
    for (int page_no = 0; page_no < 10; ++page_no) {
      IOM_ASSIGN_OR_RETURN(InstancePage page, txn.ListInstances(query));
      EXPECT_LE(page.instances.size(), 2u);
      for (const auto& instance : page.instances) seen.push_back(instance.id);
      if (!page.next_cursor) break;
      query.after_id = *page.next_cursor;
    }
    EXPECT_EQ(seen, ids);
    IOM_ASSIGN_OR_RETURN(InstancePage door,
                         txn.ListInstances({.task = "door", .limit = 10}));
    TXN_ASSERT(door.instances.size() == 2u);
    EXPECT_EQ(door.instances[0].id, ids[1]);
    EXPECT_EQ(door.instances[1].id, ids[3]);
    EXPECT_FALSE(door.next_cursor.has_value());
    return Status::Ok();
  }));
}

TEST_P(StoreTest, KeyViewsRoundTrip) {
  int64_t a = NewInstance();
  int64_t b = NewInstance();
  clock_.AdvanceMs(5);
  int64_t v1 = 0, v2 = 0, v3 = 0;
  ASSERT_OK(store_->Write([&](WriteTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(
        v1, txn.AddKeyView(a, std::string("\0\1\2", 3), "", std::nullopt));
    IOM_ASSIGN_OR_RETURN(v2, txn.AddKeyView(b, "desc-b", "jpeg-b", 77));
    IOM_ASSIGN_OR_RETURN(v3, txn.AddKeyView(a, "desc-a2", "jpeg-a2", 78));
    EXPECT_EQ(txn.AddKeyView(b + 9, "d", "j", std::nullopt).status().code(),
              StatusCode::kNotFound);
    return Status::Ok();
  }));
  EXPECT_OK(store_->Read([&](ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(std::vector<KeyViewRecord> views, txn.ListKeyViews(a));
    EXPECT_EQ(views.size(), 2u);
    EXPECT_EQ(views[0].id, v1);
    EXPECT_EQ(views[0].descriptor, std::string("\0\1\2", 3));
    EXPECT_FALSE(views[0].encounter_id.has_value());
    EXPECT_EQ(views[1].encounter_id, 78);
    EXPECT_EQ(views[1].created_at, clock_.NowMs());
    IOM_ASSIGN_OR_RETURN(InstanceRecord instance, txn.GetInstance(a));
    EXPECT_EQ(instance.updated_at, clock_.NowMs());
    std::vector<std::tuple<int64_t, int64_t, std::string>> scanned;
    IOM_RETURN_IF_ERROR(txn.ForEachKeyView(
        [&](int64_t instance_id, int64_t id, std::string_view d) -> Status {
          scanned.emplace_back(instance_id, id, std::string(d));
          return Status::Ok();
        }));
    EXPECT_EQ(scanned.size(), 3u);
    EXPECT_EQ(scanned[1], std::make_tuple(b, v2, std::string("desc-b")));
    EXPECT_EQ(scanned[2], std::make_tuple(a, v3, std::string("desc-a2")));
    // The first view with an image, skipping the one stored without.
    EXPECT_EQ(*txn.GetFirstKeyViewJpeg(a), "jpeg-a2");
    EXPECT_EQ(*txn.GetKeyViewJpeg(v2), "jpeg-b");
    EXPECT_EQ(*txn.GetKeyViewJpeg(v1), "");
    EXPECT_EQ(txn.GetKeyViewJpeg(v3 + 5).status().code(),
              StatusCode::kNotFound);
    return Status::Ok();
  }));
  ASSERT_OK(store_->Write([&](WriteTxn& txn) -> Status {
    IOM_RETURN_IF_ERROR(txn.DeleteKeyView(v3));
    EXPECT_EQ(txn.DeleteKeyView(v3).code(), StatusCode::kNotFound);
    return Status::Ok();
  }));
  EXPECT_OK(store_->Read([&](ReadTxn& txn) -> Status {
    EXPECT_EQ(txn.GetFirstKeyViewJpeg(a).status().code(),
              StatusCode::kNotFound);
    return Status::Ok();
  }));
}

TEST_P(StoreTest, ReplaceKeyViewKeepsItsIdAndInstance) {
  int64_t a = NewInstance();
  int64_t v = 0;
  ASSERT_OK(store_->Write([&](WriteTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(v, txn.AddKeyView(a, "old", "jpeg-old", 5, 0));
    IOM_RETURN_IF_ERROR(txn.ReplaceKeyView(v, "new", "jpeg-new", 9, 3));
    EXPECT_EQ(txn.ReplaceKeyView(v + 7, "x", "", 1, 1).code(),
              StatusCode::kNotFound);
    return Status::Ok();
  }));
  EXPECT_OK(store_->Read([&](ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(std::vector<KeyViewRecord> views, txn.ListKeyViews(a));
    EXPECT_EQ(views.size(), 1u);
    EXPECT_EQ(views[0].id, v);
    EXPECT_EQ(views[0].descriptor, "new");
    EXPECT_EQ(views[0].encounter_id, 9);
    EXPECT_EQ(views[0].frame_index, 3);
    EXPECT_EQ(*txn.GetKeyViewJpeg(v), "jpeg-new");
    return Status::Ok();
  }));
}

TEST_P(StoreTest, ForEachKeyViewStopsOnError) {
  int64_t a = NewInstance();
  ASSERT_OK(store_->Write([&](WriteTxn& txn) -> Status {
    IOM_RETURN_IF_ERROR(txn.AddKeyView(a, "1", "", std::nullopt).status());
    return txn.AddKeyView(a, "2", "", std::nullopt).status();
  }));
  int calls = 0;
  Status status = store_->Read([&](ReadTxn& txn) {
    return txn.ForEachKeyView([&](int64_t, int64_t, std::string_view) {
      ++calls;
      return Unavailable("index full");
    });
  });
  EXPECT_EQ(status.code(), StatusCode::kUnavailable);
  EXPECT_EQ(calls, 1);
}

TEST_P(StoreTest, ExplicitKeysMapToOneInstance) {
  int64_t a = NewInstance();
  int64_t b = NewInstance();
  ASSERT_OK(store_->Write([&](WriteTxn& txn) -> Status {
    IOM_RETURN_IF_ERROR(txn.AddExplicitKey("object_key", "mug-7", a));
    IOM_RETURN_IF_ERROR(txn.AddExplicitKey("qr", "mug-7", b));
    // Re-adding the same mapping is a no-op, not an error.
    return txn.AddExplicitKey("object_key", "mug-7", a);
  }));
  Status conflict = store_->Write([&](WriteTxn& txn) {
    return txn.AddExplicitKey("object_key", "mug-7", b);
  });
  EXPECT_EQ(conflict.code(), StatusCode::kConflict);
  EXPECT_EQ(store_
                ->Write([&](WriteTxn& txn) {
                  return txn.AddExplicitKey("qr", "x", b + 5);
                })
                .code(),
            StatusCode::kNotFound);
  EXPECT_OK(store_->Read([&](ReadTxn& txn) -> Status {
    EXPECT_EQ(*txn.FindInstanceByExplicitKey("object_key", "mug-7"), a);
    EXPECT_EQ(*txn.FindInstanceByExplicitKey("qr", "mug-7"), b);
    EXPECT_FALSE(txn.FindInstanceByExplicitKey("qr", "nope")->has_value());
    IOM_ASSIGN_OR_RETURN(auto keys, txn.ListExplicitKeys(a));
    EXPECT_EQ(keys.size(), 1u);
    EXPECT_EQ(keys[0].kind, "object_key");
    EXPECT_EQ(keys[0].value, "mug-7");
    EXPECT_EQ(keys[0].instance_id, a);
    return Status::Ok();
  }));
}

TEST_P(StoreTest, SetProcedureVersionsAndRecordsHistory) {
  int64_t a = NewInstance();
  ProcedureRecord first, second;
  ASSERT_OK(store_->Write([&](WriteTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(
        first, txn.SetProcedure(
                   a, Change("microwave", {"open-door"}, "first encounter")));
    return Status::Ok();
  }));
  EXPECT_EQ(first.version, 1);
  EXPECT_EQ(first.procedure, Procedure({"open-door"}));
  clock_.AdvanceMs(1000);
  ASSERT_OK(store_->Write([&](WriteTxn& txn) -> Status {
    IOM_RETURN_IF_ERROR(txn.UpdateProcedureFlags(
        a, "microwave",
        {.contradictions = 2, .ambiguous = true, .state = "{}"}));
    ProcedureChange change =
        Change("microwave", {"release-latch", "open-door"}, "retries needed");
    change.source = ProcedureSource::kVlm;
    change.model = "qwen2-vl";
    change.encounter_id = 12;
    change.state = R"({"latched":false})";
    IOM_ASSIGN_OR_RETURN(second, txn.SetProcedure(a, change));
    return txn.SetProcedure(a, Change("door", {"push"})).status();
  }));
  EXPECT_EQ(second.version, 2);
  EXPECT_EQ(second.source, ProcedureSource::kVlm);
  EXPECT_EQ(second.model, "qwen2-vl");
  EXPECT_EQ(second.state, R"({"latched":false})");
  EXPECT_EQ(second.updated_at, clock_.NowMs());
  EXPECT_EQ(second.contradictions, 2);  // flags carry over
  EXPECT_TRUE(second.ambiguous);
  EXPECT_OK(store_->Read([&](ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(auto history, txn.GetHistory(a, "microwave"));
    EXPECT_EQ(history.size(), 2u);
    EXPECT_EQ(history[0].version, 1);
    EXPECT_FALSE(history[0].previous.has_value());
    EXPECT_EQ(history[0].reason, "first encounter");
    EXPECT_EQ(history[1].version, 2);
    EXPECT_EQ(history[1].previous, Procedure({"open-door"}));
    EXPECT_EQ(history[1].procedure, Procedure({"release-latch", "open-door"}));
    EXPECT_EQ(history[1].encounter_id, 12);
    EXPECT_EQ(history[1].model, "qwen2-vl");
    EXPECT_EQ(history[1].created_at, clock_.NowMs());
    IOM_ASSIGN_OR_RETURN(auto all, txn.GetHistory(a, std::nullopt));
    EXPECT_EQ(all.size(), 3u);
    EXPECT_EQ(all[2].task, "door");
    IOM_ASSIGN_OR_RETURN(auto procedures, txn.ListProcedures(a));
    EXPECT_EQ(procedures.size(), 2u);
    EXPECT_EQ(procedures[0].task, "door");
    IOM_ASSIGN_OR_RETURN(auto current, txn.GetProcedure(a, "microwave"));
    EXPECT_EQ(current->version, 2);
    EXPECT_FALSE(txn.GetProcedure(a, "lamp")->has_value());
    return Status::Ok();
  }));
}

TEST_P(StoreTest, ProcedureWritesNeedTheirRows) {
  int64_t a = NewInstance();
  EXPECT_EQ(
      store_
          ->Write([&](WriteTxn& txn) {
            return txn.SetProcedure(a + 1, Change("door", {"push"})).status();
          })
          .code(),
      StatusCode::kNotFound);
  EXPECT_EQ(store_
                ->Write([&](WriteTxn& txn) {
                  return txn.UpdateProcedureFlags(a, "door", {});
                })
                .code(),
            StatusCode::kNotFound);
  EXPECT_EQ(store_
                ->Write([&](WriteTxn& txn) {
                  return txn.SetProcedure(a, Change("", {"push"})).status();
                })
                .code(),
            StatusCode::kInvalidArgument);
}

TEST_P(StoreTest, UpdateProcedureFlagsKeepsTheVersion) {
  int64_t a = NewInstance();
  ASSERT_OK(store_->Write([&](WriteTxn& txn) -> Status {
    IOM_RETURN_IF_ERROR(
        txn.SetProcedure(a, Change("cabinet", {"unlock", "open"})).status());
    return txn.UpdateProcedureFlags(
        a, "cabinet", {.contradictions = 1, .state = R"({"locked":false})"});
  }));
  EXPECT_OK(store_->Read([&](ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(auto p, txn.GetProcedure(a, "cabinet"));
    EXPECT_EQ(p->version, 1);
    EXPECT_EQ(p->contradictions, 1);
    EXPECT_FALSE(p->ambiguous);
    EXPECT_EQ(p->state, R"({"locked":false})");
    IOM_ASSIGN_OR_RETURN(auto history, txn.GetHistory(a, "cabinet"));
    EXPECT_EQ(history.size(), 1u);
    return Status::Ok();
  }));
}

TEST_P(StoreTest, DeleteInstanceCascadesButKeepsEncounters) {
  int64_t a = NewInstance();
  int64_t b = NewInstance();
  int64_t encounter = 0;
  ASSERT_OK(store_->Write([&](WriteTxn& txn) -> Status {
    for (int64_t id : {a, b}) {
      IOM_RETURN_IF_ERROR(txn.AddKeyView(id, "d", "j", std::nullopt).status());
      IOM_RETURN_IF_ERROR(
          txn.AddExplicitKey("object_key", "k" + std::to_string(id), id));
      IOM_RETURN_IF_ERROR(txn.SetProcedure(id, Change("door", {"a"})).status());
      IOM_RETURN_IF_ERROR(txn.SetProcedure(id, Change("door", {"b"})).status());
    }
    EncounterRecord e = MakeEncounter("door");
    e.instance_id = a;
    IOM_ASSIGN_OR_RETURN(encounter, txn.InsertEncounter(e, {"frame"}));
    return txn.DeleteInstance(a);
  }));
  EXPECT_OK(store_->Read([&](ReadTxn& txn) -> Status {
    EXPECT_EQ(txn.GetInstance(a).status().code(), StatusCode::kNotFound);
    EXPECT_TRUE(txn.ListKeyViews(a)->empty());
    EXPECT_EQ(txn.GetFirstKeyViewJpeg(a).status().code(),
              StatusCode::kNotFound);
    EXPECT_TRUE(txn.ListExplicitKeys(a)->empty());
    EXPECT_FALSE(
        txn.FindInstanceByExplicitKey("object_key", "k" + std::to_string(a))
            ->has_value());
    EXPECT_TRUE(txn.ListProcedures(a)->empty());
    EXPECT_TRUE(txn.GetHistory(a, std::nullopt)->empty());
    IOM_ASSIGN_OR_RETURN(EncounterRecord kept, txn.GetEncounter(encounter));
    EXPECT_FALSE(kept.instance_id.has_value());
    EXPECT_EQ(txn.GetEncounterFrames(encounter)->size(), 1u);
    int views = 0;
    IOM_RETURN_IF_ERROR(
        txn.ForEachKeyView([&](int64_t id, int64_t, std::string_view) {
          EXPECT_EQ(id, b);
          ++views;
          return Status::Ok();
        }));
    EXPECT_EQ(views, 1);
    EXPECT_EQ(txn.GetHistory(b, std::nullopt)->size(), 2u);
    return Status::Ok();
  }));
  EXPECT_EQ(store_->Write([&](WriteTxn& txn) { return txn.DeleteInstance(a); })
                .code(),
            StatusCode::kNotFound);
  // The freed explicit key can name a new instance.
  int64_t c = NewInstance();
  EXPECT_OK(store_->Write([&](WriteTxn& txn) {
    return txn.AddExplicitKey("object_key", "k" + std::to_string(a), c);
  }));
  EXPECT_EQ(*store_->IntegrityCheck(), "ok");
}

TEST_P(StoreTest, FailedWriteLeavesNothingBehind) {
  Status status = store_->Write([&](WriteTxn& txn) -> Status {
    IOM_RETURN_IF_ERROR(txn.CreateInstance("ghost").status());
    IOM_RETURN_IF_ERROR(txn.UpsertTask("ghost", "{}"));
    return Unprocessable("op not in task");
  });
  EXPECT_EQ(status.code(), StatusCode::kUnprocessable);
  status = store_->Write([&](WriteTxn& txn) -> Status {
    IOM_RETURN_IF_ERROR(txn.CreateInstance("ghost").status());
    throw std::runtime_error("bug");
  });
  EXPECT_EQ(status.code(), StatusCode::kInternal);
  EXPECT_OK(store_->Read([&](ReadTxn& txn) -> Status {
    EXPECT_TRUE(txn.ListInstances({})->instances.empty());
    EXPECT_TRUE(txn.ListTasks()->empty());
    return Status::Ok();
  }));
  // The writer is usable afterwards.
  EXPECT_GT(NewInstance(), 0);
}

TEST_P(StoreTest, NestedWriteIsRefused) {
  Status inner;
  ASSERT_OK(store_->Write([&](WriteTxn&) {
    inner = store_->Write([](WriteTxn&) { return Status::Ok(); });
    return Status::Ok();
  }));
  EXPECT_EQ(inner.code(), StatusCode::kInternal);
}

TEST_P(StoreTest, ReadSeesOneSnapshot) {
  NewInstance();
  ASSERT_OK(store_->Read([&](ReadTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(InstancePage before, txn.ListInstances({}));
    std::thread writer([&] { NewInstance(); });
    writer.join();
    IOM_ASSIGN_OR_RETURN(InstancePage after, txn.ListInstances({}));
    EXPECT_EQ(before.instances.size(), 1u);
    EXPECT_EQ(after.instances.size(), 1u);
    return Status::Ok();
  }));
  EXPECT_OK(store_->Read([&](ReadTxn& txn) -> Status {
    EXPECT_EQ(txn.ListInstances({})->instances.size(), 2u);
    return Status::Ok();
  }));
}

TEST_P(StoreTest, ReadReturnsTheCallbacksStatus) {
  Status status = store_->Read([](ReadTxn&) { return Status::Ok(); });
  EXPECT_OK(status);
  status = store_->Read([](ReadTxn&) { return NotFound("x"); });
  EXPECT_EQ(status.code(), StatusCode::kNotFound);
}

IOM_INSTANTIATE_FOR_ALL_BACKENDS(StoreTest);

}  // namespace
}  // namespace iom::store
