// quadcopter program: does a signal hold a sustained narrow spectral peak? The oscillation measure
// of the pitch-rate error (omega_sp,pitch - omega_pitch, true rate) in the single flight's and the
// experiment's summary.json, shared by both (like metrics.hpp).
//
// The signal is cut into sliding Hann windows (window_s long, hop = window_s (1 - overlap)), mean
// removed, zero-padded to a power of two. In each window:
//   * peak     = the bin of largest power with min_hz <= f <= max_hz (max_hz <= 0: 95 % of the
//                Nyquist frequency);
//   * floor    = the median power of the bins within floor_hz of the peak, excluding the peak's own
//                main lobe (|f - f_peak| < 2 / window_s: a Hann window spreads a sinusoid over
//                +-2 native bins) and DC;
//   * ratio    = peak power / floor. A window "has a peak" when ratio >= threshold.
// An oscillation is detected when consecutive windows have a peak whose frequencies stay within
// freq_tolerance_hz of the first window of the run, over at least sustain_s (from the start of
// the first window to the end of the last). Reported: the run's median frequency (each window's
// peak refined by a parabola through the log power of its neighbours), its onset (the centre of
// the run's first window), and the run's median ratio.
//
// Why these defaults. White noise: each power bin is exponentially distributed and the floor is
// the median of ~100 (zero-padded) bins, so a window's largest ratio has a median of ~9 and a 95th
// percentile of ~18 (measured, 300 windows); 30 (15 dB) is above those, and 9 windows in a row
// whose peaks agree within 1 Hz do not happen by chance. A smooth coloured spectrum (the closed
// loop's response to the noise) moves the floor with it, since the floor is local (+-10 Hz). The
// threshold sets how narrow a peak must be: noise through a second-order resonance at 9 Hz
// (tests/test_oscillation_measure.cpp) gives a median window ratio of 12 at damping 0.3, 19 at
// 0.2, 38 at 0.12, 48 at 0.1, so the measure flags a mode with damping below ~0.1-0.12 (a loop
// close to its stability limit, or a limit cycle, whose ratio is in the hundreds) and not a
// healthy loop's resonance (PX4 rate loops are tuned near 0.5-0.7). A sinusoid of amplitude a in
// white noise of sigma gives ~190 (a/sigma)^2 per window. 2 Hz keeps out the mission's manoeuvres
// (legs of ~4 s, attitude loop ~1-2 Hz); 10 s of sustain rejects transients and bursts (a gust, a
// waypoint turn); the frequency tolerance rejects sweeps faster than ~0.1 Hz/s. A slowly growing
// oscillation is reported from the first window in which it clears the threshold, so onset_s is
// when it became distinct from the noise, not when it began.
//
// No Eigen, no rcac headers: main.cpp and summary.cpp may include it.
#pragma once

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstddef>
#include <vector>

#include "metrics.hpp"

namespace quadcopter {

struct OscillationParams {
  double window_s = 2.0;           ///< Hann window length, s
  double overlap = 0.5;            ///< fraction of a window shared with the next, [0, 1)
  double min_hz = 2.0;             ///< lowest frequency searched for a peak
  double max_hz = 0.0;             ///< highest; <= 0: 0.95 of the Nyquist frequency
  double floor_hz = 10.0;          ///< half-width of the neighbourhood whose median is the floor
  double threshold = 30.0;         ///< peak power / floor for a window to have a peak
  double sustain_s = 10.0;         ///< time the consecutive windows must cover
  double freq_tolerance_hz = 1.0;  ///< each window's peak within this of the run's first
};

struct Oscillation {
  bool detected = false;
  double frequency_hz = 0.0;   ///< median peak frequency of the sustained run (0: none)
  double onset_s = 0.0;        ///< centre of the run's first window, s from the signal's start
  double peak_to_floor = 0.0;  ///< median ratio over the run; not detected: the largest of any window
};

/// One window's peak (frequency, power ratio to the local floor); ratio 0 when the band is empty.
struct WindowPeak {
  double t_centre = 0.0, frequency_hz = 0.0, ratio = 0.0;
};

namespace detail_osc {
inline double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const std::size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(m), v.end());
  const double hi = v[m];
  if (v.size() % 2 == 1) return hi;
  return 0.5 * (hi + *std::max_element(v.begin(), v.begin() + std::ptrdiff_t(m)));
}
}  // namespace detail_osc

/// The per-window peaks of x (sampled at fs Hz), in time order.
inline std::vector<WindowPeak> window_peaks(const std::vector<double>& x, double fs,
                                            const OscillationParams& p = {}) {
  std::vector<WindowPeak> out;
  const std::size_t n = std::size_t(std::llround(p.window_s * fs));
  if (n < 8 || x.size() < n || !(fs > 0)) return out;
  const std::size_t hop = std::max<std::size_t>(1, std::size_t(std::llround(double(n) * (1.0 - p.overlap))));
  const std::size_t nfft = next_pow2(n);
  const double df = fs / double(nfft);
  const double fmax = p.max_hz > 0 ? std::min(p.max_hz, fs / 2) : 0.95 * fs / 2;
  const double lobe = 2.0 / p.window_s;
  std::vector<double> w(n);
  for (std::size_t i = 0; i < n; ++i) w[i] = 0.5 - 0.5 * std::cos(2.0 * M_PI * double(i) / double(n));
  std::vector<std::complex<double>> a(nfft);
  std::vector<double> power(nfft / 2 + 1), neigh;
  for (std::size_t s = 0; s + n <= x.size(); s += hop) {
    double mean = 0;
    for (std::size_t i = 0; i < n; ++i) mean += x[s + i];
    mean /= double(n);
    std::fill(a.begin(), a.end(), std::complex<double>(0.0, 0.0));
    for (std::size_t i = 0; i < n; ++i) a[i] = (x[s + i] - mean) * w[i];
    fft(a);
    for (std::size_t k = 0; k < power.size(); ++k) power[k] = std::norm(a[k]);
    WindowPeak wp;
    wp.t_centre = (double(s) + 0.5 * double(n)) / fs;
    std::size_t kp = 0;
    for (std::size_t k = 1; k < power.size(); ++k) {
      const double f = double(k) * df;
      if (f < p.min_hz || f > fmax) continue;
      if (kp == 0 || power[k] > power[kp]) kp = k;
    }
    if (kp == 0) {
      out.push_back(wp);
      continue;
    }
    const double fp = double(kp) * df;
    neigh.clear();
    for (std::size_t k = 1; k < power.size(); ++k) {
      const double d = std::abs(double(k) * df - fp);
      if (d >= lobe && d <= p.floor_hz) neigh.push_back(power[k]);
    }
    const double floor = detail_osc::median(neigh);
    wp.ratio = floor > 0 ? power[kp] / floor : (power[kp] > 0 ? HUGE_VAL : 0.0);
    // Parabolic interpolation of the log power over the three bins around the peak.
    double fr = fp;
    if (kp + 1 < power.size() && power[kp - 1] > 0 && power[kp + 1] > 0 && power[kp] > 0) {
      const double l = std::log(power[kp - 1]), c = std::log(power[kp]), r = std::log(power[kp + 1]);
      const double den = l - 2 * c + r;
      if (den < 0) fr += 0.5 * (l - r) / den * df;
    }
    wp.frequency_hz = fr;
    out.push_back(wp);
  }
  return out;
}

/// The oscillation measure of x (sampled at fs Hz); see the header comment.
inline Oscillation detect_oscillation(const std::vector<double>& x, double fs,
                                      const OscillationParams& p = {}) {
  Oscillation o;
  const std::vector<WindowPeak> peaks = window_peaks(x, fs, p);
  const double hop_s = p.window_s * (1.0 - p.overlap);
  const auto covered = [&](std::size_t windows) { return double(windows - 1) * hop_s + p.window_s; };
  double best = 0;
  std::size_t start = 0, len = 0;
  for (std::size_t i = 0; i < peaks.size(); ++i) {
    best = std::max(best, peaks[i].ratio);
    const bool has = peaks[i].ratio >= p.threshold;
    if (has && len > 0 && std::abs(peaks[i].frequency_hz - peaks[start].frequency_hz) <= p.freq_tolerance_hz) {
      ++len;
    } else if (has) {
      // A new run (or a frequency jump: the run restarts at this window).
      if (len > 0 && covered(len) + 1e-9 >= p.sustain_s) break;
      start = i;
      len = 1;
    } else {
      if (len > 0 && covered(len) + 1e-9 >= p.sustain_s) break;
      len = 0;
    }
  }
  if (len > 0 && covered(len) + 1e-9 >= p.sustain_s) {
    std::vector<double> f, r;
    for (std::size_t i = start; i < start + len; ++i) {
      f.push_back(peaks[i].frequency_hz);
      r.push_back(peaks[i].ratio);
    }
    o.detected = true;
    o.frequency_hz = detail_osc::median(f);
    o.onset_s = peaks[start].t_centre;
    o.peak_to_floor = detail_osc::median(r);
  } else {
    o.peak_to_floor = best;
  }
  return o;
}

}  // namespace quadcopter
