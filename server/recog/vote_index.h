// VoteIndex: a shortlist by shared local features. Binary descriptors
// (ORB) are hashed into a few tables by locality-sensitive hashing (bit
// sampling: similar descriptors share the sampled bits); a query's
// descriptors vote for the stored views they collide with.
//
// Why: the colour descriptor alone shortlists badly when instances of one
// object class share a palette or the background dominates the frame; two
// views of the same object share many local features whatever the colours.
// Recognizer verifies the union of both shortlists.
//
// Cost: tables × descriptors-per-view entries of 8 bytes per stored view
// (about 10 KB per view at the defaults).
//
// Thread-safety: none; Recognizer guards it with its own lock.
#ifndef IOM_SERVER_RECOG_VOTE_INDEX_H_
#define IOM_SERVER_RECOG_VOTE_INDEX_H_

#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace iom::recog {

// Defaults, with why:
// Four tables: a matching descriptor pair differing in d of 256 bits
// collides in one 16-bit table with p = (1 - d/256)^16 (0.28 at d = 20);
// four tables give it 1 - (1 - p)^4 (0.73) to vote, while a query of 500
// descriptors still makes only 2,000 bucket lookups.
inline constexpr int kVoteTables = 4;
// 16 bits: 65,536 buckets per table, so 10^5 views x 300 descriptors fill a
// bucket with ~460 entries on average (uniform hashes; real ones are
// skewed, hence the stop-word cap); each extra bit halves the noise per
// bucket but also lowers p above.
inline constexpr int kVoteBits = 16;
// 300 strongest descriptors of a view (of max_features = 500): the weakest
// corners are the least repeatable; 300 keeps the tables at ~10 KB a view
// (tables x 300 x 8 bytes) instead of ~16 KB.
inline constexpr int kVoteMaxPerView = 300;
// See VoteIndexConfig::max_bucket_votes.
inline constexpr size_t kVoteMaxBucketVotes = 256;

struct VoteIndexConfig {
  int descriptor_bytes = 32;  // ORB
  int tables = kVoteTables;
  int bits = kVoteBits;                // per table: 2^bits buckets
  int max_per_view = kVoteMaxPerView;  // strongest descriptors per view
  // A bucket shared by more views than this says nothing about any one of
  // them (a stop word) and is skipped by Search; in a store of 10^5 views
  // the average bucket holds ~1,800 entries and counting them all cost
  // ~150 ms a query. Small stores never reach it.
  size_t max_bucket_votes = kVoteMaxBucketVotes;
  uint64_t seed = 42;
};

class VoteIndex {
 public:
  explicit VoteIndex(const VoteIndexConfig& config);

  // `descriptors` holds `count` rows of descriptor_bytes, strongest first.
  void Add(uint64_t label, const uint8_t* descriptors, size_t count);
  void Remove(uint64_t label);
  // The labels with the most votes, best first, at most k of them; views
  // with fewer than `min_votes` are left out.
  std::vector<uint64_t> Search(const uint8_t* descriptors, size_t count,
                               size_t k, int min_votes = 3) const;
  size_t size() const { return keys_of_.size(); }
  // Estimate of the heap held: 8 bytes per bucket entry plus 4 per key of
  // keys_of_, and the map nodes (bucket vectors, one node per label).
  size_t MemoryBytes() const;

 private:
  uint32_t Hash(int table, const uint8_t* descriptor) const;

  VoteIndexConfig config_;
  std::vector<std::vector<int>> bit_positions_;  // per table
  std::vector<std::unordered_map<uint32_t, std::vector<uint64_t>>> tables_;
  std::unordered_map<uint64_t, std::vector<uint32_t>> keys_of_;  // per label
  size_t entries_ = 0;  // bucket entries over all tables
};

}  // namespace iom::recog

#endif  // IOM_SERVER_RECOG_VOTE_INDEX_H_
