// The SISO example's closed loop: an RCAC-augmented PI controller on a first-order lag with a
// one-step input delay. Kept in a header so the test suite flies exactly what the example prints.
//
//   plant:      y_{k+1} = a y_k + b u_{k−1}              (lag a, gain b, one step of delay)
//   error:      z_k = r_k − y_k
//   controller: u_k = α (K_p z_k + K_i γ_k) + φ_k θ_k,   φ_k = [z_k, γ_k] (a PI regressor)
//
// u_k first reaches z at k + 2, and z falls when u rises, so the target filter is G_f = N q^{−2}
// with N < 0: in the flown index convention, filter = (0, N) (docs/algorithm.md §5).
#pragma once

#include <cmath>

#include "rcac/rcac.hpp"

namespace rcac_example {

struct SisoOptions {
  double a = 0.98;            ///< plant pole
  double b = 0.02;            ///< plant input gain (DC gain b / (1 − a) = 1)
  double kp = 2.0;            ///< the well-tuned fixed PI
  double ki = 0.15;
  double alpha = 0.25;        ///< detuning of the fixed gains (1 = as tuned)
  double n = -1.0;            ///< target filter N (its sign is the plant's, negated)
  double p0 = 0.05;           ///< RCAC P₀ = p0·I
  double ru = 0.05;           ///< R_u
  double u_max = 5.0;         ///< actuator saturation
  int steps = 6000;
  int period = 500;           ///< square-wave reference period (steps)
  bool adaptive = true;
};

struct SisoResult {
  double rms_error;           ///< √(mean z²) over the second half (after the transient of learning)
  double theta_p, theta_i;    ///< the adapted gains at the end
  bool ok;                    ///< configuration accepted and every value finite
};

inline SisoResult fly_siso(const SisoOptions& o) {
  using Regressor = rcac::PidRegressor<double, rcac::RegressorKind::PI>;
  using Updater = rcac::Rcac<double, Regressor::size, 2>;
  Regressor regressor;
  Updater rcac_pi;
  Regressor::Params rp;
  rp.dt = 1.0;                // the integral is a plain sum of past errors
  rp.integrator_limit = 1e3;
  Updater::Config cfg;
  cfg.set_p0(o.p0);
  cfg.ru = o.ru;
  cfg.filter << 0.0, o.n;
  SisoResult res{0.0, 0.0, 0.0, false};
  if (regressor.configure(rp) || rcac_pi.configure(cfg)) return res;

  double y = 0.0, u_prev = 0.0, fixed_prev = 0.0, sum_sq = 0.0;
  int counted = 0;
  for (int k = 0; k < o.steps; ++k) {
    const double r = (k / (o.period / 2)) % 2 == 0 ? 1.0 : -1.0;
    const double z = r - y;
    const auto phi = regressor.step(z);  // [z_k, γ_k]
    const double fixed = o.alpha * (o.kp * phi(0) + o.ki * phi(1));
    double adaptive = 0.0;
    if (o.adaptive) {
      // The control RCAC is charged with is its own share of what was applied (the fixed part
      // belongs to the plant it sees), clipped as the actuator clipped it.
      adaptive = rcac_pi.step(z, phi, u_prev - fixed_prev).u;
    }
    const double u = std::fmax(-o.u_max, std::fmin(o.u_max, fixed + adaptive));
    y = o.a * y + o.b * u_prev;  // u_{k−1} reaches y_{k+1}: u_k first shows in z_{k+2}
    u_prev = u;
    fixed_prev = fixed;
    if (k >= o.steps / 2) {
      sum_sq += z * z;
      ++counted;
    }
  }
  res.rms_error = std::sqrt(sum_sq / counted);
  res.theta_p = rcac_pi.theta()(0);
  res.theta_i = rcac_pi.theta()(1);
  res.ok = std::isfinite(res.rms_error) && std::isfinite(res.theta_p) && std::isfinite(res.theta_i);
  return res;
}

}  // namespace rcac_example
