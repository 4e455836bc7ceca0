// quadcopter program: the per-run metrics shared by the single flight (`quadcopter --summary`,
// flight_impl.hpp) and the experiment (experiment.cpp), and the names of the adapted-gain (theta)
// columns of both logs. One implementation, so the two paths cannot disagree.
//
//   hf_moment_ratio   = share of the spectral energy of the applied pitching moment (N m, mean
//                       removed, one sample per autopilot step) above a cutoff (kHfCutoffHz by
//                       default). 10 Hz is a decade above what the mission asks of the attitude
//                       (legs of ~4 s, attitude loop ~1-2 Hz) and a decade below the 200 Hz Nyquist
//                       frequency of the 400 Hz rate loop, so it separates the flying from
//                       rate-loop chatter; the gyro noise fed through the fixed rate gains sets a
//                       floor that the fixed-gain flight shows.
//   pitch_gain_drift  = largest max_i |theta_i| of G_omega's pitch axis (theta_p, theta_i) reached
//                       after any step of the flight;
//   pitch_gain_growth = max_i |theta_i| after the last step minus after step steps/2 (the growth
//                       over the second half of the flight).
//
// No Eigen, no rcac headers: main.cpp and summary.cpp may include it.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <cstddef>
#include <vector>

namespace quadcopter {

/// Default cutoff of hf_moment_ratio, Hz (see above).
inline constexpr double kHfCutoffHz = 10.0;

/// Longest flight the program flies (fly and experiment), s: three hours of simulated time (the
/// order-6 Hilbert mission fits) keep the per-step buffers (the pitching-moment spectrum, the
/// experiment's decimated log) below a few hundred MB. Longer values are a usage error.
inline constexpr double kMaxDurationS = 10800.0;
/// How long a landing mission flown for its own length waits past its end for the touchdown, s.
inline constexpr double kTouchdownWaitS = 2.0;

/// The adapted gains theta as log columns, in rcac::vehicle::adapted_gains() order: G_r x y z (1
/// each), G_v x y z (P, I each), G_q roll pitch yaw (1 each), G_omega roll pitch yaw (P, I each).
inline constexpr std::array<const char*, 18> kThetaColumns = {
    "th_pos_x",         "th_pos_y",          "th_pos_z",         "th_vel_x_p",
    "th_vel_x_i",       "th_vel_y_p",        "th_vel_y_i",       "th_vel_z_p",
    "th_vel_z_i",       "th_att_roll",       "th_att_pitch",     "th_att_yaw",
    "th_rate_roll_p",   "th_rate_roll_i",    "th_rate_pitch_p",  "th_rate_pitch_i",
    "th_rate_yaw_p",    "th_rate_yaw_i"};
/// Index of G_omega's pitch theta_p in kThetaColumns (theta_i follows).
inline constexpr std::size_t kThetaRatePitch = 14;

inline std::size_t next_pow2(std::size_t n) {
  std::size_t m = 1;
  while (m < n) m <<= 1;
  return m;
}

/// In-place iterative radix-2 FFT (size a power of two).
inline void fft(std::vector<std::complex<double>>& a) {
  const std::size_t n = a.size();
  for (std::size_t i = 1, j = 0; i < n; ++i) {
    std::size_t bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(a[i], a[j]);
  }
  for (std::size_t len = 2; len <= n; len <<= 1) {
    const double ang = -2.0 * M_PI / double(len);
    const std::complex<double> wl(std::cos(ang), std::sin(ang));
    for (std::size_t i = 0; i < n; i += len) {
      std::complex<double> w(1.0, 0.0);
      for (std::size_t k = 0; k < len / 2; ++k) {
        const std::complex<double> u = a[i + k], v = a[i + k + len / 2] * w;
        a[i + k] = u + v;
        a[i + k + len / 2] = u - v;
        w *= wl;
      }
    }
  }
}

/// Share of the energy of x (sampled at fs, mean removed, zero-padded to a power of two) above
/// cutoff; also the one-sided magnitude spectrum in bins of `bin_hz`.
inline double hf_ratio(const std::vector<double>& x, double fs, double cutoff,
                       std::vector<double>* f_out = nullptr, std::vector<double>* mag_out = nullptr,
                       double bin_hz = 0.25) {
  if (x.empty()) return 0.0;
  double mean = 0;
  for (double v : x) mean += v;
  mean /= double(x.size());
  std::vector<std::complex<double>> a(next_pow2(x.size()));
  for (std::size_t i = 0; i < x.size(); ++i) a[i] = x[i] - mean;
  fft(a);
  const std::size_t n = a.size();
  double total = 0, high = 0;
  const std::size_t nbins = std::size_t(fs / 2 / bin_hz) + 1;
  std::vector<double> binned(nbins, 0.0);
  std::vector<int> counts(nbins, 0);
  for (std::size_t k = 0; k <= n / 2; ++k) {
    const double f = double(k) * fs / double(n);
    const double e = std::norm(a[k]) * ((k == 0 || k == n / 2) ? 1.0 : 2.0);
    total += e;
    if (f > cutoff) high += e;
    const std::size_t b = std::min(nbins - 1, std::size_t(f / bin_hz));
    binned[b] += std::abs(a[k]) / double(x.size());
    ++counts[b];
  }
  if (f_out && mag_out) {
    f_out->clear();
    mag_out->clear();
    for (std::size_t b = 0; b < nbins; ++b) {
      if (counts[b] == 0) continue;
      f_out->push_back((double(b) + 0.5) * bin_hz);
      mag_out->push_back(2.0 * binned[b] / counts[b]);  // mean one-sided amplitude in the bin
    }
  }
  return total > 0 ? high / total : 0.0;
}

/// pitch_gain_drift and pitch_gain_growth of a flight of `steps` steps: add() G_omega's pitch
/// theta after every step k = 0 .. steps-1.
class PitchGainDrift {
 public:
  explicit PitchGainDrift(long steps) : half_(steps / 2) {}
  /// Returns max(|theta_p|, |theta_i|).
  double add(long k, double theta_p, double theta_i) {
    const double m = std::max(std::abs(theta_p), std::abs(theta_i));
    drift_ = std::max(drift_, m);
    if (k == half_) at_half_ = m;
    last_ = m;
    return m;
  }
  double drift() const { return drift_; }
  double growth() const { return last_ - at_half_; }

 private:
  long half_;
  double drift_ = 0, at_half_ = 0, last_ = 0;
};

}  // namespace quadcopter
