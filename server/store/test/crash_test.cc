// Durability under kill -9: a forked writer process streams encounters and
// procedure changes and reports each one on a pipe once Write() has
// returned OK; the test kills it mid-stream with SIGKILL, several times, and
// then requires an intact database holding every acknowledged write.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "server/store/sqlite_store.h"
#include "server/store/test/test_util.h"

namespace iom::store {
namespace {

using ::iom::store::testing::TempDir;

constexpr int kRounds = 5;
constexpr int kFramesPerEncounter = 3;
constexpr char kTask[] = "crash-task";

// One acknowledged write; 32 bytes, so a pipe write of it is atomic.
struct Ack {
  int64_t seq;
  int64_t encounter_id;
  int64_t instance_id;
  int64_t version;
};

std::string IdempotencyKey(int round, int64_t seq) {
  return "r" + std::to_string(round) + "-" + std::to_string(seq);
}

std::string Frame(int64_t seq, int k) {
  return std::string(4096, static_cast<char>('a' + (seq + k) % 26)) +
         std::to_string(seq);
}

Status WriteOne(Store& store, int round, int64_t seq, int64_t instance,
                Ack* ack) {
  return store.Write([&](WriteTxn& txn) -> Status {
    EncounterRecord e;
    e.idempotency_key = IdempotencyKey(round, seq);
    e.task = kTask;
    e.instance_id = instance;
    e.body = R"({"seq":)" + std::to_string(seq) + "}";
    std::vector<std::string> frames;
    for (int k = 0; k < kFramesPerEncounter; ++k)
      frames.push_back(Frame(seq, k));
    IOM_ASSIGN_OR_RETURN(ack->encounter_id, txn.InsertEncounter(e, frames));
    ProcedureChange change;
    change.task = kTask;
    change.procedure = {"op-" + std::to_string(seq)};
    change.reason = "crash test";
    change.encounter_id = ack->encounter_id;
    IOM_ASSIGN_OR_RETURN(ProcedureRecord record,
                         txn.SetProcedure(instance, change));
    ack->version = record.version;
    return Status::Ok();
  });
}

// The child: writes until killed. Never returns.
[[noreturn]] void RunWriter(const std::string& path, int round, int fd) {
  auto store = SqliteStore::Open({.path = path});
  if (!store.ok()) _exit(2);
  int64_t instance = 0;
  Status s = (*store)->Write([&](WriteTxn& txn) -> Status {
    IOM_ASSIGN_OR_RETURN(instance, txn.CreateInstance(std::nullopt));
    return Status::Ok();
  });
  if (!s.ok()) _exit(3);
  for (int64_t seq = 0; seq < 1'000'000; ++seq) {
    Ack ack{seq, 0, instance, 0};
    if (!WriteOne(**store, round, seq, instance, &ack).ok()) _exit(4);
    if (write(fd, &ack, sizeof ack) != sizeof ack) _exit(5);
  }
  _exit(6);
}

// Reads acks until `kill_after` have arrived, kills the writer, then drains
// the pipe: everything the writer sent before dying was acknowledged.
std::vector<Ack> RunRound(const std::string& path, int round, int kill_after) {
  int fds[2];
  EXPECT_EQ(pipe(fds), 0);
  std::fflush(nullptr);
  pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    RunWriter(path, round, fds[1]);
  }
  close(fds[1]);
  std::vector<Ack> acks;
  Ack ack;
  bool killed = false;
  while (read(fds[0], &ack, sizeof ack) == sizeof ack) {
    acks.push_back(ack);
    if (!killed && static_cast<int>(acks.size()) >= kill_after) {
      // A different pause each round moves the kill to a different point
      // of the writer's next transaction (BEGIN, inserts, COMMIT, fsync).
      usleep(static_cast<useconds_t>(round) * 700);
      kill(pid, SIGKILL);
      killed = true;
    }
  }
  close(fds[0]);
  int wstatus = 0;
  waitpid(pid, &wstatus, 0);
  EXPECT_TRUE(WIFSIGNALED(wstatus) && WTERMSIG(wstatus) == SIGKILL)
      << "writer exited on its own with status " << wstatus;
  return acks;
}

// Every acknowledged write is present; every encounter present is whole.
Status Verify(ReadTxn& txn, int round, const std::vector<Ack>& acks) {
  for (const Ack& ack : acks) {
    IOM_ASSIGN_OR_RETURN(EncounterRecord e, txn.GetEncounter(ack.encounter_id));
    if (e.idempotency_key != IdempotencyKey(round, ack.seq)) {
      return Internal("encounter " + std::to_string(e.id) + " is not seq " +
                      std::to_string(ack.seq));
    }
    IOM_ASSIGN_OR_RETURN(auto frames, txn.GetEncounterFrames(e.id));
    if (frames.size() != kFramesPerEncounter ||
        frames[2] != Frame(ack.seq, 2)) {
      return Internal("frames of seq " + std::to_string(ack.seq) + " damaged");
    }
    IOM_ASSIGN_OR_RETURN(auto history, txn.GetHistory(ack.instance_id, kTask));
    if (static_cast<int64_t>(history.size()) < ack.version ||
        history[ack.version - 1].procedure !=
            Procedure{"op-" + std::to_string(ack.seq)}) {
      return Internal("procedure version " + std::to_string(ack.version) +
                      " lost");
    }
  }
  // Writes that committed but were not yet acknowledged may be present too;
  // they must be whole.
  const int64_t beyond = acks.empty() ? 0 : acks.back().seq + 1;
  for (int64_t seq = beyond; seq < beyond + 3; ++seq) {
    IOM_ASSIGN_OR_RETURN(
        auto e, txn.FindEncounterByIdempotencyKey(IdempotencyKey(round, seq)));
    if (!e) break;
    IOM_ASSIGN_OR_RETURN(auto frames, txn.GetEncounterFrames(e->id));
    if (frames.size() != kFramesPerEncounter) {
      return Internal("unacknowledged encounter is partial");
    }
  }
  return Status::Ok();
}

TEST(StoreCrash, KillNineLosesNoAcknowledgedWrite) {
  TempDir dir;
  const std::string path = dir.File("iom.db");
  int64_t total_acked = 0;
  for (int round = 0; round < kRounds; ++round) {
    std::vector<Ack> acks = RunRound(path, round, 20 + 13 * round);
    ASSERT_GE(static_cast<int>(acks.size()), 20 + 13 * round);
    total_acked += static_cast<int64_t>(acks.size());
    auto store = SqliteStore::Open({.path = path});
    ASSERT_OK(store.status());
    auto integrity = (*store)->IntegrityCheck();
    ASSERT_OK(integrity.status());
    EXPECT_EQ(*integrity, "ok") << "round " << round;
    EXPECT_OK(
        (*store)->Read([&](ReadTxn& txn) { return Verify(txn, round, acks); }));
  }
  if (HasFailure()) return;
  std::cout << "crash test: " << kRounds << " rounds, " << total_acked
            << " acknowledged writes, 0 lost\n";
  ::testing::Test::RecordProperty("acknowledged_writes",
                                  static_cast<int>(total_acked));
}

}  // namespace
}  // namespace iom::store
