// DescriptorIndex::Save/Load on real files: a saved index answers as the
// one it was saved from and as one rebuilt from the same vectors; torn,
// corrupt or foreign files are refused (the caller rebuilds) and leave the
// index as it was; a save interrupted before its last rename leaves the
// previous save loadable.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "server/recog/index.h"

namespace iom::recog {
namespace {

namespace fs = std::filesystem;

std::vector<float> RandomUnit(int dim, std::mt19937& rng) {
  std::normal_distribution<float> n(0, 1);
  std::vector<float> v(dim);
  double norm = 0;
  for (float& x : v) {
    x = n(rng);
    norm += double{x} * x;
  }
  for (float& x : v) x = static_cast<float>(x / std::sqrt(norm));
  return v;
}

class IndexSnapshotTest : public ::testing::Test {
 protected:
  static constexpr int kDim = 24;
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("iom-index-snapshot-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::mt19937 rng(11);
    for (int i = 0; i < 500; ++i) data_.push_back(RandomUnit(kDim, rng));
  }
  void TearDown() override { fs::remove_all(dir_); }

  IndexConfig Config() const {
    return {.dim = kDim, .hnsw_min_size = 200, .seed = 3};
  }
  // Labels 0..n-1, then the multiples of 7 removed (deleted graph nodes).
  void Fill(DescriptorIndex& index, size_t n) const {
    for (size_t i = 0; i < n; ++i) ASSERT_TRUE(index.Add(i, data_[i]).ok());
    for (size_t i = 0; i < n; i += 7) ASSERT_TRUE(index.Remove(i));
  }
  std::string Path() const { return (dir_ / "recog.global").string(); }

  fs::path dir_;
  std::vector<std::vector<float>> data_;
};

void ExpectSameAnswers(const DescriptorIndex& a, const DescriptorIndex& b,
                       const std::vector<std::vector<float>>& queries) {
  for (const auto& q : queries) {
    const auto x = a.Search(q, 8), y = b.Search(q, 8);
    ASSERT_EQ(x.size(), y.size());
    for (size_t i = 0; i < x.size(); ++i) {
      EXPECT_EQ(x[i].label, y[i].label);
      EXPECT_FLOAT_EQ(x[i].similarity, y[i].similarity);
    }
  }
}

TEST_F(IndexSnapshotTest, SavedGraphReloadsAndAnswersAsSavedAndAsRebuilt) {
  DescriptorIndex saved(Config());
  Fill(saved, 500);
  ASSERT_TRUE(saved.using_hnsw());
  ASSERT_TRUE(saved.Save(Path(), 42).ok());

  DescriptorIndex loaded(Config());
  uint64_t tag = 0;
  ASSERT_TRUE(loaded.Load(Path(), &tag).ok());
  EXPECT_EQ(tag, 42u);
  EXPECT_TRUE(loaded.using_hnsw());
  EXPECT_EQ(loaded.size(), saved.size());
  ExpectSameAnswers(saved, loaded, data_);

  // A rebuilt graph has another structure; every live vector still finds
  // itself first, and no removed one comes back.
  DescriptorIndex rebuilt(Config());
  Fill(rebuilt, 500);
  for (uint64_t i = 0; i < 500; ++i) {
    const auto hit = loaded.Search(data_[i], 1);
    ASSERT_EQ(hit.size(), 1u);
    if (i % 7 == 0) {
      EXPECT_NE(hit[0].label, i);
      EXPECT_FALSE(loaded.Holds(i, data_[i]));
    } else {
      EXPECT_EQ(hit[0].label, i);
      EXPECT_EQ(rebuilt.Search(data_[i], 1)[0].label, i);
      EXPECT_TRUE(loaded.Holds(i, data_[i]));
    }
  }
  // The loaded index keeps working: adds, removes, a replaced vector.
  ASSERT_TRUE(loaded.Add(7, data_[7]).ok());
  ASSERT_TRUE(loaded.Add(1, data_[2]).ok());
  EXPECT_TRUE(loaded.Remove(3));
  EXPECT_EQ(loaded.Search(data_[7], 1)[0].label, 7u);
  EXPECT_FALSE(loaded.Holds(1, data_[1]));
  EXPECT_TRUE(loaded.Holds(1, data_[2]));
}

TEST_F(IndexSnapshotTest, ExactModeRoundTripsAndNewSaveRemovesOldFiles) {
  DescriptorIndex graph(Config());
  Fill(graph, 300);
  ASSERT_TRUE(graph.Save(Path(), 1).ok());
  DescriptorIndex exact(Config());
  Fill(exact, 100);
  ASSERT_FALSE(exact.using_hnsw());
  ASSERT_TRUE(exact.Save(Path(), 2).ok());
  // Only the meta file is left: the first save's graph file is gone.
  size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir_)) {
    (void)e;
    ++files;
  }
  EXPECT_EQ(files, 1u);
  DescriptorIndex loaded(Config());
  uint64_t tag = 0;
  ASSERT_TRUE(loaded.Load(Path(), &tag).ok());
  EXPECT_EQ(tag, 2u);
  EXPECT_FALSE(loaded.using_hnsw());
  ExpectSameAnswers(exact, loaded, data_);
}

void Truncate(const fs::path& p, uintmax_t size) { fs::resize_file(p, size); }

void FlipByte(const fs::path& p, std::streamoff at) {
  std::fstream f(p, std::ios::in | std::ios::out | std::ios::binary);
  f.seekg(at);
  char c = 0;
  f.read(&c, 1);
  c = static_cast<char>(c ^ 0x5A);
  f.seekp(at);
  f.write(&c, 1);
}

fs::path GraphFile(const fs::path& dir) {
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ".hnsw") return e.path();
  }
  return {};
}

TEST_F(IndexSnapshotTest, TornOrCorruptFilesAreRefusedAndChangeNothing) {
  DescriptorIndex saved(Config());
  Fill(saved, 400);
  ASSERT_TRUE(saved.Save(Path(), 5).ok());
  DescriptorIndex target(Config());
  ASSERT_TRUE(target.Add(1000, data_[0]).ok());
  uint64_t tag = 0;

  const fs::path graph = GraphFile(dir_);
  ASSERT_FALSE(graph.empty());
  const uintmax_t graph_size = fs::file_size(graph);
  FlipByte(graph, static_cast<std::streamoff>(graph_size / 2));
  EXPECT_EQ(target.Load(Path(), &tag).code(), StatusCode::kDataLoss);
  FlipByte(graph, static_cast<std::streamoff>(graph_size / 2));
  Truncate(graph, graph_size - 100);
  EXPECT_EQ(target.Load(Path(), &tag).code(), StatusCode::kDataLoss);

  ASSERT_TRUE(saved.Save(Path(), 6).ok());
  const uintmax_t meta_size = fs::file_size(Path());
  FlipByte(Path(), 20);
  EXPECT_EQ(target.Load(Path(), &tag).code(), StatusCode::kDataLoss);
  Truncate(Path(), meta_size / 2);
  EXPECT_EQ(target.Load(Path(), &tag).code(), StatusCode::kDataLoss);

  // Unchanged by the failed loads.
  EXPECT_EQ(target.size(), 1u);
  EXPECT_EQ(target.Search(data_[0], 1)[0].label, 1000u);

  fs::remove(Path());
  EXPECT_EQ(target.Load(Path(), &tag).code(), StatusCode::kNotFound);
  DescriptorIndex other_dim({.dim = kDim + 1});
  ASSERT_TRUE(saved.Save(Path(), 7).ok());
  EXPECT_EQ(other_dim.Load(Path(), &tag).code(),
            StatusCode::kFailedPrecondition);
}

TEST_F(IndexSnapshotTest, SaveInterruptedBeforeItsRenameLeavesThePrevious) {
  DescriptorIndex first(Config());
  Fill(first, 400);
  ASSERT_TRUE(first.Save(Path(), 8).ok());
  // What a crash leaves behind mid-save: a half-written meta temporary and
  // a graph file the meta does not name.
  std::ofstream(Path() + ".tmp") << "IOMI half";
  std::ofstream(Path() + ".9-1.hnsw.tmp") << "half a graph";
  DescriptorIndex loaded(Config());
  uint64_t tag = 0;
  ASSERT_TRUE(loaded.Load(Path(), &tag).ok());
  EXPECT_EQ(tag, 8u);
  ExpectSameAnswers(first, loaded, data_);
  // The next save clears the leftovers.
  ASSERT_TRUE(loaded.Save(Path(), 9).ok());
  EXPECT_FALSE(fs::exists(Path() + ".tmp"));
  EXPECT_FALSE(fs::exists(Path() + ".9-1.hnsw.tmp"));
}

TEST_F(IndexSnapshotTest, BackgroundBuildCatchesUpWithChangesMadeMeanwhile) {
  DescriptorIndex index(Config());
  index.DeferGraph();
  for (uint64_t i = 0; i < 400; ++i) ASSERT_TRUE(index.Add(i, data_[i]).ok());
  EXPECT_FALSE(index.using_hnsw());  // deferred: the exact scan answers
  EXPECT_TRUE(index.graph_deferred());
  auto build = index.StartGraphBuild();
  ASSERT_NE(build, nullptr);
  // Meanwhile: 50 added, 40 removed, one replaced.
  for (uint64_t i = 400; i < 450; ++i) ASSERT_TRUE(index.Add(i, data_[i]).ok());
  for (uint64_t i = 0; i < 40; ++i) ASSERT_TRUE(index.Remove(i));
  ASSERT_TRUE(index.Add(100, data_[499]).ok());
  DescriptorIndex::RunGraphBuild(*build);
  ASSERT_TRUE(index.FinishGraphBuild(build.get()).ok());
  EXPECT_TRUE(index.using_hnsw());
  EXPECT_FALSE(index.graph_deferred());
  EXPECT_EQ(index.size(), 410u);
  for (uint64_t i = 0; i < 450; ++i) {
    const auto hit = index.Search(data_[i], 1);
    ASSERT_EQ(hit.size(), 1u);
    if (i < 40 || i == 100) {
      EXPECT_NE(hit[0].label, i);
    } else {
      EXPECT_EQ(hit[0].label, i);
    }
  }
  EXPECT_EQ(index.Search(data_[499], 1)[0].label, 100u);
  // Nothing to build any more.
  EXPECT_EQ(index.StartGraphBuild(), nullptr);
}

}  // namespace
}  // namespace iom::recog
