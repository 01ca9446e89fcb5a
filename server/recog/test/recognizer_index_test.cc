// Recognizer fast start and memory budget on real photographs
// (tests/data/coil) and real files: a saved index reloads and answers as
// the recognizer it was saved from and as one rebuilt from the same views;
// views added, replaced or deleted after the save are all there after the
// replay; a stale or torn save is refused (the views are then indexed from
// scratch); the budget refuses new views with kStorageFull.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <map>

#include "server/recog/recognizer.h"
#include "server/recog/test/test_images.h"

namespace iom::recog {
namespace {

namespace fs = std::filesystem;
using testing::CoilBytes;

struct View {
  int64_t instance;
  KeyView key;
};
using Views = std::map<int64_t, View>;  // by view id, like the store

class RecognizerIndexTest : public ::testing::Test {
 protected:
  static constexpr const char* kImages[] = {
      "obj1__0",   "obj1__180", "obj1__90",  "obj5__0",
      "obj5__180", "obj5__90",  "obj7__0",   "obj7__180",
      "obj7__90",  "obj14__0",  "obj14__90", "obj14__180",
      "obj19__0",  "obj2__0",   "obj4__0",   "obj10__0"};
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("iom-recog-index-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    auto proto = Make();
    int64_t id = 1;
    for (const char* name : kImages) {
      const std::string n(name);
      const int64_t obj = std::stoll(n.substr(3, n.find("__") - 3));
      views_[id++] = View{obj, Key(*proto, n)};
    }
  }
  void TearDown() override { fs::remove_all(dir_); }

  // The graph from 8 views on, so the saved file holds an hnswlib graph.
  static std::unique_ptr<Recognizer> Make(size_t max_index_bytes = 0) {
    RecognizerConfig c;
    c.hnsw_min_views = 8;
    c.max_index_bytes = max_index_bytes;
    auto r = Recognizer::Create(c);
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    return std::move(r).value();
  }
  static KeyView Key(const Recognizer& r, const std::string& name) {
    auto p = r.Prepare(CoilBytes(name));
    EXPECT_TRUE(p.ok()) << name << ": " << p.status().ToString();
    return p.ok() ? p->key : KeyView{};
  }
  static void AddAll(Recognizer& r, const Views& views) {
    for (const auto& [id, v] : views) {
      const Status s = r.AddView(v.instance, id, v.key);
      ASSERT_TRUE(s.ok()) << s.ToString();
    }
  }
  std::string Path() const { return (dir_ / "recog-index").string(); }

  // Same hit, instance and confidence for every query.
  void ExpectSameAnswers(const Recognizer& a, const Recognizer& b) {
    for (const char* q : {"obj1__10", "obj5__10", "obj7__10", "obj14__10",
                          "obj19__350", "obj2__30", "obj4__10", "obj10__10"}) {
      const KeyView key = Key(a, q);
      const Recognition x = a.Recognize(key), y = b.Recognize(key);
      EXPECT_EQ(x.hit, y.hit) << q << ": " << x.reason << " / " << y.reason;
      EXPECT_EQ(x.instance_id, y.instance_id) << q;
      EXPECT_DOUBLE_EQ(x.confidence, y.confidence) << q;
    }
  }

  fs::path dir_;
  Views views_;
};

TEST_F(RecognizerIndexTest, SavedIndexAnswersAsSavedAndAsRebuilt) {
  auto saved = Make();
  AddAll(*saved, views_);
  ASSERT_TRUE(saved->SaveIndex(Path(), 16).ok());
  auto loaded = Make();
  ASSERT_TRUE(loaded->LoadIndex(Path(), 16).ok());
  AddAll(*loaded, views_);
  EXPECT_EQ(loaded->FinishIndexLoad(), 0u);
  EXPECT_EQ(loaded->view_count(), views_.size());
  ExpectSameAnswers(*saved, *loaded);
  auto rebuilt = Make();
  AddAll(*rebuilt, views_);
  ExpectSameAnswers(*rebuilt, *loaded);
  EXPECT_TRUE(loaded->Recognize(Key(*loaded, "obj7__10")).hit);
}

TEST_F(RecognizerIndexTest, ChangesAfterTheSaveAreReplayed) {
  auto saved = Make();
  AddAll(*saved, views_);
  ASSERT_TRUE(saved->SaveIndex(Path(), 16).ok());
  // After the save: obj19's view deleted, a view of obj2 added, and view 1
  // (obj1) replaced by a view of obj1 from another angle.
  views_.erase(13);
  views_[17] = View{2, Key(*saved, "obj2__330")};
  views_[1] = View{1, Key(*saved, "obj1__350")};
  auto loaded = Make();
  ASSERT_TRUE(loaded->LoadIndex(Path(), 19).ok());
  AddAll(*loaded, views_);
  EXPECT_EQ(loaded->FinishIndexLoad(), 1u);  // view 13
  EXPECT_EQ(loaded->view_count(), views_.size());
  const Recognition gone = loaded->Recognize(Key(*loaded, "obj19__350"));
  EXPECT_NE(gone.instance_id.value_or(-1), 19) << gone.reason;
  for (const Candidate& c : gone.candidates) EXPECT_NE(c.instance_id, 19);
  auto rebuilt = Make();
  AddAll(*rebuilt, views_);
  ExpectSameAnswers(*rebuilt, *loaded);
  // And the loaded index goes on saving and loading.
  ASSERT_TRUE(loaded->SaveIndex(Path(), 19).ok());
  auto again = Make();
  ASSERT_TRUE(again->LoadIndex(Path(), 19).ok());
  AddAll(*again, views_);
  EXPECT_EQ(again->FinishIndexLoad(), 0u);
  ExpectSameAnswers(*rebuilt, *again);
}

TEST_F(RecognizerIndexTest, StaleOrTornSavesAreRefusedAndRebuilt) {
  auto saved = Make();
  AddAll(*saved, views_);
  ASSERT_TRUE(saved->SaveIndex(Path(), 16).ok());
  auto r = Make();
  // A store behind the save (restored from a backup): stale.
  EXPECT_EQ(r->LoadIndex(Path(), 15).code(), StatusCode::kFailedPrecondition);
  fs::resize_file(Path() + ".global", fs::file_size(Path() + ".global") - 9);
  EXPECT_EQ(r->LoadIndex(Path(), 16).code(), StatusCode::kDataLoss);
  fs::remove(Path() + ".global");
  EXPECT_EQ(r->LoadIndex(Path(), 16).code(), StatusCode::kNotFound);
  // Nothing half-loaded: the views index from scratch and answer.
  AddAll(*r, views_);
  EXPECT_EQ(r->FinishIndexLoad(), 0u);
  ExpectSameAnswers(*saved, *r);
}

TEST_F(RecognizerIndexTest, BudgetRefusesNewViewsButAllowsReplacing) {
  auto unbounded = Make();
  Views first3(views_.begin(), std::next(views_.begin(), 3));
  AddAll(*unbounded, first3);
  // The empty indexes' fixed part (the vote tables' bucket arrays) is not
  // counted against the budget.
  const size_t empty = Make()->IndexMemoryBytes();
  const size_t three = unbounded->IndexMemoryBytes() - empty;
  const size_t one = three / 3;
  ASSERT_GT(one, 0u);
  // Room for three views and half of a fourth.
  auto r = Make(three + one / 2);
  AddAll(*r, first3);
  const View& fourth = views_.at(4);
  const Status refused = r->AddView(fourth.instance, 4, fourth.key);
  EXPECT_EQ(refused.code(), StatusCode::kStorageFull) << refused.ToString();
  EXPECT_NE(refused.message().find("--max-index-memory-mb"), std::string::npos);
  EXPECT_EQ(r->views_refused(), 1u);
  EXPECT_EQ(r->view_count(), 3u);
  // Replacing a stored view does not grow the index: allowed.
  EXPECT_TRUE(r->AddView(views_.at(1).instance, 1, views_.at(2).key).ok());
  // Room again once a view goes.
  r->RemoveView(3);
  EXPECT_TRUE(r->AddView(fourth.instance, 4, fourth.key).ok());
  EXPECT_LE(r->IndexMemoryBytes() - empty, three + one / 2);
}

}  // namespace
}  // namespace iom::recog
