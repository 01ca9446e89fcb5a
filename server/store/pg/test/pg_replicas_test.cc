// Two real iomd replicas on one PostgreSQL database agree on what they can
// recognise (docs/operations.md#fleet): an object learned through A is
// recalled by image on B, an instance deleted through A stops being
// recalled on B, and B catches up also after its LISTEN connection was
// killed. The waits are bounded polls; the tests assert the outcome.
//
// IOM_SYNC_BENCH_TRIALS=N (default 1) repeats the first check with N new
// objects and prints the time from A's 201 to B's first hit
// (docs/operations.md#fleet has the figure and the command).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "server/store/pg/conn.h"
#include "server/store/pg/test/pg_test_db.h"
#include "tests/integration/daemon_fixture.h"

namespace iom::testing {
namespace {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;
using store::pg::testing::TestDatabase;

constexpr auto kBound = std::chrono::seconds(10);

class PgReplicasTest : public DaemonTest {
 protected:
  void SetUp() override {
    DaemonTest::SetUp();
    StatusOr<TestDatabase> db = TestDatabase::Create();
    ASSERT_TRUE(db.ok()) << db.status().ToString();
    db_ = std::make_unique<TestDatabase>(std::move(db).value());
    // A is the fixture's daemon_/client_; B is started beside it.
    StartDaemon({"--database-url", db_->url()}, {{"IOM_REPLICA_ID", "a"}});
    DaemonOptions b;
    b.data_dir = (dir_ / "data-b").string();
    b.args = {"--database-url", db_->url()};
    b.env = {{"IOM_REPLICA_ID", "b"}};
    b.log_path = (dir_ / "iomd-b.log").string();
    b_ = std::make_unique<DaemonProcess>(b);
    ASSERT_TRUE(b_->Start()) << b_->Log();
    b_client_ = std::make_unique<httplib::Client>("127.0.0.1", b_->port());
    b_client_->set_read_timeout(30, 0);
  }
  void TearDown() override {
    b_client_.reset();
    b_.reset();
    DaemonTest::TearDown();
    db_.reset();
  }

  // Learns a new object through A; its instance id (0 on failure).
  int64_t LearnOnA(int seed) {
    Reply posted = Post("/v1/encounters",
                        {{"task", "bottle"},
                         {"first_frame", Image(SceneJpeg(seed, 0))},
                         {"operations", Ops({{"unscrew-cap", "succeeded"}})},
                         {"success", true}});
    EXPECT_EQ(posted.status, 201) << posted.raw;
    return posted.status == 201 ? posted.body["instance_id"].get<int64_t>() : 0;
  }
  // B's recall of the object by another view: the instance hit, or 0.
  int64_t RecallOnB(int seed) {
    const json body = {{"task", "bottle"},
                       {"image", Image(SceneJpeg(seed, 1))}};
    const auto start = Clock::now();
    httplib::Result res =
        b_client_->Post("/v1/recall", body.dump(), "application/json");
    last_recall_ms_ =
        std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    if (!res || res->status != 200) return -1;
    json reply = json::parse(res->body, nullptr, false);
    return reply.value("hit", false) ? reply["instance_id"].get<int64_t>() : 0;
  }
  // Polls B until its recall of `seed` is `want` (bounded); B's answer.
  int64_t PollB(int seed, int64_t want) {
    const auto end = Clock::now() + kBound;
    int64_t got = RecallOnB(seed);
    while (got != want && Clock::now() < end) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      got = RecallOnB(seed);
    }
    return got;
  }
  // Terminates B's LISTEN session; how many were terminated.
  int KillListenerOfB() {
    StatusOr<std::unique_ptr<store::pg::Conn>> conn =
        store::pg::Conn::Open({.url = db_->admin_url()});
    if (!conn.ok()) return -1;
    StatusOr<store::pg::Result> r = (*conn)->Exec(
        "SELECT count(*) FILTER (WHERE pg_terminate_backend(pid))::bigint "
        "FROM pg_stat_activity WHERE application_name = 'iomd-listen:b' "
        "AND datname = $1",
        {store::pg::Param::Text(db_->name())}, "terminate listener");
    return r.ok() ? static_cast<int>(r->Int(0, 0)) : -1;
  }

  std::unique_ptr<TestDatabase> db_;
  std::unique_ptr<DaemonProcess> b_;
  std::unique_ptr<httplib::Client> b_client_;
  double last_recall_ms_ = 0;  // of the last RecallOnB
};

TEST_F(PgReplicasTest, ObjectLearnedThroughAIsRecalledOnB) {
  const char* env = std::getenv("IOM_SYNC_BENCH_TRIALS");
  const int trials = env ? std::max(1, std::atoi(env)) : 1;
  std::vector<double> ms, recall_ms;
  for (int t = 0; t < trials; ++t) {
    const int seed = 100 + t;
    // The store is empty before the first: B must miss. (Later synthetic
    // scenes may look like earlier ones to the recognizer; B's first hit
    // is counted only on the new instance's id.)
    if (t == 0) {
      EXPECT_EQ(RecallOnB(seed), 0) << "B knew the object already";
    }
    const int64_t id = LearnOnA(seed);
    ASSERT_GT(id, 0);
    const auto acked = Clock::now();
    ASSERT_EQ(PollB(seed, id), id) << "B never recalled object " << seed << "\n"
                                   << b_->Log();
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - acked)
                     .count());
    recall_ms.push_back(last_recall_ms_);
  }
  std::sort(ms.begin(), ms.end());
  std::sort(recall_ms.begin(), recall_ms.end());
  auto at = [&](double q) {
    return ms[std::min(ms.size() - 1, static_cast<size_t>(q * ms.size()))];
  };
  std::printf(
      "[ figure ] A's 201 to B's first hit, %zu trials: p50 %.1f ms, p99 "
      "%.1f ms, max %.1f ms (B's hitting recall itself: p50 %.1f ms)\n",
      ms.size(), at(0.50), at(0.99), ms.back(),
      recall_ms[recall_ms.size() / 2]);
}

TEST_F(PgReplicasTest, InstanceDeletedThroughAIsForgottenOnB) {
  const int64_t id = LearnOnA(7);
  ASSERT_GT(id, 0);
  ASSERT_EQ(PollB(7, id), id) << b_->Log();
  ASSERT_EQ(Send("DELETE", "/v1/instances/" + std::to_string(id)).status, 204);
  EXPECT_EQ(PollB(7, 0), 0) << "B still recalls the deleted instance";
}

TEST_F(PgReplicasTest, BCatchesUpAfterItsListenConnectionIsKilled) {
  // B listens once its index is loaded: wait until the session is there.
  int killed = 0;
  for (auto end = Clock::now() + kBound; killed == 0 && Clock::now() < end;) {
    killed = KillListenerOfB();
    if (killed == 0) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_EQ(killed, 1);
  const int64_t id = LearnOnA(9);
  ASSERT_GT(id, 0);
  EXPECT_EQ(PollB(9, id), id) << b_->Log();
  // And B listens again.
  killed = 0;
  for (auto end = Clock::now() + kBound; killed == 0 && Clock::now() < end;) {
    killed = KillListenerOfB();
    if (killed == 0) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_EQ(killed, 1) << "B did not reconnect its listener";
}

}  // namespace
}  // namespace iom::testing
