// Crash loop: robots stream encounters (with frames) and recalls while iomd
// is killed with SIGKILL at random moments and restarted on the same data
// dir, again and again (20 kills; 200 with IOM_FAULT_LONG=1). A mock VLM
// with latency keeps distillation jobs in flight at kill time. After every
// restart:
//  - the database passes integrity_check and the store's invariants
//    (nothing half-written: no encounter without its frames, no pending
//    encounter without its job, no procedure without its history);
//  - every acknowledged encounter and recall is there, with its frames and
//    procedure, over the API;
//  - a post that was in flight at the kill, re-sent with its idempotency
//    key, is stored exactly once.
// At the end every pending job has finished with the VLM's answer.
#include <algorithm>
#include <atomic>
#include <mutex>
#include <random>
#include <set>
#include <thread>

#include "tests/fault/fault_fixture.h"

namespace iom::testing {
namespace {

using json = nlohmann::json;

struct Posted {
  std::string key;
  json body;
  bool labelled = true;
  bool latched = false;
  int frames = 0;
  int64_t encounter_id = 0;
  int round = 0;
};

class Ledger {
 public:
  void Acked(Posted p) {
    std::lock_guard<std::mutex> lock(mu_);
    keys_.push_back(p.key);
    acked_.push_back(std::move(p));
  }
  void InFlight(Posted p) {
    std::lock_guard<std::mutex> lock(mu_);
    in_flight_.push_back(std::move(p));
  }
  void Recalled(int64_t id) {
    std::lock_guard<std::mutex> lock(mu_);
    recalls_.push_back(id);
  }
  void Error(std::string e) {
    std::lock_guard<std::mutex> lock(mu_);
    errors_.push_back(std::move(e));
  }
  // A labelled, acknowledged key for the recaller, if any.
  std::optional<Posted> PickLabelled(std::mt19937& rng) {
    std::lock_guard<std::mutex> lock(mu_);
    if (acked_.empty()) return std::nullopt;
    for (int tries = 0; tries < 8; ++tries) {
      const Posted& p = acked_[rng() % acked_.size()];
      if (p.labelled) return p;
    }
    return std::nullopt;
  }
  std::vector<Posted> TakeInFlight() {
    std::lock_guard<std::mutex> lock(mu_);
    return std::exchange(in_flight_, {});
  }
  std::vector<Posted> acked() {
    std::lock_guard<std::mutex> lock(mu_);
    return acked_;
  }
  std::vector<int64_t> recalls() {
    std::lock_guard<std::mutex> lock(mu_);
    return recalls_;
  }
  std::vector<std::string> errors() {
    std::lock_guard<std::mutex> lock(mu_);
    return errors_;
  }

 private:
  std::mutex mu_;
  std::vector<Posted> acked_;
  std::vector<std::string> keys_;
  std::vector<Posted> in_flight_;
  std::vector<int64_t> recalls_;
  std::vector<std::string> errors_;
};

std::string IdList(const std::vector<int64_t>& ids) {
  std::string out;
  for (int64_t id : ids) out += (out.empty() ? "" : ",") + std::to_string(id);
  return out.empty() ? "0" : out;
}

class CrashLoopTest : public FaultTest {
 protected:
  // Posts `p`; true when it was acknowledged (201, or 200 replayed).
  bool PostEncounter(httplib::Client& c, Posted p, Ledger& ledger) {
    auto res = c.Post("/v1/encounters", p.body.dump(), "application/json");
    if (!res) {
      ledger.InFlight(std::move(p));  // no answer: not acknowledged
      return false;
    }
    if (res->status == 201 || res->status == 200) {
      const json body = json::parse(res->body, nullptr, false);
      p.encounter_id = body.value("encounter_id", int64_t{0});
      ledger.Acked(std::move(p));
      return true;
    }
    if (res->status == 503) {  // overloaded: not acknowledged, send again
      ledger.InFlight(std::move(p));
      return false;
    }
    ledger.Error("POST " + p.key + ": " + std::to_string(res->status) + " " +
                 res->body);
    return false;
  }

  // Writer `w`: labelled encounters with 1-3 frames, half of them latched;
  // every fourth one unlabelled (a VLM job).
  void Writer(int w, int round, std::atomic<bool>& stop, Ledger& ledger,
              std::atomic<int>& serial) {
    auto c = NewClient();
    while (!stop) {
      const int n = serial++;
      Posted p;
      p.key = "r" + std::to_string(round) + "-w" + std::to_string(w) + "-" +
              std::to_string(n);
      p.round = round;
      p.frames = 1 + n % 3;
      p.labelled = (n % 4) != 3;
      p.latched = (n % 2) == 0;
      p.body = p.labelled ? LabelledEncounter(p.key, p.frames, p.latched, n)
                          : UnlabelledEncounter(p.key, p.frames, n);
      const bool labelled = p.labelled;
      if (!PostEncounter(*c, std::move(p), ledger)) break;
      // VLM jobs at a rate the two job workers keep up with.
      if (!labelled) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }

  void Recaller(std::atomic<bool>& stop, Ledger& ledger, uint32_t seed) {
    auto c = NewClient();
    std::mt19937 rng(seed);
    while (!stop) {
      std::optional<Posted> p = ledger.PickLabelled(rng);
      if (!p) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
        continue;
      }
      const json body = {{"task", "microwave"}, {"object_key", p->key}};
      auto res = c->Post("/v1/recall", body.dump(), "application/json");
      if (!res) break;
      if (res->status != 200) {
        if (res->status != 503) {
          ledger.Error("recall " + p->key + ": " + std::to_string(res->status));
        }
        continue;
      }
      const json r = json::parse(res->body, nullptr, false);
      if (r.value("kind", "") != "recalled" ||
          r["procedure"] != ExpectedProcedure(p->latched)) {
        ledger.Error("recall " + p->key + " answered " + res->body);
      }
      ledger.Recalled(r.value("recall_id", int64_t{0}));
    }
  }

  // The acknowledged encounter over the API: there, with its frames, and
  // (labelled) recalled with its procedure.
  void VerifyOverApi(const Posted& p) {
    Reply enc = Send("GET", "/v1/encounters/" + std::to_string(p.encounter_id));
    ASSERT_EQ(enc.status, 200) << "lost encounter " << p.key;
    EXPECT_EQ(enc.body["frame_count"], p.frames) << p.key;
    EXPECT_EQ(enc.body["idempotency_key"], p.key);
    if (p.labelled) {
      EXPECT_EQ(enc.body["distillation"], "done") << enc.raw;
      Reply recall =
          Post("/v1/recall", {{"task", "microwave"}, {"object_key", p.key}});
      EXPECT_EQ(recall.body["procedure"], ExpectedProcedure(p.latched))
          << p.key << " " << recall.raw;
    } else {
      const std::string d = enc.body.value("distillation", "");
      EXPECT_TRUE(d == "pending" || d == "done") << enc.raw;
    }
  }

  // Every acknowledged encounter is in the file with all its frames.
  // Returns how many are missing.
  int64_t VerifyInDatabase(const std::vector<Posted>& acked) {
    std::vector<int64_t> ids;
    for (const Posted& p : acked) ids.push_back(p.encounter_id);
    const int64_t present =
        QueryInt(DbPath(), "SELECT count(*) FROM encounters WHERE id IN (" +
                               IdList(ids) + ")");
    EXPECT_EQ(present, static_cast<int64_t>(acked.size()));
    int64_t frames = 0;
    for (const Posted& p : acked) frames += p.frames;
    EXPECT_EQ(
        QueryInt(
            DbPath(),
            "SELECT count(*) FROM encounter_frames WHERE encounter_id IN (" +
                IdList(ids) + ")"),
        frames);
    return static_cast<int64_t>(acked.size()) - present;
  }
};

TEST_F(CrashLoopTest, SigkillAtRandomMomentsLosesNothingAcknowledged) {
  const int rounds = LongMode() ? 200 : 20;
  auto mock = std::make_unique<MockVlmProcess>(
      (dir_ / "mock.log").string(),
      std::vector<std::string>{"--latency-ms", "300"});
  ASSERT_TRUE(mock->Start());
  StartDaemon({"--vlm-base-url", mock->base_url(), "--vlm-model", "mock-vlm",
               "--job-workers", "2", "--job-max-attempts", "10000",
               "--distill-vlm-deadline-ms", "20000"});
  std::mt19937 rng(20240611u);
  Ledger ledger;
  std::atomic<int> serial{0};
  size_t retried = 0, quick_kills = 0;
  int64_t lost = 0;
  for (int round = 0; round < rounds; ++round) {
    std::atomic<bool> stop{false};
    std::vector<std::thread> threads;
    for (int w = 0; w < 2; ++w) {
      threads.emplace_back([&, w] { Writer(w, round, stop, ledger, serial); });
    }
    threads.emplace_back([&] { Recaller(stop, ledger, rng()); });
    // One kill in five lands right after start-up (jobs being requeued,
    // the first writes after recovery); the others mid-stream.
    const bool quick = rng() % 5 == 0;
    quick_kills += quick;
    const int wait_ms = quick ? static_cast<int>(rng() % 60)
                              : 200 + static_cast<int>(rng() % 1300);
    std::this_thread::sleep_for(std::chrono::milliseconds(wait_ms));
    daemon_->Kill();
    stop = true;
    for (std::thread& t : threads) t.join();

    ASSERT_TRUE(daemon_->Start()) << daemon_->Log();
    client_ = NewClient();
    const std::vector<std::string> problems = CheckDatabase(DbPath());
    ASSERT_TRUE(problems.empty())
        << "round " << round << ": " << problems.front();
    const std::vector<Posted> acked = ledger.acked();
    lost = std::max(lost, VerifyInDatabase(acked));
    EXPECT_EQ(QueryInt(DbPath(), "SELECT count(*) FROM recalls WHERE id IN (" +
                                     IdList(ledger.recalls()) + ")"),
              static_cast<int64_t>(ledger.recalls().size()));
    // This round's acknowledgements and a sample of older ones, over HTTP.
    for (const Posted& p : acked) {
      if (p.round == round || rng() % 16 == 0) VerifyOverApi(p);
    }
    // What was in flight at the kill, sent again with the same key: stored
    // once, whether or not its first attempt had committed.
    for (Posted& p : ledger.TakeInFlight()) {
      ++retried;
      const std::string key = p.key;
      ASSERT_TRUE(PostEncounter(*client_, std::move(p), ledger)) << key;
      EXPECT_EQ(QueryInt(DbPath(),
                         "SELECT count(*) FROM encounters WHERE "
                         "idempotency_key = '" +
                             key + "'"),
                1);
    }
    if (HasFatalFailure()) return;
  }
  // Every acknowledged encounter, and every VLM job run to its end.
  const std::vector<Posted> acked = ledger.acked();
  lost = std::max(lost, VerifyInDatabase(acked));
  for (const Posted& p : acked) VerifyOverApi(p);
  size_t unlabelled = 0;
  for (const Posted& p : acked) {
    if (p.labelled) continue;
    ++unlabelled;
    json enc;
    for (int i = 0; i < 1200; ++i) {
      enc =
          Send("GET", "/v1/encounters/" + std::to_string(p.encounter_id)).body;
      if (enc.value("distillation", "") != "pending") break;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    EXPECT_EQ(enc["distillation"], "done") << p.key << " " << enc.dump();
    EXPECT_EQ(enc["procedure"], ExpectedProcedure(true)) << p.key;
  }
  const int64_t resumed =
      QueryInt(DbPath(), "SELECT count(*) FROM jobs WHERE attempts > 1");
  EXPECT_TRUE(CheckDatabase(DbPath()).empty());
  EXPECT_EQ(daemon_->Stop(), 0);
  EXPECT_TRUE(CheckDatabase(DbPath()).empty());
  for (const std::string& e : ledger.errors()) ADD_FAILURE() << e;
  EXPECT_GE(acked.size(), static_cast<size_t>(rounds));
  EXPECT_GT(unlabelled, 0u);
  EXPECT_GT(resumed, 0) << "no job was interrupted by a kill";
  std::printf(
      "crash-loop: kills=%d (right after start: %zu) "
      "acknowledged_encounters=%zu "
      "frames=%lld acknowledged_recalls=%zu in_flight_resent=%zu "
      "vlm_jobs=%zu jobs_resumed_after_kill=%lld acknowledged_lost=%lld\n",
      rounds, quick_kills, acked.size(),
      static_cast<long long>(
          QueryInt(DbPath(), "SELECT count(*) FROM encounter_frames")),
      ledger.recalls().size(), retried, unlabelled,
      static_cast<long long>(resumed), static_cast<long long>(lost));
  EXPECT_EQ(lost, 0);
}

}  // namespace
}  // namespace iom::testing
