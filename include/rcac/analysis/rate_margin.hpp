// The linearised body-rate loop of one axis, and its stability margins (docs/signal_path.md §3).
//
// Why a rate loop whose gain drifts starts to oscillate: the loop
//
//   ω_sp ─►(+)─► C(q) ─► q^{-d} ─► ZOH ─► motor lag ─► M_max/(J s + c) ─┬─► ω
//           ▲ −                                                        │
//           └──── F(q) = low-pass · notch  (gyro path) ◄───────────────┘
//
// with the discrete PID of G_omega at the rate loop's period T,
//
//   C(q) F(q) = (K_p + K_i T q/(1 − q)) · (LP(q) N(q) + K_q A(q)) + K_d N(q) (1 − q)/T g/(1 − (1 − g) q),
//
// (q = z^{-1}; I from e_0..e_{k-1} as AxisLoop integrates; D the first-order-filtered backward
// difference of the notched gyro, g = 1 − exp(−2π f_D T), or with PX4's path that of the notched
// and low-passed gyro, K_d LP(q) N(q) ..., g = T/(T + 1/(2π f_D)); K_q A(q) the attitude loop G_q closed
// around it, A = T (1 + q)/(2 (1 − q)) the attitude from the rate), the command latency q^{-d}, and the
// plant from a normalised moment held over one period to the sampled body rate: a first-order
// rotor lag of time constant τ (the X500's asymmetric up/down lag enters through its describing
// function, equivalent_time_constant()), the moment M_max per unit command, inertia J and angular
// drag c, discretised exactly (zero-order hold). The total proportional gain K_p = α K_p,fixed +
// θ_p (and likewise K_i = α K_i,fixed + θ_i) is what RCAC changes; the closed loop is stable while
// every root of  den_C(q) den_G(q) + q^d num_C(q) num_G(q)  lies outside the unit circle in q
// (inside it in z). rate_kp_limit() finds the K_p where a root reaches it, and the root's angle
// gives the frequency the loop then oscillates at.
//
// G_q matters: at the ~10 Hz where the rate loop runs out of phase its K_q/(jω) ≈ 0.1 adds lag and
// gain to the feedback. The model leaves out the position loops (≤ 1 Hz), the cross-coupling of
// the axes and the mixer's saturation. It is an
// analysis tool, not part of the control path: it allocates (Eigen's eigenvalue solver).
#pragma once

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <complex>
#include <limits>
#include <vector>

#include "rcac/core/biquad.hpp"
#include "rcac/autopilot/attitude_control.hpp"
#include "rcac/autopilot/mixer.hpp"
#include "rcac/sim/plant.hpp"

namespace rcac::vehicle {

/// Everything the linearised rate loop of one axis depends on.
struct RateLoopModel {
  double rate_hz = 400.0;            ///< rate-loop rate 1/T, Hz
  double inertia = 0.02167;          ///< J about the axis, kg m^2
  double angular_drag = 0.0;         ///< c, N m/(rad/s)
  double max_moment = 2.975;         ///< M_max: N m per unit normalised moment (at hover)
  double motor_time_constant = 0.018;  ///< τ, s (0: no lag)
  double ki = 0.2;                   ///< total K_i (α K_i,fixed + θ_i), per rad
  double kd = 0.003;                 ///< K_d, per rad/s^2
  /// G_q's gain K_q (alpha_q MC_PITCH_P), rad/s per rad: the attitude loop closed around the rate
  /// loop; 0 opens it.
  double attitude_p = 6.5;
  double derivative_cutoff_hz = 30;  ///< f_D (PX4 IMU_DGYRO_CUTOFF)
  /// D differentiates the low-passed (and notched) gyro, as PX4 since v1.11; false: the notched
  /// gyro only (AttitudeControlParams::angular_acceleration_input).
  bool derivative_of_filtered = false;
  /// The D filter's gain is PX4's AlphaFilter T/(T + 1/(2 pi f_D)); false: 1 - exp(-2 pi f_D T).
  bool alpha_derivative_filter = false;
  double gyro_cutoff_hz = 30;        ///< low-pass (PX4 IMU_GYRO_CUTOFF); 0: off
  double notch_hz = 0;               ///< notch centre (PX4 IMU_GYRO_NF0_FRQ); 0: off
  double notch_bandwidth_hz = 20;    ///< notch width (PX4 IMU_GYRO_NF0_BW)
  int latency = 2;                   ///< d, periods
};

/// Real polynomial in q = z^{-1}, coefficient i of q^i.
using QPolynomial = std::vector<double>;

namespace margin_detail {

inline QPolynomial mul(const QPolynomial& a, const QPolynomial& b) {
  QPolynomial c(a.size() + b.size() - 1, 0.0);
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j) c[i + j] += a[i] * b[j];
  return c;
}

inline QPolynomial add(const QPolynomial& a, const QPolynomial& b) {
  QPolynomial c(a.size() > b.size() ? a.size() : b.size(), 0.0);
  for (std::size_t i = 0; i < a.size(); ++i) c[i] += a[i];
  for (std::size_t i = 0; i < b.size(); ++i) c[i] += b[i];
  return c;
}

inline std::complex<double> eval(const QPolynomial& p, std::complex<double> q) {
  std::complex<double> v = 0.0;
  for (std::size_t i = p.size(); i-- > 0;) v = v * q + p[i];
  return v;
}

/// exp(M) of a 3x3 matrix by scaling and squaring a Taylor series (the plant's ZOH).
inline Eigen::Matrix3d expm(const Eigen::Matrix3d& m) {
  int s = 0;
  double norm = m.cwiseAbs().rowwise().sum().maxCoeff();
  while (norm > 0.5) {
    norm *= 0.5;
    ++s;
  }
  const Eigen::Matrix3d a = m / std::ldexp(1.0, s);
  Eigen::Matrix3d term = Eigen::Matrix3d::Identity(), sum = Eigen::Matrix3d::Identity();
  for (int k = 1; k <= 18; ++k) {
    term = term * a / double(k);
    sum += term;
  }
  for (int i = 0; i < s; ++i) sum = sum * sum;
  return sum;
}

/// Biquad coefficients as numerator and denominator polynomials in q.
inline void biquad_polys(const BiquadCoefficients<double>& c, QPolynomial& num, QPolynomial& den) {
  num = {c.b0, c.b1, c.b2};
  den = {1.0, c.a1, c.a2};
}

}  // namespace margin_detail

/// The loop's transfer functions as polynomials in q.
struct RateLoopPolynomials {
  QPolynomial controller_num, controller_den;  ///< C(q) F(q), the feedback around the plant
  QPolynomial plant_num, plant_den;            ///< G(q): held normalised moment -> sampled rate
  int latency = 0;
  double kp = 0.0;
};

/// C F and G at total proportional gain kp.
inline RateLoopPolynomials rate_loop_polynomials(const RateLoopModel& m, double kp) {
  using namespace margin_detail;
  const double T = 1.0 / m.rate_hz;
  QPolynomial ln, ld, nn, nd;
  biquad_polys(Biquad<double>::design(Biquad<double>::lowpass(m.rate_hz, m.gyro_cutoff_hz)), ln, ld);
  biquad_polys(
      Biquad<double>::design(Biquad<double>::notch(m.rate_hz, m.notch_hz, m.notch_bandwidth_hz)),
      nn, nd);
  const double w_d = 2.0 * 3.14159265358979323846 * m.derivative_cutoff_hz;
  const double g = m.alpha_derivative_filter ? T / (T + 1.0 / w_d) : 1.0 - std::exp(-w_d * T);
  const QPolynomial dd{1.0, -(1.0 - g)};
  // The PI acts on e = ω_sp − F ω with ω_sp = −K_q θ from G_q (setpoint held), θ the sampled
  // attitude, θ = A ω with A = T (1 + q)/(2 (1 − q)) (trapezoidal integral of the rate):
  //   PI (F + K_q A) = (K_p (1 − q) + K_i T q)/(1 − q) · (2 (1 − q) N LP + K_q T (1 + q) N_d LP_d)
  //                    / (2 (1 − q) N_d LP_d).
  // A factor that cancels (K_i = 0, K_q = 0) is left out, so that no spurious root at z = 1 stays.
  QPolynomial pi_num{kp, m.ki * T - kp}, pi_den{1.0, -1.0};
  if (!(m.ki > 0.0 || m.ki < 0.0)) pi_num = {kp}, pi_den = {1.0};
  QPolynomial x_num = mul(nn, ln), x_den = mul(nd, ld);
  if (m.attitude_p > 0.0 || m.attitude_p < 0.0) {
    x_num = add(mul(mul({2.0, -2.0}, nn), ln), mul(mul({m.attitude_p * T, m.attitude_p * T}, nd), ld));
    x_den = mul(mul({2.0, -2.0}, nd), ld);
  }
  const QPolynomial pif_num = mul(pi_num, x_num), pif_den = mul(pi_den, x_den);
  // D on the notched gyro: K_d g/T (1 − q) N / (N_d (1 − (1 − g) q)); on the filtered gyro
  // the low-pass LP/LP_d multiplies it.
  const QPolynomial d_in_num = m.derivative_of_filtered ? mul(nn, ln) : nn;
  const QPolynomial d_in_den = m.derivative_of_filtered ? mul(nd, ld) : nd;
  const QPolynomial d_num = mul({m.kd * g / T, -m.kd * g / T}, d_in_num), d_den = mul(d_in_den, dd);
  RateLoopPolynomials p;
  p.controller_num = add(mul(pif_num, d_den), mul(d_num, pif_den));
  p.controller_den = mul(pif_den, d_den);
  // Plant, state (rate, moment): rate' = (moment - c rate)/J, moment' = (M_max u - moment)/tau.
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  a(0, 0) = -m.angular_drag / m.inertia;
  a(0, 1) = 1.0 / m.inertia;
  if (m.motor_time_constant > 0.0) {
    a(1, 1) = -1.0 / m.motor_time_constant;
    a(1, 2) = m.max_moment / m.motor_time_constant;
  }
  Eigen::Matrix3d e = expm(a * T);
  double phi11 = e(0, 0), phi12 = e(0, 1), phi22 = e(1, 1), g1 = e(0, 2), g2 = e(1, 2);
  if (!(m.motor_time_constant > 0.0)) {
    // No lag: the moment follows the command at once; a first-order plant.
    Eigen::Matrix3d b = Eigen::Matrix3d::Zero();
    b(0, 0) = a(0, 0);
    b(0, 2) = m.max_moment / m.inertia;
    e = expm(b * T);
    phi11 = e(0, 0);
    phi12 = 0.0;
    phi22 = 0.0;
    g1 = e(0, 2);
    g2 = 0.0;
  }
  // G(z) = ((z - Φ22) Γ1 + Φ12 Γ2)/((z - Φ11)(z - Φ22)) (Φ21 = 0), times z^-2 / z^-2.
  p.plant_num = {0.0, g1, phi12 * g2 - phi22 * g1};
  p.plant_den = mul({1.0, -phi11}, {1.0, -phi22});
  p.latency = m.latency;
  p.kp = kp;
  return p;
}

/// The closed loop's characteristic polynomial in q, with the whole loop gain scaled by k.
inline QPolynomial rate_loop_characteristic(const RateLoopPolynomials& p, double k = 1.0) {
  using namespace margin_detail;
  QPolynomial delay(static_cast<std::size_t>(p.latency) + 1, 0.0);
  delay.back() = k;
  return add(mul(p.controller_den, p.plant_den),
             mul(mul(p.controller_num, p.plant_num), delay));
}

/// The closed loop's dominant pole: its modulus (>= 1: unstable) and its frequency, Hz.
struct DominantPole {
  double modulus = 0.0;
  double frequency_hz = 0.0;
};

/// The dominant root of a characteristic polynomial in q (as z = 1/q), at loop rate rate_hz.
inline DominantPole dominant_root(QPolynomial c, double rate_hz) {
  while (c.size() > 1 && std::abs(c.back()) < 1e-300) c.pop_back();
  const int n = int(c.size()) - 1;
  DominantPole d;
  if (n < 1) return d;
  // In z the polynomial reads c0 z^n + c1 z^(n-1) + ... + cn: the companion matrix of that.
  Eigen::MatrixXd comp = Eigen::MatrixXd::Zero(n, n);
  for (int j = 0; j < n; ++j) comp(0, j) = -c[static_cast<std::size_t>(j + 1)] / c[0];
  for (int i = 1; i < n; ++i) comp(i, i - 1) = 1.0;
  const Eigen::EigenSolver<Eigen::MatrixXd> es(comp, false);
  for (int i = 0; i < n; ++i) {
    const std::complex<double> z = es.eigenvalues()[i];
    if (std::abs(z) > d.modulus) {
      d.modulus = std::abs(z);
      d.frequency_hz = std::abs(std::arg(z)) * rate_hz / (2.0 * 3.14159265358979323846);
    }
  }
  return d;
}

inline DominantPole dominant_pole(const RateLoopModel& m, double kp) {
  return dominant_root(rate_loop_characteristic(rate_loop_polynomials(m, kp)), m.rate_hz);
}

/// The open loop L = C F q^d G at a frequency, Hz (broken at the plant input).
inline std::complex<double> rate_open_loop(const RateLoopModel& m, double kp, double f_hz) {
  using margin_detail::eval;
  const RateLoopPolynomials p = rate_loop_polynomials(m, kp);
  const std::complex<double> q =
      std::polar(1.0, -2.0 * 3.14159265358979323846 * f_hz / m.rate_hz);
  return eval(p.controller_num, q) / eval(p.controller_den, q) * std::pow(q, p.latency) *
         eval(p.plant_num, q) / eval(p.plant_den, q);
}

/// Margins of the loop at kp. The phase margin is read at the gain crossovers (|L| = 1, the
/// smallest over them, wrapped to (-180, 180] deg, so an unstable loop shows a negative one) on a
/// frequency grid from 0.05 Hz to Nyquist refined by bisection. The gain margin is the factor by
/// which the whole loop gain can grow before a closed-loop pole reaches the unit circle (> 1), or
/// by which it must shrink to bring every pole back inside (< 1, negative dB, for an unstable
/// loop), found on the closed loop's roots; phase_crossover_hz is the frequency of that pole.
struct RateMargins {
  double gain_margin = std::numeric_limits<double>::infinity();  ///< factor on the loop gain
  double phase_crossover_hz = 0;
  double phase_margin_deg = std::numeric_limits<double>::infinity();
  double gain_crossover_hz = 0;
};

inline RateMargins rate_margins(const RateLoopModel& m, double kp) {
  RateMargins r;
  const double pi = 3.14159265358979323846;
  const RateLoopPolynomials poly = rate_loop_polynomials(m, kp);
  const auto stable = [&](double k) {
    return dominant_root(rate_loop_characteristic(poly, k), m.rate_hz).modulus < 1.0;
  };
  // Gain margin: bracket the stability boundary along k from 1 by steps of 1 %, then bisect.
  const bool stable_now = stable(1.0);
  double lo = 1.0, hi = 1.0;
  bool bracketed = false;
  for (int i = 0; i < 1200 && !bracketed; ++i) {
    hi = stable_now ? hi * 1.01 : hi / 1.01;
    if (stable(hi) != stable_now) bracketed = true; else lo = hi;
  }
  if (bracketed) {
    for (int k = 0; k < 60; ++k) {
      const double mid = 0.5 * (lo + hi);
      if (stable(mid) == stable_now) lo = mid; else hi = mid;
    }
    r.gain_margin = 0.5 * (lo + hi);
    r.phase_crossover_hz =
        dominant_root(rate_loop_characteristic(poly, stable_now ? hi : lo), m.rate_hz).frequency_hz;
  }
  // Phase margin on the frequency response.
  const double f0 = 0.05, f1 = 0.5 * m.rate_hz * 0.9999;
  const int n = 4000;
  const auto f_at = [&](int i) { return f0 * std::pow(f1 / f0, double(i) / double(n)); };
  const auto L = [&](double f) { return rate_open_loop(m, kp, f); };
  double prev = std::abs(L(f_at(0)));
  for (int i = 1; i <= n; ++i) {
    double fa = f_at(i - 1), fb = f_at(i);
    const double cur = std::abs(L(fb));
    if ((prev < 1.0) != (cur < 1.0)) {
      const bool below = prev < 1.0;
      for (int k = 0; k < 50; ++k) {
        const double mid = 0.5 * (fa + fb);
        if ((std::abs(L(mid)) < 1.0) == below) fa = mid; else fb = mid;
      }
      const double f = 0.5 * (fa + fb);
      double pm = 180.0 + std::arg(L(f)) * 180.0 / pi;
      if (pm > 180.0) pm -= 360.0;
      if (pm < r.phase_margin_deg) {
        r.phase_margin_deg = pm;
        r.gain_crossover_hz = f;
      }
    }
    prev = cur;
  }
  return r;
}

/// The range of total K_p around a stable `kp_start` for which the loop is stable, and the
/// frequency of the pole that leaves the unit circle at its upper end (the oscillation a drifting
/// gain runs into). The lower end exists because G_q is closed around the loop: too soft a rate
/// loop lets the attitude loop oscillate slowly.
struct RateKpLimit {
  bool found = false;        ///< an upper limit below kp_max
  double kp = 0.0;           ///< upper limit
  double frequency_hz = 0.0; ///< frequency of the pole crossing there
  double kp_min = 0.0;       ///< lower limit (0 if stable down to ~0)
  double frequency_min_hz = 0.0;
};

inline RateKpLimit rate_kp_limit(const RateLoopModel& m, double kp_start = 0.15,
                                 double kp_max = 20.0) {
  RateKpLimit r;
  const auto stable = [&](double k) { return dominant_pole(m, k).modulus < 1.0; };
  if (!stable(kp_start)) return r;
  // Geometric steps of 2 % to bracket each end, then bisection.
  const auto bracket = [&](double factor, double bound, double& lo, double& hi) {
    lo = hi = kp_start;
    for (;;) {
      hi *= factor;
      if (factor > 1.0 ? !(hi < bound) : !(hi > bound)) return false;
      if (!stable(hi)) break;
      lo = hi;
    }
    for (int k = 0; k < 60; ++k) {
      const double mid = 0.5 * (lo + hi);
      if (stable(mid)) lo = mid; else hi = mid;
    }
    return true;
  };
  double lo = 0, hi = 0;
  if (bracket(1.02, kp_max, lo, hi)) {
    r.found = true;
    r.kp = 0.5 * (lo + hi);
    r.frequency_hz = dominant_pole(m, hi).frequency_hz;
  }
  if (bracket(1.0 / 1.02, 1e-4, lo, hi)) {
    r.kp_min = 0.5 * (lo + hi);
    r.frequency_min_hz = dominant_pole(m, hi).frequency_hz;
  }
  return r;
}

/// The first-order time constant whose response to a sinusoid of frequency f_hz has the same phase
/// as the asymmetric lag (tau_up while the state rises, tau_down while it falls): the lag's
/// describing function, computed by integrating it exactly (piecewise exponential) over periods.
inline double equivalent_time_constant(double tau_up, double tau_down, double f_hz) {
  if (!(tau_up > 0.0) && !(tau_down > 0.0)) return 0.0;
  const double pi = 3.14159265358979323846;
  const double w = 2.0 * pi * f_hz;
  const int per_period = 2000, periods = 12;
  const double h = 1.0 / (f_hz * per_period);
  double x = 0.0;
  std::complex<double> c = 0.0, ref = 0.0;
  for (int k = 0; k < per_period * periods; ++k) {
    // The input held at its mid-step value over the step (second-order accurate), the lag solved
    // exactly over it; x is then the state at the step's end.
    const double u = std::sin(w * (k + 0.5) * h);
    const double tau = u > x ? tau_up : tau_down;
    x = tau > 0.0 ? u + (x - u) * std::exp(-h / tau) : u;
    if (k >= per_period * (periods - 4)) {  // the last four periods: settled
      const double t = (k + 1) * h;
      const std::complex<double> e = std::polar(1.0, -w * t);
      c += x * e;
      ref += std::sin(w * t) * e;
    }
  }
  const double phase = std::arg(c / ref);
  return std::tan(-phase) / w;
}

/// The model of one axis (0 roll, 1 pitch, 2 yaw) of the reference vehicle: the plant's inertia,
/// drag and rotor lag, the mixer's moment per unit command, G_omega's gains scaled by alpha
/// (θ_i added to K_i), the gyro path of `ap`, and `latency` periods.
inline RateLoopModel rate_loop_model(const PlantParams& plant, const AttitudeControlParams<double>& ap,
                                     int axis, double rate_hz, int latency, double alpha = 1.0,
                                     double theta_i = 0.0, double f_ref_hz = 10.0) {
  RateLoopModel m;
  const auto i = axis;
  m.rate_hz = rate_hz;
  m.inertia = plant.inertia[i];
  m.angular_drag = plant.angular_drag;
  Plant p;
  if (!p.configure(plant)) {
    const RotorGeometry<double> g = p.geometry();
    Mixer<double> mixer;
    // The mixer's moment per unit command assumes thrust linear in the command; linearised at
    // hover, a plant whose thrust is not (linear_speed map) gives hover_thrust_gain() times it.
    if (!mixer.configure(g)) m.max_moment = mixer.max_moment()[i] * hover_thrust_gain(plant);
  }
  m.motor_time_constant =
      equivalent_time_constant(plant.motor_time_constant_up, plant.motor_time_constant_down, f_ref_hz);
  m.ki = alpha * ap.rate_k[i] * ap.rate_i[i] + theta_i;
  m.kd = alpha * ap.rate_k[i] * ap.rate_d[i];
  // G_q's yaw gain is applied to the yaw-weighted error; for roll and pitch it is MC_*_P.
  m.attitude_p = alpha * ap.attitude_p[i];
  m.derivative_cutoff_hz = ap.angular_acceleration_cutoff_hz;
  m.derivative_of_filtered = ap.angular_acceleration_input == AngularAccelerationInput::filtered_gyro;
  m.alpha_derivative_filter = ap.angular_acceleration_filter == AngularAccelerationFilter::alpha;
  m.gyro_cutoff_hz = ap.gyro_cutoff_hz;
  m.notch_hz = ap.gyro_notch_hz;
  m.notch_bandwidth_hz = ap.gyro_notch_bandwidth_hz;
  m.latency = latency;
  return m;
}

/// The stability limit of one axis with the rotor lag's describing function taken at the frequency
/// the loop oscillates at: rate_loop_model() at a 10 Hz first guess, then at the limit's frequency
/// (two rounds settle it to < 0.1 %). The search starts from kp_start, a stable gain. `model`, when
/// given, receives the last model (the one the limit belongs to).
inline RateKpLimit settled_rate_kp_limit(const PlantParams& plant, const AttitudeControlParams<double>& ap,
                                         int axis, double rate_hz, int latency, double alpha, double theta_i,
                                         double kp_start, RateLoopModel* model = nullptr) {
  RateLoopModel m = rate_loop_model(plant, ap, axis, rate_hz, latency, alpha, theta_i, 10.0);
  RateKpLimit limit = rate_kp_limit(m, kp_start);
  for (int round = 0; round < 2 && limit.found && limit.frequency_hz > 0.5; ++round) {
    m = rate_loop_model(plant, ap, axis, rate_hz, latency, alpha, theta_i, limit.frequency_hz);
    limit = rate_kp_limit(m, kp_start);
  }
  if (model != nullptr) *model = m;
  return limit;
}

}  // namespace rcac::vehicle
