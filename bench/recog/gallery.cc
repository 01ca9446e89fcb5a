#include "bench/recog/gallery.h"

#include <map>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

namespace iom::recog::bench {
namespace {

// The encoded blobs of one recognizer's views, by instance.
struct BlobStore {
  std::mutex mu;
  std::unordered_map<int64_t, std::map<int64_t, std::string>> by_instance;
};

bool g_compact = false;
size_t g_cache_bytes = 0;
std::mutex g_mu;
// Recognizer -> its store; the loader owns the store, so it goes with the
// recognizer.
std::unordered_map<const Recognizer*, std::weak_ptr<BlobStore>> g_stores;

}  // namespace

void SetCompactViews(bool compact, size_t cache_bytes) {
  g_compact = compact;
  g_cache_bytes = cache_bytes;
}

bool CompactViews() { return g_compact; }

std::unique_ptr<Recognizer> MakeRecognizer(const RecognizerConfig& config) {
  std::unique_ptr<Recognizer> rec =
      std::move(Recognizer::Create(config)).value();
  if (!g_compact) return rec;
  auto store = std::make_shared<BlobStore>();
  rec->SetViewLoader(
      [store](int64_t instance) -> StatusOr<std::vector<LoadedKeyView>> {
        std::lock_guard lock(store->mu);
        std::vector<LoadedKeyView> out;
        auto it = store->by_instance.find(instance);
        if (it == store->by_instance.end()) return out;
        for (const auto& [view, blob] : it->second) {
          StatusOr<KeyView> key = DecodeKeyView(blob);
          if (!key.ok()) return key.status();
          out.push_back({view, std::move(key).value()});
        }
        return out;
      },
      g_cache_bytes);
  std::lock_guard lock(g_mu);
  g_stores[rec.get()] = store;
  return rec;
}

Status AddStoredView(Recognizer& rec, int64_t instance_id, int64_t view_id,
                     const KeyView& key) {
  if (g_compact) {
    std::shared_ptr<BlobStore> store;
    {
      std::lock_guard lock(g_mu);
      store = g_stores[&rec].lock();
    }
    if (store != nullptr) {
      std::lock_guard lock(store->mu);
      for (auto& [instance, views] : store->by_instance) views.erase(view_id);
      store->by_instance[instance_id][view_id] = EncodeKeyView(key);
    }
  }
  return rec.AddView(instance_id, view_id, key);
}

}  // namespace iom::recog::bench
