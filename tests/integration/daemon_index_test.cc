// The saved recognition index on a real iomd (docs/recognition.md#scale):
// a restart loads it; changes made after the last save (a view added, an
// instance deleted, then SIGKILL, so no save at shutdown) are all there
// after the next start; a torn file is detected and the index rebuilt; the
// memory budget refuses encounters that would add key views with 507 and
// counts them in /metrics; compact key views without a cache recall from
// the store's keys.
#include <filesystem>
#include <fstream>
#include <thread>

#include "tests/integration/daemon_fixture.h"

namespace iom::testing {
namespace {

using json = nlohmann::json;

class DaemonIndexTest : public DaemonTest {
 protected:
  int64_t Register(int scene) {
    // An object key of its own: a new instance keyed on the frame.
    Reply r = Post("/v1/encounters",
                   {{"task", "bottle"},
                    {"object_key", "obj-" + std::to_string(scene)},
                    {"first_frame", Image(SceneJpeg(scene, 0))},
                    {"operations", Ops({{"unscrew-cap", "succeeded"}})},
                    {"success", true}});
    EXPECT_EQ(r.status, 201) << r.raw;
    return r.body.value("instance_id", int64_t{0});
  }
  Reply Recall(int scene) {
    return Post("/v1/recall",
                {{"task", "bottle"}, {"image", Image(SceneJpeg(scene, 1))}});
  }
  std::filesystem::path IndexFile() const {
    return dir_ / "data" / "recog-index.global";
  }
  // /readyz within a few seconds (the rebuild of a small index is quick).
  bool WaitReady() {
    for (int i = 0; i < 100; ++i) {
      if (Send("GET", "/readyz").status == 200) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
  }
  void StartAgain() {
    ASSERT_TRUE(daemon_->Start()) << daemon_->Log();
    client_ = std::make_unique<httplib::Client>("127.0.0.1", daemon_->port());
    client_->set_read_timeout(30, 0);
  }
};

TEST_F(DaemonIndexTest, RestartAfterChangesSinceTheLastSaveLosesNone) {
  StartDaemon();
  const int64_t a = Register(11), b = Register(47);
  Restart();  // clean shutdown: saved
  ASSERT_TRUE(std::filesystem::exists(IndexFile()));
  EXPECT_NE(daemon_->Log().find("index: loaded"), std::string::npos)
      << daemon_->Log();
  ASSERT_TRUE(WaitReady());
  // After the save: one instance added, one deleted; then a crash.
  const int64_t c = Register(83);
  ASSERT_EQ(Send("DELETE", "/v1/instances/" + std::to_string(b)).status, 204);
  daemon_->Kill();
  StartAgain();
  ASSERT_TRUE(WaitReady());
  const std::string log = daemon_->Log();
  EXPECT_NE(log.find("dropped_since_save=1"), std::string::npos) << log;
  Reply ra = Recall(11), rb = Recall(47), rc = Recall(83);
  EXPECT_TRUE(ra.body["hit"]) << ra.raw;
  EXPECT_EQ(ra.body["instance_id"], a);
  EXPECT_TRUE(rc.body["hit"]) << rc.raw;
  EXPECT_EQ(rc.body["instance_id"], c);
  EXPECT_TRUE(!rb.body["instance_id"].is_number() ||
              rb.body["instance_id"].get<int64_t>() != b)
      << rb.raw;
}

TEST_F(DaemonIndexTest, TornIndexFileIsDetectedAndRebuilt) {
  StartDaemon();
  const int64_t a = Register(21);
  Register(57);
  ASSERT_EQ(daemon_->Stop(), 0);
  ASSERT_TRUE(std::filesystem::exists(IndexFile()));
  std::filesystem::resize_file(IndexFile(),
                               std::filesystem::file_size(IndexFile()) / 2);
  StartAgain();
  ASSERT_TRUE(WaitReady());
  EXPECT_NE(daemon_->Log().find("saved index unusable"), std::string::npos)
      << daemon_->Log();
  Reply r = Recall(21);
  EXPECT_TRUE(r.body["hit"]) << r.raw;
  EXPECT_EQ(r.body["instance_id"], a);
  // The rebuilt index was saved again: the next start loads it.
  Restart();
  EXPECT_NE(daemon_->Log().rfind("index: loaded"), std::string::npos);
}

TEST_F(DaemonIndexTest, BudgetRefusesNewKeyViewsWith507AndCountsThem) {
  // Every key in memory (~40 KB a view), so that 1 MiB fills in a few
  // encounters; compact views take the same path to the refusal.
  StartDaemon({"--max-index-memory-mb=1", "--key-view-cache-mb=-1"});
  Reply refused;
  int added = 0;
  for (int scene = 100; scene < 400; ++scene) {
    refused = Post("/v1/encounters",
                   {{"task", "bottle"},
                    {"object_key", "obj-" + std::to_string(scene)},
                    {"first_frame", Image(SceneJpeg(scene, 0, 320, 240))},
                    {"operations", Ops({{"unscrew-cap", "succeeded"}})},
                    {"success", true}});
    if (refused.status != 201) break;
    ++added;
  }
  ASSERT_EQ(refused.status, 507) << refused.raw;
  EXPECT_GT(added, 0);
  EXPECT_EQ(refused.body["error"]["code"], "insufficient_storage");
  EXPECT_NE(refused.body["error"]["message"].get<std::string>().find(
                "--max-index-memory-mb"),
            std::string::npos);
  // Refused before anything was stored: the instance count did not move.
  Reply instances = Send("GET", "/v1/instances?limit=500");
  ASSERT_EQ(instances.status, 200) << instances.raw;
  EXPECT_EQ(instances.body["data"].size(), static_cast<size_t>(added));
  // Recall still answers.
  EXPECT_EQ(Post("/v1/recall", {{"task", "bottle"},
                                {"image", Image(SceneJpeg(100, 1, 320, 240))}})
                .status,
            200);
  Reply metrics = Send("GET", "/metrics");
  EXPECT_NE(metrics.raw.find("iom_recog_key_views_refused 1"),
            std::string::npos)
      << metrics.raw.substr(0, 2000);
  EXPECT_NE(metrics.raw.find("iom_recog_index_budget_bytes 1048576"),
            std::string::npos);
  EXPECT_NE(metrics.raw.find("iom_recog_index_bytes "), std::string::npos);
}

TEST_F(DaemonIndexTest, CompactViewsWithoutCacheRecallFromTheStore) {
  // No key cached: every verification reads the instance's keys from the
  // SQLite store, across a restart too.
  StartDaemon({"--key-view-cache-mb=0"});
  const int64_t a = Register(11), b = Register(47);
  Reply ra = Recall(11);
  EXPECT_TRUE(ra.body["hit"]) << ra.raw;
  EXPECT_EQ(ra.body["instance_id"], a);
  Restart();
  ASSERT_TRUE(WaitReady());
  // The save held both compact views: no blob decoded at the start.
  EXPECT_NE(daemon_->Log().find("unchanged_since_save=2"), std::string::npos)
      << daemon_->Log();
  Reply rb = Recall(47);
  EXPECT_TRUE(rb.body["hit"]) << rb.raw;
  EXPECT_EQ(rb.body["instance_id"], b);
  Reply metrics = Send("GET", "/metrics");
  EXPECT_NE(metrics.raw.find("iom_recog_key_view_load_failures 0"),
            std::string::npos)
      << metrics.raw.substr(0, 2000);
  EXPECT_NE(metrics.raw.find("iom_recog_key_view_cache_bytes 0"),
            std::string::npos);
}

}  // namespace
}  // namespace iom::testing
