// Biquad: the second-order low-pass and notch filters of a flight stack's measurement path (the class
// comment below).
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "rcac/core/error.hpp"
#include "rcac/core/numeric.hpp"

namespace rcac {

/// Which filter a Biquad is.
enum class BiquadKind {
  pass,     ///< y = x
  lowpass,  ///< second-order Butterworth low-pass (PX4 LowPassFilter2p)
  notch,    ///< second-order notch (PX4 NotchFilter)
};

/// The names of BiquadKind: "pass", "lowpass", "notch".
inline constexpr EnumName<BiquadKind> kBiquadKindNames[] = {
    {BiquadKind::pass, "pass", nullptr},
    {BiquadKind::lowpass, "lowpass", nullptr},
    {BiquadKind::notch, "notch", nullptr},
};
/// The name table of BiquadKind (found by argument-dependent lookup).
constexpr const auto& enum_names(BiquadKind) noexcept { return kBiquadKindNames; }

/// One biquad's coefficients, normalised so that a0 = 1:
/// y_k = b0 x_k + b1 x_{k−1} + b2 x_{k−2} − a1 y_{k−1} − a2 y_{k−2}. The defaults pass x through.
template <class Scalar>
struct BiquadCoefficients {
  /// Weight of x_k (default 1).
  Scalar b0 = Scalar(1), b1 = Scalar(0), b2 = Scalar(0);
  /// Weight of −y_{k−1} (default 0).
  Scalar a1 = Scalar(0), a2 = Scalar(0);
  /// \var b1
  /// Weight of x_{k−1} (default 0).
  /// \var b2
  /// Weight of x_{k−2} (default 0).
  /// \var a2
  /// Weight of −y_{k−2} (default 0).
};

/// A second-order digital filter for the measurement path of a flight stack: the Butterworth
/// low-pass a rate loop's gyro passes through (PX4's IMU_GYRO_CUTOFF, its LowPassFilter2p) and the
/// notch that removes one structural resonance (IMU_GYRO_NF0_FRQ / IMU_GYRO_NF0_BW). Both are one
/// biquad, here in transposed direct form II:
///
///     y_k = b0 x_k + s1,    s1 <- b1 x_k - a1 y_k + s2,    s2 <- b2 x_k - a2 y_k
///
/// Coefficients (docs/signal_path.md §1 derives them and their frequency responses):
///   - low-pass, cutoff f_c at sample rate f_s (bilinear transform with pre-warping, so that the
///     digital response is -3 dB at exactly f_c): Ω = tan(π f_c / f_s), c = 1 + √2 Ω + Ω²,
///     b0 = b2 = Ω²/c, b1 = 2 b0, a1 = 2(Ω² − 1)/c, a2 = (1 − √2 Ω + Ω²)/c;
///   - notch at f_0 with -3 dB bandwidth B: α = tan(π B / f_s), β = −cos(2π f_0 / f_s),
///     b0 = b2 = 1/(1+α), b1 = a1 = 2β/(1+α), a2 = (1−α)/(1+α).
///
/// Both have unity gain at DC. A cutoff (or centre frequency) of 0 is PX4's "off": the filter passes
/// its input through unchanged.
///
/// Semantics a flight stack relies on:
///   * the first sample after configure() or reset() settles the filter: its state is set to the
///     steady state of that sample, so a gyro that starts at 0.3 rad/s does not ring from 0;
///   * a non-finite sample is returned as it is (the consumer's own guard sees the fault) and does
///     not enter the state; if a finite but huge sample overflows the state, the filter settles on
///     that sample instead of carrying inf. Either way the next finite sample gets a finite answer.
///
/// Fixed size, no heap, no exceptions; Scalar is float or double; Channels filters run side by side
/// with the same coefficients (three for a gyro).
template <class Scalar, int Channels = 1>
class Biquad {
  static_assert(Channels >= 1, "at least one channel");

 public:
  using scalar_type = Scalar;                          ///< float or double
  using Sample = Eigen::Matrix<Scalar, Channels, 1>;  ///< one sample of every channel

  /// What configure() designs the filter from; the defaults are valid (kind pass).
  struct Params {
    BiquadKind kind = BiquadKind::pass;  ///< low-pass, notch, or pass-through
    Scalar sample_rate_hz = Scalar(400);  ///< f_s, > 0
    /// Low-pass: cutoff f_c; notch: centre f_0. In [0, f_s/2); 0 turns the filter off (pass).
    Scalar frequency_hz = Scalar(0);
    Scalar bandwidth_hz = Scalar(20);  ///< notch only: -3 dB width B, in (0, f_s/2)
  };

  /// The Butterworth low-pass of PX4's LowPassFilter2p (cutoff 0: off).
  static Params lowpass(Scalar sample_rate_hz, Scalar cutoff_hz) noexcept {
    Params p;
    p.kind = BiquadKind::lowpass;
    p.sample_rate_hz = sample_rate_hz;
    p.frequency_hz = cutoff_hz;
    return p;
  }
  /// The notch of PX4's NotchFilter (centre 0: off).
  static Params notch(Scalar sample_rate_hz, Scalar centre_hz, Scalar bandwidth_hz) noexcept {
    Params p;
    p.kind = BiquadKind::notch;
    p.sample_rate_hz = sample_rate_hz;
    p.frequency_hz = centre_hz;
    p.bandwidth_hz = bandwidth_hz;
    return p;
  }

  /// Checks every rule of Params; names the field that fails.
  static ConfigError validate(const Params& p) noexcept {
    if (auto e = check_positive(p.sample_rate_hz, "sample_rate_hz")) return e;
    if (auto e = check_nonnegative(p.frequency_hz, "frequency_hz")) return e;
    const Scalar nyquist = p.sample_rate_hz / Scalar(2);
    if (p.kind != BiquadKind::pass && !(p.frequency_hz < nyquist))
      return config_error(ErrorCode::out_of_range, "frequency_hz",
                          "must be below half the sample rate");
    if (p.kind == BiquadKind::notch && p.frequency_hz > Scalar(0)) {
      if (auto e = check_positive(p.bandwidth_hz, "bandwidth_hz")) return e;
      if (!(p.bandwidth_hz < nyquist))
        return config_error(ErrorCode::out_of_range, "bandwidth_hz",
                            "must be below half the sample rate");
    }
    return config_ok();
  }

  /// The coefficients Params gives (validate() first: this does not check).
  static BiquadCoefficients<Scalar> design(const Params& p) noexcept {
    BiquadCoefficients<Scalar> c;
    if (p.kind == BiquadKind::pass || !(p.frequency_hz > Scalar(0))) return c;
    // Computed in double and rounded once, so float and double filters share their design.
    const double pi = 3.14159265358979323846;
    const double fs = double(p.sample_rate_hz);
    if (p.kind == BiquadKind::lowpass) {
      const double w = std::tan(pi * double(p.frequency_hz) / fs);
      const double r2 = std::sqrt(2.0);
      const double n = 1.0 / (1.0 + r2 * w + w * w);
      c.b0 = Scalar(w * w * n);
      c.b1 = Scalar(2.0 * w * w * n);
      c.b2 = c.b0;
      c.a1 = Scalar(2.0 * (w * w - 1.0) * n);
      c.a2 = Scalar((1.0 - r2 * w + w * w) * n);
    } else {
      const double alpha = std::tan(pi * double(p.bandwidth_hz) / fs);
      const double beta = -std::cos(2.0 * pi * double(p.frequency_hz) / fs);
      const double n = 1.0 / (1.0 + alpha);
      c.b0 = Scalar(n);
      c.b1 = Scalar(2.0 * beta * n);
      c.b2 = c.b0;
      c.a1 = c.b1;
      c.a2 = Scalar((1.0 - alpha) * n);
    }
    return c;
  }

  /// Validates, designs, and resets (the next sample settles the filter). On error nothing
  /// changes.
  ConfigError configure(const Params& p) noexcept {
    if (auto e = validate(p)) return e;
    params_ = p;
    c_ = design(p);
    pass_ = p.kind == BiquadKind::pass || !(p.frequency_hz > Scalar(0));
    reset();
    return config_ok();
  }

  /// Forgets the past: the next sample settles the filter.
  void reset() noexcept {
    s1_.setZero();
    s2_.setZero();
    settled_.setZero();
  }

  /// Sets the state to the steady state of a constant input x (output x, unity DC gain).
  void settle(const Sample& x) noexcept {
    for (int i = 0; i < Channels; ++i) settle_channel(i, x[i]);
  }

  /// One sample in, one out (see the header comment for non-finite samples).
  Sample apply(const Sample& x) noexcept {
    if (pass_) return x;
    Sample y;
    for (int i = 0; i < Channels; ++i) y[i] = apply_channel(i, x[i]);
    return y;
  }

  /// Channels == 1: scalar in, scalar out.
  template <int C = Channels, std::enable_if_t<C == 1, int> = 0>
  Scalar apply(Scalar x) noexcept {
    return pass_ ? x : apply_channel(0, x);
  }

  /// The parameters of the last successful configure() (the defaults before).
  const Params& params() const noexcept { return params_; }
  /// The coefficients in use, as design() gave them (a0 = 1).
  const BiquadCoefficients<Scalar>& coefficients() const noexcept { return c_; }
  /// True when the filter passes its input unchanged (kind pass, or frequency 0).
  bool passes_through() const noexcept { return pass_; }

 private:
  void settle_channel(int i, Scalar x) noexcept {
    // Unity DC gain: y = x; the recursion's fixed point gives both states.
    s2_[i] = (c_.b2 - c_.a2) * x;
    s1_[i] = (c_.b1 - c_.a1) * x + s2_[i];
    settled_[i] = Scalar(1);
  }

  Scalar apply_channel(int i, Scalar x) noexcept {
    if (!all_finite(x)) return x;
    if (!(settled_[i] > Scalar(0))) settle_channel(i, x);
    const Scalar y = c_.b0 * x + s1_[i];
    const Scalar n1 = c_.b1 * x - c_.a1 * y + s2_[i];
    const Scalar n2 = c_.b2 * x - c_.a2 * y;
    if (!all_finite(y + n1 + n2)) {
      settle_channel(i, x);
      return x;
    }
    s1_[i] = n1;
    s2_[i] = n2;
    return y;
  }

  Params params_{};
  BiquadCoefficients<Scalar> c_{};
  Sample s1_ = Sample::Zero();
  Sample s2_ = Sample::Zero();
  Sample settled_ = Sample::Zero();  // 1 once a channel has seen its first finite sample
  bool pass_ = true;
};

}  // namespace rcac
