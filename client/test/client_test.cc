// Every Client method against a real iomd process (auth off) on a loopback
// port with a temporary data directory.
#include "iom/client.h"

#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <thread>

#include "client/test/iomd_process.h"

namespace iom::client {
namespace {

using testing::IomdProcess;
using testing::ReadFile;

std::string TestImage(const std::string& name) {
  return ReadFile(std::string(IOM_CLIENT_TEST_DATA) + "/" + name);
}

RecallRequest ByImage(const std::string& image, const std::string& robot = "") {
  RecallRequest r;
  r.task = "microwave";
  r.image = image;
  r.robot_id = robot;
  return r;
}

RecallRequest ByKey(const std::string& key) {
  RecallRequest r;
  r.task = "microwave";
  r.object_key = key;
  return r;
}

class ClientTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string error;
    daemon_ = IomdProcess::Start({}, &error);
    ASSERT_TRUE(daemon_) << error;
    client_ = std::make_unique<Client>(daemon_->url());
  }

  // An encounter on an instance named only by its object key (no image):
  // the microwave's latch was engaged.
  EncounterResult LatchedEncounter(const std::string& object_key) {
    EncounterRequest req;
    req.task = "microwave";
    req.object_key = object_key;
    req.operations = {{"open-door", Outcome::kFailed},
                      {"release-latch", Outcome::kSucceeded},
                      {"open-door", Outcome::kSucceeded}};
    req.success = true;
    Result<EncounterResult> r = client_->PostEncounter(req);
    EXPECT_TRUE(r.ok()) << r.error().ToString();
    return r.ok() ? *r : EncounterResult{};
  }

  std::unique_ptr<IomdProcess> daemon_;
  std::unique_ptr<Client> client_;
};

const Procedure kLatched = {"release-latch", "open-door"};

TEST_F(ClientTest, ProbesVersionAndMetrics) {
  Result<ProbeStatus> health = client_->Health();
  ASSERT_TRUE(health.ok()) << health.error().ToString();
  EXPECT_EQ(health->status, "ok");
  Result<ProbeStatus> ready = client_->Ready();
  ASSERT_TRUE(ready.ok()) << ready.error().ToString();
  EXPECT_EQ(ready->status, "ready");
  Result<VersionInfo> version = client_->Version();
  ASSERT_TRUE(version.ok()) << version.error().ToString();
  EXPECT_FALSE(version->iomd.empty());
  EXPECT_EQ(version->api, "v1");
  EXPECT_GE(version->schema_version, 1);
  EXPECT_GE(version->tasks, 10);
  Result<std::string> metrics = client_->Metrics();
  ASSERT_TRUE(metrics.ok()) << metrics.error().ToString();
  EXPECT_NE(metrics->find("iom_http_requests_total"), std::string::npos);
}

TEST_F(ClientTest, TaskCatalog) {
  Result<TaskList> tasks = client_->ListTasks();
  ASSERT_TRUE(tasks.ok()) << tasks.error().ToString();
  auto microwave =
      std::find_if(tasks->data.begin(), tasks->data.end(),
                   [](const auto& t) { return t.name == "microwave"; });
  ASSERT_NE(microwave, tasks->data.end());
  EXPECT_EQ(microwave->origin, "builtin");
  EXPECT_EQ(microwave->probes, (std::vector<Procedure>{{"open-door"}}));
  Result<TaskDocument> task = client_->GetTask("microwave");
  ASSERT_TRUE(task.ok()) << task.error().ToString();
  EXPECT_EQ(task->instruction, "open the microwave");
  EXPECT_NE(task->raw_json.find("hidden_states"), std::string::npos);

  Result<TaskDocument> missing = client_->GetTask("no-such-task");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().http_status, 404);
  EXPECT_EQ(missing.error().code, "not_found");

  const std::string drawer = R"({
    "instruction": "open the test drawer",
    "variables": {"locked": {"values": [false, true], "hidden": true},
                  "open": {"values": [false, true], "initial": false}},
    "operations": {"pull": {"requires": {"locked": false},
                            "effects": {"open": true}},
                   "unlock": {"effects": {"locked": false}}},
    "goal": {"open": true}})";
  Result<TaskDocument> put = client_->PutTask("test-drawer", drawer);
  ASSERT_TRUE(put.ok()) << put.error().ToString();
  EXPECT_EQ(put->name, "test-drawer");
  EXPECT_EQ(put->procedures,
            (std::vector<Procedure>{{"pull"}, {"unlock", "pull"}}));
  Result<TaskDocument> renamed =
      client_->PutTask("other-name", R"({"name": "test-drawer"})");
  ASSERT_FALSE(renamed.ok());
  EXPECT_EQ(renamed.error().http_status, 422);
  Result<TaskDocument> garbage = client_->PutTask("x", "{not json");
  ASSERT_FALSE(garbage.ok());
  EXPECT_EQ(garbage.error().code, "invalid_argument");
  EXPECT_EQ(garbage.error().http_status, 0);
}

TEST_F(ClientTest, RecallEncounterRecall) {
  Result<RecallResult> miss =
      client_->Recall(ByImage(TestImage("obj1__0.png"), "r1"));
  ASSERT_TRUE(miss.ok()) << miss.error().ToString();
  EXPECT_FALSE(miss->hit);
  EXPECT_FALSE(miss->instance_id.has_value());
  EXPECT_EQ(miss->kind, "probe");
  EXPECT_EQ(miss->procedure, Procedure{"open-door"});
  EXPECT_EQ(miss->key_source, "appearance");

  EncounterRequest req;
  req.task = "microwave";
  req.robot_id = "r1";
  req.recall_id = miss->recall_id;
  req.first_frame = TestImage("obj1__0.png");
  req.frames = {TestImage("obj1__10.png")};
  req.operations = {{"open-door", Outcome::kFailed},
                    {"release-latch", Outcome::kSucceeded},
                    {"open-door", Outcome::kSucceeded}};
  req.actions = {{0.1, 0.2}, {0.3, 0.4}};
  req.success = true;
  req.idempotency_key = "client-test-episode-1";
  Result<EncounterResult> posted = client_->PostEncounter(req);
  ASSERT_TRUE(posted.ok()) << posted.error().ToString();
  EXPECT_TRUE(posted->created_instance);
  EXPECT_EQ(posted->distillation, "done");
  EXPECT_EQ(posted->procedure, kLatched);
  EXPECT_FALSE(posted->replayed);
  ASSERT_TRUE(posted->instance_id.has_value());

  Result<EncounterResult> again = client_->PostEncounter(req);
  ASSERT_TRUE(again.ok()) << again.error().ToString();
  EXPECT_TRUE(again->replayed);
  EXPECT_EQ(again->encounter_id, posted->encounter_id);

  Result<RecallResult> hit =
      client_->Recall(ByImage(TestImage("obj1__10.png")));
  ASSERT_TRUE(hit.ok()) << hit.error().ToString();
  EXPECT_TRUE(hit->hit) << hit->reason;
  EXPECT_EQ(hit->instance_id, posted->instance_id);
  EXPECT_EQ(hit->kind, "recalled");
  EXPECT_EQ(hit->procedure, kLatched);
  ASSERT_FALSE(hit->candidates.empty());
  EXPECT_GT(hit->confidence, 0.5);

  Result<Encounter> stored = client_->GetEncounter(posted->encounter_id);
  ASSERT_TRUE(stored.ok()) << stored.error().ToString();
  EXPECT_EQ(stored->task, "microwave");
  EXPECT_EQ(stored->robot_id, "r1");
  EXPECT_EQ(stored->recall_id, miss->recall_id);
  EXPECT_EQ(stored->instance_id, posted->instance_id);
  ASSERT_EQ(stored->operations.size(), 3u);
  EXPECT_EQ(stored->operations[0].outcome, Outcome::kFailed);
  EXPECT_EQ(stored->frame_count, 2);
  EXPECT_EQ(stored->action_count, 2);
  EXPECT_EQ(stored->idempotency_key, "client-test-episode-1");
  EXPECT_EQ(stored->procedure, kLatched);

  Result<Image> image = client_->GetInstanceImage(*posted->instance_id);
  ASSERT_TRUE(image.ok()) << image.error().ToString();
  EXPECT_EQ(image->content_type, "image/jpeg");
  ASSERT_GT(image->bytes.size(), 3u);
  EXPECT_EQ(image->bytes.substr(0, 3), "\xFF\xD8\xFF");
}

TEST_F(ClientTest, ListPagesWithCursor) {
  for (const char* key : {"page-a", "page-b", "page-c"}) LatchedEncounter(key);
  Result<InstancePage> first = client_->ListInstances("", 2);
  ASSERT_TRUE(first.ok()) << first.error().ToString();
  ASSERT_EQ(first->data.size(), 2u);
  ASSERT_TRUE(first->next_cursor.has_value());
  Result<InstancePage> second =
      client_->ListInstances("", 2, *first->next_cursor);
  ASSERT_TRUE(second.ok()) << second.error().ToString();
  ASSERT_EQ(second->data.size(), 1u);
  EXPECT_FALSE(second->next_cursor.has_value());
  EXPECT_EQ(second->data[0].procedures.at("microwave"), kLatched);

  Result<InstancePage> door = client_->ListInstances("door");
  ASSERT_TRUE(door.ok()) << door.error().ToString();
  EXPECT_TRUE(door->data.empty());
  Result<InstancePage> bad = client_->ListInstances("", 5000);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().code, "invalid_argument");
  EXPECT_EQ(bad.error().http_status, 400);
}

TEST_F(ClientTest, InstanceOverrideHistoryDelete) {
  const EncounterResult made = LatchedEncounter("admin-key");
  ASSERT_TRUE(made.instance_id.has_value());
  const int64_t id = *made.instance_id;
  Result<Instance> inst = client_->GetInstance(id);
  ASSERT_TRUE(inst.ok()) << inst.error().ToString();
  EXPECT_EQ(inst->encounters, 1);
  ASSERT_EQ(inst->explicit_keys.size(), 1u);
  EXPECT_EQ(inst->explicit_keys[0].value, "admin-key");
  EXPECT_EQ(inst->procedures.at("microwave").procedure, kLatched);
  EXPECT_EQ(inst->procedures.at("microwave").source, "rule");

  Result<StoredProcedure> set =
      client_->OverrideProcedure(id, "microwave", {"open-door"});
  ASSERT_TRUE(set.ok()) << set.error().ToString();
  EXPECT_EQ(set->source, "manual");
  EXPECT_EQ(set->version, 2);
  Result<StoredProcedure> wrong =
      client_->OverrideProcedure(id, "microwave", {"fly"});
  ASSERT_FALSE(wrong.ok());
  EXPECT_EQ(wrong.error().http_status, 422);
  EXPECT_EQ(wrong.error().code, "unprocessable");
  EXPECT_FALSE(wrong.error().request_id.empty());

  Result<History> history = client_->GetHistory(id, "microwave");
  ASSERT_TRUE(history.ok()) << history.error().ToString();
  ASSERT_EQ(history->data.size(), 2u);
  EXPECT_EQ(history->data[0].procedure, kLatched);
  EXPECT_EQ(history->data[1].source, "manual");
  EXPECT_EQ(history->data[1].previous, kLatched);
  EXPECT_EQ(history->data[0].encounter_id, made.encounter_id);

  ASSERT_TRUE(client_->DeleteInstance(id).ok());
  Result<Instance> gone = client_->GetInstance(id);
  ASSERT_FALSE(gone.ok());
  EXPECT_EQ(gone.error().http_status, 404);
  Result<void> twice = client_->DeleteInstance(id);
  ASSERT_FALSE(twice.ok());
  EXPECT_EQ(twice.error().code, "not_found");
  EXPECT_FALSE(client_->GetHistory(id).ok());
  EXPECT_FALSE(client_->GetInstanceImage(id).ok());
}

TEST_F(ClientTest, BackupWritesAFileOnTheDaemonsHost) {
  LatchedEncounter("backup-key");
  Result<BackupResult> backup = client_->Backup();
  ASSERT_TRUE(backup.ok()) << backup.error().ToString();
  EXPECT_GT(backup->bytes, 0);
  EXPECT_EQ(backup->path.rfind(daemon_->data_dir(), 0), 0u) << backup->path;
  EXPECT_TRUE(std::filesystem::exists(backup->path));
}

TEST_F(ClientTest, ErrorsCarryTheDaemonsCodeAndRequestId) {
  Result<Encounter> missing = client_->GetEncounter(987654);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, "not_found");
  EXPECT_EQ(missing.error().http_status, 404);
  EXPECT_FALSE(missing.error().request_id.empty());
  EXPECT_FALSE(missing.error().retryable);
  Result<RecallResult> bad = client_->Recall(ByImage(""));  // no image, no key
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().code, "invalid_argument");
  EXPECT_EQ(bad.error().http_status, 400);
  Result<RecallResult> not_image =
      client_->Recall(ByImage("definitely not a picture"));
  ASSERT_FALSE(not_image.ok());
  EXPECT_EQ(not_image.error().http_status, 415);
}

TEST_F(ClientTest, OneClientSharedByThreads) {
  LatchedEncounter("shared-key");
  std::atomic<int> ok{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&] {
      for (int i = 0; i < 15; ++i) {
        Result<RecallResult> r = client_->Recall(ByKey("shared-key"));
        if (r.ok() && r->hit && r->procedure == kLatched) ++ok;
        if (client_->ListInstances().ok()) ++ok;
      }
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(ok.load(), 4 * 15 * 2);
}

TEST_F(ClientTest, StoppedDaemonIsATransportFailure) {
  const std::string url = daemon_->url();
  daemon_.reset();
  ClientOptions options;
  options.base_url = url;
  options.max_retries = 1;
  options.initial_backoff = std::chrono::milliseconds(5);
  Client client(options);
  Result<ProbeStatus> r = client.Health();
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(r.error().transport_failure()) << r.error().ToString();
}

}  // namespace
}  // namespace iom::client
