// Reproducible randomness: the same seed gives the same numbers on every platform (the standard
// distributions are implementation-defined, so we draw indices ourselves).
#pragma once

#include <cstdint>
#include <random>

namespace graspd {

class SeededRandom {
 public:
  explicit SeededRandom(uint64_t seed) : engine_(seed) {}

  // Uniform in [0, n), n > 0, by rejection (no modulo bias).
  uint64_t UniformIndex(uint64_t n) {
    const uint64_t limit = UINT64_MAX - UINT64_MAX % n;
    uint64_t x;
    do {
      x = engine_();
    } while (x >= limit);
    return x % n;
  }
  // Uniform in [0, 1) with 53 random bits.
  double UniformUnit() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

 private:
  std::mt19937_64 engine_;  // its output sequence is fixed by the C++ standard
};

// Seeds of independent restarts: restart 0 uses `seed` itself, restart i a SplitMix64 hash.
inline uint64_t RestartSeed(uint64_t seed, int restart) {
  if (restart == 0) return seed;
  uint64_t z = seed + 0x9E3779B97F4A7C15ull * static_cast<uint64_t>(restart);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace graspd
