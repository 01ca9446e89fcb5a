// Compact key views (docs/recognition.md#scale): with a KeyViewLoader the
// Recognizer keeps in memory only what shortlisting needs (the global
// vectors in the indexes, the vote tables, who owns each view) and fetches
// a view's full key (local features for verification, the exact global
// vector for the fused score) from the store when the view is shortlisted.
// ViewCache holds the recently used full keys, least recently used out
// first, within a byte budget.
//
// The loader is the daemon's (recog does not know the store): it returns
// the stored keys of one instance (at most max_views_per_instance, so one
// read serves every view of the instance a shortlist names).
//
// Thread-safety: ViewCache is internally synchronised; the loader is called
// from recall threads concurrently and must be safe for that.
#ifndef IOM_SERVER_RECOG_VIEW_CACHE_H_
#define IOM_SERVER_RECOG_VIEW_CACHE_H_

#include <cstddef>
#include <cstdint>
#include <functional>
#include <list>
#include <memory>
#include <mutex>
#include <unordered_map>
#include <vector>

#include "proto/status.h"
#include "server/recog/key_view.h"

namespace iom::recog {

struct LoadedKeyView {
  int64_t view_id = 0;
  KeyView key;
};
// The stored key views of `instance_id` (each decoded); kNotFound or an
// empty list when it has none. Errors reach the recall as a reason and the
// loader-failure count, never as a crash.
using KeyViewLoader =
    std::function<StatusOr<std::vector<LoadedKeyView>>(int64_t instance_id)>;

// One key view in the recognizer: full (keypoints and descriptors present)
// or compact (instance and view only; `key` empty).
struct StoredView {
  int64_t instance_id = 0;
  int64_t view_id = 0;
  KeyView key;
  uint32_t blob_crc = 0;  // compact: KeyViewBlobCrc of the stored blob
};
using ViewPtr = std::shared_ptr<const StoredView>;

// Heap bytes of one stored view (vectors, keypoints, descriptors) plus the
// StoredView, its shared_ptr control block and three map entries.
size_t ViewBytes(const KeyView& k);

class ViewCache {
 public:
  explicit ViewCache(size_t max_bytes) : max_bytes_(max_bytes) {}

  // The cached full view, now the most recently used; nullptr on a miss.
  ViewPtr Find(uint64_t handle);
  // Inserts or replaces; evicts the least recently used past max_bytes.
  void Put(uint64_t handle, ViewPtr view);
  void Erase(uint64_t handle);

  size_t bytes() const;
  uint64_t hits() const;
  uint64_t misses() const;

 private:
  struct Entry {
    uint64_t handle;
    ViewPtr view;
    size_t bytes;
  };
  void EraseLocked(
      std::unordered_map<uint64_t, std::list<Entry>::iterator>::iterator it);

  const size_t max_bytes_;
  mutable std::mutex mu_;
  std::list<Entry> lru_;  // most recent first; guarded by mu_
  std::unordered_map<uint64_t, std::list<Entry>::iterator> where_;
  size_t bytes_ = 0;
  uint64_t hits_ = 0, misses_ = 0;
};

}  // namespace iom::recog

#endif  // IOM_SERVER_RECOG_VIEW_CACHE_H_
