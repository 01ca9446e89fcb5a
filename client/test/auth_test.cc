// The client against an iomd with bearer tokens configured (IOM_TOKENS):
// missing and wrong tokens, scopes, and the public probes.
#include <gtest/gtest.h>

#include "client/test/iomd_process.h"
#include "iom/client.h"

namespace iom::client {
namespace {

using testing::IomdProcess;

constexpr char kWrite[] = "plain-token-1";
constexpr char kAdmin[] = "plain-token-2";
constexpr char kRead[] = "plain-token-3";

class AuthTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::string error;
    daemon_ = IomdProcess::Start({{"IOM_TOKENS", testing::kTestTokens}}, &error)
                  .release();
    ASSERT_NE(daemon_, nullptr) << error;
  }
  static void TearDownTestSuite() {
    delete daemon_;
    daemon_ = nullptr;
  }

  static Client As(const std::string& token) {
    return Client(daemon_->url(), token);
  }

  // An instance to act on, created with the write token.
  static int64_t MakeInstance(const std::string& key) {
    EncounterRequest req;
    req.task = "microwave";
    req.object_key = key;
    req.operations = {{"open-door", Outcome::kSucceeded}};
    req.success = true;
    Result<EncounterResult> r = As(kWrite).PostEncounter(req);
    EXPECT_TRUE(r.ok()) << r.error().ToString();
    return r.ok() ? r->instance_id.value_or(0) : 0;
  }

  static IomdProcess* daemon_;
};

IomdProcess* AuthTest::daemon_ = nullptr;

TEST_F(AuthTest, NoTokenIs401ButProbesArePublic) {
  Client anonymous = As("");
  Result<TaskList> tasks = anonymous.ListTasks();
  ASSERT_FALSE(tasks.ok());
  EXPECT_EQ(tasks.error().http_status, 401);
  EXPECT_EQ(tasks.error().code, "unauthenticated");
  EXPECT_FALSE(tasks.error().retryable);
  EXPECT_TRUE(anonymous.Health().ok());
  EXPECT_TRUE(anonymous.Ready().ok());
}

TEST_F(AuthTest, WrongTokenIs401) {
  Result<VersionInfo> r = As("not-a-token").Version();
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().http_status, 401);
  EXPECT_EQ(r.error().code, "unauthenticated");
}

TEST_F(AuthTest, ReadTokenReadsButCannotWrite) {
  const int64_t id = MakeInstance("auth-read");
  Client reader = As(kRead);
  EXPECT_TRUE(reader.GetInstance(id).ok());
  EXPECT_TRUE(reader.ListInstances().ok());
  EXPECT_TRUE(reader.Metrics().ok());
  RecallRequest req;
  req.task = "microwave";
  req.object_key = "auth-read";
  Result<RecallResult> recall = reader.Recall(req);
  ASSERT_FALSE(recall.ok());
  EXPECT_EQ(recall.error().http_status, 403);
  EXPECT_EQ(recall.error().code, "permission_denied");
  Result<void> del = reader.DeleteInstance(id);
  ASSERT_FALSE(del.ok());
  EXPECT_EQ(del.error().http_status, 403);
}

TEST_F(AuthTest, DeleteAndBackupNeedTheAdminScope) {
  const int64_t id = MakeInstance("auth-admin");
  Client robot = As(kWrite);
  Result<void> by_robot = robot.DeleteInstance(id);
  ASSERT_FALSE(by_robot.ok());
  EXPECT_EQ(by_robot.error().http_status, 403);
  EXPECT_EQ(by_robot.error().code, "permission_denied");
  EXPECT_FALSE(robot.Backup().ok());
  EXPECT_TRUE(robot.OverrideProcedure(id, "microwave", {"open-door"}).ok());

  Client ops = As(kAdmin);
  EXPECT_TRUE(ops.DeleteInstance(id).ok());
  EXPECT_TRUE(ops.Backup().ok());
  EXPECT_FALSE(ops.GetInstance(id).ok());
}

}  // namespace
}  // namespace iom::client
