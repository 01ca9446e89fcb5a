// Compact key views (view_cache.h) on real photographs (tests/data/coil):
// a recognizer that keeps only the compact part of each view and loads the
// full keys on demand answers as one holding every key in memory; a failing
// loader is a clear error, not a crash, and recall goes on from the views
// it can load; a replaced view is never answered from its old key.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <map>
#include <mutex>
#include <set>

#include "server/recog/recognizer.h"
#include "server/recog/test/test_images.h"

namespace iom::recog {
namespace {

using testing::CoilBytes;

// The "store" behind the loader: encoded blobs by view id, decoded at each
// load as the daemon's loader does.
class FakeStoreLoader {
 public:
  void Put(int64_t instance, int64_t view, const KeyView& key) {
    std::lock_guard lock(mu_);
    blobs_[view] = {instance, EncodeKeyView(key)};
  }
  void FailInstance(int64_t instance) {
    std::lock_guard lock(mu_);
    failing_.insert(instance);
  }
  int loads() const {
    std::lock_guard lock(mu_);
    return loads_;
  }
  KeyViewLoader Loader() {
    return [this](int64_t instance) -> StatusOr<std::vector<LoadedKeyView>> {
      std::lock_guard lock(mu_);
      ++loads_;
      if (failing_.count(instance) != 0) {
        return Status(StatusCode::kUnavailable, "store: disk I/O error");
      }
      std::vector<LoadedKeyView> out;
      for (const auto& [view, entry] : blobs_) {
        if (entry.first != instance) continue;
        auto key = DecodeKeyView(entry.second);
        if (!key.ok()) return key.status();
        out.push_back({view, std::move(key).value()});
      }
      return out;
    };
  }

 private:
  mutable std::mutex mu_;
  std::map<int64_t, std::pair<int64_t, std::string>> blobs_;
  std::set<int64_t> failing_;
  int loads_ = 0;
};

class CompactViewTest : public ::testing::Test {
 protected:
  static constexpr const char* kImages[] = {
      "obj1__0",  "obj1__180", "obj5__0",  "obj5__180", "obj7__0", "obj7__90",
      "obj14__0", "obj14__90", "obj19__0", "obj2__0",   "obj4__0", "obj10__0"};
  static constexpr const char* kQueries[] = {
      "obj1__10", "obj5__10", "obj7__10",  "obj14__10", "obj19__350",
      "obj2__30", "obj4__10", "obj10__10", "obj5__45",  "obj7__350"};

  static std::unique_ptr<Recognizer> Make() {
    auto r = Recognizer::Create(RecognizerConfig{});
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    return std::move(r).value();
  }
  static int64_t Object(const std::string& name) {
    return std::stoll(name.substr(3, name.find("__") - 3));
  }
  KeyView Key(const std::string& name) {
    auto p = full_->Prepare(CoilBytes(name));
    EXPECT_TRUE(p.ok()) << name << ": " << p.status().ToString();
    return p.ok() ? p->key : KeyView{};
  }
  // The same views into the full recognizer and into `compact` (and the
  // fake store behind its loader).
  void AddAll(Recognizer& compact) {
    int64_t id = 1;
    for (const char* name : kImages) {
      const KeyView key = Key(name);
      ASSERT_TRUE(full_->AddView(Object(name), id, key).ok());
      store_.Put(Object(name), id, key);
      ASSERT_TRUE(compact.AddView(Object(name), id, key).ok());
      ++id;
    }
  }

  std::unique_ptr<Recognizer> full_ = Make();
  FakeStoreLoader store_;
};

TEST_F(CompactViewTest, AnswersAsTheFullKeysWithAndWithoutCache) {
  // No cache at all (every verification loads) and a cache for every view.
  for (size_t cache_bytes : {size_t{0}, size_t{64} << 20}) {
    full_ = Make();
    auto compact = Make();
    compact->SetViewLoader(store_.Loader(), cache_bytes);
    AddAll(*compact);
    const int loads_before = store_.loads();
    for (const char* q : kQueries) {
      const KeyView key = Key(q);
      const Recognition a = full_->Recognize(key), b = compact->Recognize(key);
      EXPECT_EQ(a.hit, b.hit) << q << ": " << a.reason << " / " << b.reason;
      EXPECT_EQ(a.instance_id, b.instance_id) << q;
      ASSERT_FALSE(b.candidates.empty()) << q;
      EXPECT_EQ(a.candidates.front().instance_id,
                b.candidates.front().instance_id)
          << q;
      EXPECT_DOUBLE_EQ(a.confidence, b.confidence) << q;
      EXPECT_EQ(b.reason, a.reason) << q;
    }
    EXPECT_TRUE(compact->Recognize(Key("obj7__10")).hit);
    // Without a cache the keys came from the loader, with one from memory.
    if (cache_bytes == 0) {
      EXPECT_GT(store_.loads(), loads_before);
    } else {
      EXPECT_EQ(store_.loads(), loads_before);
    }
    EXPECT_EQ(compact->view_load_failures(), 0u);
  }
}

TEST_F(CompactViewTest, CompactViewsHoldLessThanFullOnes) {
  auto compact = Make();
  compact->SetViewLoader(store_.Loader(), 0);
  AddAll(*compact);
  // The keys' local features (~25 KB a view) are not held.
  EXPECT_LT(compact->IndexMemoryBytes() + 12 * 15'000,
            full_->IndexMemoryBytes());
}

TEST_F(CompactViewTest, LoaderFailureIsAClearErrorNotACrash) {
  auto compact = Make();
  compact->SetViewLoader(store_.Loader(), 0);
  AddAll(*compact);
  store_.FailInstance(7);
  // The views of instance 7 cannot be verified: left out, said so.
  const Recognition r = compact->Recognize(Key("obj7__10"));
  EXPECT_NE(r.instance_id.value_or(-1), 7) << r.reason;
  for (const Candidate& c : r.candidates) EXPECT_NE(c.instance_id, 7);
  EXPECT_NE(r.reason.find("disk I/O error"), std::string::npos) << r.reason;
  EXPECT_GT(compact->view_load_failures(), 0u);
  // Other instances still answer.
  const Recognition other = compact->Recognize(Key("obj5__10"));
  EXPECT_TRUE(other.hit) << other.reason;
  EXPECT_EQ(other.instance_id, 5);
  // Deciding on a new view of instance 7 needs its views: the error.
  const auto decision = compact->DecideKeyView(7, Key("obj7__180"));
  ASSERT_FALSE(decision.ok());
  EXPECT_EQ(decision.status().code(), StatusCode::kUnavailable);
  EXPECT_NE(decision.status().message().find("instance 7"), std::string::npos)
      << decision.status().ToString();
  EXPECT_FALSE(compact->IsNovelView(7, Key("obj7__180")));
}

TEST_F(CompactViewTest, ViewGoneFromTheStoreIsLeftOut) {
  auto compact = Make();
  compact->SetViewLoader(
      [](int64_t) -> StatusOr<std::vector<LoadedKeyView>> {
        return std::vector<LoadedKeyView>{};
      },
      0);
  ASSERT_TRUE(compact->AddView(5, 1, Key("obj5__0")).ok());
  const Recognition r = compact->Recognize(Key("obj5__10"));
  EXPECT_FALSE(r.hit);
  EXPECT_NE(r.reason.find("not in the store"), std::string::npos) << r.reason;
}

TEST_F(CompactViewTest, ReplacedViewAnswersFromItsNewKey) {
  for (size_t cache_bytes : {size_t{0}, size_t{64} << 20}) {
    auto compact = Make();
    compact->SetViewLoader(store_.Loader(), cache_bytes);
    store_.Put(1, 1, Key("obj1__0"));
    ASSERT_TRUE(compact->AddView(1, 1, Key("obj1__0")).ok());
    ASSERT_TRUE(compact->Recognize(Key("obj1__10")).hit);
    // The store replaces the view, then the recognizer hears of it.
    store_.Put(1, 1, Key("obj14__0"));
    ASSERT_TRUE(compact->AddView(1, 1, Key("obj14__0")).ok());
    const Recognition r = compact->Recognize(Key("obj14__10"));
    EXPECT_TRUE(r.hit) << r.reason;
    ASSERT_FALSE(r.candidates.empty());
    EXPECT_GT(r.candidates.front().inliers, 15) << r.reason;
  }
}

// Fast start with compact views: the save holds the views and the vote
// tables, so a restart replays only what changed (HoldsStoredView for the
// rest) and answers as a recognizer rebuilt from the store.
TEST_F(CompactViewTest, SavedCompactViewsReplayOnlyTheChanges) {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("iom-compact-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "recog-index").string();
  auto saved = Make();
  saved->SetViewLoader(store_.Loader(), 0);
  AddAll(*saved);
  ASSERT_TRUE(saved->SaveIndex(path, 12).ok());
  ASSERT_TRUE(fs::exists(path + ".views"));
  // After the save: view 9 (obj19) deleted, view 1 (obj1) replaced by
  // obj14's key, a view 13 of obj2 added.
  std::map<int64_t, std::pair<int64_t, KeyView>> now;
  int64_t id = 1;
  for (const char* name : kImages) now[id++] = {Object(name), Key(name)};
  now.erase(9);
  now[1] = {1, Key("obj14__0")};
  now[13] = {2, Key("obj2__330")};
  FakeStoreLoader store;
  for (const auto& [view, entry] : now) {
    store.Put(entry.first, view, entry.second);
  }
  auto loaded = Make();
  loaded->SetViewLoader(store.Loader(), 0);
  ASSERT_TRUE(loaded->LoadIndex(path, 15).ok());
  size_t replayed = 0;
  for (const auto& [view, entry] : now) {
    // What the daemon's start does with each stored blob.
    const std::string blob = EncodeKeyView(entry.second);
    if (loaded->HoldsStoredView(entry.first, view, KeyViewBlobCrc(blob))) {
      continue;
    }
    ++replayed;
    ASSERT_TRUE(loaded->AddView(entry.first, view, entry.second).ok());
  }
  EXPECT_EQ(replayed, 2u);                   // the replaced and the added view
  EXPECT_EQ(loaded->FinishIndexLoad(), 1u);  // view 9
  EXPECT_EQ(loaded->view_count(), now.size());
  EXPECT_TRUE(loaded->index_complete());
  // As a recognizer rebuilt from the store with every key in memory.
  auto rebuilt = Make();
  for (const auto& [view, entry] : now) {
    ASSERT_TRUE(rebuilt->AddView(entry.first, view, entry.second).ok());
  }
  for (const char* q : kQueries) {
    const KeyView key = Key(q);
    const Recognition a = rebuilt->Recognize(key), b = loaded->Recognize(key);
    EXPECT_EQ(a.hit, b.hit) << q << ": " << a.reason << " / " << b.reason;
    EXPECT_EQ(a.instance_id, b.instance_id) << q;
    EXPECT_DOUBLE_EQ(a.confidence, b.confidence) << q;
  }
  const Recognition gone = loaded->Recognize(Key("obj19__350"));
  for (const Candidate& c : gone.candidates) EXPECT_NE(c.instance_id, 19);
  // Instance 1 now looks like instance 14 (a look-alike: a miss), and
  // verifies with the new key.
  const Recognition replaced = loaded->Recognize(Key("obj14__10"));
  bool one_verified = false;
  for (const Candidate& c : replaced.candidates) {
    one_verified |= c.instance_id == 1 && c.inliers > 15;
  }
  EXPECT_TRUE(one_verified) << replaced.reason;
  // A torn views file: refused, nothing half-loaded.
  ASSERT_TRUE(loaded->SaveIndex(path, 15).ok());
  fs::resize_file(path + ".views", fs::file_size(path + ".views") - 5);
  auto torn = Make();
  torn->SetViewLoader(store.Loader(), 0);
  EXPECT_EQ(torn->LoadIndex(path, 15).code(), StatusCode::kDataLoss);
  EXPECT_EQ(torn->view_count(), 0u);
  EXPECT_FALSE(torn->HoldsStoredView(2, 13, 0));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace iom::recog
