// DescriptorIndex: exact answers below the switch-over, hnswlib above it,
// and the same neighbours either way on easy data.
#include "server/recog/index.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace iom::recog {
namespace {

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

TEST(DescriptorIndexTest, ExactSearchRanksByInnerProduct) {
  DescriptorIndex index({.dim = 2, .hnsw_min_size = 1000});
  ASSERT_TRUE(index.Add(1, std::vector<float>{1, 0}).ok());
  ASSERT_TRUE(index.Add(2, std::vector<float>{0, 1}).ok());
  ASSERT_TRUE(index.Add(3, std::vector<float>{0.6f, 0.8f}).ok());
  const auto hits = index.Search(std::vector<float>{0.8f, 0.6f}, 2);
  ASSERT_EQ(hits.size(), 2u);
  EXPECT_EQ(hits[0].label, 3u);  // 0.96
  EXPECT_EQ(hits[1].label, 1u);  // 0.8
  EXPECT_NEAR(hits[0].similarity, 0.96f, 1e-6);
  EXPECT_FALSE(index.using_hnsw());
  EXPECT_TRUE(index.Remove(3));
  EXPECT_FALSE(index.Remove(3));
  EXPECT_EQ(index.Search(std::vector<float>{0.8f, 0.6f}, 1)[0].label, 1u);
  // Replacing a label keeps one entry.
  ASSERT_TRUE(index.Add(2, std::vector<float>{-1, 0}).ok());
  EXPECT_EQ(index.size(), 2u);
  EXPECT_EQ(index.Search(std::vector<float>{-1, 0}, 1)[0].label, 2u);
}

TEST(DescriptorIndexTest, RejectsBadVectors) {
  DescriptorIndex index({.dim = 3});
  EXPECT_EQ(index.Add(1, std::vector<float>{1, 0}).code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(index.Add(1, std::vector<float>{1, NAN, 0}).code(),
            StatusCode::kInvalidArgument);
  EXPECT_TRUE(index.Search(std::vector<float>{1, 0}, 3).empty());
}

TEST(DescriptorIndexTest, SwitchesToHnswAndBackWithTheSameAnswers) {
  constexpr int kDim = 32;
  std::mt19937 rng(5);
  DescriptorIndex index({.dim = kDim, .hnsw_min_size = 200, .seed = 9});
  std::vector<std::vector<float>> data;
  for (uint64_t i = 0; i < 600; ++i) {
    data.push_back(RandomUnit(kDim, rng));
    ASSERT_TRUE(index.Add(i, data.back()).ok());
  }
  EXPECT_TRUE(index.using_hnsw());
  for (uint64_t i = 0; i < 600; i += 37) {
    const auto hits = index.Search(data[i], 1);
    ASSERT_EQ(hits.size(), 1u);
    EXPECT_EQ(hits[0].label, i);
    EXPECT_NEAR(hits[0].similarity, 1.0f, 1e-4);
  }
  // Deleted vectors are never returned.
  for (uint64_t i = 0; i < 300; ++i) ASSERT_TRUE(index.Remove(i));
  for (uint64_t i = 0; i < 300; i += 29) {
    for (const Neighbour& n : index.Search(data[i], 5))
      EXPECT_GE(n.label, 300u);
  }
  for (uint64_t i = 300; i < 520; ++i) ASSERT_TRUE(index.Remove(i));
  EXPECT_FALSE(index.using_hnsw());
  EXPECT_EQ(index.size(), 80u);
  EXPECT_EQ(index.Search(data[550], 1)[0].label, 550u);
}

}  // namespace
}  // namespace iom::recog
