#pragma once
// Seeded random streams. NumpyRandom reproduces NumPy's legacy RandomState (MT19937) doubles bit for bit, which the
// reference pose generator depends on; Rng is the generator every trial owns for its own draws.
#include <cstdint>
#include <random>
#include <vector>

namespace artvs {

// NumPy RandomState(seed): random_sample() and uniform(lo, hi) give the same values as NumPy.
class NumpyRandom {
 public:
  explicit NumpyRandom(uint32_t seed) : mt_(seed) {}
  // 53-bit double in [0, 1) from two 32-bit draws, exactly as NumPy's random_sample().
  double randomSample() {
    const uint64_t a = mt_() >> 5, b = mt_() >> 6;
    return (static_cast<double>(a) * 67108864.0 + static_cast<double>(b)) / 9007199254740992.0;
  }
  double uniform(double lo, double hi) { return lo + (hi - lo) * randomSample(); }

 private:
  std::mt19937 mt_;
};

// A trial's own generator. Distributions are written here (not std::*_distribution) so that a seed gives the same
// stream with every standard library.
class Rng {
 public:
  explicit Rng(uint64_t seed) : mt_(seed) {}
  // Derive an independent stream for (seed, stream index), e.g. one per trial.
  static Rng forStream(uint64_t seed, uint64_t stream);

  double uniform01() { return static_cast<double>(mt_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform01(); }
  // Integer in [0, n) without modulo bias.
  uint64_t below(uint64_t n);
  // Standard normal (Marsaglia polar method).
  double normal();
  // k distinct indices from [0, n), in draw order (partial Fisher-Yates). k is clamped to n.
  std::vector<int> sampleWithoutReplacement(int n, int k);
  uint64_t next() { return mt_(); }

 private:
  std::mt19937_64 mt_;
  bool has_spare_ = false;
  double spare_ = 0;
};

}  // namespace artvs
