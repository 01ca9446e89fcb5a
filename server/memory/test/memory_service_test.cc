// The memory flows on a real SQLite file and the real recognizer.
#include "server/memory/memory_service.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "proto/catalog.h"
#include "server/replies/reply_json.h"
#include "server/replies/view_json.h"
#include "server/store/sqlite_store.h"
#include "tests/support/scenes.h"

namespace iom::memory {
namespace {

using json = nlohmann::json;
using ::iom::testing::SceneJpeg;

std::vector<ExecutedOp> Log(
    std::initializer_list<std::pair<const char*, Outcome>> steps) {
  std::vector<ExecutedOp> out;
  for (const auto& [op, outcome] : steps) out.push_back({op, outcome});
  return out;
}

const Outcome S = Outcome::kSucceeded;
const Outcome F = Outcome::kFailed;

class MemoryServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("iom_memory_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    store_ = *store::SqliteStore::Open({.path = (dir_ / "iom.db").string()});
    for (Task& t : *BuiltinTasks()) {
      catalog_.Put(std::move(t), TaskCatalog::Origin::kBuiltin);
    }
    Reopen();
  }
  void TearDown() override {
    service_.reset();
    recognizer_.reset();
    store_.reset();
    std::filesystem::remove_all(dir_);
  }
  // A fresh recognizer and service over the same store, as after a restart.
  void Reopen() {
    service_.reset();
    recognizer_ = *recog::Recognizer::Create({});
    service_ = std::make_unique<MemoryService>(store_.get(), recognizer_.get(),
                                               &catalog_, &SystemClock::Get(),
                                               MemoryConfig{}, nullptr);
    ASSERT_TRUE(service_->Load().ok());
  }
  json Recall(const std::string& task, const std::string& key) {
    RecallRequest r;
    r.task = task;
    r.robot_id = "test-robot";
    r.object_key = key;
    StatusOr<RecallReply> out = service_->Recall(r);
    EXPECT_TRUE(out.ok()) << out.status().ToString();
    return out.ok() ? replies::RecallReplyJson(*out) : json();
  }
  json RecallImage(const std::string& task, const std::string& jpeg) {
    RecallRequest r;
    r.task = task;
    r.image = jpeg;
    r.robot_id = "test-robot";
    StatusOr<RecallReply> out = service_->Recall(r);
    EXPECT_TRUE(out.ok()) << out.status().ToString();
    return out.ok() ? replies::RecallReplyJson(*out) : json();
  }
  // The reply as the REST API renders it, and whether the post created it.
  struct Posted {
    json body;
    bool created = true;
  };
  StatusOr<Posted> Post(EncounterRequest r) {
    IOM_ASSIGN_OR_RETURN(EncounterReply reply, service_->PostEncounter(r));
    return Posted{replies::EncounterReplyJson(reply), reply.created()};
  }
  // The views as the API renders them (server/replies/view_json.h).
  json Instance(int64_t id) {
    StatusOr<InstanceView> view = service_->GetInstance(id);
    EXPECT_TRUE(view.ok()) << view.status().ToString();
    return view.ok() ? replies::InstanceViewJson(*view) : json();
  }
  Status PutTask(const std::string& name, const json& body) {
    IOM_ASSIGN_OR_RETURN(Task task, Task::FromJson(body));
    return service_->PutTask(name, std::move(task)).status();
  }
  EncounterRequest Encounter(const std::string& task, const std::string& key,
                             std::vector<ExecutedOp> ops) {
    EncounterRequest r;
    r.task = task;
    r.object_key = key;
    r.operations = std::move(ops);
    r.success = true;
    return r;
  }

  std::filesystem::path dir_;
  std::unique_ptr<store::Store> store_;
  TaskCatalog catalog_;
  std::unique_ptr<recog::Recognizer> recognizer_;
  std::unique_ptr<MemoryService> service_;
};

TEST_F(MemoryServiceTest, TryOnceThenOptimal) {
  json first = Recall("microwave", "mw-1");
  EXPECT_FALSE(first["hit"]);
  EXPECT_EQ(first["kind"], "probe");
  EXPECT_EQ(first["procedure"], json({"open-door"}));

  auto posted = Post(Encounter(
      "microwave", "mw-1",
      Log({{"open-door", F}, {"release-latch", S}, {"open-door", S}})));
  ASSERT_TRUE(posted.ok()) << posted.status().ToString();
  EXPECT_TRUE(posted->created);
  EXPECT_EQ(posted->body["distillation"], "done");
  EXPECT_EQ(posted->body["procedure"], json({"release-latch", "open-door"}));
  EXPECT_TRUE(posted->body["created_instance"]);

  json again = Recall("microwave", "mw-1");
  EXPECT_TRUE(again["hit"]);
  EXPECT_EQ(again["kind"], "recalled");
  EXPECT_EQ(again["instance_id"], posted->body["instance_id"]);
  EXPECT_EQ(again["procedure"], json({"release-latch", "open-door"}));
}

TEST_F(MemoryServiceTest, ContradictionSelfCorrectsThenMarksAmbiguous) {
  ASSERT_TRUE(Post(Encounter("door", "d",
                             Log({{"turn-clockwise", S}, {"open-door", S}})))
                  .ok());
  json r1 = Recall("door", "d");
  ASSERT_EQ(r1["procedure"], json({"turn-clockwise", "open-door"}));
  EncounterRequest e1 = Encounter("door", "d",
                                  Log({{"turn-clockwise", F},
                                       {"turn-clockwise", F},
                                       {"turn-counterclockwise", S},
                                       {"open-door", S}}));
  e1.recall_id = r1["recall_id"].get<int64_t>();
  auto c1 = Post(e1);
  ASSERT_TRUE(c1.ok()) << c1.status().ToString();
  EXPECT_TRUE(c1->body["self_correction"]["replaced"]);
  json r2 = Recall("door", "d");
  EXPECT_EQ(r2["procedure"], json({"turn-counterclockwise", "open-door"}));

  EncounterRequest e2 = Encounter("door", "d",
                                  Log({{"turn-counterclockwise", F},
                                       {"turn-counterclockwise", F},
                                       {"turn-clockwise", S},
                                       {"open-door", S}}));
  e2.recall_id = r2["recall_id"].get<int64_t>();
  auto c2 = Post(e2);
  ASSERT_TRUE(c2.ok());
  EXPECT_FALSE(c2->body["self_correction"]["replaced"]);
  EXPECT_TRUE(c2->body["ambiguous"]);
  // Reported, not flipped back.
  json r3 = Recall("door", "d");
  EXPECT_EQ(r3["procedure"], json({"turn-counterclockwise", "open-door"}));
  EXPECT_TRUE(r3["ambiguous"]);

  const int64_t id = c2->body["instance_id"];
  json inst = Instance(id);
  EXPECT_TRUE(inst["ambiguous"]);
  EXPECT_EQ(inst["procedures"]["door"]["contradictions"], 2);
  json history =
      replies::HistoryPageJson(*service_->GetHistory(id, std::nullopt));
  ASSERT_EQ(history["data"].size(), 2u);
  EXPECT_EQ(history["data"][1]["previous"],
            json({"turn-clockwise", "open-door"}));
  EXPECT_NE(
      history["data"][1]["reason"].get<std::string>().find("self-correction"),
      std::string::npos);

  // An operator's override settles it.
  ASSERT_TRUE(
      service_->OverrideProcedure(id, "door", {"turn-clockwise", "open-door"})
          .ok());
  EXPECT_FALSE(Instance(id)["ambiguous"]);
}

TEST_F(MemoryServiceTest, BadInputIsRejectedAndChangesNothing) {
  auto unknown_task = Post(Encounter("toaster", "x", {}));
  EXPECT_EQ(unknown_task.status().code(), StatusCode::kUnprocessable);
  auto unknown_op = Post(Encounter("microwave", "x", Log({{"kick-door", F}})));
  EXPECT_EQ(unknown_op.status().code(), StatusCode::kUnprocessable);
  EXPECT_NE(unknown_op.status().message().find("operations[0]"),
            std::string::npos);
  EncounterRequest bad_recall = Encounter("microwave", "x", {});
  bad_recall.recall_id = 999;
  EXPECT_EQ(Post(bad_recall).status().code(), StatusCode::kUnprocessable);
  EncounterRequest bad_frame = Encounter("microwave", "x", {});
  bad_frame.frames = {"GIF89a not an image we take"};
  EXPECT_EQ(Post(bad_frame).status().code(), StatusCode::kUnsupportedMedia);
  StatusOr<InstanceList> list =
      service_->ListInstances(std::nullopt, 10, std::nullopt);
  ASSERT_TRUE(list.ok());
  EXPECT_TRUE(replies::InstanceListJson(*list)["data"].empty());
}

TEST_F(MemoryServiceTest, IdempotentReplayDoesNotDuplicate) {
  EncounterRequest e = Encounter("microwave", "k", Log({{"open-door", S}}));
  e.idempotency_key = "robot-1:42";
  auto a = Post(e);
  auto b = Post(e);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_TRUE(a->created);
  EXPECT_FALSE(b->created);
  EXPECT_EQ(a->body["encounter_id"], b->body["encounter_id"]);
  json inst = Instance(a->body["instance_id"]);
  EXPECT_EQ(inst["encounters"], 1);
}

TEST_F(MemoryServiceTest, PersistingLockIsRememberedUnlocked) {
  // A locked safe (handle does not move), unlocked, one turn, opened.
  auto posted = Post(Encounter("safe", "safe-1",
                               Log({{"turn-handle", F},
                                    {"enter-code", S},
                                    {"turn-handle", S},
                                    {"pull-door", S}})));
  ASSERT_TRUE(posted.ok()) << posted.status().ToString();
  EXPECT_EQ(posted->body["procedure"],
            json({"enter-code", "turn-handle", "pull-door"}));
  // The lock persists as left: the next visit needs no code.
  json next = Recall("safe", "safe-1");
  EXPECT_EQ(next["procedure"], json({"turn-handle", "pull-door"}));
}

TEST_F(MemoryServiceTest, UnrevealingEncounterWithoutVlmIsSkipped) {
  auto posted = Post(Encounter("microwave", "m",
                               Log({{"release-latch", S}, {"open-door", S}})));
  ASSERT_TRUE(posted.ok());
  EXPECT_EQ(posted->body["distillation"], "skipped");
  EXPECT_TRUE(posted->body["procedure"].is_null());
  json r = Recall("microwave", "m");
  EXPECT_TRUE(r["hit"]);
  EXPECT_EQ(r["kind"], "probe");  // known instance, procedure still unknown
}

TEST_F(MemoryServiceTest, AppearanceRecallSurvivesRestartAndForgetsOnDelete) {
  EncounterRequest e;
  e.task = "cabinet";
  e.first_frame = SceneJpeg(1, 0);
  e.operations = Log({{"pull-drawer", S}});
  e.success = true;
  auto posted = Post(e);
  ASSERT_TRUE(posted.ok()) << posted.status().ToString();
  EXPECT_TRUE(posted->body["key_view_added"]);
  const int64_t id = posted->body["instance_id"];

  json same = RecallImage("cabinet", SceneJpeg(1, 1));
  EXPECT_TRUE(same["hit"]) << same.dump();
  EXPECT_EQ(same["instance_id"], id);
  EXPECT_EQ(same["procedure"], json({"pull-drawer"}));
  EXPECT_EQ(same["key_source"], "appearance");
  json other = RecallImage("cabinet", SceneJpeg(2, 0));
  EXPECT_FALSE(other["hit"]) << other.dump();
  EXPECT_EQ(other["procedure"], json({"pull-drawer"}));  // the probe

  Reopen();  // the index is rebuilt from the store
  EXPECT_EQ(RecallImage("cabinet", SceneJpeg(1, 2))["instance_id"], id);

  ASSERT_FALSE(service_->GetInstanceImage(id)->empty());
  ASSERT_TRUE(service_->DeleteInstance(id).ok());
  EXPECT_FALSE(RecallImage("cabinet", SceneJpeg(1, 1))["hit"]);
  EXPECT_EQ(service_->GetInstance(id).status().code(), StatusCode::kNotFound);
}

TEST_F(MemoryServiceTest, LaterFramesAreKeyedByAJobAfterTheAnswer) {
  EncounterRequest e;
  e.task = "cabinet";
  e.first_frame = SceneJpeg(1, 0);
  e.operations = Log({{"pull-drawer", S}});
  e.success = true;
  auto first = Post(e);
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  const int64_t id = first->body["instance_id"];
  EXPECT_EQ(first->body["key_views_pending"], 0);
  // The same instance seen from elsewhere: the answer needs no frame, so
  // every frame waits for the job.
  EncounterRequest later = e;
  later.idempotency_key = "later";
  later.instance_id = id;
  later.frames = {SceneJpeg(7, 0), SceneJpeg(7, 1)};
  auto posted = Post(later);
  ASSERT_TRUE(posted.ok()) << posted.status().ToString();
  EXPECT_FALSE(posted->body["key_view_added"]);
  EXPECT_EQ(posted->body["key_views_pending"], 3);
  EXPECT_FALSE(RecallImage("cabinet", SceneJpeg(7, 2))["hit"]);

  jobs::JobRunner runner(store_.get(), &SystemClock::Get(),
                         {.kinds = {kKeyViewsJob}});
  runner.Register(kKeyViewsJob, service_->MakeKeyViewJobHandler());
  StatusOr<bool> ran = runner.RunOnce();
  ASSERT_TRUE(ran.ok() && *ran) << ran.status().ToString();
  EXPECT_FALSE(*runner.RunOnce());  // one job per encounter
  // The first frame duplicates the stored view; the new place is kept.
  const int views = Instance(id)["key_views"];
  EXPECT_GE(views, 2);
  EXPECT_LE(views, 3);
  EXPECT_EQ(RecallImage("cabinet", SceneJpeg(7, 2))["instance_id"], id);
  Reopen();
  EXPECT_EQ(RecallImage("cabinet", SceneJpeg(7, 2))["instance_id"], id);
  json encounter = replies::EncounterViewJson(
      *service_->GetEncounter(posted->body["encounter_id"]));
  EXPECT_EQ(encounter["key_view_job"]["state"], "done");
  EXPECT_FALSE(encounter.contains("job"));  // no VLM distillation
}

// The same picture with other bytes, as a camera that stamps each frame
// with its time writes it: a JPEG comment segment right after SOI.
std::string Restamped(const std::string& jpeg, const std::string& stamp) {
  const std::string segment = std::string("\xff\xfe\x00", 3) +
                              static_cast<char>(stamp.size() + 2) + stamp;
  return jpeg.substr(0, 2) + segment + jpeg.substr(2);
}

TEST_F(MemoryServiceTest, NearIdenticalFramesAreNotKeyedAndACapBoundsTheRest) {
  EncounterRequest e;
  e.task = "cabinet";
  e.first_frame = SceneJpeg(1, 0);
  e.operations = Log({{"pull-drawer", S}});
  e.success = true;
  auto first = Post(e);
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  const int64_t id = first->body["instance_id"];
  jobs::JobRunner runner(store_.get(), &SystemClock::Get(),
                         {.kinds = {kKeyViewsJob}});
  runner.Register(kKeyViewsJob, service_->MakeKeyViewJobHandler());
  auto post_frames = [&](const std::string& key,
                         std::vector<std::string> frames) {
    EncounterRequest later = e;
    later.first_frame.clear();
    later.idempotency_key = key;
    later.instance_id = id;
    later.frames = std::move(frames);
    auto posted = Post(later);
    ASSERT_TRUE(posted.ok()) << posted.status().ToString();
    StatusOr<bool> ran = runner.RunOnce();
    ASSERT_TRUE(ran.ok() && *ran) << ran.status().ToString();
  };
  auto skipped = [&] {
    return static_cast<int64_t>(service_->stats().key_view_frames_skipped);
  };

  // Frames 1 and 2 repeat frame 0's picture with other bytes: not keyed.
  const std::string seven = SceneJpeg(7, 0);
  post_frames("near", {seven, Restamped(seven, "t1"), Restamped(seven, "t2"),
                       SceneJpeg(8, 0), SceneJpeg(9, 0)});
  EXPECT_EQ(skipped(), 2);
  const int views = Instance(id)["key_views"];
  EXPECT_GE(views, 2);
  EXPECT_LE(views, 4);
  // Six new pictures: as many keyed as the cap allows.
  post_frames("many", {SceneJpeg(13, 0), SceneJpeg(14, 0), SceneJpeg(15, 0),
                       SceneJpeg(16, 0), SceneJpeg(17, 0), SceneJpeg(18, 0)});
  const int over_cap = 6 - MemoryConfig{}.max_key_view_frames;
  EXPECT_EQ(skipped(), 2 + over_cap);
  const int more = Instance(id)["key_views"];
  EXPECT_GT(more, views);
  // A later encounter's copy of a frame judged before is not keyed either.
  post_frames("again", {Restamped(seven, "t3")});
  EXPECT_EQ(skipped(), 2 + over_cap + 1);
  EXPECT_EQ(Instance(id)["key_views"], more);
}

TEST_F(MemoryServiceTest, TasksRegisterAndValidate) {
  json task = replies::TaskJson(**service_->GetTask("microwave"));
  task.erase("hidden_states");
  task["name"] = "oven";
  task["instruction"] = "open the oven";
  EXPECT_EQ(PutTask("stove", task).code(), StatusCode::kUnprocessable);
  ASSERT_TRUE(PutTask("oven", task).ok());
  EXPECT_TRUE(Recall("oven", "o")["procedure"].is_array());
  task["operations"].erase("release-latch");
  EXPECT_FALSE(PutTask("oven", task).ok());
  // The catalog entry survives a restart (stored).
  Reopen();
  EXPECT_TRUE(service_->GetTask("oven").ok());
}

}  // namespace
}  // namespace iom::memory
