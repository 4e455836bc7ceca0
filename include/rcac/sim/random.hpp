// Seeded, platform-independent random numbers for the simulated sensors and wind.
//
// std::mt19937_64 is fully specified by the standard, but std::normal_distribution is not (each
// standard library may use a different algorithm), so a flight would differ between libstdc++
// and libc++. The uniform and normal variates are therefore made here: 53 random bits to a
// double in (0, 1], then Box-Muller. Same seed, same sequence, bit for bit, on every platform
// with IEEE doubles and correctly rounded std::log/std::sqrt/std::cos/std::sin (the last two are
// not guaranteed correctly rounded by every libm; on one toolchain the flight is always
// reproducible).
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

namespace rcac::vehicle {

class Rng {
 public:
  explicit Rng(std::uint64_t seed = 0) noexcept : engine_(seed) {}

  void seed(std::uint64_t s) noexcept {
    engine_.seed(s);
    has_spare_ = false;
  }

  /// Uniform in (0, 1]: never 0, so log() below is finite.
  double uniform() noexcept {
    const std::uint64_t bits = engine_() >> 11;  // 53 bits, the double mantissa
    return static_cast<double>(bits + 1) * 0x1.0p-53;
  }

  /// Standard normal N(0, 1), Box-Muller; the second variate of each pair is cached.
  double normal() noexcept {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    constexpr double two_pi = 6.283185307179586476925286766559;
    const double r = std::sqrt(-2.0 * std::log(uniform()));
    const double phi = two_pi * uniform();
    spare_ = r * std::sin(phi);
    has_spare_ = true;
    return r * std::cos(phi);
  }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace rcac::vehicle
