// Quad-X control allocation: (collective thrust, roll/pitch/yaw moment), normalised, -> four
// normalised rotor thrusts in [0, 1] (docs/quadcopter.md "Autopilot / Mixer").
//
// Normalisation, fixed by the rotor geometry alone:
//   collective c in [0, 1]:  total thrust = c * 4 T_max (PX4's convention; hover = m g / (4 T_max));
//   moment m_j in [-1, 1]:   tau_j = m_j * tau_max_j, where tau_max_j is the largest moment the
//                            geometry can produce about axis j with every rotor in [0, 1]
//                            (one side full, the other off). X500: 2.98 N m roll and pitch,
//                            0.27 N m yaw.
// With the plant's moment model tau_i = (-y_i T_i, x_i T_i, spin_i k_q T_i) (plant_params.hpp) the
// demand is w = S [c; m] with S = diag(4 T_max, tau_max), and the rotors solve B t = w,
// B = T_max [1; -y; x; spin k_q]. M = B^-1 S is computed once in configure(); a symmetric
// quad-X gets M = [1, +-1/2, +-1/2, +-1/2] per rotor.
//
// Saturation, roll/pitch first (attitude keeps the vehicle upright; yaw can wait):
//   1. t = c M_c + m_x M_x + m_y M_y. If its spread max - min exceeds 1 no collective can fit it:
//      roll and pitch are scaled down together (their ratio, hence the tilt direction, is kept).
//   2. The collective is shifted (down if a rotor is above 1, up if one is below 0) to bring the
//      roll/pitch allocation into [0, 1]: thrust is sacrificed before attitude.
//   3. Yaw is added with the largest scale s in [0, 1] that keeps every rotor in [0, 1]; neither
//      collective nor roll/pitch are touched by it.
// The achieved (c, m) are returned so that the rate loop's anti-windup and augmentation see the
// moment that was actually commanded.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <cmath>
#include <limits>

#include "rcac/core/error.hpp"
#include "rcac/core/numeric.hpp"
#include "rcac/autopilot/types.hpp"

namespace rcac::vehicle {

template <class Scalar>
struct MixerOutput {
  RotorCommand<Scalar> rotors = RotorCommand<Scalar>::Zero();  ///< normalised, each in [0, 1]
  Scalar collective = Scalar(0);             ///< achieved collective, normalised
  Vec3<Scalar> moment = Vec3<Scalar>::Zero();  ///< achieved moments, normalised
  bool saturated = false;                    ///< the demand was not reproduced exactly
};

template <class Scalar>
class Mixer {
 public:
  using Mat4 = Eigen::Matrix<Scalar, 4, 4>;

  /// Rejects a non-finite or singular geometry, or one that cannot produce a moment both ways.
  ConfigError configure(const RotorGeometry<Scalar>& g) noexcept {
    if (auto e = check_finite(g.x, "x")) return e;
    if (auto e = check_finite(g.y, "y")) return e;
    if (auto e = check_finite(g.spin, "spin")) return e;
    if (auto e = check_positive(g.max_thrust, "max_thrust")) return e;
    if (auto e = check_positive(g.yaw_per_thrust, "yaw_per_thrust")) return e;
    Mat4 B;
    for (int i = 0; i < 4; ++i)
      B.col(i) << Scalar(1), -g.y[i], g.x[i], g.spin[i] * g.yaw_per_thrust;
    B *= g.max_thrust;
    // Largest one-signed moment per axis: sum of the positive (or negative) entries of its row,
    // whichever side is weaker, so that +-1 are both reachable.
    Vec3<Scalar> tau_max;
    for (int j = 0; j < 3; ++j) {
      Scalar pos = Scalar(0), neg = Scalar(0);
      for (int i = 0; i < 4; ++i) {
        const Scalar b = B(j + 1, i);
        if (b > Scalar(0)) pos += b; else neg -= b;
      }
      tau_max[j] = pos < neg ? pos : neg;
      if (!(tau_max[j] > Scalar(0)))
        return config_error(ErrorCode::inconsistent, j == 2 ? "spin" : (j == 0 ? "y" : "x"),
                            "the rotors cannot produce a moment of both signs about an axis");
    }
    Mat4 Binv;
    bool invertible = false;
    Scalar det = Scalar(0);
    B.computeInverseAndDetWithCheck(Binv, det, invertible);
    // Scale-free singularity test (det against Hadamard's bound), as the plant does.
    Scalar bound = Scalar(1);
    for (int i = 0; i < 4; ++i) bound *= B.row(i).norm();
    if (!invertible || !(std::abs(det) > Scalar(1e-6) * bound))
      return config_error(ErrorCode::inconsistent, "x", "singular control allocation");
    Vec4<Scalar> s;
    s << Scalar(4) * g.max_thrust, tau_max;
    mix_ = Binv * s.asDiagonal();
    unmix_ = s.cwiseInverse().asDiagonal() * B;
    tau_max_ = tau_max;
    geometry_ = g;
    return config_ok();
  }

  /// collective in [0, 1], moment in [-1, 1]^3 (clamped to those first).
  MixerOutput<Scalar> mix(Scalar collective, const Vec3<Scalar>& moment) const noexcept {
    MixerOutput<Scalar> out;
    const Scalar c = collective < Scalar(0) ? Scalar(0) : (collective > Scalar(1) ? Scalar(1) : collective);
    Vec3<Scalar> m;
    for (int j = 0; j < 3; ++j) m[j] = clamp_abs(moment[j], Scalar(1));
    if (!all_finite(c + m.sum())) {
      // Non-finite demand: the only safe allocation is idle rotors (never NaN to the motors).
      out.saturated = true;
      return out;
    }
    Vec4<Scalar> rp = m[0] * mix_.col(1) + m[1] * mix_.col(2);
    const Scalar spread = rp.maxCoeff() - rp.minCoeff();
    bool clipped = false;  // any of the three steps changed the demand
    if (spread > Scalar(1)) {
      const Scalar k = Scalar(1) / spread;
      rp *= k;
      clipped = true;
    }
    Vec4<Scalar> t = c * mix_.col(0) + rp;
    const Scalar hi = t.maxCoeff();
    const Scalar lo = t.minCoeff();
    if (hi > Scalar(1)) {
      t.array() -= (hi - Scalar(1)) * mix_.col(0).array();
      clipped = true;
    } else if (lo < Scalar(0)) {
      t.array() -= lo * mix_.col(0).array();
      clipped = true;
    }
    // Yaw: the largest s in [0, 1] with every t_i + s y_i in [0, 1], i.e. the smallest of 1 and the
    // rooms num_i / den_i (den_i = |y_i| > 0). The fractions are compared crosswise, so that only
    // the smallest is divided, and only when it is below 1 (a division is ~14 cycles on a
    // Cortex-M): a room replaces 1 only if num < den, and each later one only if smaller still.
    const Vec4<Scalar> y = m[2] * mix_.col(3);
    Scalar num = Scalar(1), den = Scalar(1);
    for (int i = 0; i < 4; ++i) {
      Scalar n, d;
      if (y[i] > Scalar(0)) {
        n = Scalar(1) - t[i];
        d = y[i];
      } else if (y[i] < Scalar(0)) {
        n = t[i];
        d = -y[i];
      } else {
        continue;
      }
      if (n * den < num * d) {
        num = n;
        den = d;
      }
    }
    Scalar s = Scalar(1);
    if (num < den) {
      s = num / den;
      if (s < Scalar(0)) s = Scalar(0);
      clipped = true;
    }
    t += s * y;
    // Rounding only; the construction above already keeps t in [0, 1].
    out.rotors = t.cwiseMax(Scalar(0)).cwiseMin(Scalar(1));
    if (!clipped) {
      // Nothing was cut: the rotors reproduce the demand (exactly, but for the rounding of t, which
      // the product below would only add to), so the demand is what was achieved.
      out.collective = c;
      out.moment = m;
      return out;
    }
    const Vec4<Scalar> w = unmix_ * out.rotors;
    out.collective = w[0];
    out.moment = w.template tail<3>();
    const Scalar tol = Scalar(1e3) * std::numeric_limits<Scalar>::epsilon();
    out.saturated = std::abs(out.collective - c) > tol || (out.moment - m).cwiseAbs().maxCoeff() > tol;
    return out;
  }

  /// Physical (total thrust N, moment N m) produced by normalised rotor thrusts.
  Vec4<Scalar> wrench(const RotorCommand<Scalar>& rotors) const noexcept {
    Vec4<Scalar> s;
    s << Scalar(4) * geometry_.max_thrust, tau_max_;
    return s.asDiagonal() * (unmix_ * rotors);
  }

  /// tau_max per axis, N m: what a normalised moment of 1 means on this vehicle.
  const Vec3<Scalar>& max_moment() const noexcept { return tau_max_; }
  /// Rotor i's thrust per unit of (collective, m_x, m_y, m_z): the allocation matrix M.
  const Mat4& allocation() const noexcept { return mix_; }

 private:
  Mat4 mix_ = Mat4::Zero();
  Mat4 unmix_ = Mat4::Zero();
  Vec3<Scalar> tau_max_ = Vec3<Scalar>::Zero();
  RotorGeometry<Scalar> geometry_{};
};

}  // namespace rcac::vehicle
