#include "server/recog/vote_index.h"

#include <algorithm>
#include <random>

namespace iom::recog {

VoteIndex::VoteIndex(const VoteIndexConfig& config)
    : config_(config), tables_(config.tables) {
  std::mt19937_64 rng(config.seed);
  const int total_bits = config.descriptor_bytes * 8;
  for (int t = 0; t < config.tables; ++t) {
    std::vector<int> all(total_bits);
    for (int i = 0; i < total_bits; ++i) all[i] = i;
    std::shuffle(all.begin(), all.end(), rng);
    all.resize(std::min(config.bits, total_bits));
    bit_positions_.push_back(std::move(all));
  }
}

uint32_t VoteIndex::Hash(int table, const uint8_t* d) const {
  uint32_t h = 0;
  for (int bit : bit_positions_[table]) {
    h = (h << 1) | ((d[bit >> 3] >> (bit & 7)) & 1u);
  }
  return h;
}

void VoteIndex::Add(uint64_t label, const uint8_t* descriptors, size_t count) {
  Remove(label);
  count = std::min(count, static_cast<size_t>(config_.max_per_view));
  std::vector<uint32_t>& keys = keys_of_[label];
  keys.reserve(count * config_.tables);
  for (size_t i = 0; i < count; ++i) {
    const uint8_t* d = descriptors + i * config_.descriptor_bytes;
    for (int t = 0; t < config_.tables; ++t) {
      const uint32_t h = Hash(t, d);
      tables_[t][h].push_back(label);
      keys.push_back(h);
      ++entries_;
    }
  }
}

void VoteIndex::Remove(uint64_t label) {
  auto it = keys_of_.find(label);
  if (it == keys_of_.end()) return;
  const std::vector<uint32_t>& keys = it->second;
  for (size_t i = 0; i < keys.size(); ++i) {
    const int t = static_cast<int>(i % config_.tables);
    auto bucket = tables_[t].find(keys[i]);
    if (bucket == tables_[t].end()) continue;
    std::vector<uint64_t>& labels = bucket->second;
    auto pos = std::find(labels.begin(), labels.end(), label);
    if (pos != labels.end()) {
      *pos = labels.back();
      labels.pop_back();
      --entries_;
    }
    if (labels.empty()) tables_[t].erase(bucket);
  }
  keys_of_.erase(it);
}

size_t VoteIndex::MemoryBytes() const {
  // A map node with a std::vector value: key, vector header, next pointer,
  // cached hash, and the bucket array's pointer.
  constexpr size_t kNode = 4 * sizeof(void*) + sizeof(std::vector<int>);
  size_t buckets = 0;
  for (const auto& table : tables_) buckets += table.size();
  return entries_ * (sizeof(uint64_t) + sizeof(uint32_t)) +
         (buckets + keys_of_.size()) * kNode;
}

std::vector<uint64_t> VoteIndex::Search(const uint8_t* descriptors,
                                        size_t count, size_t k,
                                        int min_votes) const {
  std::unordered_map<uint64_t, int> votes;
  for (size_t i = 0; i < count; ++i) {
    const uint8_t* d = descriptors + i * config_.descriptor_bytes;
    for (int t = 0; t < config_.tables; ++t) {
      auto bucket = tables_[t].find(Hash(t, d));
      if (bucket == tables_[t].end() ||
          bucket->second.size() > config_.max_bucket_votes) {
        continue;
      }
      for (uint64_t label : bucket->second) ++votes[label];
    }
  }
  std::vector<std::pair<int, uint64_t>> ranked;
  for (const auto& [label, n] : votes) {
    if (n >= min_votes) ranked.emplace_back(n, label);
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

}  // namespace iom::recog
