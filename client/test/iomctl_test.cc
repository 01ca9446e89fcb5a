// iomctl as a user runs it: the real binary against a real iomd, checking
// output and exit codes (0 ok, 1 server error, 2 usage, 3 cannot connect).
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "client/test/iomd_process.h"
#include "iom/client.h"

namespace iom::client {
namespace {

using json = nlohmann::json;
using testing::EnvVars;
using testing::IomdProcess;
using testing::ProcessResult;

std::string TestImage(const std::string& name) {
  return std::string(IOM_CLIENT_TEST_DATA) + "/" + name;
}

ProcessResult Iomctl(std::vector<std::string> args, const EnvVars& env = {}) {
  args.insert(args.begin(), testing::BinDir() + "/iomctl");
  return testing::RunProcess(args, env);
}

class IomctlTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::string error;
    daemon_ = IomdProcess::Start({}, &error).release();
    ASSERT_NE(daemon_, nullptr) << error;
    // Two instances to inspect, made through the library.
    Client client(daemon_->url());
    for (const char* key : {"ctl-a", "ctl-b"}) {
      EncounterRequest req;
      req.task = "microwave";
      req.object_key = key;
      req.first_frame = testing::ReadFile(TestImage("obj1__0.png"));
      req.operations = {{"open-door", Outcome::kFailed},
                        {"release-latch", Outcome::kSucceeded},
                        {"open-door", Outcome::kSucceeded}};
      req.success = true;
      Result<EncounterResult> r = client.PostEncounter(req);
      ASSERT_TRUE(r.ok()) << r.error().ToString();
      ids_.push_back(*r->instance_id);
      encounter_ = r->encounter_id;
    }
  }
  static void TearDownTestSuite() {
    delete daemon_;
    daemon_ = nullptr;
  }

  // iomctl --server <daemon> args...
  static ProcessResult Run(std::vector<std::string> args) {
    args.insert(args.begin(), {"--server", daemon_->url()});
    return Iomctl(args);
  }

  static IomdProcess* daemon_;
  static std::vector<int64_t> ids_;
  static int64_t encounter_;
};

IomdProcess* IomctlTest::daemon_ = nullptr;
std::vector<int64_t> IomctlTest::ids_;
int64_t IomctlTest::encounter_ = 0;

TEST_F(IomctlTest, HealthAndVersion) {
  ProcessResult health = Run({"health"});
  EXPECT_EQ(health.exit_code, 0) << health.err;
  EXPECT_EQ(health.out, "ok\n");
  ProcessResult version = Run({"version", "--json"});
  ASSERT_EQ(version.exit_code, 0) << version.err;
  EXPECT_EQ(json::parse(version.out)["api"], "v1");
  ProcessResult human = Iomctl({"version"}, {{"IOM_SERVER", daemon_->url()}});
  EXPECT_EQ(human.exit_code, 0) << human.err;
  EXPECT_EQ(human.out.rfind("iomd ", 0), 0u) << human.out;
}

TEST_F(IomctlTest, UsageErrorsExitTwo) {
  EXPECT_EQ(Iomctl({}).exit_code, 2);
  EXPECT_EQ(Run({"instances"}).exit_code, 2);
  EXPECT_EQ(Run({"instances", "show", "seven"}).exit_code, 2);
  EXPECT_EQ(Run({"instances", "list", "--bogus"}).exit_code, 2);
  EXPECT_EQ(
      Run({"recall", "--task", "microwave", "/no/such/file.png"}).exit_code, 2);
  EXPECT_EQ(Iomctl({"--server", "not a url", "health"}).exit_code, 2);
  ProcessResult help = Iomctl({"--help"});
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("instances"), std::string::npos);
}

TEST_F(IomctlTest, CannotConnectExitsThree) {
  ProcessResult r =
      Iomctl({"--server", "http://127.0.0.1:1", "--retries", "0", "health"});
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  EXPECT_NE(r.err.find("unavailable"), std::string::npos) << r.err;
}

TEST_F(IomctlTest, ServerErrorsExitOne) {
  ProcessResult r = Run({"encounter", "show", "999999", "--json"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(json::parse(r.out)["error"]["code"], "not_found") << r.out;
  EXPECT_NE(r.err.find("not_found (404)"), std::string::npos) << r.err;
  ProcessResult op =
      Run({"procedure", "set", std::to_string(ids_[0]), "microwave", "fly"});
  EXPECT_EQ(op.exit_code, 1);
  EXPECT_NE(op.err.find("unprocessable"), std::string::npos) << op.err;
}

TEST_F(IomctlTest, ListAndShowInstances) {
  ProcessResult list = Run({"instances", "list"});
  ASSERT_EQ(list.exit_code, 0) << list.err;
  EXPECT_EQ(list.out.rfind("INSTANCE", 0), 0u) << list.out;
  EXPECT_NE(list.out.find("microwave: release-latch,open-door"),
            std::string::npos);
  ProcessResult all =
      Run({"instances", "list", "--limit", "1", "--all", "--json"});
  ASSERT_EQ(all.exit_code, 0) << all.err;
  const json page = json::parse(all.out);
  EXPECT_EQ(page["data"].size(), 2u);
  EXPECT_TRUE(page["next_cursor"].is_null());
  ProcessResult one = Run({"instances", "list", "--limit", "1"});
  EXPECT_NE(one.out.find("(more:"), std::string::npos) << one.out;

  const std::string id = std::to_string(ids_[0]);
  ProcessResult show = Run({"instances", "show", id});
  ASSERT_EQ(show.exit_code, 0) << show.err;
  EXPECT_NE(show.out.find("key         object_key=ctl-a"), std::string::npos)
      << show.out;
  ProcessResult history =
      Run({"instances", "history", id, "--task", "microwave"});
  ASSERT_EQ(history.exit_code, 0) << history.err;
  EXPECT_NE(history.out.find("first revelation"), std::string::npos)
      << history.out;
  ProcessResult encounter =
      Run({"encounter", "show", std::to_string(encounter_)});
  ASSERT_EQ(encounter.exit_code, 0) << encounter.err;
  EXPECT_NE(encounter.out.find("open-door (failed)"), std::string::npos)
      << encounter.out;
}

TEST_F(IomctlTest, ImageOverrideDelete) {
  const std::string id = std::to_string(ids_[1]);
  const std::string dir = testing::MakeTempDir();
  ProcessResult image =
      Run({"instances", "image", id, "--out", dir + "/k.jpg"});
  ASSERT_EQ(image.exit_code, 0) << image.err;
  EXPECT_EQ(testing::ReadFile(dir + "/k.jpg").substr(0, 2), "\xFF\xD8");
  std::filesystem::remove_all(dir);

  ProcessResult set = Run({"procedure", "set", id, "microwave", "open-door"});
  ASSERT_EQ(set.exit_code, 0) << set.err;
  EXPECT_NE(set.out.find("open-door (manual, version 2)"), std::string::npos)
      << set.out;
  ProcessResult del = Run({"instances", "delete", id});
  ASSERT_EQ(del.exit_code, 0) << del.err;
  EXPECT_EQ(Run({"instances", "show", id}).exit_code, 1);
}

TEST_F(IomctlTest, RecallTasksBackup) {
  ProcessResult miss =
      Run({"recall", "--task", "microwave", TestImage("obj5__0.png")});
  ASSERT_EQ(miss.exit_code, 0) << miss.err;
  EXPECT_NE(miss.out.find("result      miss"), std::string::npos) << miss.out;
  ProcessResult key =
      Run({"recall", "--task", "microwave", "--object-key", "ctl-a", "--json"});
  ASSERT_EQ(key.exit_code, 0) << key.err;
  EXPECT_EQ(json::parse(key.out)["kind"], "recalled");

  ProcessResult tasks = Run({"tasks", "list"});
  ASSERT_EQ(tasks.exit_code, 0) << tasks.err;
  EXPECT_NE(tasks.out.find("microwave"), std::string::npos);
  ProcessResult show = Run({"tasks", "show", "microwave"});
  ASSERT_EQ(show.exit_code, 0) << show.err;
  EXPECT_NE(show.out.find("HIDDEN STATE"), std::string::npos) << show.out;

  const std::string dir = testing::MakeTempDir();
  ASSERT_TRUE(testing::WriteFile(
      dir + "/t.json", R"({"name": "ctl-box", "instruction": "open the box",
    "variables": {"open": {"values": [false, true], "initial": false}},
    "operations": {"lift-lid": {"effects": {"open": true}}},
    "goal": {"open": true}})"));
  ProcessResult put = Run({"tasks", "put", dir + "/t.json"});
  EXPECT_EQ(put.exit_code, 0) << put.err;
  EXPECT_EQ(put.out, "registered task ctl-box\n");
  std::filesystem::remove_all(dir);

  ProcessResult backup = Run({"backup"});
  ASSERT_EQ(backup.exit_code, 0) << backup.err;
  ASSERT_FALSE(backup.out.empty());
  EXPECT_TRUE(
      std::filesystem::exists(backup.out.substr(0, backup.out.size() - 1)))
      << backup.out;
}

// iomctl migrate runs the iomd beside it: the daemon's SQLite memory (read
// on a snapshot while it serves) copied into a fresh directory, verified,
// and the copy opens with the same instances.
TEST_F(IomctlTest, MigrateCopiesTheDaemonsStore) {
  const std::string dir = testing::MakeTempDir();
  const std::vector<std::string> args = {"migrate", "--from",
                                         "sqlite:" + daemon_->data_dir(),
                                         "--to", "sqlite:" + dir + "/copy"};
  ProcessResult first = Iomctl(args);
  ASSERT_EQ(first.exit_code, 0) << first.out << first.err;
  EXPECT_NE(first.out.find("migrate: OK"), std::string::npos) << first.out;
  EXPECT_TRUE(std::filesystem::exists(dir + "/copy/iom.db"));
  ProcessResult again = Iomctl(args);
  EXPECT_EQ(again.exit_code, 0) << again.out << again.err;
  EXPECT_NE(again.out.find(" 0 rows written"), std::string::npos) << again.out;
  EXPECT_EQ(Iomctl({"migrate", "--to", "sqlite:" + dir}).exit_code, 2);
  ProcessResult help = Iomctl({"migrate", "--help"});
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("--verify-only"), std::string::npos) << help.out;
  std::filesystem::remove_all(dir);
}

TEST(IomctlAuth, TokenFromEnvironmentIsUsedAndNeverPrinted) {
  std::string error;
  auto daemon =
      IomdProcess::Start({{"IOM_TOKENS", testing::kTestTokens}}, &error);
  ASSERT_TRUE(daemon) << error;
  const EnvVars env = {{"IOM_SERVER", daemon->url()},
                       {"IOM_TOKEN", "plain-token-3"}};
  ProcessResult list = Iomctl({"instances", "list"}, env);
  EXPECT_EQ(list.exit_code, 0) << list.err;
  ProcessResult backup = Iomctl({"backup", "--json"}, env);  // read scope
  EXPECT_EQ(backup.exit_code, 1);
  EXPECT_NE(backup.out.find("permission_denied"), std::string::npos);
  ProcessResult anonymous =
      Iomctl({"--server", daemon->url(), "tasks", "list"});
  EXPECT_EQ(anonymous.exit_code, 1);
  EXPECT_NE(anonymous.err.find("unauthenticated"), std::string::npos);
  ProcessResult help = Iomctl({"--help"}, env);
  for (const ProcessResult* r : {&list, &backup, &anonymous, &help}) {
    EXPECT_EQ(r->out.find("plain-token"), std::string::npos) << r->out;
    EXPECT_EQ(r->err.find("plain-token"), std::string::npos) << r->err;
  }
}

}  // namespace
}  // namespace iom::client
