// Shared by the fuzz targets (tests/fuzz/README.md): a reader that turns the fuzzer's bytes into
// values, and the check that stops the run on a violated property.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>

namespace rcac_fuzz {

/// A violated property: print it and abort (libFuzzer records the input; the replay driver fails).
#define RCAC_FUZZ_CHECK(cond)                                                          \
  do {                                                                                 \
    if (!(cond)) {                                                                     \
      std::fprintf(stderr, "%s:%d: property violated: %s\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                    \
    }                                                                                  \
  } while (false)

/// Consumes the input front to back; past its end every read returns zero bytes.
class Bytes {
 public:
  Bytes(const std::uint8_t* data, std::size_t size) noexcept : data_(data), size_(size) {}

  bool empty() const noexcept { return pos_ >= size_; }
  std::uint8_t byte() noexcept { return pos_ < size_ ? data_[pos_++] : std::uint8_t(0); }

  template <class T>
  T raw() noexcept {
    unsigned char b[sizeof(T)] = {};
    for (std::size_t i = 0; i < sizeof(T); ++i) b[i] = byte();
    T v;
    std::memcpy(&v, b, sizeof(T));
    return v;
  }

  /// A floating-point value: one byte selects the form, so that both arbitrary bit patterns (NaN,
  /// ±inf, subnormals, the extremes) and moderate values that let an updater adapt are common.
  template <class Scalar>
  Scalar number() noexcept {
    const std::uint8_t how = byte();
    switch (how % 4) {
      case 0: return raw<Scalar>();  // any bit pattern
      case 1: {                      // sign · mantissa · 2^e, e over the whole exponent range
        const int e = static_cast<int>(static_cast<std::int8_t>(byte())) *
                      std::numeric_limits<Scalar>::max_exponent / 128;
        const Scalar m = Scalar(1) + static_cast<Scalar>(byte()) / Scalar(256);
        return std::ldexp((how & 4) ? -m : m, e);
      }
      default: {  // moderate: ±(0 … 8) in steps of 1/32, or a power of ten in 1e−8 … 1e8
        if (how & 8) return static_cast<Scalar>(std::pow(10.0, static_cast<int>(byte() % 17) - 8));
        const Scalar v = static_cast<Scalar>(static_cast<std::int8_t>(byte())) / Scalar(16);
        return v;
      }
    }
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

template <class A>
bool same_bits(const A& a, const A& b) noexcept {
  return std::memcmp(&a, &b, sizeof(A)) == 0;
}

}  // namespace rcac_fuzz
