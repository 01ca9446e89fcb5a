// IndexSync: keeps this replica's in-memory recognition index following
// the key views other replicas write to the shared store
// (docs/operations.md#fleet).
//
// After the initial load, a thread waits for a change (Store::WaitForChange:
// a PostgreSQL notification, or at the latest every `poll_ms` as a safety
// net), reads the changes after the last applied seq
// (ReadTxn::KeyViewChangesSince, in pages) and applies them in seq order:
// a written view is added or replaced by id, a deleted view or instance is
// removed. The views this replica wrote itself are already in the index;
// applying them again replaces them with the same key, which is harmless.
// A read that fails (the database away) is retried at the next wake-up;
// nothing is skipped, since the applied seq only moves past what was read.
//
// Thread-safety: Start/Stop from the controlling thread; applied_seq() and
// lag() from any thread. The Recognizer is thread-safe itself.
#ifndef IOM_SERVER_INDEX_SYNC_H_
#define IOM_SERVER_INDEX_SYNC_H_

#include <atomic>
#include <cstdint>
#include <thread>

#include "proto/status.h"

namespace iom::recog {
class Recognizer;
}
namespace iom::store {
class Store;
struct KeyViewChanges;
}  // namespace iom::store

namespace iom::daemon {

class IndexSync {
 public:
  // Borrows `store` and `recognizer`, which must outlive it. `from_seq`:
  // the change seq read before the initial load (every later change is
  // applied, some maybe twice).
  IndexSync(store::Store* store, recog::Recognizer* recognizer,
            int64_t from_seq, int poll_ms);
  ~IndexSync();
  IndexSync(const IndexSync&) = delete;
  IndexSync& operator=(const IndexSync&) = delete;

  void Start();
  // Returns within about one wait (at most poll_ms).
  void Stop();

  // The seq up to which the store's changes are in the index.
  int64_t applied_seq() const { return applied_.load(); }
  // The store's seq last seen minus applied_seq(): 0 when caught up.
  int64_t lag() const { return seen_.load() - applied_.load(); }

  // One catch-up: reads and applies every change after applied_seq().
  Status CatchUp();

 private:
  void Run();
  void Apply(const store::KeyViewChanges& changes);

  store::Store* const store_;
  recog::Recognizer* const recognizer_;
  const int poll_ms_;
  std::atomic<int64_t> applied_;
  std::atomic<int64_t> seen_;
  std::atomic<bool> stopping_{false};
  std::thread thread_;
};

}  // namespace iom::daemon

#endif  // IOM_SERVER_INDEX_SYNC_H_
