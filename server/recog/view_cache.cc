#include "server/recog/view_cache.h"

namespace iom::recog {

size_t ViewBytes(const KeyView& k) {
  constexpr size_t kOverhead = sizeof(StoredView) + 3 * 48;
  return (k.global.capacity() + k.embedding.capacity()) * sizeof(float) +
         k.keypoints.capacity() * sizeof(Keypoint) + k.descriptors.capacity() +
         k.shape.capacity() + k.embedder_id.capacity() + kOverhead;
}

ViewPtr ViewCache::Find(uint64_t handle) {
  std::lock_guard lock(mu_);
  auto it = where_.find(handle);
  if (it == where_.end()) {
    ++misses_;
    return nullptr;
  }
  ++hits_;
  lru_.splice(lru_.begin(), lru_, it->second);
  return it->second->view;
}

void ViewCache::Put(uint64_t handle, ViewPtr view) {
  const size_t bytes = ViewBytes(view->key);
  std::lock_guard lock(mu_);
  if (auto it = where_.find(handle); it != where_.end()) EraseLocked(it);
  if (bytes > max_bytes_) return;
  lru_.push_front(Entry{handle, std::move(view), bytes});
  where_[handle] = lru_.begin();
  bytes_ += bytes;
  while (bytes_ > max_bytes_) EraseLocked(where_.find(lru_.back().handle));
}

void ViewCache::Erase(uint64_t handle) {
  std::lock_guard lock(mu_);
  if (auto it = where_.find(handle); it != where_.end()) EraseLocked(it);
}

void ViewCache::EraseLocked(
    std::unordered_map<uint64_t, std::list<Entry>::iterator>::iterator it) {
  bytes_ -= it->second->bytes;
  lru_.erase(it->second);
  where_.erase(it);
}

size_t ViewCache::bytes() const {
  std::lock_guard lock(mu_);
  return bytes_;
}
uint64_t ViewCache::hits() const {
  std::lock_guard lock(mu_);
  return hits_;
}
uint64_t ViewCache::misses() const {
  std::lock_guard lock(mu_);
  return misses_;
}

}  // namespace iom::recog
