// `quadcopter experiment`: the five configurations of docs/quadcopter.md section 3 on identical
// missions, noise and seeds, for each alpha and seed, one run per thread (docs/results.md).
// Also holds fly(), the one translation unit that instantiates the adaptive simulation.
#include "experiment.hpp"

#include <algorithm>
#include <atomic>
#include <cerrno>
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

namespace rcac::experiment {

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
  sp.command_latency = spec.latency;
  vehicle::AutopilotParams<Scalar> ap;
  vehicle::set_alpha(ap, Scalar(spec.alpha));
  ap.attitude.gyro_cutoff_hz = Scalar(spec.gyro_cutoff_hz);
  ap.attitude.gyro_notch_hz = Scalar(spec.gyro_notch_hz);
  ap.attitude.gyro_notch_bandwidth_hz = Scalar(spec.gyro_notch_bw_hz);
  auto sim = std::make_unique<Sim>();
  if (auto e = sim->configure(sp, ap)) return fail(e);
  vehicle::AdaptiveParams<Scalar> params =
      spec.override_params ? spec.params : vehicle::default_adaptive_params(ap);
  if (spec.rate_p0 > 0)
    for (auto& a : params.rate) a.updater.set_p0(Scalar(spec.rate_p0));
  if (!spec.adaptive) params.enable(false, false, false, false);
  vehicle::deadzone_on_pitch(params, spec.deadzone);
  if (auto e = vehicle::configure_adaptive(sim->autopilot(), params)) return fail(e);

  const auto mission = experiment_mission();
  const double T = spec.duration > 0 ? spec.duration : mission.duration() + 5.0;
  res.duration = T;
  sim->reset();
  const double period = sim->period();
  const long steps = long(std::llround(T / period));
  double sr = 0, sw = 0;
  std::vector<double> moment;
  moment.reserve(std::size_t(steps));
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
  s.alpha = alpha;
  s.seed = seed;
  s.gyro_noise = o.gyro_noise;
  s.duration = o.duration;
  s.hf_cutoff_hz = o.hf_cutoff_hz;
  s.log_every = o.log_every;
  s.rate_p0 = o.rate_p0;
  s.gyro_cutoff_hz = o.gyro_cutoff_hz;
  s.gyro_notch_hz = o.gyro_notch_hz;
  s.gyro_notch_bw_hz = o.gyro_notch_bw_hz;
  s.latency = o.latency;
  return s;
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

void write_log(const std::string& path, const FlightResult& r) {
  std::ofstream f(path);
  f << "t,x,y,z,x_sp,y_sp,z_sp,p,q,r,p_sp,q_sp,r_sp,L,M,N";
  const char* loops[4] = {"pos", "vel", "att", "rate"};
  const char* ax[3] = {"x", "y", "z"};
  const char* rax[3] = {"roll", "pitch", "yaw"};
  for (int l = 0; l < 4; ++l)
    for (int i = 0; i < 3; ++i) f << ",u_" << loops[l] << "_" << (l < 2 ? ax[i] : rax[i]);
  for (const char* name : quadcopter::kThetaColumns) f << ',' << name;
  f << "\n" << std::setprecision(7);
  for (const auto& s : r.log) {
    f << s.t;
    for (auto v : s.p) f << ',' << v;
    for (auto v : s.p_sp) f << ',' << v;
    for (auto v : s.w) f << ',' << v;
    for (auto v : s.w_sp) f << ',' << v;
    for (auto v : s.moment) f << ',' << v;
    for (auto v : s.adaptive) f << ',' << v;
    for (auto v : s.theta) f << ',' << v;
    f << '\n';
  }
}

void write_spectrum(const std::string& path, const FlightResult& r) {
  std::ofstream f(path);
  f << "f_hz,amplitude_nm\n" << std::setprecision(7);
  for (std::size_t i = 0; i < r.spectrum_f.size(); ++i)
    f << r.spectrum_f[i] << ',' << r.spectrum_mag[i] << '\n';
}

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

std::vector<RunRecord> run_experiment(const ExperimentOptions& o, std::string* error) {
  std::vector<RunRecord> runs;
  for (double a : o.alphas)
    for (int s = 1; s <= o.seeds; ++s)
      for (int c = 0; c < 5; ++c) {
        RunRecord r;
        r.config = c;
        r.alpha = a;
        r.seed = std::uint64_t(s);
        runs.push_back(r);
      }
  std::atomic<std::size_t> next{0};
  std::mutex mu;
  std::string first_error;
  const auto worker = [&] {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= runs.size()) return;
      RunRecord& rr = runs[i];
      std::string err;
      FlightResult fr = fly(spec_for(rr.config, rr.alpha, rr.seed, o), !o.out.empty(), &err);
      if (!err.empty()) {
        std::lock_guard<std::mutex> lock(mu);
        if (first_error.empty()) first_error = err;
      }
      if (!o.out.empty()) {
        const std::string base = o.out + "/" + run_name(rr.config, rr.alpha, rr.seed);
        write_log(base + ".csv", fr);
        write_spectrum(base + ".spectrum.csv", fr);
        fr.log.clear();
        fr.log.shrink_to_fit();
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

std::string summary_json(const std::vector<RunRecord>& runs, const ExperimentOptions& o) {
  std::ostringstream j;
  j << "{\n  \"settings\": {\"alphas\": [";
  for (std::size_t i = 0; i < o.alphas.size(); ++i) j << (i ? ", " : "") << num(o.alphas[i]);
  j << "], \"seeds\": " << o.seeds << ", \"duration_s\": " << num(runs.empty() ? o.duration : runs[0].result.duration)
    << ", \"gyro_noise\": " << num(o.gyro_noise) << ", \"hf_cutoff_hz\": " << num(o.hf_cutoff_hz) << ", \"rate_p0\": " << num(o.rate_p0)
    << ", \"signal_path\": {\"gyro_cutoff_hz\": " << num(o.gyro_cutoff_hz) << ", \"gyro_notch_hz\": " << num(o.gyro_notch_hz)
    << ", \"gyro_notch_bw_hz\": " << num(o.gyro_notch_bw_hz) << ", \"latency_periods\": " << o.latency << "}"
    << ", \"deadzone\": {\"n1_s\": " << num(double(o.deadzone.dz.hard.s))
    << ", \"n2_s1\": " << num(double(o.deadzone.dz.cubic.s1)) << ", \"n2_a\": " << num(double(o.deadzone.dz.cubic.a))
    << ", \"n3_s1\": " << num(double(o.deadzone.dz.smooth.s1)) << ", \"n3_s2\": " << num(double(o.deadzone.dz.smooth.s2))
    << "}},\n  \"runs\": [\n";
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const auto& r = runs[i];
    const auto& f = r.result;
    j << "    {\"run\": \"" << run_name(r.config, r.alpha, r.seed) << "\", \"config\": \"" << kConfigs[r.config]
      << "\", \"alpha\": " << num(r.alpha) << ", \"seed\": " << r.seed << ", \"J_r\": " << num(f.J_r)
      << ", \"J_omega\": " << num(f.J_omega) << ", \"hf_moment_ratio\": " << num(f.hf_moment_ratio)
      << ", \"pitch_gain_drift\": " << num(f.pitch_gain_drift)
      << ", \"pitch_gain_growth\": " << num(f.pitch_gain_growth) << ", \"pitch_theta_final\": ["
      << num(f.pitch_theta_final[0]) << ", " << num(f.pitch_theta_final[1]) << "], \"finite\": "
      << (f.finite ? "true" : "false") << "}" << (i + 1 < runs.size() ? "," : "") << "\n";
  }
  j << "  ],\n  \"aggregates\": [\n";
  bool first = true;
  for (double a : o.alphas)
    for (int c = 0; c < 5; ++c) {
      std::vector<double> jr, jw, hf, dr;
      for (const auto& r : runs)
        if (r.config == c && !(r.alpha < a) && !(r.alpha > a)) {
          jr.push_back(r.result.J_r);
          jw.push_back(r.result.J_omega);
          hf.push_back(r.result.hf_moment_ratio);
          dr.push_back(r.result.pitch_gain_drift);
        }
      const auto put = [&](const char* name, const std::vector<double>& v) {
        const Stat s = stat(v);
        j << ", \"" << name << "\": {\"mean\": " << num(s.mean) << ", \"sd\": " << num(s.sd)
          << ", \"min\": " << num(s.min) << ", \"max\": " << num(s.max) << "}";
      };
      j << (first ? "" : ",\n") << "    {\"config\": \"" << kConfigs[c] << "\", \"alpha\": " << num(a)
        << ", \"n\": " << jr.size();
      put("J_r", jr);
      put("J_omega", jw);
      put("hf_moment_ratio", hf);
      put("pitch_gain_drift", dr);
      j << "}";
      first = false;
    }
  j << "\n  ]\n}\n";
  return j.str();
}

std::string summary_md(const std::vector<RunRecord>& runs, const ExperimentOptions& o) {
  std::ostringstream m;
  m << "| config | alpha | J_r [m] | J_omega [rad/s] | hf_moment_ratio | pitch_gain_drift |\n"
       "|---|---|---|---|---|---|\n";
  for (double a : o.alphas)
    for (int c = 0; c < 5; ++c) {
      std::vector<double> v[4];
      for (const auto& r : runs)
        if (r.config == c && !(r.alpha < a) && !(r.alpha > a)) {
          v[0].push_back(r.result.J_r);
          v[1].push_back(r.result.J_omega);
          v[2].push_back(r.result.hf_moment_ratio);
          v[3].push_back(r.result.pitch_gain_drift);
        }
      m << "| " << kConfigs[c] << " | " << std::fixed << std::setprecision(2) << a;
      for (int k = 0; k < 4; ++k) {
        const Stat s = stat(v[k]);
        m << " | " << std::setprecision(4) << s.mean << " ± " << s.sd;
      }
      m << " |\n";
    }
  m << "\nmean ± sample standard deviation over " << o.seeds << " seed(s); gyro noise " << o.gyro_noise
    << " rad/s; HF cutoff " << o.hf_cutoff_hz << " Hz.\n";
  return m.str();
}

namespace {

bool parse_double(const char* s, double& out) {
  char* end = nullptr;
  errno = 0;
  out = std::strtod(s, &end);
  return end != s && *end == '\0' && errno == 0 && std::isfinite(out);
}

void usage(std::ostream& os) {
  os << "usage: quadcopter experiment --out DIR [--alpha A,B,...] [--seeds K] [--duration T]\n"
        "                             [--gyro-noise S] [--hf-cutoff HZ] [--threads N]\n"
        "                             [--n1-s S] [--n2-s1 S] [--n2-a A] [--n3-s1 S] [--n3-s2 S]\n"
        "                             [--log-every N] [--rate-p0 P]\n"
        "                             [--gyro-cutoff HZ] [--gyro-notch HZ,BW] [--latency N]\n";
}

}  // namespace

int experiment_main(int argc, char** argv) {
  ExperimentOptions o;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&]() -> const char* {
      if (i + 1 >= argc) {
        std::cerr << "experiment: " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    const auto dbl = [&](double lo) {
      const char* v = value();
      double x = 0;
      if (!parse_double(v, x) || x < lo) {
        std::cerr << "experiment: bad value for " << a << ": " << v << "\n";
        std::exit(2);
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
        if (!parse_double(part.c_str(), x) || x < 0) {
          std::cerr << "experiment: bad alpha '" << part << "'\n";
          return 2;
        }
        o.alphas.push_back(x);
      }
      if (o.alphas.empty()) return 2;
    } else if (a == "--seeds") {
      o.seeds = int(dbl(1));
    } else if (a == "--duration") {
      o.duration = dbl(0);
    } else if (a == "--gyro-noise") {
      o.gyro_noise = dbl(0);
    } else if (a == "--hf-cutoff") {
      o.hf_cutoff_hz = dbl(0);
    } else if (a == "--threads") {
      o.threads = int(dbl(1));
    } else if (a == "--log-every") {
      o.log_every = int(dbl(1));
    } else if (a == "--rate-p0") {
      o.rate_p0 = dbl(0);
    } else if (a == "--gyro-cutoff") {
      o.gyro_cutoff_hz = dbl(0);
    } else if (a == "--gyro-notch") {
      const std::string v = value();
      const auto comma = v.find(',');
      if (comma == std::string::npos || !parse_double(v.substr(0, comma).c_str(), o.gyro_notch_hz) ||
          !parse_double(v.substr(comma + 1).c_str(), o.gyro_notch_bw_hz) || o.gyro_notch_hz < 0) {
        std::cerr << "experiment: bad value for --gyro-notch: " << v << " (HZ,BW)\n";
        return 2;
      }
    } else if (a == "--latency") {
      const double d = dbl(0);
      if (d > vehicle::kMaxCommandLatency || std::floor(d) < d) {
        std::cerr << "experiment: bad value for --latency: must be a whole number of periods, 0..16\n";
        return 2;
      }
      o.latency = int(d);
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
    } else if (a == "-h" || a == "--help") {
      usage(std::cout);
      return 0;
    } else {
      std::cerr << "experiment: unknown option " << a << "\n";
      usage(std::cerr);
      return 2;
    }
  }
  if (o.out.empty()) {
    usage(std::cerr);
    return 2;
  }
  // Validate the deadzone parameters once, before flying anything.
  for (DeadzoneKind k : {DeadzoneKind::hard, DeadzoneKind::cubic, DeadzoneKind::smooth}) {
    Deadzone<Scalar>::Params p = o.deadzone.dz;
    p.kind = k;
    Deadzone<Scalar> d;
    if (auto e = d.configure(p)) {
      std::cerr << "experiment: deadzone " << to_string(k) << ": " << e.parameter << " " << e.message << "\n";
      return 2;
    }
  }
  if (!make_dir(o.out)) {
    std::cerr << "experiment: cannot create " << o.out << ": " << std::strerror(errno) << "\n";
    return 1;
  }
  std::cerr << "experiment: " << o.alphas.size() * std::size_t(o.seeds) * 5 << " runs on " << o.threads
            << " threads\n";
  std::string err;
  const auto runs = run_experiment(o, &err);
  if (!err.empty()) {
    std::cerr << "experiment: " << err << "\n";
    return 1;
  }
  std::ofstream(o.out + "/summary.json") << summary_json(runs, o);
  std::ofstream(o.out + "/summary.md") << summary_md(runs, o);
  std::cout << summary_md(runs, o);
  bool finite = true;
  for (const auto& r : runs) finite = finite && r.result.finite;
  if (!finite) std::cerr << "experiment: a run produced a non-finite value (see summary.json)\n";
  return finite ? 0 : 3;
}

}  // namespace rcac::experiment
