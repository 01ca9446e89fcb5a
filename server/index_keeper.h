// IndexKeeper: the saved recognition index of one daemon
// (docs/recognition.md#scale, docs/operations.md#recognition-index).
//
// At start, BeforeLoad loads "<data_dir>/recog-index.*" into the
// recognizer, tagged with the store's key-view change sequence; the memory
// service then adds the store's views (the ones the file holds cost a
// comparison, the others an insert) and AfterLoad drops the views deleted
// since the save. Without a usable file (missing, torn, stale) the views go
// into the exact scan at once and a background thread builds the ANN graph;
// complete() is false, and /readyz says why, until it is done.
//
// Saves: after a background rebuild, every `interval_s` when the change
// sequence moved, and at Stop() (clean shutdown). A crash loses nothing:
// at the next start the store's changes since the last save are replayed.
//
// Thread-safety: BeforeLoad/AfterLoad/Stop from the controlling thread;
// complete() and not_ready_reason() from any thread.
#ifndef IOM_SERVER_INDEX_KEEPER_H_
#define IOM_SERVER_INDEX_KEEPER_H_

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

#include "proto/status.h"
#include "server/recog/view_cache.h"

namespace iom::recog {
class Recognizer;
}
namespace iom::store {
class Store;
}

namespace iom::daemon {

class IndexKeeper {
 public:
  // Borrows `store` and `recognizer`, which must outlive it.
  IndexKeeper(store::Store* store, recog::Recognizer* recognizer,
              std::string path, int interval_s);
  ~IndexKeeper();
  IndexKeeper(const IndexKeeper&) = delete;
  IndexKeeper& operator=(const IndexKeeper&) = delete;

  // The loader of compact key views (recog/view_cache.h): the instance's
  // stored keys, decoded, from one read of the store (ListKeyViews). Keys of
  // another format are left out (the recognizer does not hold them either).
  static recog::KeyViewLoader StoreLoader(store::Store* store);

  void BeforeLoad();
  void AfterLoad();
  // Stops the thread and saves (when the index is complete).
  void Stop();

  bool complete() const;
  // Empty when complete.
  std::string not_ready_reason() const;

 private:
  void Run();
  Status Save();
  StatusOr<uint64_t> StoreSeq() const;
  void SetReason(std::string reason);

  store::Store* const store_;
  recog::Recognizer* const recognizer_;
  const std::string path_;
  const int interval_s_;
  bool loaded_ = false;
  uint64_t saved_seq_ = 0;  // Run's thread only, after start
  mutable std::mutex mu_;
  std::condition_variable wake_;
  bool stopping_ = false;  // guarded by mu_
  std::string reason_;     // guarded by mu_
  std::thread thread_;
};

}  // namespace iom::daemon

#endif  // IOM_SERVER_INDEX_KEEPER_H_
