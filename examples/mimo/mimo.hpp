// The MIMO example's closed loop: Johansson's quadruple-tank process (K. H. Johansson, "The
// quadruple-tank process: a multivariable laboratory process with an adjustable zero", IEEE
// Transactions on Control Systems Technology 8(3):456–465, 2000), linearised at its minimum-phase
// operating point P− (the paper's Table 2), with two decentralised PI loops detuned by α and
// augmented by RCAC: either two SISO updaters (one per loop) or one MIMO updater for both.
// Kept in a header so that the test suite runs exactly what the example prints.
//
//   ẋ1 = −x1/T1 + A3/(A1 T3) x3 + γ1 k1/A1 v1        y1 = kc x1
//   ẋ2 = −x2/T2 + A4/(A2 T4) x4 + γ2 k2/A2 v2        y2 = kc x2
//   ẋ3 = −x3/T3 + (1 − γ2) k2/A3 v2
//   ẋ4 = −x4/T4 + (1 − γ1) k1/A4 v1
//
// (x: level deviations [cm], v: pump-voltage deviations [V], y: level-sensor deviations [V]). Each
// pump feeds one lower tank directly and the other loop's upper tank, which drains into the other
// lower tank: u1 reaches y2 (and u2 y1) through a second lag. Sampled with a zero-order hold at
// Ts = 5 s (the plant is integrated by RK4 within each hold interval), so u_k first shows in y_{k+1}.
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "rcac/rcac.hpp"

namespace rcac_example {

/// The linearised quadruple tank at P− (Johansson 2000, Table 2): T_i [s] = A_i/a_i √(2h_i⁰/g).
struct QuadrupleTank {
  double A1 = 28, A2 = 32, A3 = 28, A4 = 32;  ///< tank cross-sections [cm²]
  double T1 = 62, T2 = 90, T3 = 23, T4 = 30;  ///< time constants [s]
  double k1 = 3.33, k2 = 3.35;                ///< pump gains [cm³/(V s)]
  double g1 = 0.70, g2 = 0.60;                ///< valve splits γ1, γ2
  double kc = 0.50;                           ///< level sensor gain [V/cm]

  Eigen::Vector4d x = Eigen::Vector4d::Zero();

  Eigen::Vector4d derivative(const Eigen::Vector4d& s, const Eigen::Vector2d& v) const {
    return {-s(0) / T1 + A3 / (A1 * T3) * s(2) + g1 * k1 / A1 * v(0),
            -s(1) / T2 + A4 / (A2 * T4) * s(3) + g2 * k2 / A2 * v(1),
            -s(2) / T3 + (1 - g2) * k2 / A3 * v(1), -s(3) / T4 + (1 - g1) * k1 / A4 * v(0)};
  }
  /// One hold interval of length ts with v held, by `sub` RK4 steps.
  void advance(const Eigen::Vector2d& v, double ts, int sub = 20) {
    const double h = ts / sub;
    for (int i = 0; i < sub; ++i) {
      const Eigen::Vector4d a = derivative(x, v);
      const Eigen::Vector4d b = derivative(x + 0.5 * h * a, v);
      const Eigen::Vector4d c = derivative(x + 0.5 * h * b, v);
      const Eigen::Vector4d d = derivative(x + h * c, v);
      x += h / 6 * (a + 2 * b + 2 * c + d);
    }
  }
  Eigen::Vector2d output() const { return {kc * x(0), kc * x(1)}; }
  /// Markov parameter H_i = C A_d^{i−1} B_d of the sampled plant, by simulating a unit pulse of each
  /// input over one hold interval from rest.
  Eigen::Matrix2d markov(int i, double ts) const {
    Eigen::Matrix2d H;
    for (int j = 0; j < 2; ++j) {
      QuadrupleTank p = *this;
      p.x.setZero();
      Eigen::Vector2d v = Eigen::Vector2d::Zero();
      v(j) = 1;
      p.advance(v, ts);
      for (int k = 1; k < i; ++k) p.advance(Eigen::Vector2d::Zero(), ts);
      H.col(j) = p.output();
    }
    return H;
  }
};

enum class Adaptive { none, siso, mimo_block, mimo_shared };

constexpr const char* to_string(Adaptive a) noexcept {
  switch (a) {
    case Adaptive::none: return "fixed PI only";
    case Adaptive::siso: return "two SISO RCAC";
    case Adaptive::mimo_block: return "one MIMO RCAC, block regressor";
    case Adaptive::mimo_shared: return "one MIMO RCAC, shared regressor";
  }
  return "unknown";
}

struct MimoOptions {
  double ts = 5.0;           ///< sample time [s]
  double kp = 3.0, ki = 0.3; ///< the fixed decentralised PI (per loop), before detuning
  double alpha = 0.2;        ///< detuning of the fixed gains
  double p0 = 10.0;          ///< RCAC P₀ = p0·I
  double ru = 0.01;          ///< R_u = ru·I (R_z = I)
  double u_max = 3.0;        ///< pump-voltage deviation limit [V]
  int steps = 4000;          ///< 4000 · 5 s
  int period1 = 200;         ///< square-wave periods of the two level references (steps)
  int period2 = 280;
  Adaptive adaptive = Adaptive::mimo_shared;
};

struct MimoResult {
  double rms_error;  ///< √(mean |z|²) over the second half
  double rms_cross;  ///< RMS of each loop's error in the first 40 steps after only the *other* reference stepped
  bool ok;
};

inline MimoResult fly_mimo(const MimoOptions& o) {
  using Pi = rcac::PidRegressor<double, rcac::RegressorKind::PI>;
  using Block = rcac::BlockPidRegressor<double, rcac::RegressorKind::PI, 2>;
  using Shared = rcac::SharedPidRegressor<double, rcac::RegressorKind::PI, 2, 2>;
  using Siso = rcac::Rcac<double, Pi::size, 1, rcac::Kernel::scalar>;
  using MimoB = rcac::MimoRcac<double, 2, 2, Block::size, 1>;
  using MimoS = rcac::MimoRcac<double, 2, 2, Shared::size, 1>;
  MimoResult res{0, 0, false};

  QuadrupleTank plant;
  // The target filter: G_f = N q⁻¹ with N = −H_1 (z = r − y falls as u rises). The MIMO filter keeps
  // H_1's cross terms; each SISO filter sees only its own diagonal entry.
  const Eigen::Matrix2d N = -plant.markov(1, o.ts);

  Block block;
  Shared shared;
  Pi::Params rp;
  rp.dt = 1.0;
  rp.integrator_limit = 1e3;
  if (block.configure(rp) || shared.configure(rp)) return res;
  Siso siso[2];
  MimoB mimo_b;
  MimoS mimo_s;
  for (int i = 0; i < 2; ++i) {
    Siso::Config c;
    c.set_p0(o.p0);
    c.ru = o.ru;
    c.filter(0) = N(i, i);
    if (siso[i].configure(c)) return res;
  }
  {
    MimoB::Config c;
    c.set_p0(o.p0);
    c.ru = o.ru * Eigen::Matrix2d::Identity();
    c.tap(1) = N;
    if (mimo_b.configure(c)) return res;
    MimoS::Config d;
    d.set_p0(o.p0);
    d.ru = c.ru;
    d.tap(1) = N;
    if (mimo_s.configure(d)) return res;
  }

  Eigen::Vector2d u_prev = Eigen::Vector2d::Zero(), fixed_prev = Eigen::Vector2d::Zero();
  double sum_sq = 0, cross_sq = 0;
  int counted = 0, cross_counted = 0;
  for (int k = 0; k < o.steps; ++k) {
    const Eigen::Vector2d r((k / (o.period1 / 2)) % 2 == 0 ? 1.0 : -1.0, (k / (o.period2 / 2)) % 2 == 0 ? 0.8 : -0.8);
    const Eigen::Vector2d z = r - plant.output();
    const Block::Phi phi = block.step(z);  // blkdiag([z1 γ1], [z2 γ2]): the fixed PI and the block RCAC
    const Shared::Phi phis = shared.step(z);
    Eigen::Vector2d fixed;
    for (int i = 0; i < 2; ++i) fixed(i) = o.alpha * (o.kp * phi(i, 2 * i) + o.ki * phi(i, 2 * i + 1));
    // What RCAC is charged with: its own share of what was applied (as examples/siso).
    const Eigen::Vector2d applied = u_prev - fixed_prev;
    Eigen::Vector2d adaptive = Eigen::Vector2d::Zero();
    switch (o.adaptive) {
      case Adaptive::none: break;
      case Adaptive::siso:
        for (int i = 0; i < 2; ++i)
          adaptive(i) = siso[i].step(z(i), phi.block<1, 2>(i, 2 * i), applied(i)).u;
        break;
      case Adaptive::mimo_block: adaptive = mimo_b.step(z, phi, applied).u; break;
      case Adaptive::mimo_shared: adaptive = mimo_s.step(z, phis, applied).u; break;
    }
    const Eigen::Vector2d u = (fixed + adaptive).cwiseMax(-o.u_max).cwiseMin(o.u_max);
    plant.advance(u, o.ts);
    u_prev = u;
    fixed_prev = fixed;
    if (k >= o.steps / 2) {
      sum_sq += z.squaredNorm();
      ++counted;
      // Interaction: loop 1 within 40 steps after a step of r2 alone (r1 steady), and vice versa.
      const int since1 = k % (o.period1 / 2), since2 = k % (o.period2 / 2);
      if (since2 < 40 && since1 >= 40) cross_sq += z(0) * z(0), ++cross_counted;
      if (since1 < 40 && since2 >= 40) cross_sq += z(1) * z(1), ++cross_counted;
    }
  }
  res.rms_error = std::sqrt(sum_sq / counted);
  res.rms_cross = cross_counted > 0 ? std::sqrt(cross_sq / cross_counted) : 0.0;
  res.ok = std::isfinite(res.rms_error) && std::isfinite(res.rms_cross);
  return res;
}

}  // namespace rcac_example
