// iomd end to end on the PostgreSQL backend: a real daemon with
// --database-url on a real cluster. What it learns is recalled, also after
// a restart; with PostgreSQL stopped under requests it answers 503 with
// Retry-After (never 500, never a hang) and /readyz is not ready, and it
// serves again once PostgreSQL is back, having lost nothing it acknowledged.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "server/store/pg/test/pg_test_db.h"
#include "tests/integration/daemon_fixture.h"
#include "tests/support/child_process.h"

namespace iom::testing {
namespace {

using json = nlohmann::json;
using store::pg::testing::TestDatabase;

class PgDaemonTest : public DaemonTest {
 protected:
  void StartOn(const std::string& url) {
    StartDaemon({"--database-url", url},
                {{"IOM_DATABASE_POOL_WAIT_MS", "2000"},
                 {"IOM_DATABASE_STATEMENT_TIMEOUT_MS", "5000"}});
  }
  json Encounter(const std::string& key) {
    return {{"task", "microwave"},
            {"object_key", key},
            {"idempotency_key", key},
            {"frames", {Image(SceneJpeg(7, 0, 160, 120))}},
            {"operations", Ops({{"open-door", "succeeded"}})},
            {"success", true}};
  }
};

TEST_F(PgDaemonTest, RecallsWhatItLearnedAlsoAfterARestart) {
  StatusOr<TestDatabase> db = TestDatabase::Create();
  ASSERT_TRUE(db.ok()) << db.status().ToString();
  StartOn(db->url());
  Reply miss = Post("/v1/recall",
                    {{"task", "bottle"}, {"image", Image(SceneJpeg(11, 1))}});
  ASSERT_EQ(miss.status, 200) << miss.raw;
  EXPECT_FALSE(miss.body["hit"]) << miss.raw;
  Reply posted =
      Post("/v1/encounters", {{"task", "bottle"},
                              {"first_frame", Image(SceneJpeg(11, 0))},
                              {"operations", Ops({{"lift-cap", "failed"},
                                                  {"unscrew-cap", "succeeded"},
                                                  {"lift-cap", "succeeded"}})},
                              {"success", true}});
  ASSERT_EQ(posted.status, 201) << posted.raw;
  for (int run = 0; run < 2; ++run) {
    Reply recalled = Post(
        "/v1/recall", {{"task", "bottle"}, {"image", Image(SceneJpeg(11, 1))}});
    EXPECT_TRUE(recalled.body["hit"]) << recalled.raw;
    EXPECT_EQ(recalled.body["instance_id"], posted.body["instance_id"]);
    EXPECT_EQ(recalled.body["procedure"], json({"unscrew-cap", "lift-cap"}));
    if (run == 0) Restart();
  }
  // The memory is in PostgreSQL, not in the data dir.
  EXPECT_FALSE(std::filesystem::exists(dir_ / "data" / "iom.db"));
}

// The upgrade path: a memory learned on SQLite, copied with
// `iomd migrate` into PostgreSQL, recalled there; the copy re-runs as a
// no-op.
TEST_F(PgDaemonTest, MigratedSqliteMemoryIsRecalledFromPostgresql) {
  StatusOr<TestDatabase> db = TestDatabase::Create();
  ASSERT_TRUE(db.ok()) << db.status().ToString();
  StartDaemon();  // the default: SQLite in the data dir
  Reply posted = Post("/v1/encounters", Encounter("mug-7"));
  ASSERT_EQ(posted.status, 201) << posted.raw;
  ASSERT_EQ(daemon_->Stop(), 0) << daemon_->Log();
  const std::vector<std::string> migrate = {
      std::string(IOM_BIN_DIR) + "/iomd",   "migrate", "--from",
      "sqlite:" + (dir_ / "data").string(), "--to",    db->url()};
  ProcessOutput first = RunProcess(migrate, {.env = {}, .clear_iom_env = true});
  ASSERT_EQ(first.exit_code, 0) << first.out << first.err;
  EXPECT_NE(first.out.find("migrate: OK"), std::string::npos) << first.out;
  ProcessOutput again = RunProcess(migrate, {.env = {}, .clear_iom_env = true});
  ASSERT_EQ(again.exit_code, 0) << again.out << again.err;
  EXPECT_NE(again.out.find(" 0 rows written"), std::string::npos) << again.out;
  std::filesystem::remove_all(dir_ / "data");  // nothing left to fall back on
  StartOn(db->url());
  Reply recalled =
      Post("/v1/recall", {{"task", "microwave"}, {"object_key", "mug-7"}});
  EXPECT_EQ(recalled.status, 200) << recalled.raw;
  EXPECT_EQ(recalled.body["instance_id"], posted.body["instance_id"]);
  EXPECT_EQ(recalled.body["procedure"], json({"open-door"})) << recalled.raw;
  Reply encounter =
      Send("GET", "/v1/encounters/" + posted.body["encounter_id"].dump());
  EXPECT_EQ(encounter.status, 200) << encounter.raw;
}

// Its own cluster: stopping the shared one would fail the other tests.
class PgDaemonFaultTest : public PgDaemonTest {
 protected:
  void SetUp() override {
    PgDaemonTest::SetUp();
    const char* src = std::getenv("IOM_SOURCE_DIR");
    ASSERT_NE(src, nullptr);
    script_ = std::string(src) + "/server/store/pg/test/pg_cluster.sh";
    state_ = (dir_ / "cluster").string();
    ASSERT_EQ(Cluster("start"), 0);
  }
  void TearDown() override {
    daemon_.reset();
    (void)Cluster("stop");
    PgDaemonTest::TearDown();
  }
  int Cluster(const std::string& cmd) {
    const std::string line = script_ + " " + cmd + " " + state_ + " >>" +
                             (dir_ / "cluster.log").string() + " 2>&1";
    return std::system(line.c_str());
  }
  std::string Url() {
    std::ifstream in(state_ + "/url");
    std::string url;
    std::getline(in, url);
    return url;
  }

  std::string script_;
  std::string state_;
};

TEST_F(PgDaemonFaultTest, PostgresDownIs503WithRetryAfterAndServiceResumes) {
  StartOn(Url());
  std::vector<std::pair<int64_t, std::string>> acknowledged;
  for (int i = 0; i < 5; ++i) {
    const std::string key = "before-" + std::to_string(i);
    Reply r = Post("/v1/encounters", Encounter(key));
    ASSERT_EQ(r.status, 201) << r.raw;
    acknowledged.emplace_back(r.body["encounter_id"].get<int64_t>(), key);
  }
  ASSERT_EQ(Cluster("pause"), 0);
  client_->set_read_timeout(30, 0);  // a hang fails the request below
  for (int i = 0; i < 6; ++i) {
    const std::string key = "during-" + std::to_string(i);
    Reply r = i % 2 == 0 ? Post("/v1/encounters", Encounter(key))
                         : Post("/v1/recall",
                                {{"task", "microwave"}, {"object_key", key}});
    ASSERT_NE(r.status, 0) << "no answer while PostgreSQL is down";
    EXPECT_EQ(r.status, 503) << r.raw;
    EXPECT_TRUE(r.headers.count("Retry-After")) << r.raw;
  }
  Reply ready = Send("GET", "/readyz");
  EXPECT_EQ(ready.status, 503) << ready.raw;
  EXPECT_NE(ready.raw.find("store"), std::string::npos) << ready.raw;
  ASSERT_EQ(Cluster("resume"), 0);
  const auto resumed = std::chrono::steady_clock::now();
  int status = 0;
  while (std::chrono::steady_clock::now() - resumed <
         std::chrono::seconds(60)) {
    Reply r = Post("/v1/encounters", Encounter("after"));
    status = r.status;
    if (status == 201) {
      acknowledged.emplace_back(r.body["encounter_id"].get<int64_t>(), "after");
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_EQ(status, 201) << "not served again after PostgreSQL came back";
  std::printf(
      "[ figure ] served again %.2f s after PostgreSQL was back\n",
      std::chrono::duration<double>(std::chrono::steady_clock::now() - resumed)
          .count());
  EXPECT_EQ(Send("GET", "/readyz").status, 200);
  for (const auto& [id, key] : acknowledged) {
    Reply enc = Send("GET", "/v1/encounters/" + std::to_string(id));
    EXPECT_EQ(enc.status, 200) << "lost encounter " << id;
    Reply recall =
        Post("/v1/recall", {{"task", "microwave"}, {"object_key", key}});
    EXPECT_EQ(recall.body["procedure"], json({"open-door"})) << key;
  }
}

}  // namespace
}  // namespace iom::testing
