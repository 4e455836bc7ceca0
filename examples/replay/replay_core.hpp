// rcac-replay (shared by its translation units): runs the RCAC updater over a CSV log of steps, so that hyperparameters can be tuned
// offline on flight data before flying.
//
//   rcac-replay [options] INPUT.csv
//
// INPUT: a header line, then one row per step: z, phi_0 … phi_{lθ−1}, u_prev (u_prev is the control
// applied at the previous step). lθ = columns − 2, from 1 to 12. "nan" and "inf" are accepted as
// values (a sensor dropout) and are handled as the updater handles them. OUTPUT (stdout or
// --output): a header, then u, theta_0 … theta_{lθ−1} per step, printed so that they round-trip.
#pragma once

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "rcac/rcac.hpp"

namespace rcac_replay {

inline constexpr int kMaxTheta = 12;
inline constexpr int kMaxFilter = 4;

struct Options {
  std::string input;
  std::string output;
  std::vector<double> p0{1.0};
  std::vector<double> theta0;
  double rz = 1.0;
  double ru = 0.0;
  double lambda = 1.0;
  std::vector<double> filter;
  int warmup = -1;  // -1: n_f
  bool single = false;
  std::string deadzone = "none";
  double dz_s = 0.02, dz_s1 = 0.02, dz_s2 = 0.05, dz_a = 1000.0;
  std::string normalize = "none";
  double mu = 1.0, nu = 1.0;
};

struct Log {
  int n_theta = 0;
  std::vector<std::vector<double>> rows;  // z, phi…, u_prev
};

/// Called by fail() instead of exiting when set (the fuzz target of tests/fuzz throws from it); it
/// must not return.
using FailHandler = void (*)(const std::string&);
inline FailHandler& fail_handler() {
  static FailHandler handler = nullptr;
  return handler;
}

[[noreturn]] inline void fail(const std::string& msg) {
  if (fail_handler() != nullptr) fail_handler()(msg);
  std::cerr << "rcac-replay: " << msg << "\n";
  std::exit(2);
}

inline std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream ss(line);
  while (std::getline(ss, field, ',')) out.push_back(field);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

inline std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

inline bool parse_number(const std::string& text, double& out) {
  const std::string t = trim(text);
  if (t.empty()) return false;
  errno = 0;
  char* end = nullptr;
  out = std::strtod(t.c_str(), &end);
  // ERANGE is also set for a subnormal (underflowing) value, which is a number: only overflow fails.
  return end == t.c_str() + t.size() && !(errno == ERANGE && std::isinf(out));
}

inline Log read_log(const std::string& path) {
  std::ifstream in(path);
  if (!in) fail(path + ": cannot open file");
  Log log;
  std::string line;
  if (!std::getline(in, line)) fail(path + ": empty file (expected a header line)");
  const auto header = split(line);
  const int columns = static_cast<int>(header.size());
  if (columns < 3 || columns > kMaxTheta + 2)
    fail(path + ":1: header has " + std::to_string(columns) + " columns; expected z, 1 to 12 phi columns, u_prev");
  log.n_theta = columns - 2;
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (trim(line).empty()) continue;
    const auto fields = split(line);
    if (static_cast<int>(fields.size()) != columns)
      fail(path + ":" + std::to_string(line_no) + ": " + std::to_string(fields.size()) + " fields, expected " +
           std::to_string(columns));
    std::vector<double> row(static_cast<size_t>(columns));
    for (size_t c = 0; c < fields.size(); ++c) {
      if (!parse_number(fields[c], row[c]))
        fail(path + ":" + std::to_string(line_no) + ": column " + std::to_string(c + 1) + " ('" + trim(fields[c]) +
             "') is not a number");
    }
    log.rows.push_back(std::move(row));
  }
  if (log.rows.empty()) fail(path + ": no data rows after the header");
  return log;
}

// v in Scalar, out-of-range values as ±inf (what the conversion instruction gives; in C++ converting
// a double beyond the float range is undefined, and the sanitizer build reports it).
template <class Scalar>
Scalar to_scalar(double v) {
  if (!(std::abs(v) > static_cast<double>(std::numeric_limits<Scalar>::max()))) return static_cast<Scalar>(v);
  return v > 0 ? std::numeric_limits<Scalar>::infinity() : -std::numeric_limits<Scalar>::infinity();
}

// A flag's value in Scalar: a nonzero value that rounds to 0 there (e.g. --ru 1e-46 with --float) is
// an error rather than a silent change of meaning (R_u = 0 is the one-row form).
template <class Scalar>
Scalar narrow(double v, const char* flag) {
  const Scalar s = to_scalar<Scalar>(v);
  if (std::fpclassify(v) != FP_ZERO && std::fpclassify(s) == FP_ZERO) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    fail(std::string(flag) + ": " + buf + " is nonzero but rounds to 0 in " +
         (sizeof(Scalar) == sizeof(float) ? "float" : "double"));
  }
  return s;
}

// Maps a rejected parameter of the library to the flag that set it.
inline std::string flag_for(const std::string& parameter) {
  if (parameter == "p0") return "--p0";
  if (parameter == "theta0") return "--theta0";
  if (parameter == "rz") return "--rz";
  if (parameter == "ru") return "--ru";
  if (parameter == "lambda") return "--lambda";
  if (parameter == "filter") return "--filter";
  if (parameter == "warmup") return "--warmup";
  if (parameter == "s") return "--dz-s";
  if (parameter == "s1") return "--dz-s1";
  if (parameter == "s2") return "--dz-s2";
  if (parameter == "a") return "--dz-a";
  if (parameter == "mu") return "--mu";
  if (parameter == "nu") return "--nu";
  return parameter;
}

inline void check(const rcac::ConfigError& err) {
  if (err) fail(flag_for(err.parameter) + ": " + err.message);
}

template <class Scalar>
struct ErrorMap {
  rcac::Deadzone<Scalar> deadzone;
  rcac::Normalization<Scalar> normalization;
  Scalar operator()(Scalar z) const { return normalization(deadzone(z)); }
};

template <class Scalar>
ErrorMap<Scalar> make_error_map(const Options& o) {
  ErrorMap<Scalar> m;
  typename rcac::Deadzone<Scalar>::Params dz;
  if (o.deadzone == "none") dz.kind = rcac::DeadzoneKind::none;
  else if (o.deadzone == "hard") dz.kind = rcac::DeadzoneKind::hard;
  else if (o.deadzone == "cubic") dz.kind = rcac::DeadzoneKind::cubic;
  else if (o.deadzone == "smooth") dz.kind = rcac::DeadzoneKind::smooth;
  dz.hard.s = narrow<Scalar>(o.dz_s, "--dz-s");
  dz.cubic.s1 = narrow<Scalar>(o.dz_s1, "--dz-s1");
  dz.cubic.a = narrow<Scalar>(o.dz_a, "--dz-a");
  dz.smooth.s1 = narrow<Scalar>(o.dz_s1, "--dz-s1");
  dz.smooth.s2 = narrow<Scalar>(o.dz_s2, "--dz-s2");
  check(m.deadzone.configure(dz));
  typename rcac::Normalization<Scalar>::Params np;
  if (o.normalize == "none") np.kind = rcac::NormalizationKind::none;
  else if (o.normalize == "rational") np.kind = rcac::NormalizationKind::rational;
  else if (o.normalize == "arctangent") np.kind = rcac::NormalizationKind::arctangent;
  else if (o.normalize == "algebraic") np.kind = rcac::NormalizationKind::algebraic;
  else if (o.normalize == "tanh") np.kind = rcac::NormalizationKind::tanh;
  else if (o.normalize == "erf") np.kind = rcac::NormalizationKind::erf;
  np.mu = narrow<Scalar>(o.mu, "--mu");
  np.nu = narrow<Scalar>(o.nu, "--nu");
  check(m.normalization.configure(np));
  return m;
}

// The updater is instantiated with kMaxFilter taps whatever --filter gives: the missing taps are
// N_i = 0, which contribute exact zeros to Φ_f and u_f, so the result is that of the shorter filter
// (the default warm-up stays the given n_f). This keeps the tool to 12 instantiations per scalar.
template <class Scalar, int L, int NF>
typename rcac::Rcac<Scalar, L, NF>::Config make_config(const Options& o) {
  typename rcac::Rcac<Scalar, L, NF>::Config c;
  const auto n = static_cast<size_t>(L);
  if (o.p0.size() == 1) {
    c.set_p0(narrow<Scalar>(o.p0[0], "--p0"));
  } else if (o.p0.size() == n) {
    c.p0.setZero();
    for (int i = 0; i < L; ++i) c.p0(i, i) = narrow<Scalar>(o.p0[static_cast<size_t>(i)], "--p0");
  } else if (o.p0.size() == n * n) {
    for (int i = 0; i < L; ++i)
      for (int j = 0; j < L; ++j) c.p0(i, j) = narrow<Scalar>(o.p0[static_cast<size_t>(i * L + j)], "--p0");
  } else {
    fail("--p0: expected 1, " + std::to_string(n) + " (diagonal) or " + std::to_string(n * n) +
         " (row-major matrix) values for " + std::to_string(L) + " gains, got " + std::to_string(o.p0.size()));
  }
  if (!o.theta0.empty()) {
    if (o.theta0.size() != n)
      fail("--theta0: expected " + std::to_string(n) + " values, got " + std::to_string(o.theta0.size()));
    for (int i = 0; i < L; ++i) c.theta0(i) = narrow<Scalar>(o.theta0[static_cast<size_t>(i)], "--theta0");
  }
  c.rz = narrow<Scalar>(o.rz, "--rz");
  c.ru = narrow<Scalar>(o.ru, "--ru");
  c.lambda = narrow<Scalar>(o.lambda, "--lambda");
  const int nf = static_cast<int>(o.filter.size());
  c.filter.setZero();
  for (int i = 0; i < nf; ++i) c.filter(i) = narrow<Scalar>(o.filter[static_cast<size_t>(i)], "--filter");
  c.warmup = o.warmup < 0 ? nf : o.warmup;
  return c;
}

template <class Scalar, int L, int NF>
void run(const Options& o, const Log& log, std::ostream& out) {
  rcac::Rcac<Scalar, L, NF> updater;
  check(updater.configure(make_config<Scalar, L, NF>(o)));
  const auto error_map = make_error_map<Scalar>(o);
  out << "u";
  for (int i = 0; i < L; ++i) out << ",theta_" << i;
  out << "\n";
  char buf[64];
  const int digits = std::numeric_limits<Scalar>::max_digits10;
  auto put = [&](Scalar v) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, static_cast<double>(v));
    out << buf;
  };
  for (const auto& row : log.rows) {
    Eigen::Matrix<Scalar, 1, L> phi;
    for (int i = 0; i < L; ++i) phi(i) = to_scalar<Scalar>(row[static_cast<size_t>(i + 1)]);
    const Scalar z = error_map(to_scalar<Scalar>(row[0]));
    const auto res = updater.step(z, phi, to_scalar<Scalar>(row.back()));
    put(res.u);
    for (int i = 0; i < L; ++i) {
      out << ",";
      put(updater.theta()(i));
    }
    out << "\n";
  }
}

template <class Scalar, int... Ls>
void dispatch(const Options& o, const Log& log, std::ostream& out, std::integer_sequence<int, Ls...>) {
  ((Ls + 1 == log.n_theta ? (run<Scalar, Ls + 1, kMaxFilter>(o, log, out), true) : false) || ...);
}

void replay_float(const Options& o, const Log& log, std::ostream& out);
void replay_double(const Options& o, const Log& log, std::ostream& out);

}  // namespace rcac_replay
