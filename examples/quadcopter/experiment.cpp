// `quadcopter experiment`: the nine configurations of docs/quadcopter.md "Experiment" on identical
// missions, noise and seeds, for each alpha and seed, one run per thread (docs/results.md).
// Also holds fly(), the one translation unit that instantiates the adaptive simulation.
#include "experiment.hpp"

#include <unistd.h>

#include "rcac_config_impl.hpp"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <mutex>
#include <sstream>
#include <sys/stat.h>
#include <thread>

#include "../common/output_file.hpp"

namespace rcac::experiment {

namespace {

/// Switches on one drift protection of a G_omega axis with the experiment's values.
void apply_protection(vehicle::RateRcac<Scalar>::Params& a, RateProtection which,
                      const ProtectionSettings& v) {
  auto& p = a.protection;
  switch (which) {
    case RateProtection::none: break;
    case RateProtection::sigma_mod:
      p.sigma_mod = true;
      p.leakage.sigma = Scalar(v.sigma);
      break;
    case RateProtection::e_mod:
      p.e_mod = true;
      p.e_modification.sigma = Scalar(v.e_sigma);
      break;
    case RateProtection::projection:
      p.projection = true;
      p.box.lower.setConstant(Scalar(-v.box));
      p.box.upper.setConstant(Scalar(v.box));
      break;
    case RateProtection::covariance_bound:
      p.covariance_bound = true;
      p.covariance.max = Scalar(v.cov_max) * a.updater.p0.trace();
      p.covariance.measure = CovarianceMeasure::trace;
      p.covariance.action = CovarianceAction::rescale;
      break;
  }
}

}  // namespace

FlightResult fly(const FlightSpec& spec, bool keep_log, std::string* error) {
  FlightResult res;
  const auto fail = [&](const ConfigError& e) {
    if (error) *error = std::string(e.parameter) + ": " + e.message;
    res.finite = false;
    return res;
  };
  vehicle::SimulationParams sp;
  sp.sensors.gyro_noise = spec.gyro_noise;
  sp.sensors.seed = spec.seed;
  sp.wind.seed = spec.seed + 1000;
  sp.command_latency = spec.signal.latency;
  vehicle::AutopilotParams<Scalar> ap;
  vehicle::set_alpha(ap, Scalar(spec.alpha));
  ap.attitude.gyro_cutoff_hz = Scalar(spec.signal.gyro_cutoff_hz);
  ap.attitude.gyro_notch_hz = Scalar(spec.signal.notch_hz);
  ap.attitude.gyro_notch_bandwidth_hz = Scalar(spec.signal.notch_bw_hz);
  auto sim = std::make_unique<Sim>();
  if (auto e = sim->configure(sp, ap)) return fail(e);
  vehicle::AdaptiveParams<Scalar> params =
      spec.override_params ? spec.params
      : spec.rcac          ? quadcopter::resolve(*spec.rcac, ap)
                           : vehicle::default_adaptive_params(ap);
  if (spec.rate_p0 > 0)
    for (auto& a : params.rate) a.updater.set_p0(Scalar(spec.rate_p0));
  if (!spec.adaptive) params.enable(false, false, false, false);
  vehicle::deadzone_on_pitch(params, spec.deadzone);
  for (auto& a : params.rate) apply_protection(a, spec.protection, spec.protection_settings);
  if (auto e = vehicle::configure_adaptive(sim->autopilot(), params)) return fail(e);

  const auto mission = experiment_mission();
  const double T = spec.duration > 0 ? spec.duration : mission.duration() + 5.0;
  res.duration = T;
  sim->reset();
  const double period = sim->period();
  const long steps = long(std::llround(T / period));
  double sr = 0, sw = 0;
  std::vector<double> moment, rate_error;
  moment.reserve(std::size_t(steps));
  rate_error.reserve(std::size_t(steps));
  quadcopter::PitchGainDrift drift(steps);
  const int every = std::max(1, spec.log_every);
  for (long k = 0; k < steps; ++k) {
    const double t = double(k) * period;
    const auto setpoint = mission.setpoint(t);
    const auto r = sim->step(setpoint);
    const auto& truth = r.truth;
    const double er = (setpoint.position - truth.position).squaredNorm();
    const double ew = double(r.log.rate.setpoint.y()) - truth.rates.y();
    sr += er;
    sw += ew * ew;
    rate_error.push_back(ew);
    const double m = double(r.log.moment_nm.y());
    moment.push_back(m);
    const auto pitch = sim->autopilot().rate_loop().axis(1).augmentation().theta();
    const double th = drift.add(k, double(pitch(0)), double(pitch(1)));
    if (!std::isfinite(er) || !std::isfinite(ew) || !std::isfinite(m) || !std::isfinite(th) ||
        !r.command.allFinite())
      res.finite = false;
    if (keep_log && k % every == 0) {
      Sample s;
      s.t = t;
      for (int i = 0; i < 3; ++i) {
        const auto u = std::size_t(i);
        s.p[u] = truth.position[i];
        s.p_sp[u] = setpoint.position[i];
        s.w[u] = truth.rates[i];
        s.w_sp[u] = double(r.log.rate.setpoint[i]);
        s.moment[u] = double(r.log.moment_nm[i]);
        s.adaptive[u] = double(r.log.position.adaptive[i]);
        s.adaptive[3 + u] = double(r.log.velocity.adaptive[i]);
        s.adaptive[6 + u] = double(r.log.attitude.adaptive[i]);
        s.adaptive[9 + u] = double(r.log.rate.adaptive[i]);
      }
      const auto g = vehicle::adapted_gains(sim->autopilot());
      for (std::size_t i = 0; i < g.size(); ++i) s.theta[i] = double(g[i]);
      res.log.push_back(s);
    }
  }
  const auto pitch = sim->autopilot().rate_loop().axis(1).augmentation().theta();
  res.pitch_theta_final = {double(pitch(0)), double(pitch(1))};
  res.pitch_gain_drift = drift.drift();
  res.pitch_gain_growth = drift.growth();
  res.oscillation = quadcopter::detect_oscillation(rate_error, 1.0 / period);
  res.J_r = std::sqrt(sr / double(steps));
  res.J_omega = std::sqrt(sw / double(steps));
  res.hf_moment_ratio = hf_ratio(moment, 1.0 / period, spec.hf_cutoff_hz,
                                 keep_log ? &res.spectrum_f : nullptr,
                                 keep_log ? &res.spectrum_mag : nullptr);
  if (!std::isfinite(res.J_r) || !std::isfinite(res.J_omega) || !std::isfinite(res.hf_moment_ratio))
    res.finite = false;
  return res;
}

// ------------------------------------------------------------------------------------------
// The experiment table

DeadzoneParams::DeadzoneParams() {
  dz.hard.s = Scalar(0.02);
  dz.cubic.s1 = Scalar(0.02);
  dz.smooth.s1 = Scalar(0.02);
  dz.smooth.s2 = Scalar(0.05);
}

FlightSpec spec_for(int config, double alpha, std::uint64_t seed, const ExperimentOptions& o) {
  FlightSpec s;
  s.adaptive = config != 0;
  s.deadzone = o.deadzone.dz;
  s.deadzone.kind = config == 2   ? DeadzoneKind::hard
                    : config == 3 ? DeadzoneKind::cubic
                    : config == 4 ? DeadzoneKind::smooth
                                  : DeadzoneKind::none;
  s.protection = config == 5   ? RateProtection::sigma_mod
                 : config == 6 ? RateProtection::e_mod
                 : config == 7 ? RateProtection::projection
                 : config == 8 ? RateProtection::covariance_bound
                               : RateProtection::none;
  s.protection_settings = o.protection;
  s.signal = o.signal;
  s.alpha = alpha;
  s.seed = seed;
  s.gyro_noise = o.gyro_noise;
  s.duration = o.duration;
  s.hf_cutoff_hz = o.hf_cutoff_hz;
  s.log_every = o.log_every;
  s.rate_p0 = o.rate_p0;
  s.rcac = o.rcac;
  return s;
}

bool parse_seeds(const std::string& text, std::vector<std::uint64_t>& seeds, std::string& error) {
  std::vector<std::uint64_t> out;
  const auto number = [&](const std::string& t, std::uint64_t& v) {
    if (t.empty() || t.size() > 9 || t.find_first_not_of("0123456789") != std::string::npos) return false;
    v = std::stoull(t);
    return v >= 1;
  };
  std::stringstream ss(text);
  std::string part;
  while (std::getline(ss, part, ',')) {
    const auto dash = part.find('-');
    std::uint64_t lo = 0, hi = 0;
    if (dash == std::string::npos ? !number(part, lo) : !number(part.substr(0, dash), lo) ||
                                                          !number(part.substr(dash + 1), hi)) {
      error = "'" + part + "' is not a seed (a positive integer) or a range LO-HI";
      return false;
    }
    if (dash == std::string::npos) hi = lo;
    if (hi < lo) {
      error = "range '" + part + "' runs backwards";
      return false;
    }
    for (std::uint64_t s = lo; s <= hi; ++s) {
      if (std::find(out.begin(), out.end(), s) != out.end()) {
        error = "seed " + std::to_string(s) + " is listed twice";
        return false;
      }
      if (out.size() >= 10000) {
        error = "more than 10000 seeds";
        return false;
      }
      out.push_back(s);
    }
  }
  if (out.empty() || (!text.empty() && text.back() == ',')) {
    error = "expected a list such as 1,2,3 or 4-9";
    return false;
  }
  seeds = out;
  return true;
}

std::string run_name(int config, double alpha, std::uint64_t seed) {
  std::ostringstream os;
  os << kConfigs[config] << "_a" << std::fixed << std::setprecision(2) << alpha << "_s" << seed;
  return os.str();
}

namespace {

std::string num(double x) {
  if (!std::isfinite(x)) return "null";
  std::ostringstream os;
  os << std::setprecision(9) << x;
  return os.str();
}

// Each output is written whole to a temporary file and renamed onto its path
// (../common/output_file.hpp): an interrupted experiment never leaves a half-written file.
void write_text(const std::string& path, const std::string& text) {
  rcac_examples::write_file(path, text);
}

/// A JSON string literal.
std::string quoted(const std::string& s) {
  std::string q = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') q += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", unsigned(static_cast<unsigned char>(c)));
      q += buf;
    } else {
      q += c;
    }
  }
  return q + "\"";
}

// The columns, named as in the single flight's log (`quadcopter --log`, flight_impl.hpp) where
// it has them: t (s); x y z true position and x_sp y_sp z_sp the mission's set-point (m, NED);
// wx wy wz the true body rates and wx_sp wy_sp wz_sp the rate loop's set-point (rad/s, FRD);
// e_w_pitch_true = wy_sp - wy (the pitch-rate error of J_omega and of the oscillation measure);
// tau_x tau_y tau_z the applied moment (N m); adapt_<loop>_<axis> each augmentation's adaptive
// output u_k (r: G_r, v: G_v, q: G_q, w: G_omega); th_* the adapted gains (metrics.hpp).
void write_log(const std::string& path, const FlightResult& r) {
  std::ostringstream f;
  f << "t,x,y,z,x_sp,y_sp,z_sp,wx,wy,wz,wx_sp,wy_sp,wz_sp,e_w_pitch_true,tau_x,tau_y,tau_z";
  const char* loops[4] = {"r", "v", "q", "w"};
  const char* ax[3] = {"x", "y", "z"};
  const char* rax[3] = {"roll", "pitch", "yaw"};
  for (int l = 0; l < 4; ++l)
    for (int i = 0; i < 3; ++i) f << ",adapt_" << loops[l] << "_" << (l < 2 ? ax[i] : rax[i]);
  for (const char* name : quadcopter::kThetaColumns) f << ',' << name;
  f << "\n" << std::setprecision(7);
  for (const auto& s : r.log) {
    f << s.t;
    for (auto v : s.p) f << ',' << v;
    for (auto v : s.p_sp) f << ',' << v;
    for (auto v : s.w) f << ',' << v;
    for (auto v : s.w_sp) f << ',' << v;
    f << ',' << s.w_sp[1] - s.w[1];
    for (auto v : s.moment) f << ',' << v;
    for (auto v : s.adaptive) f << ',' << v;
    for (auto v : s.theta) f << ',' << v;
    f << '\n';
  }
  write_text(path, f.str());
}

void write_spectrum(const std::string& path, const FlightResult& r) {
  std::ostringstream f;
  f << "f_hz,amplitude_nm\n" << std::setprecision(7);
  for (std::size_t i = 0; i < r.spectrum_f.size(); ++i)
    f << r.spectrum_f[i] << ',' << r.spectrum_mag[i] << '\n';
  write_text(path, f.str());
}

// Progress of the runs on stderr: on a terminal one line rewritten in place (done/total, elapsed,
// ETA); otherwise (a log file, CI) one line per finished run.
class Progress {
 public:
  explicit Progress(std::size_t total)
      : total_(total), tty_(::isatty(STDERR_FILENO) != 0), t0_(Clock::now()) {}
  void run_done(const std::string& name, const FlightResult& r) {
    ++done_;
    const double elapsed = std::chrono::duration<double>(Clock::now() - t0_).count();
    const double eta = elapsed / double(done_) * double(total_ - done_);
    if (tty_) {
      std::fprintf(stderr, "\rexperiment: %zu/%zu runs, %s elapsed, ETA %s   ", done_, total_,
                   clock_text(elapsed).c_str(), clock_text(eta).c_str());
      if (done_ == total_) std::fputc('\n', stderr);
    } else {
      std::fprintf(stderr, "experiment: run %zu/%zu %s: J_r %.4g m, J_omega %.4g rad/s%s (%s elapsed, ETA %s)\n",
                   done_, total_, name.c_str(), r.J_r, r.J_omega, r.finite ? "" : ", NOT FINITE",
                   clock_text(elapsed).c_str(), clock_text(eta).c_str());
    }
    std::fflush(stderr);
  }

 private:
  using Clock = std::chrono::steady_clock;
  static std::string clock_text(double seconds) {
    const long t = long(seconds + 0.5);
    char buf[32];
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, t / 60 % 60, t % 60);
    return buf;
  }
  std::size_t total_, done_ = 0;
  bool tty_;
  Clock::time_point t0_;
};

bool make_dir(const std::string& d) {
  std::string acc;
  std::stringstream ss(d);
  std::string part;
  if (!d.empty() && d[0] == '/') acc = "/";
  while (std::getline(ss, part, '/')) {
    if (part.empty()) continue;
    acc += part + "/";
    if (mkdir(acc.c_str(), 0755) != 0 && errno != EEXIST) return false;
  }
  return true;
}

struct Stat {
  double mean = 0, sd = 0, min = 0, max = 0;
};

Stat stat(const std::vector<double>& v) {
  Stat s;
  if (v.empty()) return s;
  s.min = s.max = v[0];
  for (double x : v) {
    s.mean += x;
    s.min = std::min(s.min, x);
    s.max = std::max(s.max, x);
  }
  s.mean /= double(v.size());
  for (double x : v) s.sd += (x - s.mean) * (x - s.mean);
  s.sd = v.size() > 1 ? std::sqrt(s.sd / double(v.size() - 1)) : 0.0;
  return s;
}

}  // namespace

std::vector<RunRecord> run_list(const ExperimentOptions& o) {
  std::vector<RunRecord> runs;
  for (double a : o.alphas)
    for (std::uint64_t s : o.seeds)
      for (int c = 0; c < kNumConfigs; ++c) {
        RunRecord r;
        r.index = runs.size();
        r.config = c;
        r.alpha = a;
        r.seed = s;
        runs.push_back(r);
      }
  return runs;
}

std::vector<RunRecord> run_experiment(const ExperimentOptions& o, std::string* error) {
  std::vector<RunRecord> runs;
  for (const RunRecord& r : run_list(o))
    if (int(r.index % std::size_t(o.shards)) == o.shard - 1) runs.push_back(r);
  std::atomic<std::size_t> next{0};
  std::mutex mu;
  std::string first_error;
  std::unique_ptr<Progress> progress;
  if (o.progress) progress = std::make_unique<Progress>(runs.size());
  const auto worker = [&] {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= runs.size()) return;
      RunRecord& rr = runs[i];
      std::string err;
      const bool logged = !o.out.empty() && (o.log_seeds.empty() || std::find(o.log_seeds.begin(), o.log_seeds.end(),
                                                                              rr.seed) != o.log_seeds.end());
      FlightResult fr = fly(spec_for(rr.config, rr.alpha, rr.seed, o), logged, &err);
      if (!err.empty()) {
        std::lock_guard<std::mutex> lock(mu);
        if (first_error.empty()) first_error = err;
      }
      if (logged) {
        const std::string base = o.out + "/" + run_name(rr.config, rr.alpha, rr.seed);
        try {
          write_log(base + ".csv", fr);
          write_spectrum(base + ".spectrum.csv", fr);
        } catch (const std::exception& e) {
          std::lock_guard<std::mutex> lock(mu);
          if (first_error.empty()) first_error = std::string("--out: ") + e.what();
        }
        fr.log.clear();
        fr.log.shrink_to_fit();
      }
      if (progress) {
        std::lock_guard<std::mutex> lock(mu);
        progress->run_done(run_name(rr.config, rr.alpha, rr.seed), fr);
      }
      rr.result = std::move(fr);
    }
  };
  const int n = std::max(1, o.threads);
  std::vector<std::thread> pool;
  for (int t = 0; t < n; ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  if (error) *error = first_error;
  return runs;
}

namespace {

/// The runs of one configuration at one alpha.
std::vector<const FlightResult*> group(const std::vector<RunRecord>& runs, int config, double alpha) {
  std::vector<const FlightResult*> g;
  for (const auto& r : runs)
    if (r.config == config && !(r.alpha < alpha) && !(r.alpha > alpha)) g.push_back(&r.result);
  return g;
}

template <class F>
std::vector<double> column(const std::vector<const FlightResult*>& g, F&& f) {
  std::vector<double> v;
  for (const FlightResult* r : g) v.push_back(f(*r));
  return v;
}

/// Frequency and onset of the runs that oscillate.
std::vector<double> oscillating(const std::vector<const FlightResult*>& g, bool onset) {
  std::vector<double> v;
  for (const FlightResult* r : g)
    if (r->oscillation.detected) v.push_back(onset ? r->oscillation.onset_s : r->oscillation.frequency_hz);
  return v;
}

std::string seed_list(const std::vector<std::uint64_t>& seeds) {
  std::ostringstream os;
  for (std::size_t i = 0; i < seeds.size(); ++i) os << (i ? ", " : "") << seeds[i];
  return os.str();
}

}  // namespace

std::string summary_json(const std::vector<RunRecord>& runs, const ExperimentOptions& o) {
  std::ostringstream j;
  const quadcopter::OscillationParams op;
  j << "{\n  \"settings\": {\"alphas\": [";
  for (std::size_t i = 0; i < o.alphas.size(); ++i) j << (i ? ", " : "") << num(o.alphas[i]);
  j << "], \"seeds\": [" << seed_list(o.seeds) << "], \"duration_s\": "
    << num(runs.empty() ? o.duration : runs[0].result.duration) << ", \"gyro_noise\": " << num(o.gyro_noise)
    << ", \"hf_cutoff_hz\": " << num(o.hf_cutoff_hz) << ", \"rate_p0\": " << num(o.rate_p0)
    << ", \"deadzone\": {\"n1_s\": " << num(double(o.deadzone.dz.hard.s))
    << ", \"n2_s1\": " << num(double(o.deadzone.dz.cubic.s1)) << ", \"n2_a\": " << num(double(o.deadzone.dz.cubic.a))
    << ", \"n3_s1\": " << num(double(o.deadzone.dz.smooth.s1)) << ", \"n3_s2\": " << num(double(o.deadzone.dz.smooth.s2))
    << "}, \"protection\": {\"sigma\": " << num(o.protection.sigma) << ", \"e_sigma\": " << num(o.protection.e_sigma)
    << ", \"box\": " << num(o.protection.box) << ", \"cov_max_of_trace_p0\": " << num(o.protection.cov_max)
    << "}, \"signal\": {\"gyro_cutoff_hz\": " << num(o.signal.gyro_cutoff_hz) << ", \"notch_hz\": " << num(o.signal.notch_hz)
    << ", \"notch_bw_hz\": " << num(o.signal.notch_bw_hz) << ", \"latency\": " << o.signal.latency
    << "}, \"oscillation\": {\"signal\": \"pitch-rate error (rate set-point - true pitch rate)\", \"window_s\": "
    << num(op.window_s) << ", \"overlap\": " << num(op.overlap) << ", \"min_hz\": " << num(op.min_hz)
    << ", \"floor_hz\": " << num(op.floor_hz) << ", \"threshold\": " << num(op.threshold)
    << ", \"sustain_s\": " << num(op.sustain_s) << ", \"freq_tolerance_hz\": " << num(op.freq_tolerance_hz) << "}";
  if (!o.rcac_config.empty()) j << ", \"rcac_config\": " << quoted(o.rcac_config);
  j << "},\n  \"runs\": [\n";
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const auto& r = runs[i];
    const auto& f = r.result;
    const auto& osc = f.oscillation;
    j << "    {\"run\": \"" << run_name(r.config, r.alpha, r.seed) << "\", \"config\": \"" << kConfigs[r.config]
      << "\", \"alpha\": " << num(r.alpha) << ", \"seed\": " << r.seed << ", \"J_r\": " << num(f.J_r)
      << ", \"J_omega\": " << num(f.J_omega) << ", \"hf_moment_ratio\": " << num(f.hf_moment_ratio)
      << ", \"pitch_gain_drift\": " << num(f.pitch_gain_drift)
      << ", \"pitch_gain_growth\": " << num(f.pitch_gain_growth) << ", \"pitch_theta_final\": ["
      << num(f.pitch_theta_final[0]) << ", " << num(f.pitch_theta_final[1]) << "], \"oscillation\": {\"detected\": "
      << (osc.detected ? "true" : "false") << ", \"frequency_hz\": " << num(osc.frequency_hz)
      << ", \"onset_s\": " << num(osc.onset_s) << ", \"peak_to_floor\": " << num(osc.peak_to_floor)
      << "}, \"finite\": " << (f.finite ? "true" : "false") << "}" << (i + 1 < runs.size() ? "," : "") << "\n";
  }
  j << "  ],\n  \"aggregates\": [\n";
  bool first = true;
  const auto put = [&](const char* name, const std::vector<double>& v) {
    const Stat s = stat(v);
    j << ", \"" << name << "\": {\"mean\": " << num(s.mean) << ", \"sd\": " << num(s.sd)
      << ", \"min\": " << num(s.min) << ", \"max\": " << num(s.max) << "}";
  };
  for (double a : o.alphas)
    for (int c = 0; c < kNumConfigs; ++c) {
      const auto g = group(runs, c, a);
      j << (first ? "" : ",\n") << "    {\"config\": \"" << kConfigs[c] << "\", \"alpha\": " << num(a)
        << ", \"n\": " << g.size();
      put("J_r", column(g, [](const FlightResult& r) { return r.J_r; }));
      put("J_omega", column(g, [](const FlightResult& r) { return r.J_omega; }));
      put("hf_moment_ratio", column(g, [](const FlightResult& r) { return r.hf_moment_ratio; }));
      put("pitch_gain_drift", column(g, [](const FlightResult& r) { return r.pitch_gain_drift; }));
      put("pitch_gain_growth", column(g, [](const FlightResult& r) { return r.pitch_gain_growth; }));
      j << ", \"oscillating\": " << oscillating(g, false).size();
      put("oscillation_frequency_hz", oscillating(g, false));
      put("oscillation_onset_s", oscillating(g, true));
      j << "}";
      first = false;
    }
  j << "\n  ]\n}\n";
  return j.str();
}

std::string summary_md(const std::vector<RunRecord>& runs, const ExperimentOptions& o) {
  std::ostringstream m;
  m << "| config | alpha | J_r [m] | J_omega [rad/s] | hf_moment_ratio | pitch_gain_drift | pitch_gain_growth "
       "| oscillating | osc. frequency [Hz] | osc. onset [s] |\n"
       "|---|---|---|---|---|---|---|---|---|---|\n";
  for (double a : o.alphas)
    for (int c = 0; c < kNumConfigs; ++c) {
      const auto g = group(runs, c, a);
      m << "| " << kConfigs[c] << " | " << std::fixed << std::setprecision(2) << a;
      for (const auto& v : {column(g, [](const FlightResult& r) { return r.J_r; }),
                            column(g, [](const FlightResult& r) { return r.J_omega; }),
                            column(g, [](const FlightResult& r) { return r.hf_moment_ratio; }),
                            column(g, [](const FlightResult& r) { return r.pitch_gain_drift; }),
                            column(g, [](const FlightResult& r) { return r.pitch_gain_growth; })}) {
        const Stat s = stat(v);
        m << " | " << std::setprecision(4) << s.mean << " ± " << s.sd;
      }
      const auto f = oscillating(g, false), t = oscillating(g, true);
      m << " | " << f.size() << "/" << g.size();
      if (f.empty()) {
        m << " | – | –";
      } else {
        const Stat sf = stat(f), st = stat(t);
        m << " | " << std::setprecision(2) << sf.min << "–" << sf.max << " | " << std::setprecision(0) << st.min
          << "–" << st.max;
      }
      m << " |\n";
    }
  // The table's fixed-point format is not the footnote's: 0.01 rad/s, 10 Hz, not 0.0100, 10.0000.
  m << std::defaultfloat << std::setprecision(6);
  m << "\nmean ± sample standard deviation over seeds " << seed_list(o.seeds) << "; gyro noise " << o.gyro_noise
    << " rad/s; HF cutoff " << o.hf_cutoff_hz << " Hz; oscillation: runs with a sustained narrow peak in the "
       "pitch-rate error (examples/quadcopter/oscillation.hpp), its frequency and onset ranges over those runs.\n";
  return m.str();
}

namespace {

bool parse_double(const char* s, double& out) {
  char* end = nullptr;
  errno = 0;
  out = std::strtod(s, &end);
  return end != s && *end == '\0' && errno == 0 && std::isfinite(out);
}

std::string num_text(double x) {
  std::ostringstream os;
  os << x;
  return os.str();
}

/// The largest --latency, autopilot periods.
constexpr int kMaxLatency = vehicle::kMaxCommandLatency;

/// Every option with its meaning, unit and default (the defaults are ExperimentOptions').
void usage(std::ostream& os) {
  const ExperimentOptions d;
  std::string alphas;
  for (double a : d.alphas) alphas += (alphas.empty() ? "" : ",") + num_text(a);
  const auto& dz = d.deadzone.dz;
  std::string seeds;
  for (auto v : d.seeds) seeds += (seeds.empty() ? "" : ",") + std::to_string(v);
  os << "Flies nine configurations on the same order-2 Hilbert mission, noise and seeds, for each\n"
        "alpha and seed: fixed, adaptive, adaptive-n1/-n2/-n3 (the paper's deadzones on G_omega's\n"
        "pitch axis) and adaptive without deadzone plus one drift protection on G_omega\n"
        "(-sigma, -emod, -projection, -covbound), and prints the table of J_r, J_omega,\n"
        "hf_moment_ratio, pitch_gain_drift, pitch_gain_growth and the oscillation measure\n"
        "(docs/quadcopter.md \"Experiment\", docs/results.md).\n"
        "\n"
        "usage: quadcopter experiment --out DIR [options]\n"
        "\n"
        "Options (default in brackets):\n"
        "  --out DIR          results folder, created if missing (must not be a file): one CSV log\n"
        "                     and one spectrum per run, summary.json, summary.md. Required.\n"
        "  --alpha A,B,...    alphas, scale of every loop's fixed-gain output, >= 0 [" << alphas << "]\n"
        "  --seeds LIST       seeds of the sensor noise and gust, e.g. 1,2,3 or 4-9 or 1-3,7 [" << seeds << "]\n"
        "  --duration T       seconds per flight, > 0 and at most " << quadcopter::kMaxDurationS
     << " [mission + 5 s]\n"
        "  --gyro-noise S     gyro white-noise sigma, rad/s, >= 0 [" << d.gyro_noise << "]\n"
        "  --hf-cutoff HZ     cutoff of hf_moment_ratio, Hz, >= 0 [" << d.hf_cutoff_hz << "]\n"
        "  --threads N        flights in parallel, 1 to 256 [" << d.threads << "]\n"
        "  --log-seeds LIST   only these seeds' runs write their CSV logs [every seed]\n"
        "  --log-every N      keep every N-th 400 Hz step in the CSV logs, 1 to 1000000 [" << d.log_every << "]\n"
        "  --rate-p0 P        P0 of G_omega's augmentation, >= 0 (0: the library default) [" << d.rate_p0 << "]\n"
        "  --n1-s S           N1 (hard deadzone) half-width s, rad/s [" << dz.hard.s << "]\n"
        "  --n2-s1 S          N2 (cubic deadzone) half-width s1, rad/s [" << dz.cubic.s1 << "]\n"
        "  --n2-a A           N2 curvature a, 1/(rad/s)^2 [" << dz.cubic.a << "]\n"
        "  --n3-s1 S          N3 (smooth deadzone) half-width s1, rad/s [" << dz.smooth.s1 << "]\n"
        "  --n3-s2 S          N3 end of the transition s2 (> s1), rad/s [" << dz.smooth.s2 << "]\n"
        "  --sigma-mod S      sigma-modification of -sigma, per update, in (0, 1] [" << d.protection.sigma << "]\n"
        "  --e-mod S          e-modification of -emod, per unit |z|, > 0 [" << d.protection.e_sigma << "]\n"
        "  --box B            projection of -projection: |K_p|, |K_i| <= B, > 0 [" << d.protection.box << "]\n"
        "  --cov-max F        covariance bound of -covbound: tr P <= F tr P0, > 0 [" << d.protection.cov_max << "]\n"
        "  --gyro-cutoff HZ   gyro low-pass cutoff of G_omega, Hz, 0 = off [" << num_text(d.signal.gyro_cutoff_hz)
     << "]\n"
        "  --gyro-notch HZ,BW gyro notch centre and bandwidth, Hz, HZ 0 = off [" << num_text(d.signal.notch_hz)
     << "," << num_text(d.signal.notch_bw_hz) << (d.signal.notch_hz > 0 ? "" : " (off)") << "]\n"
        "  --latency N        command latency, whole autopilot periods, 0 to " << kMaxLatency << " ["
     << d.signal.latency << "]\n"
        "                     (the signal path: docs/signal_path.md)\n"
        "  --rcac-config FILE every RCAC hyperparameter from FILE (docs/tuning.md); each\n"
        "                     configuration still sets the pitch-rate deadzone kind, whose widths\n"
        "                     then come from the file (not with --n1-s ... --n3-s2) [none]\n"
        "  --shard I/N        fly only the I-th of N disjoint parts of the run list and write\n"
        "                     runs.json (no summary); 1 <= I <= N [1/1: every run]\n"
        "  --merge DIR        (repeated, one per shard) fly nothing: combine the shards' runs.json\n"
        "                     into the summary, as `quadcopter experiment-merge DIR... --out DIR` [none]\n"
        "  -h, --help         this help\n"
        "\n"
        "Progress goes to stderr (a live line on a terminal, one line per run otherwise). Exit status:\n"
        "0 done, 1 a run could not be configured or an output not written, 2 a usage error,\n"
        "3 a run produced a non-finite value.\n";
}

[[noreturn]] void usage_error(const std::string& msg) {
  std::cerr << "quadcopter experiment: " << msg << " (quadcopter experiment --help)\n";
  std::exit(2);
}

}  // namespace

int experiment_main(int argc, char** argv) {
  ExperimentOptions o;
  o.progress = true;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&]() -> const char* {
      if (i + 1 >= argc) usage_error(a + ": needs a value");
      return argv[++i];
    };
    // A number in [lo, hi]; `integer`: a whole number.
    const auto dbl = [&](double lo, double hi = std::numeric_limits<double>::max(),
                         bool integer = false) {
      const char* v = value();
      double x = 0;
      if (!parse_double(v, x)) usage_error(a + ": '" + v + "' is not a finite number");
      if (x < lo || x > hi || (integer && std::floor(x) < x))
        usage_error(a + ": must be " + (integer ? "a whole number " : "") + "in [" +
                    num_text(lo) + ", " + num_text(hi) + "], got " + v);
      return x;
    };
    // A value in (0, hi].
    const auto positive = [&](double hi) {
      const double x = dbl(0);
      if (!(x > 0 && x <= hi)) {
        usage_error(a + ": must be > 0" + (hi < HUGE_VAL ? " and <= 1" : ""));
      }
      return x;
    };
    if (a == "--out") {
      o.out = value();
    } else if (a == "--alpha") {
      o.alphas.clear();
      std::stringstream ss(value());
      std::string part;
      while (std::getline(ss, part, ',')) {
        double x = 0;
        if (!parse_double(part.c_str(), x) || x < 0) usage_error("--alpha: bad alpha '" + part + "' (>= 0)");
        o.alphas.push_back(x);
      }
      if (o.alphas.empty()) usage_error("--alpha: no value");
    } else if (a == "--seeds" || a == "--log-seeds") {
      const char* v = value();
      std::string why;
      if (!parse_seeds(v, a == "--seeds" ? o.seeds : o.log_seeds, why)) usage_error(a + ": " + why);
    } else if (a == "--sigma-mod") {
      o.protection.sigma = positive(1.0);
    } else if (a == "--e-mod") {
      o.protection.e_sigma = positive(HUGE_VAL);
    } else if (a == "--box") {
      o.protection.box = positive(HUGE_VAL);
    } else if (a == "--cov-max") {
      o.protection.cov_max = positive(HUGE_VAL);
    } else if (a == "--gyro-cutoff") {
      o.signal.gyro_cutoff_hz = dbl(0);
    } else if (a == "--gyro-notch") {
      const std::string v = value();
      const auto comma = v.find(',');
      double f = 0, bw = 0;
      if (comma == std::string::npos || !parse_double(v.substr(0, comma).c_str(), f) ||
          !parse_double(v.substr(comma + 1).c_str(), bw) || f < 0 || bw < 0 || (f > 0 && !(bw > 0))) {
        usage_error("--gyro-notch: expected HZ,BW (both >= 0, BW > 0 when HZ > 0; 0,0 = off), got '" + v + "'");
      }
      o.signal.notch_hz = f;
      o.signal.notch_bw_hz = bw;
    } else if (a == "--latency") {
      const double n = dbl(0);
      if (std::floor(n) < n || n > kMaxLatency)
        usage_error("--latency: must be a whole number of periods, 0 to " + std::to_string(kMaxLatency));
      o.signal.latency = int(n);
    } else if (a == "--duration") {
      o.duration = dbl(0, quadcopter::kMaxDurationS);
      if (!(o.duration > 0)) usage_error("--duration: must be > 0");
    } else if (a == "--gyro-noise") {
      o.gyro_noise = dbl(0);
    } else if (a == "--hf-cutoff") {
      o.hf_cutoff_hz = dbl(0);
    } else if (a == "--threads") {
      o.threads = int(dbl(1, 256, true));
    } else if (a == "--log-every") {
      o.log_every = int(dbl(1, 1e6, true));
    } else if (a == "--rate-p0") {
      o.rate_p0 = dbl(0);
    } else if (a == "--n1-s") {
      o.deadzone.dz.hard.s = Scalar(dbl(0));
    } else if (a == "--n2-s1") {
      o.deadzone.dz.cubic.s1 = Scalar(dbl(0));
    } else if (a == "--n2-a") {
      o.deadzone.dz.cubic.a = Scalar(dbl(0));
    } else if (a == "--n3-s1") {
      o.deadzone.dz.smooth.s1 = Scalar(dbl(0));
    } else if (a == "--n3-s2") {
      o.deadzone.dz.smooth.s2 = Scalar(dbl(0));
    } else if (a == "--shard") {
      const char* v = value();
      if (!parse_shard(v, o.shard, o.shards))
        usage_error(std::string("--shard: bad value '") + v + "' (I/N with 1 <= I <= N)");
    } else if (a == "--merge") {
      o.merge.push_back(value());
    } else if (a == "--rcac-config") {
      o.rcac_config = value();
    } else if (a == "-h" || a == "--help") {
      usage(std::cout);
      return 0;
    } else {
      usage_error("unknown option " + a);
    }
  }
  if (o.out.empty()) usage_error("--out DIR is required");
  {
    // The gyro path is validated once here, before anything is flown or written.
    vehicle::AttitudeControlParams<Scalar> ap;
    ap.gyro_cutoff_hz = Scalar(o.signal.gyro_cutoff_hz);
    ap.gyro_notch_hz = Scalar(o.signal.notch_hz);
    ap.gyro_notch_bandwidth_hz = Scalar(o.signal.notch_bw_hz);
    if (auto e = vehicle::AttitudeControl<Scalar>::validate(ap)) {
      const std::string p = e.parameter;
      usage_error((p == "gyro_cutoff_hz" ? "--gyro-cutoff: " : "--gyro-notch: ") + std::string(e.message));
    }
  }
  if (!o.rcac_config.empty()) {
    for (int i = 0; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--n1-s" || a == "--n2-s1" || a == "--n2-a" || a == "--n3-s1" || a == "--n3-s2")
        usage_error(a + ": not with --rcac-config (the file gives the widths)");
    }
    try {
      o.rcac = quadcopter::read_rcac_config(o.rcac_config);
    } catch (const quadcopter::RcacConfigError& e) {
      usage_error("--rcac-config: " + o.rcac_config + ": " + e.what());
    }
    // The widths of the three deadzones from the file's pitch rate axis, as a double -> float
    // conversion identical to resolve()'s.
    const auto pitch = quadcopter::resolve(*o.rcac, vehicle::AutopilotParams<Scalar>{}).rate[1];
    o.deadzone.dz = pitch.deadzone;
  }
  // Validate the deadzone parameters once, before flying anything.
  for (DeadzoneKind k : {DeadzoneKind::hard, DeadzoneKind::cubic, DeadzoneKind::smooth}) {
    Deadzone<Scalar>::Params p = o.deadzone.dz;
    p.kind = k;
    Deadzone<Scalar> d;
    if (auto e = d.configure(p)) usage_error(std::string("deadzone ") + to_string(k) + ": " + e.parameter + " " + e.message);
  }
  struct stat st {};
  if (::stat(o.out.c_str(), &st) == 0 && !S_ISDIR(st.st_mode))
    usage_error("--out: " + o.out + " exists and is not a folder");
  if (!make_dir(o.out)) {
    std::cerr << "quadcopter experiment: --out: cannot create " << o.out << ": " << std::strerror(errno) << "\n";
    return 1;
  }
  // The summaries' files are created now (as temporary files), so that an unwritable folder
  // fails before the flights, not after them.
  std::unique_ptr<rcac_examples::OutputFile> json_file, md_file;
  try {
    json_file = std::make_unique<rcac_examples::OutputFile>(o.out + "/summary.json");
    md_file = std::make_unique<rcac_examples::OutputFile>(o.out + "/summary.md");
  } catch (const std::exception& e) {
    std::cerr << "quadcopter experiment: --out: " << e.what() << "\n";
    return 1;
  }
  const auto key = shard_key(argc, argv);
  const std::size_t total = run_list(o).size();
  std::vector<RunRecord> runs;
  if (!o.merge.empty()) {
    if (o.shards > 1) usage_error("--merge and --shard exclude each other");
    try {
      runs = load_shards(o.merge, key, run_list(o), o.out);
    } catch (const std::exception& e) {
      std::cerr << "quadcopter experiment: --merge: " << e.what() << "\n";
      return 2;
    }
  } else {
    std::cerr << "experiment: " << total << " runs";
    if (o.shards > 1) std::cerr << ", shard " << o.shard << "/" << o.shards;
    std::cerr << " on " << o.threads << " threads\n";
    std::string err;
    runs = run_experiment(o, &err);
    if (!err.empty()) {
      std::cerr << "quadcopter experiment: " << err << "\n";
      return 1;
    }
  }
  try {
    rcac_examples::OutputFile runs_file(o.out + "/runs.json");
    const std::string text = runs_json(runs, total, o, key);
    if (std::fwrite(text.data(), 1, text.size(), runs_file.get()) != text.size())
      throw std::runtime_error("write error on " + runs_file.path());
    runs_file.commit();
  } catch (const std::exception& e) {
    std::cerr << "quadcopter experiment: --out: " << e.what() << "\n";
    return 1;
  }
  if (o.shards > 1) {
    // A shard writes no summary: its temporary summary files are removed (not committed).
    bool finite_shard = true;
    for (const auto& r : runs) finite_shard = finite_shard && r.result.finite;
    std::cerr << "experiment: shard " << o.shard << "/" << o.shards << ": " << runs.size()
              << " runs in " << o.out << "/runs.json (quadcopter experiment-merge combines the shards)\n";
    return finite_shard ? 0 : 3;
  }
  const std::string md = summary_md(runs, o), json = summary_json(runs, o);
  try {
    for (auto* f : {json_file.get(), md_file.get()}) {
      const std::string& text = f == json_file.get() ? json : md;
      if (std::fwrite(text.data(), 1, text.size(), f->get()) != text.size())
        throw std::runtime_error("write error on " + f->path());
      f->commit();
    }
  } catch (const std::exception& e) {
    std::cerr << "quadcopter experiment: --out: " << e.what() << "\n";
    return 1;
  }
  std::cout << md;
  bool finite = true;
  for (const auto& r : runs) finite = finite && r.result.finite;
  if (!finite) std::cerr << "experiment: a run produced a non-finite value (see summary.json)\n";
  return finite ? 0 : 3;
}

}  // namespace rcac::experiment
