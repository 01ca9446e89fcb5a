#include "server/recog/vote_index.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace iom::recog {
namespace {

std::vector<uint8_t> RandomDescriptors(size_t count, std::mt19937& rng) {
  std::vector<uint8_t> out(count * 32);
  for (uint8_t& b : out) b = static_cast<uint8_t>(rng());
  return out;
}

// Flips `bits` random bits of every descriptor, as a second view of the
// same points would.
std::vector<uint8_t> Perturb(std::vector<uint8_t> d, int bits,
                             std::mt19937& rng) {
  for (size_t row = 0; row < d.size() / 32; ++row) {
    for (int i = 0; i < bits; ++i) {
      const int bit = static_cast<int>(rng() % 256);
      d[row * 32 + bit / 8] ^= static_cast<uint8_t>(1u << (bit % 8));
    }
  }
  return d;
}

TEST(VoteIndexTest, ViewSharingDescriptorsWinsAndOthersStayOut) {
  std::mt19937 rng(3);
  VoteIndex index({});
  std::vector<std::vector<uint8_t>> views;
  // Few enough entries that chance collisions stay below min_votes.
  for (uint64_t label = 1; label <= 20; ++label) {
    views.push_back(RandomDescriptors(50, rng));
    index.Add(label, views.back().data(), 50);
  }
  EXPECT_EQ(index.size(), 20u);
  const std::vector<uint8_t> query = Perturb(views[16], 8, rng);
  const std::vector<uint64_t> hits = index.Search(query.data(), 50, 5);
  ASSERT_FALSE(hits.empty());
  EXPECT_EQ(hits.front(), 17u);
  const std::vector<uint8_t> stranger = RandomDescriptors(50, rng);
  EXPECT_TRUE(index.Search(stranger.data(), 50, 5).empty());
}

TEST(VoteIndexTest, RemoveAndReplaceForgetTheOldDescriptors) {
  std::mt19937 rng(4);
  VoteIndex index({});
  const std::vector<uint8_t> a = RandomDescriptors(60, rng);
  const std::vector<uint8_t> b = RandomDescriptors(60, rng);
  index.Add(1, a.data(), 60);
  index.Add(1, b.data(), 60);  // replaces
  EXPECT_TRUE(index.Search(a.data(), 60, 3).empty());
  EXPECT_EQ(index.Search(b.data(), 60, 3), std::vector<uint64_t>{1});
  index.Remove(1);
  EXPECT_EQ(index.size(), 0u);
  EXPECT_TRUE(index.Search(b.data(), 60, 3).empty());
}

TEST(VoteIndexTest, BucketsSharedByTooManyViewsAreNotCounted) {
  std::mt19937 rng(5);
  VoteIndexConfig config;
  config.max_bucket_votes = 20;
  VoteIndex index(config);
  // 30 views all carry the same 50 descriptors (a pattern many objects
  // share) plus 50 of their own.
  const std::vector<uint8_t> shared = RandomDescriptors(50, rng);
  std::vector<std::vector<uint8_t>> own;
  for (uint64_t label = 1; label <= 30; ++label) {
    own.push_back(RandomDescriptors(50, rng));
    std::vector<uint8_t> d = own.back();
    d.insert(d.end(), shared.begin(), shared.end());
    index.Add(label, d.data(), 100);
  }
  EXPECT_TRUE(index.Search(shared.data(), 50, 5).empty());
  EXPECT_EQ(index.Search(own[9].data(), 50, 1), std::vector<uint64_t>{10});
}

TEST(VoteIndexTest, RemovedViewsAreSweptAndTheirSlotsReused) {
  std::mt19937 rng(6);
  VoteIndex index({});
  std::vector<std::vector<uint8_t>> views;
  for (uint64_t label = 1; label <= 40; ++label) {
    views.push_back(RandomDescriptors(60, rng));
    index.Add(label, views.back().data(), 60);
  }
  const size_t full = index.MemoryBytes();
  // Removing 30 of 40 passes the sweep threshold (an eighth dead).
  for (uint64_t label = 1; label <= 30; ++label) index.Remove(label);
  EXPECT_EQ(index.size(), 10u);
  EXPECT_LT(index.MemoryBytes(), full);
  for (uint64_t label = 1; label <= 30; ++label) {
    EXPECT_TRUE(index.Search(views[label - 1].data(), 60, 3).empty()) << label;
  }
  // New views take the swept slots and are found under their own labels;
  // the survivors still are.
  for (uint64_t label = 101; label <= 130; ++label) {
    index.Add(label, views[label - 101].data(), 60);
  }
  for (uint64_t label = 101; label <= 130; ++label) {
    EXPECT_EQ(index.Search(views[label - 101].data(), 60, 1),
              std::vector<uint64_t>{label});
  }
  EXPECT_EQ(index.Search(views[34].data(), 60, 1), std::vector<uint64_t>{35});
  EXPECT_EQ(index.size(), 40u);
}

TEST(VoteIndexTest, EncodedIndexDecodesToTheSameAnswers) {
  std::mt19937 rng(7);
  VoteIndex index({});
  std::vector<std::vector<uint8_t>> views;
  for (uint64_t label = 1; label <= 20; ++label) {
    views.push_back(RandomDescriptors(50, rng));
    index.Add(label * 7, views.back().data(), 50);
  }
  index.Remove(14);  // dead, not yet swept: not in the decoded index
  VoteIndex copy({});
  ASSERT_TRUE(copy.Decode(index.Encode()).ok());
  EXPECT_EQ(copy.size(), 19u);
  for (uint64_t label = 1; label <= 20; ++label) {
    const std::vector<uint8_t> q = Perturb(views[label - 1], 8, rng);
    EXPECT_EQ(copy.Search(q.data(), 50, 3), index.Search(q.data(), 50, 3));
  }
  EXPECT_TRUE(copy.Search(views[1].data(), 50, 3).empty());
  // Torn or from another layout: kDataLoss, the index unchanged.
  std::string bytes = index.Encode();
  EXPECT_EQ(copy.Decode(bytes.substr(0, bytes.size() - 3)).code(),
            StatusCode::kDataLoss);
  VoteIndexConfig other;
  other.tables = 3;
  VoteIndex wrong(other);
  EXPECT_EQ(wrong.Decode(bytes).code(), StatusCode::kDataLoss);
  EXPECT_EQ(copy.size(), 19u);
}

}  // namespace
}  // namespace iom::recog
