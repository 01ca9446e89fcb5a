// Rng: the deterministic pseudo-random source of the simulator: its
// renderer and its world (hidden states, execution noise, the evaluator's
// random draws). MixSeed: the one way the simulator derives seeds.
//
// std::uniform_*_distribution and std::discrete_distribution are
// implementation-defined, and so is std::hash, so a seed would not
// reproduce the same world or picture across standard libraries; this
// generator (SplitMix64), its mappings and the seed mix are fully specified
// here instead, so the same seed gives the same run everywhere.
//
// Thread-safety: a value type; one instance must not be shared between
// threads without synchronisation, copies are independent.
#ifndef IOM_ROBOT_SIM_RENDER_RNG_H_
#define IOM_ROBOT_SIM_RENDER_RNG_H_

#include <cstddef>
#include <cstdint>
#include <iterator>
#include <string_view>
#include <vector>

namespace iom::sim {

// Combines two values into one well-mixed 64-bit seed (order matters).
uint64_t MixSeed(uint64_t a, uint64_t b);
// More values fold in left to right with the same mix:
// MixSeed(a, b, c) == MixSeed(MixSeed(a, b), c).
template <typename... More>
uint64_t MixSeed(uint64_t a, uint64_t b, uint64_t c, More... more) {
  return MixSeed(MixSeed(a, b), c, static_cast<uint64_t>(more)...);
}
// A seed from a name (a task's), the same on every platform: FNV-1a.
uint64_t NameSeed(std::string_view name);

class Rng {
 public:
  explicit Rng(uint64_t seed) : seed_(seed), state_(seed) {}

  uint64_t Next();
  // Uniform in [0, 1).
  double Uniform();
  // Uniform in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Uniform in [-magnitude, magnitude).
  double Symmetric(double magnitude) { return Uniform(-magnitude, magnitude); }
  // Uniform integer in [lo, hi], both inclusive.
  int Int(int lo, int hi);
  bool Chance(double p) { return Uniform() < p; }
  // An index drawn with probability weights[i] / sum (weights >= 0): the
  // specified replacement of std::discrete_distribution. 0 when the sum is
  // not positive.
  size_t Weighted(const std::vector<double>& weights);
  // An independent stream derived from this generator's seed (not its
  // position) and a salt, so that adding draws to one part of the generation
  // does not shift another.
  Rng Fork(uint64_t salt) const { return Rng(MixSeed(seed_, salt)); }

  // A uniformly chosen element of a non-empty array or container.
  template <typename C>
  const auto& Pick(const C& items) {
    return items[static_cast<size_t>(
        Int(0, static_cast<int>(std::size(items)) - 1))];
  }

 private:
  uint64_t seed_;
  uint64_t state_;
};

}  // namespace iom::sim

#endif  // IOM_ROBOT_SIM_RENDER_RNG_H_
