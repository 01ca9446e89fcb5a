// Spool: the robot's durable outbox of encounters (docs/robot.md). An
// encounter is written here (temp file + fsync + rename) before its first
// post attempt and removed only once the daemon acknowledged it (2xx, a
// replay included), so a daemon outage or a robot crash never loses one.
// Re-sending is safe: every spooled encounter carries its idempotency key,
// and the daemon answers a repeated key with the first post's result.
//
// Layout of the directory:
//   <key>.encounter.json   one pending encounter, mode 0600:
//                          {"format": "iom-robot-spool/2", "request":
//                          <the POST /v1/encounters body>} by proto's
//                          codec (spool_codec.cc); /1 files still load
//   rejected/              encounters the daemon refused for good (400,
//                          409, 413, 415, 422) with a .reason.txt each;
//                          kept for a human, never re-sent
//   .tmp-*                 a write a crash interrupted; ignored
//
// Thread-safety: all methods may be called from any thread. Claim/Release
// keep two threads of one process from posting the same encounter at once;
// across processes the idempotency key makes a double post harmless.
#ifndef IOM_ROBOT_SPOOL_H_
#define IOM_ROBOT_SPOOL_H_

#include <iom/client.h>

#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "proto/status.h"

namespace iom::robot {

// What to do with an encounter after a post attempt.
enum class PostFate {
  kDelivered,  // acknowledged: remove it
  kKeep,       // may succeed later (down, busy, 5xx, auth): keep it
  kReject,     // the daemon will never take it: set it aside
};
PostFate ClassifyPost(const client::Result<client::EncounterResult>& result);

struct FlushStats {
  int delivered = 0;
  int kept = 0;      // still pending
  int rejected = 0;  // moved to rejected/
  // The last error that kept an encounter ("" if none), with request_id.
  std::string last_error;
  bool auth_failed = false;  // 401/403: fix the token, retrying won't help
};

class Spool {
 public:
  // Opens (creating) the spool directory; kStorageFull if it cannot.
  static StatusOr<std::unique_ptr<Spool>> Open(const std::string& dir);

  const std::string& dir() const { return dir_; }

  // Stores `request` durably under its idempotency_key (required, at most
  // 256 characters; its escaped file name at most 200). Replaces an earlier
  // copy with the same key.
  Status Put(const client::EncounterRequest& request);
  // Idempotency keys of the pending encounters, oldest first.
  StatusOr<std::vector<std::string>> Pending() const;
  StatusOr<client::EncounterRequest> Get(const std::string& key) const;
  Status Remove(const std::string& key);
  // Moves the encounter to rejected/ with `reason` beside it.
  Status Reject(const std::string& key, const std::string& reason);

  // While claimed by one thread, Flush skips the key. Claim returns false
  // if it is already claimed.
  bool Claim(const std::string& key);
  void Release(const std::string& key);

  // Posts every pending, unclaimed encounter, oldest first. Stops at the
  // first one that must be kept (the daemon is down, busy, failing or
  // refusing the token: the next would fare no better) and counts the rest
  // as kept.
  FlushStats Flush(client::Client& client);

  // The encounter's JSON form in the spool (exposed for tests).
  static std::string Encode(const client::EncounterRequest& request);
  static StatusOr<client::EncounterRequest> Decode(const std::string& text);

 private:
  explicit Spool(std::string dir) : dir_(std::move(dir)) {}
  std::string PathOf(const std::string& key) const;
  // Posts one claimed encounter and files it by the answer.
  PostFate FlushOne(client::Client& client, const std::string& key,
                    FlushStats& stats);

  std::string dir_;
  std::mutex mu_;
  std::set<std::string> claimed_;  // guarded by mu_
};

// A fresh idempotency key: "<robot_id>-<UTC yyyymmddThhmmssZ>-<16 hex>"
// (robot_id reduced to [A-Za-z0-9_.-], at most 64 characters).
std::string NewEncounterKey(const std::string& robot_id);

}  // namespace iom::robot

#endif  // IOM_ROBOT_SPOOL_H_
