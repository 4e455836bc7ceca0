// `quadcopter experiment`: the configurations of docs/quadcopter.md "Experiment" on identical
// missions, noise and seeds, for each alpha and seed, one run per thread (docs/results.md). Each
// run is a flight of the program's one flight runner (flight.hpp).
#include "experiment.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "../common/output_file.hpp"
#include "rcac_config_impl.hpp"

namespace quadcopter::experiment {

namespace {

/// The program's name of a deadzone kind: the library's alias ("n1", "n2", "n3"; "none").
const char* deadzone_name(DeadzoneKind k) { return rcac::to_alias(k); }

const char* protection_name(RateProtection p) {
  switch (p) {
    case RateProtection::sigma_mod: return "sigma";
    case RateProtection::e_mod: return "emod";
    case RateProtection::projection: return "projection";
    case RateProtection::covariance_bound: return "covbound";
    default: return "none";
  }
}

/// A number as a flag value that reads back to the same double.
std::string exact(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

}  // namespace

double mission_duration() {
  vehicle::HilbertParams<double> hp;
  std::array<vehicle::Vec3<double>, 16> wp{};
  int n = 0;
  static_cast<void>(vehicle::hilbert_waypoints(hp, wp.data(), 16, n));
  vehicle::MissionParams<double> mp;
  mp.land = false;
  vehicle::Mission<double, 16> m;
  static_cast<void>(m.configure(mp, vehicle::Vec3<double>::Zero(), wp.data(), n));
  return m.duration();
}

quadcopter::FlightOptions flight_options(const FlightSpec& spec) {
  quadcopter::FlightOptions o;
  o.single_precision = true;
  o.controller = spec.adaptive ? "adaptive" : "fixed";
  o.seed = spec.seed;
  o.gyro_noise = spec.gyro_noise;
  o.alpha_r = o.alpha_v = o.alpha_q = o.alpha_w = spec.alpha;
  // Longer than the mission: the runner hovers at the end instead of landing.
  o.duration = spec.duration > 0 ? spec.duration : mission_duration() + 5.0;
  o.hf_cutoff_hz = spec.hf_cutoff_hz;
  o.log_every = std::max(1, spec.log_every);
  o.gyro_cutoff_hz = spec.signal.gyro_cutoff_hz;
  o.gyro_notch_hz = spec.signal.notch_hz;
  o.gyro_notch_bw_hz = spec.signal.notch_bw_hz;
  o.latency = spec.signal.latency;
  o.rate_control = spec.signal.rate_control;
  o.preset = spec.signal.preset;
  o.rate_hz = spec.signal.rate_hz;
  o.gain_compression = spec.signal.gain_compression;
  if (!spec.adaptive) return o;
  // The paper's augmentations: no attitude deadzone, no box projections but the configuration's,
  // no leakage on G_v, no supervisor.
  o.dz_att = 0.0;
  o.att_box = 0.0;
  o.rate_box = 0.0;
  o.vel_leak = 0.0;
  o.supervisor = false;
  o.deadzone = deadzone_name(spec.deadzone.kind);
  o.dz_width_auto = spec.dz_width_auto;
  const auto& dz = spec.deadzone;
  o.dz_s = double(dz.hard.s);
  o.dz_s1 = double(dz.kind == DeadzoneKind::smooth ? dz.smooth.s1 : dz.cubic.s1);
  o.dz_a = double(dz.cubic.a);
  o.dz_s2 = double(dz.smooth.s2);
  o.rcac = spec.rcac;
  o.deadzone_over_file = spec.rcac != nullptr;
  o.rate_p0 = spec.rate_p0;
  o.rate_protection = protection_name(spec.protection);
  o.sigma_mod = spec.protection_settings.sigma;
  o.e_mod = spec.protection_settings.e_sigma;
  o.box = spec.protection_settings.box;
  o.cov_max = spec.protection_settings.cov_max;
  return o;
}

std::vector<std::string> fly_arguments(const FlightSpec& spec, const std::string& rcac_config) {
  const quadcopter::FlightOptions o = flight_options(spec);
  std::vector<std::string> a = {"fly",           "--float",
                                "--controller",  o.controller,
                                "--seed",        std::to_string(o.seed),
                                "--alpha",       exact(o.alpha_r),
                                "--gyro-noise",  exact(o.gyro_noise),
                                "--duration",    exact(o.duration),
                                "--hf-cutoff",   exact(o.hf_cutoff_hz),
                                "--log-every",   std::to_string(o.log_every),
                                "--gyro-cutoff", exact(o.gyro_cutoff_hz),
                                "--gyro-notch",  exact(o.gyro_notch_hz) + "," + exact(o.gyro_notch_bw_hz),
                                "--latency",     std::to_string(o.latency),
                                "--rate-control", o.rate_control,
                                "--preset",      o.preset,
                                "--rate",        exact(o.rate_hz)};
  // Explicit: the program's default for the adaptive controller is on.
  a.insert(a.end(), {"--gain-compression", o.gain_compression ? "on" : "off"});
  if (!spec.adaptive) return a;
  if (spec.rcac) {
    // The file gives the widths and protections; the configuration the deadzone's kind.
    a.insert(a.end(), {"--rcac-config", rcac_config, "--deadzone", o.deadzone});
  } else {
    for (const char* f : {"--dz-att", "--att-box", "--rate-box", "--vel-leak"}) a.insert(a.end(), {f, "0"});
    a.insert(a.end(), {"--supervisor", "off"});
    a.insert(a.end(), {"--deadzone", o.deadzone, "--dz-s", exact(o.dz_s), "--dz-s1", exact(o.dz_s1), "--dz-a",
                       exact(o.dz_a), "--dz-s2", exact(o.dz_s2)});
  }
  // Explicit: the program's default is auto for a deadzone given without --rcac-config.
  a.insert(a.end(), {"--dz-width", o.dz_width_auto ? "auto" : "fixed"});
  if (o.rate_p0 > 0) a.insert(a.end(), {"--rate-p0", exact(o.rate_p0)});
  a.insert(a.end(), {"--rate-protection", o.rate_protection});
  if (o.rate_protection == "sigma") a.insert(a.end(), {"--sigma-mod", exact(o.sigma_mod)});
  if (o.rate_protection == "emod") a.insert(a.end(), {"--e-mod", exact(o.e_mod)});
  if (o.rate_protection == "projection") a.insert(a.end(), {"--box", exact(o.box)});
  if (o.rate_protection == "covbound") a.insert(a.end(), {"--cov-max", exact(o.cov_max)});
  return a;
}

// The columns of a run's log, named as in the single flight's log (`quadcopter --log`,
// flight_impl.hpp), of which they are a selection: t (s); x y z true position and x_sp y_sp z_sp
// the mission's set-point (m, NED); wx wy wz the true body rates and wx_sp wy_sp wz_sp the rate
// loop's set-point (rad/s, FRD); e_w_pitch_true = wy_sp - wy (the pitch-rate error of J_omega and
// of the oscillation measure); tau_x tau_y tau_z the applied moment (N m); adapt_<loop>_<axis>
// each augmentation's adaptive output u_k (r: G_r, v: G_v, q: G_q, w: G_omega); th_* the adapted
// gains (metrics.hpp).
const std::vector<std::string>& log_columns() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n = {"t",     "x",     "y",    "z",     "x_sp",  "y_sp",  "z_sp",
                                  "wx",    "wy",    "wz",   "wx_sp", "wy_sp", "wz_sp", "e_w_pitch_true",
                                  "tau_x", "tau_y", "tau_z"};
    const char* loops[4] = {"r", "v", "q", "w"};
    const char* ax[3] = {"x", "y", "z"};
    const char* rax[3] = {"roll", "pitch", "yaw"};
    for (int l = 0; l < 4; ++l)
      for (int i = 0; i < 3; ++i)
        n.push_back(std::string("adapt_") + loops[l] + "_" + (l < 2 ? ax[i] : rax[i]));
    for (const char* name : quadcopter::kThetaColumns) n.emplace_back(name);
    return n;
  }();
  return names;
}

FlightResult fly(const FlightSpec& spec, quadcopter::RowSink* log, std::string* error) {
  quadcopter::FlightOptions o = flight_options(spec);
  o.spectrum = log != nullptr;
  try {
    if (log == nullptr) return quadcopter::fly(o, nullptr);
    quadcopter::SelectColumns select(*log, log_columns());
    return quadcopter::fly(o, &select);
  } catch (const quadcopter::FlightError& e) {
    if (error) *error = e.parameter + ": " + e.what();
  }
  FlightResult res;
  res.finite = false;
  return res;
}

// ------------------------------------------------------------------------------------------
// The experiment table

DeadzoneParams::DeadzoneParams() { dz = vehicle::rate_deadzone_widths<Scalar>(); }

DeadzoneParams DeadzoneParams::paper() {
  DeadzoneParams p;
  p.dz = Deadzone<Scalar>::Params{};
  return p;
}

FlightSpec spec_for(int config, double alpha, std::uint64_t seed, const ExperimentOptions& o) {
  const Configuration& c = kConfigurations[config];
  FlightSpec s;
  s.adaptive = c.adaptive;
  s.deadzone = o.deadzone.dz;
  s.deadzone.kind = c.deadzone;
  s.dz_width_auto = o.dz_width == "auto" && c.deadzone != DeadzoneKind::none;
  s.protection = c.protection;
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
  os << kConfigurations[config].name << "_a" << std::fixed << std::setprecision(2) << alpha << "_s" << seed;
  return os.str();
}

namespace {

void write_spectrum(const std::string& path, const FlightResult& r) {
  std::ostringstream f;
  f << "f_hz,amplitude_nm\n" << std::setprecision(7);
  for (std::size_t i = 0; i < r.spectrum_f.size(); ++i)
    f << r.spectrum_f[i] << ',' << r.spectrum_mag[i] << '\n';
  rcac_examples::write_file(path, f.str());
}

// Progress of the runs on stderr: on a terminal one line rewritten in place (done/total, elapsed,
// ETA); otherwise (a log file, CI) one line per finished run, numbered by its place in the run
// list (runs finish out of order on several threads; the number names the run, not the count).
class Progress {
 public:
  explicit Progress(std::size_t total)
      : total_(total), tty_(::isatty(STDERR_FILENO) != 0), t0_(Clock::now()) {}
  void run_done(std::size_t index, const std::string& name, const FlightResult& r) {
    ++done_;
    const double elapsed = std::chrono::duration<double>(Clock::now() - t0_).count();
    const double eta = elapsed / double(done_) * double(total_ - done_);
    if (tty_) {
      std::fprintf(stderr, "\rexperiment: %zu/%zu runs, %s elapsed, ETA %s   ", done_, total_,
                   clock_text(elapsed).c_str(), clock_text(eta).c_str());
      if (done_ == total_) std::fputc('\n', stderr);
    } else {
      std::fprintf(stderr, "experiment: run %zu/%zu %s: J_r %.4g m, J_omega %.4g rad/s%s (%s elapsed, ETA %s)\n",
                   index + 1, total_, name.c_str(), r.J_r, r.J_omega, r.finite ? "" : ", NOT FINITE",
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

struct Stat {
  double mean = 0, sd = 0, min = 0, max = 0;
  std::size_t n = 0;  // values; the sample standard deviation is defined for n >= 2 only
};

Stat stat(const std::vector<double>& v) {
  Stat s;
  s.n = v.size();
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
      const std::string base = o.out + "/" + run_name(rr.config, rr.alpha, rr.seed);
      FlightResult fr;
      // Each output is written to a temporary file and renamed onto its path when whole
      // (../common/output_file.hpp): an interrupted experiment never leaves a half-written file.
      try {
        std::unique_ptr<quadcopter::CsvWriter> log;
        if (logged) log = std::make_unique<quadcopter::CsvWriter>(base + ".csv");
        fr = fly(spec_for(rr.config, rr.alpha, rr.seed, o), log.get(), &err);
        if (log && err.empty()) {
          log->close();
          write_spectrum(base + ".spectrum.csv", fr);
        }
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(mu);
        if (first_error.empty()) first_error = std::string("--out: ") + e.what();
      }
      if (!err.empty()) {
        std::lock_guard<std::mutex> lock(mu);
        if (first_error.empty()) first_error = err;
      }
      fr.spectrum_f.clear();
      fr.spectrum_f.shrink_to_fit();
      fr.spectrum_mag.clear();
      fr.spectrum_mag.shrink_to_fit();
      if (progress) {
        std::lock_guard<std::mutex> lock(mu);
        progress->run_done(i, run_name(rr.config, rr.alpha, rr.seed), fr);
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
  using Json = nlohmann::ordered_json;
  const quadcopter::OscillationParams op;
  Json settings;
  settings["alphas"] = o.alphas;
  settings["seeds"] = o.seeds;
  settings["duration_s"] = runs.empty() ? o.duration : runs[0].result.duration_s;
  settings["gyro_noise"] = o.gyro_noise;
  settings["hf_cutoff_hz"] = o.hf_cutoff_hz;
  settings["rate_p0"] = o.rate_p0;
  const auto& dz = o.deadzone.dz;
  settings["deadzone"] = {{"n1_s", shortest_double(dz.hard.s)},
                          {"n2_s1", shortest_double(dz.cubic.s1)},
                          {"n2_a", shortest_double(dz.cubic.a)},
                          {"n3_s1", shortest_double(dz.smooth.s1)},
                          {"n3_s2", shortest_double(dz.smooth.s2)},
                          {"width", o.dz_width}};
  settings["protection"] = {{"sigma", o.protection.sigma},
                            {"e_sigma", o.protection.e_sigma},
                            {"box", o.protection.box},
                            {"cov_max_of_trace_p0", o.protection.cov_max}};
  settings["signal"] = {{"loop", o.signal.loop},
                        {"preset", o.signal.preset},
                        {"rate_hz", o.signal.rate_hz},
                        {"gyro_cutoff_hz", o.signal.gyro_cutoff_hz},
                        {"notch_hz", o.signal.notch_hz},
                        {"notch_bw_hz", o.signal.notch_bw_hz},
                        {"latency", o.signal.latency},
                        {"rate_control", o.signal.rate_control}};
  // Only when on, so that the summary of an experiment without it keeps its bytes.
  if (o.signal.gain_compression) settings["signal"]["gain_compression"] = true;
  settings["oscillation"] = {{"signal", "pitch-rate error (rate set-point - true pitch rate)"},
                             {"window_s", op.window_s},
                             {"overlap", op.overlap},
                             {"min_hz", op.min_hz},
                             {"floor_hz", op.floor_hz},
                             {"threshold", op.threshold},
                             {"sustain_s", op.sustain_s},
                             {"freq_tolerance_hz", op.freq_tolerance_hz}};
  if (!o.rcac_config.empty()) settings["rcac_config"] = o.rcac_config;
  Json list = Json::array();
  for (const auto& r : runs) {
    const auto& f = r.result;
    const auto& osc = f.oscillation;
    list.push_back({{"run", run_name(r.config, r.alpha, r.seed)},
                    {"config", kConfigurations[r.config].name},
                    {"alpha", r.alpha},
                    {"seed", r.seed},
                    {"J_r", f.J_r},
                    {"J_omega", f.J_omega},
                    {"hf_moment_ratio", f.hf_moment_ratio},
                    {"pitch_gain_drift", f.pitch_gain_drift},
                    {"pitch_gain_growth", f.pitch_gain_growth},
                    {"pitch_theta_final", {f.pitch_theta_final[0], f.pitch_theta_final[1]}},
                    {"oscillation",
                     {{"detected", osc.detected},
                      {"frequency_hz", osc.frequency_hz},
                      {"onset_s", osc.onset_s},
                      {"peak_to_floor", osc.peak_to_floor}}},
                    {"unplanned_touchdowns", f.unplanned_touchdowns},
                    {"finite", f.finite},
                    {"pitch_deadzone_width", f.pitch_deadzone_width >= 0.0 ? Json(f.pitch_deadzone_width) : Json(nullptr)},
                    {"fly", fly_arguments(spec_for(r.config, r.alpha, r.seed, o), o.rcac_config)}});
  }
  const auto stats = [](const std::vector<double>& v) {
    const Stat s = stat(v);
    // null: no sample standard deviation of fewer than two values (one seed).
    return Json{{"mean", s.mean}, {"sd", s.n > 1 ? Json(s.sd) : Json(nullptr)}, {"min", s.min}, {"max", s.max}};
  };
  Json aggregates = Json::array();
  for (double a : o.alphas)
    for (int c = 0; c < kNumConfigs; ++c) {
      const auto g = group(runs, c, a);
      Json j;
      j["config"] = kConfigurations[c].name;
      j["alpha"] = a;
      j["n"] = g.size();
      j["J_r"] = stats(column(g, [](const FlightResult& r) { return r.J_r; }));
      j["J_omega"] = stats(column(g, [](const FlightResult& r) { return r.J_omega; }));
      j["hf_moment_ratio"] = stats(column(g, [](const FlightResult& r) { return r.hf_moment_ratio; }));
      j["pitch_gain_drift"] = stats(column(g, [](const FlightResult& r) { return r.pitch_gain_drift; }));
      j["pitch_gain_growth"] = stats(column(g, [](const FlightResult& r) { return r.pitch_gain_growth; }));
      j["oscillating"] = oscillating(g, false).size();
      j["oscillation_frequency_hz"] = stats(oscillating(g, false));
      j["oscillation_onset_s"] = stats(oscillating(g, true));
      aggregates.push_back(j);
    }
  Json doc;
  doc["settings"] = settings;
  doc["runs"] = list;
  doc["aggregates"] = aggregates;
  return doc.dump(2) + "\n";
}

std::string summary_md(const std::vector<RunRecord>& runs, const ExperimentOptions& o) {
  std::ostringstream m;
  m << "| config | alpha | J_r [m] | J_omega [rad/s] | hf_moment_ratio | pitch_gain_drift | pitch_gain_growth "
       "| oscillating | osc. frequency [Hz] | osc. onset [s] |\n"
       "|---|---|---|---|---|---|---|---|---|---|\n";
  for (double a : o.alphas)
    for (int c = 0; c < kNumConfigs; ++c) {
      const auto g = group(runs, c, a);
      m << "| " << kConfigurations[c].name << " | " << std::fixed << std::setprecision(2) << a;
      for (const auto& v : {column(g, [](const FlightResult& r) { return r.J_r; }),
                            column(g, [](const FlightResult& r) { return r.J_omega; }),
                            column(g, [](const FlightResult& r) { return r.hf_moment_ratio; }),
                            column(g, [](const FlightResult& r) { return r.pitch_gain_drift; }),
                            column(g, [](const FlightResult& r) { return r.pitch_gain_growth; })}) {
        const Stat s = stat(v);
        m << " | " << std::setprecision(4) << s.mean << " ± ";
        if (s.n > 1)
          m << s.sd;
        else
          m << "–";  // one value: no sample standard deviation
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

std::string finish_options(ExperimentOptions& o, const std::string& width_flag) {
  {
    // The gyro path is validated once here, before anything is flown or written.
    vehicle::AttitudeControlParams<Scalar> ap;
    ap.gyro_cutoff_hz = Scalar(o.signal.gyro_cutoff_hz);
    ap.gyro_notch_hz = Scalar(o.signal.notch_hz);
    ap.gyro_notch_bandwidth_hz = Scalar(o.signal.notch_bw_hz);
    if (auto e = vehicle::AttitudeControl<Scalar>::validate(ap)) {
      const std::string p = e.parameter;
      return (p == "gyro_cutoff_hz" ? "--gyro-cutoff: " : "--gyro-notch: ") + std::string(e.message);
    }
  }
  if (!o.rcac_config.empty()) {
    if (!width_flag.empty()) return width_flag + ": not with --rcac-config (the file gives the widths)";
    try {
      o.rcac = quadcopter::read_rcac_config(o.rcac_config);
    } catch (const quadcopter::RcacConfigError& e) {
      return "--rcac-config: " + o.rcac_config + ": " + e.what();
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
    if (auto e = d.configure(p))
      return std::string("deadzone ") + to_string(k) + ": " + e.parameter + " " + e.message;
  }
  if (!o.merge.empty() && o.shards > 1) return "--merge and --shard exclude each other";
  if (std::filesystem::exists(o.out) && !std::filesystem::is_directory(o.out))
    return "--out: " + o.out + " exists and is not a folder";
  return "";
}

int run_and_write(const ExperimentOptions& o, const std::vector<std::string>& key) {
  const auto fail = [](const std::string& msg) {
    std::cerr << "quadcopter experiment: " << msg << "\n";
    return 1;
  };
  std::error_code ec;
  std::filesystem::create_directories(o.out, ec);
  if (ec) return fail("--out: cannot create " + o.out + ": " + ec.message());
  // The summaries' files are created now (as temporary files), so that an unwritable folder
  // fails before the flights, not after them.
  std::unique_ptr<rcac_examples::OutputFile> json_file, md_file;
  try {
    json_file = std::make_unique<rcac_examples::OutputFile>(o.out + "/summary.json");
    md_file = std::make_unique<rcac_examples::OutputFile>(o.out + "/summary.md");
  } catch (const std::exception& e) {
    return fail(std::string("--out: ") + e.what());
  }
  const std::size_t total = run_list(o).size();
  std::vector<RunRecord> runs;
  if (!o.merge.empty()) {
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
    if (!err.empty()) return fail(err);
  }
  try {
    rcac_examples::write_file(o.out + "/runs.json", runs_json(runs, total, o, key));
  } catch (const std::exception& e) {
    return fail(std::string("--out: ") + e.what());
  }
  bool finite = true;
  for (const auto& r : runs) finite = finite && r.result.finite;
  if (o.shards > 1) {
    // A shard writes no summary: its temporary summary files are removed (not committed).
    std::cerr << "experiment: shard " << o.shard << "/" << o.shards << ": " << runs.size()
              << " runs in " << o.out << "/runs.json (quadcopter experiment-merge combines the shards)\n";
    return finite ? 0 : 3;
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
    return fail(std::string("--out: ") + e.what());
  }
  std::cout << md;
  if (!finite) std::cerr << "experiment: a run produced a non-finite value (see summary.json)\n";
  return finite ? 0 : 3;
}

}  // namespace quadcopter::experiment
