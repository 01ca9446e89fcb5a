// Disk full and I/O errors: the fault shim (LD_PRELOAD) makes writes and
// syncs of files in the data dir fail while a control file exists. While
// it does, writes answer 507 with the JSON error and nothing else changes;
// reads keep working; the database stays sound; once space returns (the
// control file is removed, the daemon is not restarted) writes succeed
// again, and everything acknowledged is there, also after a restart.
#include <thread>

#include "tests/fault/fault_fixture.h"

namespace iom::testing {
namespace {

using json = nlohmann::json;

struct DiskFault {
  const char* what;
  const char* spec;  // the control file, see fault_shim.cc
};

// Writes and syncs failing from the first call, syncs only (the WAL frames
// reach the page cache, the commit's fsync fails), a short write before
// ENOSPC, and a failure after a few writes have gone through (mid-commit).
const DiskFault kFaults[] = {
    {"disk full", "ENOSPC"},
    {"fsync fails with EIO", "EIO sync"},
    {"short write, then disk full", "ENOSPC write short"},
    {"write EIO in the middle of a commit", "EIO write after=2"},
    {"quota exceeded", "EDQUOT"},
};

class DiskFaultTest : public FaultTest {
 protected:
  // Posts a labelled encounter; returns the status and records what was
  // acknowledged.
  int PostOne(const std::string& key, bool latched) {
    Reply r =
        Post("/v1/encounters", LabelledEncounter(key, 2, latched, serial_++));
    if (r.status == 201 || r.status == 200) {
      acked_.emplace_back(key, latched);
      ids_[key] = r.body["encounter_id"].get<int64_t>();
    } else {
      EXPECT_TRUE(r.body.contains("error")) << key << ": " << r.raw;
      last_error_ = r.body;
    }
    return r.status;
  }
  void VerifyAcked() {
    for (const auto& [key, latched] : acked_) {
      Reply enc = Send("GET", "/v1/encounters/" + std::to_string(ids_[key]));
      ASSERT_EQ(enc.status, 200) << "lost " << key;
      EXPECT_EQ(enc.body["frame_count"], 2) << key;
      Reply recall =
          Post("/v1/recall", {{"task", "microwave"}, {"object_key", key}});
      ASSERT_EQ(recall.status, 200) << recall.raw;
      EXPECT_EQ(recall.body["procedure"], ExpectedProcedure(latched)) << key;
    }
  }

  std::vector<std::pair<std::string, bool>> acked_;
  std::map<std::string, int64_t> ids_;
  json last_error_;
  int serial_ = 1;
};

TEST_F(DiskFaultTest, WritesFailCleanlyAndRecoverWhenSpaceReturns) {
  StartDaemonWithShim();
  for (int i = 0; i < 3; ++i) {
    ASSERT_EQ(PostOne("base-" + std::to_string(i), i % 2 == 0), 201);
  }
  int rejected = 0;
  for (const DiskFault& f : kFaults) {
    SCOPED_TRACE(f.what);
    SetFault(f.spec);
    int failed_here = 0;
    for (int i = 0; i < 4; ++i) {
      const std::string key = std::string(f.spec) + "-" + std::to_string(i);
      const int status = PostOne(key, i % 2 == 0);
      if (status == 201) continue;  // let through before the fault (after=N)
      ++failed_here;
      EXPECT_EQ(status, 507) << key << " " << last_error_.dump();
      EXPECT_EQ(last_error_["error"]["code"], "insufficient_storage");
      // A rejected encounter left nothing behind.
      EXPECT_EQ(QueryInt(DbPath(),
                         "SELECT count(*) FROM encounters WHERE "
                         "idempotency_key = '" +
                             key + "'"),
                0);
    }
    EXPECT_GT(failed_here, 0);
    rejected += failed_here;
    // Reads do not need the disk to take writes.
    EXPECT_EQ(Send("GET", "/v1/instances?limit=5").status, 200);
    EXPECT_EQ(Send("GET", "/healthz").status, 200);
    EXPECT_EQ(
        Send("GET", "/v1/encounters/" + std::to_string(ids_["base-0"])).status,
        200);
    ClearFault();
    // Space is back: the next write succeeds, without a restart.
    ASSERT_EQ(PostOne(std::string("after-") + f.spec, false), 201)
        << last_error_.dump();
    EXPECT_GT(InjectedFaults(), 0);
    const std::vector<std::string> problems = CheckDatabase(DbPath());
    EXPECT_TRUE(problems.empty()) << problems.front();
    VerifyAcked();
  }
  ASSERT_EQ(daemon_->Stop(), 0) << daemon_->Log();
  EXPECT_TRUE(CheckDatabase(DbPath()).empty());
  ASSERT_TRUE(daemon_->Start());
  client_ = NewClient();
  VerifyAcked();
  std::printf(
      "disk-faults: kinds=%zu writes_rejected=%d acknowledged=%zu lost=0\n",
      std::size(kFaults), rejected, acked_.size());
}

// A crash while the disk is failing: after the restart (space back) the
// database is sound, what was acknowledged is there, and a post that got
// 507 can be sent again with its idempotency key and is stored once.
TEST_F(DiskFaultTest, CrashWhileTheDiskFailsRecoversOnRestart) {
  StartDaemonWithShim();
  ASSERT_EQ(PostOne("before", true), 201);
  for (const char* spec : {"EIO sync", "ENOSPC write short"}) {
    SCOPED_TRACE(spec);
    SetFault(spec);
    const std::string key = std::string("during-") + spec;
    ASSERT_EQ(PostOne(key, false), 507);
    daemon_->Kill();
    ClearFault();
    ASSERT_TRUE(daemon_->Start()) << daemon_->Log();
    client_ = NewClient();
    const std::vector<std::string> problems = CheckDatabase(DbPath());
    ASSERT_TRUE(problems.empty()) << problems.front();
    VerifyAcked();
    // Not acknowledged, so the robot sends it again: 201, or 200 if the
    // failed commit's frames reached the file after all (a failed fsync
    // does not undo a write); once either way.
    const int again = PostOne(key, false);
    EXPECT_TRUE(again == 201 || again == 200) << again;
    EXPECT_EQ(QueryInt(DbPath(),
                       "SELECT count(*) FROM encounters WHERE "
                       "idempotency_key = '" +
                           key + "'"),
              1);
  }
  VerifyAcked();
}

// The durable job queue under a failing disk: a VLM job whose result
// cannot be written is retried, and finishes once space returns.
TEST_F(DiskFaultTest, DistillationJobsOutliveAFailingDisk) {
  auto mock = std::make_unique<MockVlmProcess>(
      (dir_ / "mock.log").string(),
      std::vector<std::string>{"--latency-ms", "1500"});
  ASSERT_TRUE(mock->Start());
  StartDaemonWithShim({"--vlm-base-url", mock->base_url(), "--vlm-model",
                       "mock-vlm", "--job-max-attempts", "50"});
  Reply posted = Post("/v1/encounters", UnlabelledEncounter("job", 1, 3));
  ASSERT_EQ(posted.status, 201) << posted.raw;
  EXPECT_EQ(posted.body["distillation"], "pending");
  SetFault("ENOSPC");  // while the VLM is still thinking
  std::this_thread::sleep_for(std::chrono::seconds(3));
  const std::string path =
      "/v1/encounters/" +
      std::to_string(posted.body["encounter_id"].get<int64_t>());
  EXPECT_EQ(Send("GET", path).body["distillation"], "pending");
  ClearFault();
  json enc;
  for (int i = 0; i < 600; ++i) {
    enc = Send("GET", path).body;
    if (enc.value("distillation", "") != "pending") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_EQ(enc["distillation"], "done") << enc.dump();
  EXPECT_EQ(enc["procedure"], ExpectedProcedure(true));
  EXPECT_TRUE(CheckDatabase(DbPath()).empty());
}

}  // namespace
}  // namespace iom::testing
