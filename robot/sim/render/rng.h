// Rng: the deterministic pseudo-random source of the simulator's renderer.
//
// std::uniform_*_distribution is implementation-defined, so a seed would not
// reproduce the same appearance across standard libraries; this generator
// (SplitMix64) and its mappings are fully specified here instead. Appearance
// and view parameters are derived from it, so the same seed gives the same
// picture everywhere.
//
// Thread-safety: a value type; one instance must not be shared between
// threads without synchronisation, copies are independent.
#ifndef IOM_ROBOT_SIM_RENDER_RNG_H_
#define IOM_ROBOT_SIM_RENDER_RNG_H_

#include <cstdint>
#include <iterator>

namespace iom::sim {

// Combines two values into one well-mixed 64-bit seed (order matters).
uint64_t MixSeed(uint64_t a, uint64_t b);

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
