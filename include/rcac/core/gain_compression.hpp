// Gain compression: a multiplicative gain k ∈ [k_min, 1] per axis on a controller's output that
// falls when the output oscillates and recovers slowly when it does not (docs/algorithm.md §6.6).
//
// The "spectral damper" of J. Orr and T. Van Zwieten, "Robust, practical adaptive control for
// launch vehicles", AIAA Guidance, Navigation, and Control Conference, 2012, as PX4 flies it on
// its fixed-wing rate controller (PX4-Autopilot, src/lib/rate_control/gain_compression.cpp,
// added in 2025; commit 05c3b08bb72bc18bcca01a306f4667983a666427). Per axis, at period T:
//
//     h ← α h + α (u_k − u_{k−1}),   α = 1 / (1 + 2π f_h T)        first-order high-pass of u
//     y ← y + a (h² − y),            a = T / (T + 1/(2π f_l))      PX4's AlphaFilter low-pass of h²
//     k̇ = −G max(k − k_min, 0) y + L (1 − k)
//     k ← clamp(k + k̇ T, k_min, 1)
//
// with PX4's constants f_h = 10 Hz (one octave above f_l), f_l = 5 Hz, G = 200, L = 0.1 1/s and
// k_min = 0.3 (FW_GC_GAIN_MIN). y is the power of u above f_h: an oscillation of the loop pulls k
// down at a rate ∝ y, and without one k returns to 1 with time constant 1/L. The caller applies
// k to its output and feeds the result back as u (PX4 feeds the compressed output).
//
// The first finite sample of an axis after reset() only seeds u_{k−1}, so that the output's
// level is not read as a step. A non-finite sample leaves that axis' state exactly as it was.
// Fixed size, no heap; a step costs a few multiplies per axis, no division.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "rcac/core/error.hpp"
#include "rcac/core/numeric.hpp"

namespace rcac {

/// The parameters of GainCompression (PX4's values by default).
template <class Scalar>
struct GainCompressionParams {
  Scalar gain_min = Scalar(0.3);       ///< k_min ∈ (0, 1] (PX4 FW_GC_GAIN_MIN)
  Scalar highpass_hz = Scalar(10);     ///< f_h, the high-pass's cut-off, Hz, < 1/(2T)
  Scalar lowpass_hz = Scalar(5);       ///< f_l, the low-pass of h²'s cut-off, Hz, < 1/(2T)
  Scalar damping_gain = Scalar(200);   ///< G, the pull of y on k (per unit of y, 1/s), >= 0
  Scalar leakage = Scalar(0.1);        ///< L, the return toward 1, 1/s, >= 0
  Scalar dt = Scalar(0.0025);          ///< T, the period of update(), s
};

/// Gain compression on N axes (see the file's comment).
template <class Scalar, int N>
class GainCompression {
 public:
  using scalar_type = Scalar;                      ///< float or double
  using Params = GainCompressionParams<Scalar>;    ///< what configure() accepts
  using Vec = Eigen::Matrix<Scalar, N, 1>;         ///< one value per axis

  /// Configured with the default Params.
  GainCompression() noexcept { static_cast<void>(configure(Params{})); }

  /// Every rule of Params; names the field that fails.
  static ConfigError validate(const Params& p) noexcept {
    if (!all_finite(p.gain_min) || !(p.gain_min > Scalar(0)) || p.gain_min > Scalar(1))
      return config_error(ErrorCode::out_of_range, "gain_min", "must be in (0, 1]");
    if (auto e = check_positive(p.dt, "dt")) return e;
    if (auto e = check_positive(p.highpass_hz, "highpass_hz")) return e;
    if (!(p.highpass_hz * p.dt < Scalar(0.5)))
      return config_error(ErrorCode::out_of_range, "highpass_hz", "must be below half the rate 1/dt");
    if (auto e = check_positive(p.lowpass_hz, "lowpass_hz")) return e;
    if (!(p.lowpass_hz * p.dt < Scalar(0.5)))
      return config_error(ErrorCode::out_of_range, "lowpass_hz", "must be below half the rate 1/dt");
    if (auto e = check_nonnegative(p.damping_gain, "damping_gain")) return e;
    if (auto e = check_nonnegative(p.leakage, "leakage")) return e;
    if (!(p.leakage * p.dt <= Scalar(1)))
      return config_error(ErrorCode::out_of_range, "leakage", "must be <= 1/dt (larger overshoots 1)");
    return config_ok();
  }

  /// Validates, then takes p and resets; a rejected p changes nothing.
  ConfigError configure(const Params& p) noexcept {
    if (auto e = validate(p)) return e;
    params_ = p;
    const Scalar two_pi = Scalar(2) * Scalar(EIGEN_PI);
    alpha_ = Scalar(1) / (Scalar(1) + two_pi * p.highpass_hz * p.dt);
    a_ = p.dt / (p.dt + Scalar(1) / (two_pi * p.lowpass_hz));
    damping_dt_ = p.damping_gain * p.dt;
    leakage_dt_ = p.leakage * p.dt;
    reset();
    return config_ok();
  }

  /// k = 1 on every axis, filters at rest, the next sample seeds u_{k−1}.
  void reset() noexcept {
    gain_.setOnes();
    highpass_.setZero();
    power_.setZero();
    previous_.setZero();
    seeded_.setZero();
  }

  /// One step with the output u (one value per axis); returns k. A non-finite u_i leaves axis i
  /// as it was.
  const Vec& update(const Vec& u) noexcept {
    for (int i = 0; i < N; ++i) {
      const Scalar x = u[i];
      if (!all_finite(x)) continue;
      if (!(seeded_[i] > Scalar(0))) {
        previous_[i] = x;
        seeded_[i] = Scalar(1);
      }
      highpass_[i] = alpha_ * (highpass_[i] + x - previous_[i]);
      power_[i] += a_ * (highpass_[i] * highpass_[i] - power_[i]);
      previous_[i] = x;
      const Scalar k = gain_[i];
      const Scalar excess = std::max(k - params_.gain_min, Scalar(0));
      const Scalar next = k - damping_dt_ * excess * power_[i] + leakage_dt_ * (Scalar(1) - k);
      gain_[i] = std::min(std::max(next, params_.gain_min), Scalar(1));
    }
    return gain_;
  }

  /// k per axis, in [k_min, 1].
  const Vec& gains() const noexcept { return gain_; }
  /// h per axis (the high-passed output).
  const Vec& highpass() const noexcept { return highpass_; }
  /// y per axis (the low-passed h²).
  const Vec& power() const noexcept { return power_; }
  /// The high-pass's α = 1 / (1 + 2π f_h T).
  Scalar highpass_alpha() const noexcept { return alpha_; }
  /// The low-pass's a = T / (T + 1/(2π f_l)).
  Scalar lowpass_gain() const noexcept { return a_; }
  /// The parameters of the last successful configure().
  const Params& params() const noexcept { return params_; }

 private:
  Params params_{};
  Scalar alpha_ = Scalar(1);
  Scalar a_ = Scalar(1);
  Scalar damping_dt_ = Scalar(0);  // G T
  Scalar leakage_dt_ = Scalar(0);  // L T
  Vec gain_ = Vec::Ones();
  Vec highpass_ = Vec::Zero();
  Vec power_ = Vec::Zero();
  Vec previous_ = Vec::Zero();
  Vec seeded_ = Vec::Zero();  // 1 once an axis has seen a finite sample since reset()
};

}  // namespace rcac
