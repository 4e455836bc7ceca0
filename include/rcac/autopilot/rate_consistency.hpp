// A gyro that lies plausibly: stuck, frozen or lagging (docs/robustness.md "Sensor faults a gate
// cannot see"). The rate loop's plausibility gate tests each sample alone (a magnitude, a slew);
// a frozen reading passes it, and so does a lagging one. Two tests that look at more than one
// sample, per axis:
//
//   * stale: the reading repeats bit for bit for `stale_samples` consecutive samples. A working
//     gyro's noise never does (PX4's sensor voting flags "stale data" the same way, after 100
//     equal samples); a driver or bus that stopped delivering does. Off (0) for a gyro whose
//     quantisation step is large against its noise, which then repeats in calm hover.
//   * residual: the gyro against the attitude estimate. q_hat is the attitude propagated with the
//     gyro and pulled toward the estimate q with time constant tau (a complementary filter):
//         q_hat <- q_hat (x) (1, g dt / 2),   delta = 2 vec(q_hat^-1 (x) q),
//         q_hat <- q_hat (x) (1, delta dt / (2 tau)),   r <- r + (dt / tau_r) (delta / tau - r).
//     In steady state a gyro error b (the reading minus the true rate) leaves delta = b tau, so r
//     is the gyro's error low-passed; a stuck axis shows the true rate it no longer reads, a lag
//     of d seconds shows d times the angular acceleration. The axis is suspect while |r| exceeds
//     `threshold`. The noise of r is about the attitude noise over tau times sqrt(dt / (2 tau_r))
//     (0.006 rad/s for 0.002 rad, tau = tau_r = 0.05 s at 400 Hz); a constant gyro bias shows as
//     itself, so the threshold must stay above the biases the vehicle flies with.
//
// A reading that moved by more than max_slew dt from the last one used (a spike, a burst sample:
// the rate loop's gate rejects those) is not integrated: q_hat is propagated with the last reading
// used instead, so one wild sample does not turn q_hat away and raise the alarm for a fault the
// gate already handles. It does not count toward the stale test either. After more than
// `max_skipped` consecutive skipped readings the filter restarts from the current reading and
// estimate (the vehicle moved while the readings were wild, and the last reading used no longer
// describes it): the check is blind for that long, which is the gate's and the cascade hold's
// time.
//
// The residual needs an attitude estimate that is not the same axis's gyro integrated: the
// simulation's is truth plus noise; a flight stack's estimator corrects its gyro integration with
// the accelerometer and magnetometer (or a second IMU), which makes the residual smaller and slower
// for the same fault. A non-finite gyro or attitude sample is not this monitor's business (the
// loops distrust it themselves): it is skipped, and the filter restarts from the next finite one.
// An estimate that repeats bit for bit is no news: an estimator that runs slower than the gyro
// hands the same attitude to several ticks, and a stuck one hands it on. For such a tick q_hat is
// only propagated with the gyro (no pull, no residual update; the observer below likewise), so a
// frozen estimate never makes the gyro suspect; when the estimate has repeated for more than
// stale_samples ticks (max_skipped when the stale test is off) the filter restarts once it moves
// again (the gyro integration alone, over that long, is no reference).
// Per tick: three quaternion products, one normalisation (a square root and a division), about a
// dozen compares; no heap.
#pragma once

#include <cstdint>
#include <cstring>

#include "rcac/core/error.hpp"
#include "rcac/core/numeric.hpp"
#include "rcac/autopilot/types.hpp"

namespace rcac::vehicle {

template <class Scalar>
struct RateConsistencyParams {
  bool enabled = false;
  Scalar threshold = Scalar(0.5);   ///< |r| above it: suspect, rad/s, > 0
  Scalar tau = Scalar(0.05);        ///< pull of q_hat toward the estimate, s, > 0
  Scalar tau_residual = Scalar(0.05);  ///< low-pass of the residual, s, > 0
  int stale_samples = 20;           ///< equal consecutive readings that make an axis stale; 0: off
  /// A reading that moved by more than max_slew dt from the last one used is skipped, rad/s^2,
  /// > 0 (400: the rate loop's gate, rate_gate()).
  Scalar max_slew = Scalar(400);
  int max_skipped = 12;             ///< consecutive skipped readings before a restart, >= 0
  /// Fly a suspect or non-finite axis on a rate observed from the attitude estimate (substitute())
  /// instead of its reading.
  bool substitute = false;
  Scalar observer_hz = Scalar(8);   ///< natural frequency of that observer, Hz, > 0
};

template <class Scalar>
class RateConsistency {
 public:
  /// Validates p for ticks of period dt (s). Resets.
  ConfigError configure(const RateConsistencyParams<Scalar>& p, Scalar dt) noexcept {
    if (auto e = check_positive(dt, "dt")) return e;
    if (auto e = check_positive(p.threshold, "consistency.threshold")) return e;
    if (auto e = check_positive(p.tau, "consistency.tau")) return e;
    if (auto e = check_positive(p.tau_residual, "consistency.tau_residual")) return e;
    if (!(p.tau >= dt))
      return config_error(ErrorCode::out_of_range, "consistency.tau", "must be >= the period");
    if (!(p.tau_residual >= dt))
      return config_error(ErrorCode::out_of_range, "consistency.tau_residual",
                          "must be >= the period");
    if (p.stale_samples < 0)
      return config_error(ErrorCode::negative, "consistency.stale_samples", "must be >= 0");
    if (auto e = check_positive(p.max_slew, "consistency.max_slew")) return e;
    if (p.max_skipped < 0)
      return config_error(ErrorCode::negative, "consistency.max_skipped", "must be >= 0");
    if (auto e = check_positive(p.observer_hz, "consistency.observer_hz")) return e;
    const Scalar wn = Scalar(6.283185307179586) * p.observer_hz;
    if (!(wn * dt < Scalar(0.5)))
      return config_error(ErrorCode::out_of_range, "consistency.observer_hz",
                          "must be below 0.08 times the tick rate");
    p_ = p;
    half_dt_ = Scalar(0.5) * dt;
    pull_ = Scalar(0.5) * dt / p.tau;
    inv_tau_ = Scalar(1) / p.tau;
    smooth_ = dt / p.tau_residual;
    max_step_ = p.max_slew * dt;
    k_angle_ = Scalar(0.8) * wn * dt;  // zeta w_n dt: the pull's vector part is half the angle
    k_rate_ = wn * wn * dt;
    reset();
    return config_ok();
  }

  void reset() noexcept {
    started_ = false;
    skipped_ = 0;
    observing_ = 0;
    q_obs_ = Quat<Scalar>::Identity();
    rate_obs_.setZero();
    q_hat_ = Quat<Scalar>::Identity();
    last_q_ = Quat<Scalar>::Identity();
    repeats_ = 0;
    residual_.setZero();
    last_.setZero();
    for (auto& n : equal_) n = 0;
    suspect_ = 0;
  }

  /// One tick with the raw gyro (body FRD, rad/s) and the attitude estimate. Returns true when an
  /// axis is suspect.
  bool update(const Vec3<Scalar>& gyro, const Quat<Scalar>& q) noexcept {
    if (!p_.enabled) return false;
    if (!all_finite(q.coeffs())) {
      started_ = false;
      observing_ = 0;
      return suspect_ != 0;
    }
    if (!all_finite(gyro)) {
      // An axis without a reading is suspect; the others are not judged meanwhile (the loops
      // distrust the sample themselves), and the filter restarts when the reading returns.
      std::uint8_t s = 0;
      for (int i = 0; i < 3; ++i)
        if (!all_finite(gyro[i])) s = static_cast<std::uint8_t>(s | (1u << i));
      suspect_ = s;
      if (p_.substitute) observe(gyro, q, true);
      started_ = false;
      return true;
    }
    // Bit-equal estimate coefficients: no new estimate this tick.
    const bool repeated = started_ && std::memcmp(q.coeffs().data(), last_q_.coeffs().data(),
                                                  4 * sizeof(Scalar)) == 0;
    const int max_repeats = p_.stale_samples > 0 ? p_.stale_samples : p_.max_skipped;
    if (repeated) {
      repeats_ = repeats_ < 0x7fff ? repeats_ + 1 : repeats_;
    } else {
      if (repeats_ > max_repeats) started_ = false;  // restart below from this estimate
      repeats_ = 0;
      last_q_ = q;
    }
    const bool jump = started_ && !((gyro - last_).cwiseAbs().maxCoeff() <= max_step_);
    skipped_ = jump ? skipped_ + 1 : 0;
    if (!started_ || skipped_ > p_.max_skipped) {
      started_ = true;
      skipped_ = 0;
      q_hat_ = q;
      last_q_ = q;
      repeats_ = 0;
      residual_.setZero();
      last_ = gyro;
      for (auto& n : equal_) n = 0;
      suspect_ = 0;
      return false;
    }
    const Vec3<Scalar>& g = jump ? last_ : gyro;
    const Quat<Scalar> step(Scalar(1), half_dt_ * g.x(), half_dt_ * g.y(), half_dt_ * g.z());
    Quat<Scalar> predicted = q_hat_ * step;
    if (repeated) {
      // Propagate only; the suspect bits, the stale counts and the observer's rate keep their
      // values (the observer propagates too).
      q_hat_ = unit(predicted);
      if (!jump) last_ = gyro;
      if (p_.substitute) observe(gyro, q, false);
      return suspect_ != 0;
    }
    Quat<Scalar> e = predicted.conjugate() * q;
    if (e.w() < Scalar(0)) e.coeffs() = -e.coeffs();
    const Vec3<Scalar> delta = Scalar(2) * e.vec();
    const Quat<Scalar> pull(Scalar(1), pull_ * delta.x(), pull_ * delta.y(), pull_ * delta.z());
    q_hat_ = unit(Quat<Scalar>(predicted * pull));
    residual_ += smooth_ * (inv_tau_ * delta - residual_);
    std::uint8_t s = 0;
    for (int i = 0; i < 3; ++i) {
      // Bit-equal readings: a float compare would also call -0 and +0 equal.
      const bool same = !jump && std::memcmp(&gyro[i], &last_[i], sizeof(Scalar)) == 0;
      if (!jump) equal_[i] = same ? (equal_[i] < 0x7fff ? equal_[i] + 1 : equal_[i]) : 0;
      const bool stale = p_.stale_samples > 0 && equal_[i] + 1 >= p_.stale_samples;
      const bool off = !(std::abs(residual_[i]) <= p_.threshold);
      if (stale || off) s = static_cast<std::uint8_t>(s | (1u << i));
    }
    if (!jump) last_ = gyro;
    suspect_ = s;
    if (p_.substitute) observe(gyro, q, true);
    return s != 0;
  }

  /// The rates the rate loop should use: `gyro`, with every suspect (or non-finite) axis replaced
  /// by the observer's rate while substitution is on and the observer runs. Call after update().
  Vec3<Scalar> substitute(const Vec3<Scalar>& gyro) const noexcept {
    if (observing_ == 0) return gyro;
    Vec3<Scalar> w = gyro;
    for (int i = 0; i < 3; ++i)
      if ((observing_ >> i) & 1u) w[i] = rate_obs_[i];
    return w;
  }
  /// Bit i set: axis i is flown on the observed rate.
  std::uint8_t substituted() const noexcept { return observing_; }

  /// Bit i set: axis i (roll, pitch, yaw) is suspect at the last update.
  std::uint8_t suspect() const noexcept { return suspect_; }
  /// The low-passed residual r (rad/s, body FRD).
  const Vec3<Scalar>& residual() const noexcept { return residual_; }
  const RateConsistencyParams<Scalar>& params() const noexcept { return p_; }

 private:
  // The substitute: while an axis is suspect, a second-order observer tracks the attitude estimate
  // with the good axes' readings and its own rate for the suspect ones,
  //   q_obs <- q_obs (x) (1, w dt / 2),  delta = 2 vec(q_obs^-1 (x) q),
  //   q_obs <- q_obs (x) (1, k_angle delta / 2),  w_i <- w_i + k_rate delta_i (suspect axes),
  // a phase-locked loop per axis with natural frequency observer_hz and damping 0.8. It starts
  // from the estimate and from the last reading used when an axis turns suspect, and stops when no
  // axis is.
  // With `fresh` false (a repeated estimate) it only propagates.
  void observe(const Vec3<Scalar>& gyro, const Quat<Scalar>& q, bool fresh) noexcept {
    const std::uint8_t want = suspect_;
    if (want == 0) {
      observing_ = 0;
      return;
    }
    if (observing_ == 0) q_obs_ = q;
    for (int i = 0; i < 3; ++i) {
      const bool was = (observing_ >> i) & 1u;
      if (((want >> i) & 1u) && !was) rate_obs_[i] = all_finite(last_[i]) ? last_[i] : Scalar(0);
    }
    observing_ = want;
    Vec3<Scalar> w;
    for (int i = 0; i < 3; ++i) w[i] = ((want >> i) & 1u) ? rate_obs_[i] : gyro[i];
    const Quat<Scalar> step(Scalar(1), half_dt_ * w.x(), half_dt_ * w.y(), half_dt_ * w.z());
    const Quat<Scalar> predicted = q_obs_ * step;
    if (!fresh) {
      q_obs_ = unit(predicted);
      return;
    }
    Quat<Scalar> e = predicted.conjugate() * q;
    if (e.w() < Scalar(0)) e.coeffs() = -e.coeffs();
    const Vec3<Scalar> delta = Scalar(2) * e.vec();
    const Quat<Scalar> pull(Scalar(1), k_angle_ * delta.x(), k_angle_ * delta.y(),
                            k_angle_ * delta.z());
    q_obs_ = unit(Quat<Scalar>(predicted * pull));
    for (int i = 0; i < 3; ++i)
      if ((want >> i) & 1u) rate_obs_[i] += k_rate_ * delta[i];
  }

  RateConsistencyParams<Scalar> p_{};
  Scalar half_dt_ = Scalar(0.00125);
  Scalar pull_ = Scalar(0.025);
  Scalar inv_tau_ = Scalar(20);
  Scalar smooth_ = Scalar(0.05);
  Scalar max_step_ = Scalar(1);
  Scalar k_angle_ = Scalar(0.1);
  Scalar k_rate_ = Scalar(6.3);
  std::uint8_t observing_ = 0;
  Quat<Scalar> q_obs_ = Quat<Scalar>::Identity();
  Vec3<Scalar> rate_obs_ = Vec3<Scalar>::Zero();
  bool started_ = false;
  int skipped_ = 0;
  Quat<Scalar> q_hat_ = Quat<Scalar>::Identity();
  Quat<Scalar> last_q_ = Quat<Scalar>::Identity();  // the last estimate that was news
  int repeats_ = 0;  // consecutive ticks the estimate repeated
  Vec3<Scalar> residual_ = Vec3<Scalar>::Zero();
  Vec3<Scalar> last_ = Vec3<Scalar>::Zero();
  int equal_[3] = {0, 0, 0};
  std::uint8_t suspect_ = 0;
};

}  // namespace rcac::vehicle
