#include "server/recog/vote_index.h"

#include <algorithm>
#include <cstring>
#include <random>

namespace iom::recog {
namespace {

constexpr int kMaxBits = 16;
constexpr std::string_view kMagic = "IOMV";

void PutU32(std::string* out, uint32_t v) {
  out->append(reinterpret_cast<const char*>(&v), sizeof(v));
}
void PutU64(std::string* out, uint64_t v) {
  out->append(reinterpret_cast<const char*>(&v), sizeof(v));
}

// Bounds-checked native-endian reader (the saved index is a cache of this
// machine's store, never exchanged).
class In {
 public:
  explicit In(std::string_view b) : b_(b) {}
  bool Take(void* out, size_t n) {
    if (n > b_.size() - pos_) return ok_ = false;
    if (n == 0) return true;  // `out` may be an empty vector's null data()
    std::memcpy(out, b_.data() + pos_, n);
    pos_ += n;
    return true;
  }
  uint64_t U64() {
    uint64_t v = 0;
    Take(&v, sizeof(v));
    return v;
  }
  uint32_t U32() {
    uint32_t v = 0;
    Take(&v, sizeof(v));
    return v;
  }
  size_t left() const { return b_.size() - pos_; }
  bool ok() const { return ok_; }

 private:
  std::string_view b_;
  size_t pos_ = 0;
  bool ok_ = true;
};

}  // namespace

VoteIndex::VoteIndex(const VoteIndexConfig& config_in) : config_(config_in) {
  config_.bits = std::clamp(config_.bits, 1, kMaxBits);
  std::mt19937_64 rng(config_.seed);
  const int total_bits = config_.descriptor_bytes * 8;
  for (int t = 0; t < config_.tables; ++t) {
    std::vector<int> all(total_bits);
    for (int i = 0; i < total_bits; ++i) all[i] = i;
    std::shuffle(all.begin(), all.end(), rng);
    all.resize(std::min(config_.bits, total_bits));
    bit_positions_.push_back(std::move(all));
  }
  tables_.assign(config_.tables,
                 std::vector<std::vector<uint32_t>>(size_t{1} << config_.bits));
}

uint32_t VoteIndex::Hash(int table, const uint8_t* d) const {
  uint32_t h = 0;
  for (int bit : bit_positions_[table]) {
    h = (h << 1) | ((d[bit >> 3] >> (bit & 7)) & 1u);
  }
  return h;
}

uint32_t VoteIndex::NewSlot(uint64_t label) {
  uint32_t slot = 0;
  if (!free_slots_.empty()) {
    slot = free_slots_.back();
    free_slots_.pop_back();
    label_of_slot_[slot] = label;
    entries_of_slot_[slot] = 0;
  } else {
    slot = static_cast<uint32_t>(label_of_slot_.size());
    label_of_slot_.push_back(label);
    entries_of_slot_.push_back(0);
  }
  slot_of_[label] = slot;
  return slot;
}

// Grows a full bucket by an eighth rather than doubling it: the buckets are
// nearly all of the index's memory, and doubling leaves a third of it
// unused on average. Still amortised O(1) per push.
void VoteIndex::Push(std::vector<uint32_t>& bucket, uint32_t slot) {
  if (bucket.size() == bucket.capacity()) {
    bucket.reserve(bucket.size() + bucket.size() / 8 + 1);
  }
  bucket.push_back(slot);
}

void VoteIndex::Add(uint64_t label, const uint8_t* descriptors, size_t count) {
  Remove(label);
  count = std::min(count, static_cast<size_t>(config_.max_per_view));
  const uint32_t slot = NewSlot(label);
  for (size_t i = 0; i < count; ++i) {
    const uint8_t* d = descriptors + i * config_.descriptor_bytes;
    for (int t = 0; t < config_.tables; ++t) {
      Push(tables_[t][Hash(t, d)], slot);
    }
  }
  const size_t added = count * config_.tables;
  entries_of_slot_[slot] = static_cast<uint32_t>(added);
  entries_ += added;
}

void VoteIndex::Remove(uint64_t label) {
  auto it = slot_of_.find(label);
  if (it == slot_of_.end()) return;
  label_of_slot_[it->second] = kDead;
  dead_entries_ += entries_of_slot_[it->second];
  slot_of_.erase(it);
  if (dead_entries_ > 1024 && dead_entries_ > entries_ / 8) Sweep();
}

// One pass over every bucket drops the dead slots' entries; the slots are
// then free for reuse.
void VoteIndex::Sweep() {
  for (auto& table : tables_) {
    for (std::vector<uint32_t>& bucket : table) {
      std::erase_if(bucket,
                    [&](uint32_t s) { return label_of_slot_[s] == kDead; });
      if (bucket.capacity() > bucket.size() + bucket.size() / 4 + 8) {
        bucket.shrink_to_fit();
      }
    }
  }
  free_slots_.clear();
  for (uint32_t s = 0; s < label_of_slot_.size(); ++s) {
    if (label_of_slot_[s] == kDead) {
      free_slots_.push_back(s);
      entries_of_slot_[s] = 0;
    }
  }
  entries_ -= dead_entries_;
  dead_entries_ = 0;
}

size_t VoteIndex::MemoryBytes() const {
  // An unordered_map node: key, value, next pointer, cached hash, plus the
  // bucket array's pointer.
  constexpr size_t kNode = 4 * sizeof(void*) + sizeof(uint64_t);
  size_t bytes = 0;
  for (const auto& table : tables_) {
    bytes += table.size() * sizeof(std::vector<uint32_t>);
    for (const auto& bucket : table) bytes += bucket.capacity() * 4;
  }
  // Dead entries are not counted: the sweep frees them (at most an eighth
  // of the entries), and the budget should have room again after a removal.
  return bytes - dead_entries_ * 4 +
         label_of_slot_.capacity() * (sizeof(uint64_t) + sizeof(uint32_t)) +
         free_slots_.capacity() * 4 + slot_of_.size() * kNode;
}

std::vector<uint64_t> VoteIndex::Search(const uint8_t* descriptors,
                                        size_t count, size_t k,
                                        int min_votes) const {
  std::unordered_map<uint32_t, int> votes;
  for (size_t i = 0; i < count; ++i) {
    const uint8_t* d = descriptors + i * config_.descriptor_bytes;
    for (int t = 0; t < config_.tables; ++t) {
      const std::vector<uint32_t>& bucket = tables_[t][Hash(t, d)];
      // Dead entries count towards the stop-word cap until the sweep: at
      // most an eighth more.
      if (bucket.size() > config_.max_bucket_votes) continue;
      for (uint32_t slot : bucket) ++votes[slot];
    }
  }
  std::vector<std::pair<int, uint64_t>> ranked;
  for (const auto& [slot, n] : votes) {
    const uint64_t label = label_of_slot_[slot];
    if (n >= min_votes && label != kDead) ranked.emplace_back(n, label);
  }
  const size_t keep = std::min(k, ranked.size());
  std::partial_sort(ranked.begin(), ranked.begin() + keep, ranked.end(),
                    [](const auto& a, const auto& b) {
                      return a.first != b.first ? a.first > b.first
                                                : a.second < b.second;
                    });
  std::vector<uint64_t> out;
  for (size_t i = 0; i < keep; ++i) out.push_back(ranked[i].second);
  return out;
}

// Layout: "IOMV", u32 tables, u32 bits, u64 slots, slots x (u64 label,
// u32 entries), then per table and bucket u32 n + n x u32 slot.
std::string VoteIndex::Encode() const {
  std::string out(kMagic);
  PutU32(&out, static_cast<uint32_t>(config_.tables));
  PutU32(&out, static_cast<uint32_t>(config_.bits));
  PutU64(&out, label_of_slot_.size());
  for (size_t s = 0; s < label_of_slot_.size(); ++s) {
    PutU64(&out, label_of_slot_[s]);
    PutU32(&out, entries_of_slot_[s]);
  }
  out.reserve(out.size() + (entries_ + tables_.size() * tables_[0].size()) * 4);
  for (const auto& table : tables_) {
    for (const auto& bucket : table) {
      PutU32(&out, static_cast<uint32_t>(bucket.size()));
      out.append(reinterpret_cast<const char*>(bucket.data()),
                 bucket.size() * 4);
    }
  }
  return out;
}

Status VoteIndex::Decode(std::string_view bytes) {
  const auto corrupt = [](const char* what) {
    return Status(StatusCode::kDataLoss, std::string("vote index: ") + what);
  };
  if (bytes.substr(0, kMagic.size()) != kMagic) return corrupt("bad magic");
  In in(bytes.substr(kMagic.size()));
  if (in.U32() != static_cast<uint32_t>(config_.tables) ||
      in.U32() != static_cast<uint32_t>(config_.bits)) {
    return corrupt("another table layout");
  }
  const uint64_t slots = in.U64();
  if (!in.ok() || slots > in.left() / 12) return corrupt("bad slot count");
  VoteIndex next(config_);
  next.label_of_slot_.resize(slots);
  next.entries_of_slot_.resize(slots);
  for (uint64_t s = 0; s < slots; ++s) {
    next.label_of_slot_[s] = in.U64();
    next.entries_of_slot_[s] = in.U32();
    if (next.label_of_slot_[s] == kDead) {
      next.dead_entries_ += next.entries_of_slot_[s];
    } else if (!next.slot_of_.emplace(next.label_of_slot_[s], s).second) {
      return corrupt("a label twice");
    }
  }
  for (auto& table : next.tables_) {
    for (auto& bucket : table) {
      const uint32_t n = in.U32();
      if (!in.ok() || n > in.left() / 4) return corrupt("bad bucket");
      bucket.resize(n);
      in.Take(bucket.data(), size_t{n} * 4);
      for (uint32_t s : bucket) {
        if (s >= slots) return corrupt("bad slot");
      }
      next.entries_ += n;
    }
  }
  if (!in.ok() || in.left() != 0) return corrupt("bad length");
  *this = std::move(next);
  if (dead_entries_ > 0) Sweep();
  return Status::Ok();
}

}  // namespace iom::recog
