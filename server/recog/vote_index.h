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
// Cost, compact for 10^6 views in a few GB (docs/recognition.md#scale): a
// view is a 32-bit slot, so an entry is 4 bytes, tables x max_per_view of
// them per view (4.8 KB at the defaults, buckets grown by 1/8 so the slack
// stays small), plus ~40 bytes for the label maps. Nothing else is kept per
// view: Remove marks the slot dead (Search ignores it) and the dead entries
// are swept out of the buckets in one pass once they are an eighth of all
// (O(entries), estimated at about a second at 10^6 views, amortised over
// that many removals); only then are the slots reused.
//
// Thread-safety: none; Recognizer guards it with its own lock.
#ifndef IOM_SERVER_RECOG_VOTE_INDEX_H_
#define IOM_SERVER_RECOG_VOTE_INDEX_H_

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "proto/status.h"

namespace iom::recog {

// Defaults, with why:
// Four tables: a matching descriptor pair differing in d of 256 bits
// collides in one 16-bit table with p = (1 - d/256)^16 (0.28 at d = 20);
// four tables give it 1 - (1 - p)^4 (0.73) to vote, while a query of 500
// descriptors still makes only 2,000 bucket lookups.
inline constexpr int kVoteTables = 4;
// 16 bits (the most a table may have: buckets are a dense array of 2^bits):
// 65,536 buckets per table, so 10^5 views x 300 descriptors fill a
// bucket with ~460 entries on average (uniform hashes; real ones are
// skewed, hence the stop-word cap); each extra bit halves the noise per
// bucket but also lowers p above.
inline constexpr int kVoteBits = 16;
// 300 strongest descriptors of a view (of max_features = 500): the weakest
// corners are the least repeatable; 300 keeps the tables at ~4.8 KB a view
// (tables x 300 x 4 bytes) instead of ~8 KB.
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
  size_t size() const { return slot_of_.size(); }
  // Estimate of the heap held: the bucket arrays (capacity, less the dead
  // entries the next sweep frees), the slot table and the label map.
  size_t MemoryBytes() const;

  // The whole index as bytes (for the saved index, index_file.h), and back.
  // Decode checks every count against the bytes present and the config
  // (tables, bits); kDataLoss when they do not fit. The CRC is the
  // caller's (the saved file has one).
  std::string Encode() const;
  Status Decode(std::string_view bytes);

 private:
  static constexpr uint64_t kDead = ~uint64_t{0};
  uint32_t Hash(int table, const uint8_t* descriptor) const;
  uint32_t NewSlot(uint64_t label);
  void Push(std::vector<uint32_t>& bucket, uint32_t slot);
  void Sweep();

  VoteIndexConfig config_;
  std::vector<std::vector<int>> bit_positions_;  // per table
  // tables_[t][hash]: slots of the views with a descriptor in the bucket.
  std::vector<std::vector<std::vector<uint32_t>>> tables_;
  std::vector<uint64_t> label_of_slot_;  // kDead: removed, not yet swept
  std::unordered_map<uint64_t, uint32_t> slot_of_;
  std::vector<uint32_t> free_slots_;  // swept dead slots
  size_t entries_ = 0;                // bucket entries, dead included
  size_t dead_entries_ = 0;
  std::vector<uint32_t> entries_of_slot_;  // entries per slot, for the sweep
};

}  // namespace iom::recog

#endif  // IOM_SERVER_RECOG_VOTE_INDEX_H_
