#pragma once
// A counter-based random stream (SplitMix64): the value for (seed, index) is fixed, so noise is the same
// for every platform, standard library and thread count (std:: distributions are not portable).
#include <algorithm>
#include <cmath>
#include <cstdint>

namespace stereorig::speckle_detail {

inline std::uint64_t SplitMix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

class CounterRng {
 public:
  CounterRng(std::uint64_t seed, std::uint64_t stream)
      : state_(SplitMix64(seed ^ SplitMix64(stream + 0x632BE59BD9B4E019ull))) {}
  std::uint64_t Next() { return SplitMix64(state_++); }
  // Uniform in (0, 1): never 0, so logs are finite.
  double Uniform() { return (static_cast<double>(Next() >> 11) + 0.5) * (1.0 / 9007199254740992.0); }
  double Normal() {  // Box-Muller, one value per call
    const double u1 = Uniform(), u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }
  // Poisson(mean): Knuth's product method for small means, a rounded normal for large ones (mean >= 40,
  // where the two differ by less than the 1-DN quantization that follows).
  double Poisson(double mean) {
    if (mean <= 0.0) return 0.0;
    if (mean >= 40.0) return std::max(0.0, std::floor(mean + std::sqrt(mean) * Normal() + 0.5));
    const double limit = std::exp(-mean);
    double p = Uniform();
    int k = 0;
    while (p > limit) {
      p *= Uniform();
      ++k;
    }
    return k;
  }

 private:
  std::uint64_t state_;
};

}  // namespace stereorig::speckle_detail
