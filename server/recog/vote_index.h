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

struct VoteIndexConfig {
  int descriptor_bytes = 32;  // ORB
  int tables = 4;
  int bits = 16;           // per table: 2^bits buckets
  int max_per_view = 300;  // strongest descriptors indexed per view
  // A bucket shared by more views than this says nothing about any one of
  // them (a stop word) and is skipped by Search; in a store of 10^5 views
  // the average bucket holds ~1,800 entries and counting them all cost
  // ~150 ms a query. Small stores never reach it.
  size_t max_bucket_votes = 256;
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

 private:
  uint32_t Hash(int table, const uint8_t* descriptor) const;

  VoteIndexConfig config_;
  std::vector<std::vector<int>> bit_positions_;  // per table
  std::vector<std::unordered_map<uint32_t, std::vector<uint64_t>>> tables_;
  std::unordered_map<uint64_t, std::vector<uint32_t>> keys_of_;  // per label
};

}  // namespace iom::recog

#endif  // IOM_SERVER_RECOG_VOTE_INDEX_H_
