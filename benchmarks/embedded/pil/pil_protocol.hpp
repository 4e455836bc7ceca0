// The processor-in-the-loop wire format (docs/benchmarks.md "Processor in the loop"), shared by the
// Cortex-M image (pil.cpp) and the host flight runner (examples/quadcopter/pil_link.cpp), so that
// both ends read and write the same words in the same order.
//
// Every message is a sequence of 32-bit little-endian words (both ends are little-endian: x86-64
// and Armv7-M).
//   host -> image, once:  kConfigMagic, controller (kFixed | kAdaptive), n, then n words: every
//                         field of AutopilotParams<float> and, for kAdaptive, of
//                         AdaptiveParams<float>, in the order their describe() functions give
//                         (include/rcac/*/params_schema.hpp), each as put_field() writes it.
//   image -> host, once:  kReadyMagic, status (0: configured, else 1 + the ErrorCode of the
//                         rejected parameter), the calibration (SysTick ticks of the empty call).
//   host -> image, every tick: kSampleWords words: kTick, the estimate, the setpoint (pack_sample).
//                         kEnd instead of kTick ends the run (the image exits with status 0).
//   host -> image, kDump: the image answers n, then its autopilot object's n words (its own
//                         memory layout: only the same image can restore them).
//   host -> image, kRestore, n, n words: the image copies them into its autopilot object. A file
//                         of config, kRestore and one tick replays that tick alone, from the state
//                         the flight had (scripts/pil.sh profiles the worst tick so).
//   image -> host, every tick: kReplyWords words: the four rotor commands' bits, the tick's SysTick
//                         ticks (call overhead not subtracted).
// Fields go by value, not by memory layout: the struct layouts differ between the two compilers
// (arm-none-eabi packs enumerations into one byte), the values do not.
#pragma once

#include <cstdint>
#include <cstring>
#include <type_traits>

#include "rcac/autopilot/adaptive_autopilot.hpp"
#include "rcac/autopilot/params_schema.hpp"

namespace rcac_pil {

inline constexpr std::uint32_t kConfigMagic = 0x4C495052u;  // "RPIL"
inline constexpr std::uint32_t kReadyMagic = 0x59444552u;   // "REDY"
inline constexpr std::uint32_t kTick = 1u;
inline constexpr std::uint32_t kEnd = 2u;
inline constexpr std::uint32_t kDump = 3u;
inline constexpr std::uint32_t kRestore = 4u;
inline constexpr std::uint32_t kFixed = 0u;
inline constexpr std::uint32_t kAdaptive = 1u;
/// kTick, position 3, velocity 3, acceleration 3, attitude 4 (x, y, z, w), rates 3, landed,
/// setpoint position 3, velocity 3, acceleration 3, yaw, yaw rate.
inline constexpr int kSampleWords = 1 + 16 + 1 + 11;
inline constexpr int kReplyWords = 4 + 1;
/// Words of the largest configuration (AutopilotParams + AdaptiveParams need about 1,300).
inline constexpr int kMaxConfigWords = 4096;

inline std::uint32_t bits(float x) noexcept {
  std::uint32_t w;
  std::memcpy(&w, &x, sizeof w);
  return w;
}
inline float from_bits(std::uint32_t w) noexcept {
  float x;
  std::memcpy(&x, &w, sizeof x);
  return x;
}

/// A schema visitor (core/params_schema.hpp) that writes (Out = true) or reads every field of a
/// Params struct as words: floating point by its bits (a double as two words), integers,
/// enumerations and booleans as a 64-bit integer (two words). Eigen fields entry by entry.
template <bool Out>
class FieldWords {
 public:
  FieldWords(std::uint32_t* words, int capacity) noexcept : w_(words), cap_(capacity) {}
  bool begin(const char*) noexcept { return true; }
  void end() noexcept {}
  template <class T>
  void field(const char*, T& value, const rcac::schema::Field&) noexcept {
    using U = std::remove_const_t<T>;
    if constexpr (rcac::schema::is_eigen<U>::value) {
      for (int i = 0; i < static_cast<int>(value.size()); ++i) scalar(value.data()[i]);
    } else {
      scalar(value);
    }
  }
  /// Words written or read; -1 once the buffer was too small.
  int count() const noexcept { return overflow_ ? -1 : n_; }

 private:
  template <class T>
  void scalar(T& v) noexcept {
    using U = std::remove_const_t<T>;
    if constexpr (std::is_floating_point<U>::value) {
      static_assert(sizeof(U) % 4 == 0, "float or double");
      std::uint32_t tmp[sizeof(U) / 4] = {};
      if constexpr (Out) std::memcpy(tmp, &v, sizeof(U));
      for (std::uint32_t& t : tmp) word(t);
      if constexpr (!Out) std::memcpy(&v, tmp, sizeof(U));
    } else {
      std::int64_t x = 0;
      if constexpr (Out) x = static_cast<std::int64_t>(v);
      std::uint32_t lo = static_cast<std::uint32_t>(static_cast<std::uint64_t>(x));
      std::uint32_t hi = static_cast<std::uint32_t>(static_cast<std::uint64_t>(x) >> 32);
      word(lo);
      word(hi);
      if constexpr (!Out) {
        x = static_cast<std::int64_t>(static_cast<std::uint64_t>(lo) | (static_cast<std::uint64_t>(hi) << 32));
        if constexpr (std::is_same<U, bool>::value)
          v = x != 0;
        else
          v = static_cast<U>(x);
      }
    }
  }
  void word(std::uint32_t& t) noexcept {
    if (n_ >= cap_) {
      overflow_ = true;
      return;
    }
    if constexpr (Out)
      w_[n_] = t;
    else
      t = w_[n_];
    ++n_;
  }
  std::uint32_t* w_;
  int cap_;
  int n_ = 0;
  bool overflow_ = false;
};

/// Writes (Out) or reads the configuration's words: `ap`, then `ad` when it is not null. Returns
/// the number of words, -1 if `capacity` was too small.
template <bool Out, class AP, class AD>
int config_words(std::uint32_t* words, int capacity, AP& ap, AD* ad) noexcept {
  FieldWords<Out> v(words, capacity);
  describe(v, ap);
  if (ad != nullptr) describe(v, *ad);
  return v.count();
}

/// One tick's input as words (kSampleWords, the first kTick).
inline void pack_sample(const rcac::vehicle::Estimate<float>& e,
                        const rcac::vehicle::TrajectorySetpoint<float>& sp, std::uint32_t* w) noexcept {
  int n = 0;
  w[n++] = kTick;
  const auto put3 = [&](const rcac::vehicle::Vec3<float>& v) {
    for (int i = 0; i < 3; ++i) w[n++] = bits(v[i]);
  };
  put3(e.position);
  put3(e.velocity);
  put3(e.acceleration);
  for (int i = 0; i < 4; ++i) w[n++] = bits(e.attitude.coeffs()[i]);
  put3(e.rates);
  w[n++] = e.landed ? 1u : 0u;
  put3(sp.position);
  put3(sp.velocity);
  put3(sp.acceleration);
  w[n++] = bits(sp.yaw);
  w[n++] = bits(sp.yaw_rate);
}

/// The inverse of pack_sample (words after the opcode).
inline void unpack_sample(const std::uint32_t* w, rcac::vehicle::Estimate<float>& e,
                          rcac::vehicle::TrajectorySetpoint<float>& sp) noexcept {
  int n = 1;
  const auto get3 = [&](rcac::vehicle::Vec3<float>& v) {
    for (int i = 0; i < 3; ++i) v[i] = from_bits(w[n++]);
  };
  get3(e.position);
  get3(e.velocity);
  get3(e.acceleration);
  for (int i = 0; i < 4; ++i) e.attitude.coeffs()[i] = from_bits(w[n++]);
  get3(e.rates);
  e.landed = w[n++] != 0u;
  get3(sp.position);
  get3(sp.velocity);
  get3(sp.acceleration);
  sp.yaw = from_bits(w[n++]);
  sp.yaw_rate = from_bits(w[n++]);
}

}  // namespace rcac_pil
