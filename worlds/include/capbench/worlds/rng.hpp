#pragma once
// Seeded random numbers of our own: std distributions differ between standard
// libraries, so results would not repeat across machines.
#include <cmath>
#include <cstdint>

namespace capbench {

// SplitMix64 (Steele, Lea, Flood 2014): tiny, fast, passes BigCrush as a generator.
class Rng {
 public:
  explicit Rng(std::uint64_t seed = 0) : state_(seed) {}

  std::uint64_t next_u64() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Standard normal by Box-Muller; uses two uniforms per call (no cached spare, so
  // the stream position depends only on the number of calls).
  double normal() {
    double u1 = uniform();
    const double u2 = uniform();
    if (u1 < 1e-300) u1 = 1e-300;
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }
  double normal(double mean, double stddev) { return mean + stddev * normal(); }
  // Independent stream derived from this seed and a label, e.g. per episode.
  static std::uint64_t mix(std::uint64_t a, std::uint64_t b) {
    Rng r(a ^ (b * 0xD1B54A32D192ED03ull));
    r.next_u64();
    return r.next_u64();
  }

 private:
  std::uint64_t state_;
};

// Stateless hash of integer lattice coordinates to [0, 1): the basis of value noise.
inline double lattice_hash(std::int64_t i, std::int64_t j, std::uint64_t seed) {
  Rng r(seed ^ (static_cast<std::uint64_t>(i) * 0x8CB92BA72F3D8DD7ull) ^
        (static_cast<std::uint64_t>(j) * 0xB3E4A7C5F1D3A2B1ull));
  return r.uniform();
}

}  // namespace capbench
