// rcac-replay's MIMO row format (--lz LZ --lu LU): the MIMO updater (rcac/core/mimo_updater.hpp)
// over a CSV log, one row per step, streamed (one row read, replayed and written before the next).
//
//   input header:  z_0 … z_{LZ−1}, phi_<r>_<c> … (row-major: r = 0 … LU−1, c = 0 … lθ−1),
//                  u_prev_0 … u_prev_{LU−1}          (lθ from the number of phi columns)
//   output header: u_0 … u_{LU−1}, theta_0 … theta_{lθ−1}, status
//
// --filter gives n_f·LZ·LU numbers, tap by tap (N_1 first), each tap row-major; --rz, --ru a scalar
// (times the identity) or the whole matrix row-major; --p0 and --theta0 as in the SISO format. The
// error map (--deadzone, --normalize) is applied to every z entry. Sizes are compile-time in the
// library, so the tool carries a few: kMimoSizes below (every size is its own instantiation).
#pragma once

#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "replay_core.hpp"

namespace rcac_replay {

/// What --lz/--lu and the matrix-valued flags gave.
struct MimoOptions {
  int lz = 0, lu = 0;
  std::vector<double> rz{1.0}, ru{0.0};
};

/// The (l_z, l_u, lθ) the tool is built for: block PI and PID regressors (lθ = 2l_u, 3l_u) and the
/// shared PI regressor of two channels (lθ = 8).
#define RCAC_REPLAY_MIMO_SIZES(X) X(2, 2, 4) X(2, 2, 6) X(2, 2, 8) X(3, 3, 6) X(3, 3, 9)

inline std::string mimo_sizes_text() {
  std::string t;
#define RCAC_REPLAY_SIZE_TEXT(a, b, c) \
  t += std::string(t.empty() ? "" : ", ") + "(" #a "," #b "," #c ")";
  RCAC_REPLAY_MIMO_SIZES(RCAC_REPLAY_SIZE_TEXT)
#undef RCAC_REPLAY_SIZE_TEXT
  return t;
}

inline std::vector<std::string> mimo_split(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream ss(line);
  while (std::getline(ss, field, ',')) out.push_back(std::string(trim(field)));  // trim may return a view
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

/// The expected input header for these sizes.
inline std::vector<std::string> mimo_input_header(int lz, int lu, int n_theta) {
  std::vector<std::string> h;
  for (int i = 0; i < lz; ++i) h.push_back("z_" + std::to_string(i));
  for (int r = 0; r < lu; ++r)
    for (int c = 0; c < n_theta; ++c) h.push_back("phi_" + std::to_string(r) + "_" + std::to_string(c));
  for (int i = 0; i < lu; ++i) h.push_back("u_prev_" + std::to_string(i));
  return h;
}

/// lθ from the header line, which must name exactly the columns above.
inline int mimo_n_theta(const std::string& path, const std::string& line, int lz, int lu) {
  const auto f = mimo_split(line);
  const int columns = static_cast<int>(f.size());
  const int phi = columns - lz - lu;
  if (phi < lu || phi % lu != 0)
    fail(path + ":1: header has " + std::to_string(columns) + " columns; expected z_0..z_" + std::to_string(lz - 1) +
         ", " + std::to_string(lu) + " x ltheta phi_<row>_<col> columns, u_prev_0..u_prev_" + std::to_string(lu - 1));
  const int n_theta = phi / lu;
  const auto expect = mimo_input_header(lz, lu, n_theta);
  for (int c = 0; c < columns; ++c)
    if (f[static_cast<size_t>(c)] != expect[static_cast<size_t>(c)])
      fail(path + ":1: column " + std::to_string(c + 1) + " is '" + f[static_cast<size_t>(c)] + "', expected '" +
           expect[static_cast<size_t>(c)] + "'");
  return n_theta;
}

/// A square matrix flag: one value (times the identity) or n·n values row-major.
template <class Matrix>
void square_from(const std::vector<double>& v, int n, const char* flag, Matrix& m) {
  if (v.size() == 1) {
    m.setIdentity();
    m *= static_cast<typename Matrix::Scalar>(v[0]);
  } else if (v.size() == static_cast<size_t>(n * n)) {
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) m(i, j) = static_cast<typename Matrix::Scalar>(v[static_cast<size_t>(i * n + j)]);
  } else {
    fail(std::string(flag) + ": expected 1 or " + std::to_string(n * n) + " (row-major " + std::to_string(n) + "x" +
         std::to_string(n) + ") values, got " + std::to_string(v.size()));
  }
}

template <class Scalar, int LZ, int LU, int L, int NF>
typename rcac::MimoRcac<Scalar, LZ, LU, L, NF>::Config make_mimo_config(const Options& o, const MimoOptions& m) {
  typename rcac::MimoRcac<Scalar, LZ, LU, L, NF>::Config c;
  // P0 and theta0 as in the SISO format (make_config validates and fills them the same way).
  const auto siso = make_config<Scalar, L, 1>([&] {
    Options s = o;
    s.filter = {1.0};
    return s;
  }());
  c.p0 = siso.p0;
  c.theta0 = siso.theta0;
  square_from(m.rz, LZ, "--rz", c.rz);
  square_from(m.ru, LU, "--ru", c.ru);
  c.lambda = static_cast<Scalar>(o.lambda);
  const size_t tap = static_cast<size_t>(LZ * LU);
  if (o.filter.empty() || o.filter.size() % tap != 0 || o.filter.size() / tap > static_cast<size_t>(kMaxFilter))
    fail("--filter: expected n_f*" + std::to_string(LZ) + "*" + std::to_string(LU) + " values (n_f = 1 to " +
         std::to_string(kMaxFilter) + " taps, each row-major), got " + std::to_string(o.filter.size()));
  const int nf = static_cast<int>(o.filter.size() / tap);
  c.filter.setZero();
  for (int t = 0; t < nf; ++t)
    for (int i = 0; i < LZ; ++i)
      for (int j = 0; j < LU; ++j)
        c.tap(t + 1)(i, j) = static_cast<Scalar>(o.filter[static_cast<size_t>(t) * tap + static_cast<size_t>(i * LU + j)]);
  c.warmup = o.warmup < 0 ? nf : o.warmup;
  return c;
}

/// Replays the rows after the header; the missing taps up to kMaxFilter are zero (as in the SISO
/// format: the result is that of the shorter filter).
template <class Scalar, int LZ, int LU, int L>
void replay_mimo(const Options& o, const MimoOptions& m, std::istream& in, const std::string& path, std::ostream& out) {
  using R = rcac::MimoRcac<Scalar, LZ, LU, L, kMaxFilter>;
  R updater;
  check(updater.configure(make_mimo_config<Scalar, LZ, LU, L, kMaxFilter>(o, m)));
  const auto error_map = make_error_map<Scalar>(o);
  // The output header goes out with the first data row, so a log without one prints nothing.
  const auto header = [&] {
    for (int i = 0; i < LU; ++i) out << (i ? ",u_" : "u_") << i;
    for (int i = 0; i < L; ++i) out << ",theta_" << i;
    out << ",status\n";
  };
  constexpr int columns = LZ + LU * L + LU;
  char buf[64];
  const int digits = std::numeric_limits<Scalar>::max_digits10;
  const auto put = [&](Scalar v) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, static_cast<double>(v));
    out << buf;
  };
  std::string line;
  long line_no = 1, rows = 0;
  double row[rcac::detail::dim(columns)];
  while (std::getline(in, line)) {
    ++line_no;
    if (trim(line).empty()) continue;
    const auto f = mimo_split(line);
    const std::string where = path + ":" + std::to_string(line_no) + ": ";
    if (static_cast<int>(f.size()) != columns)
      fail(where + std::to_string(f.size()) + " fields, expected " + std::to_string(columns));
    for (int c = 0; c < columns; ++c)
      if (!parse_number(f[static_cast<size_t>(c)], row[c]))
        fail(where + "column " + std::to_string(c + 1) + " ('" + f[static_cast<size_t>(c)] + "') is not a number");
    typename R::ZVector z;
    typename R::Regressor phi;
    typename R::UVector u_prev;
    for (int i = 0; i < LZ; ++i) z(i) = error_map(static_cast<Scalar>(row[i]));
    for (int r = 0; r < LU; ++r)
      for (int c = 0; c < L; ++c) phi(r, c) = static_cast<Scalar>(row[LZ + r * L + c]);
    for (int i = 0; i < LU; ++i) u_prev(i) = static_cast<Scalar>(row[LZ + LU * L + i]);
    const auto res = updater.step(z, phi, u_prev);
    if (rows == 0) header();
    for (int i = 0; i < LU; ++i) {
      if (i) out << ",";
      put(res.u(i));
    }
    for (int i = 0; i < L; ++i) {
      out << ",";
      put(updater.theta()(i));
    }
    out << "," << rcac::to_string(res.status) << "\n";
    ++rows;
  }
  if (rows == 0) fail(path + ": no data rows after the header");
}

void replay_mimo_float(const Options& o, const MimoOptions& m, std::ostream& out);
void replay_mimo_double(const Options& o, const MimoOptions& m, std::ostream& out);

/// Opens the log, reads its header and runs the instantiation for (l_z, l_u, lθ).
template <class Scalar>
void replay_mimo_any(const Options& o, const MimoOptions& m, std::ostream& out) {
  std::ifstream file(o.input);
  if (!file) fail(o.input + ": cannot open file");
  std::string line;
  if (!std::getline(file, line)) fail(o.input + ": empty file (expected a header line)");
  const int n = mimo_n_theta(o.input, line, m.lz, m.lu);
  bool done = false;
#define RCAC_REPLAY_MIMO_CASE(a, b, c)                                        \
  if (!done && m.lz == a && m.lu == b && n == c) {                            \
    replay_mimo<Scalar, a, b, c>(o, m, file, o.input, out);                   \
    done = true;                                                              \
  }
  RCAC_REPLAY_MIMO_SIZES(RCAC_REPLAY_MIMO_CASE)
#undef RCAC_REPLAY_MIMO_CASE
  if (!done)
    fail("--lz " + std::to_string(m.lz) + " --lu " + std::to_string(m.lu) + " with ltheta = " + std::to_string(n) +
         " is not built into rcac-replay; sizes (lz,lu,ltheta): " + mimo_sizes_text());
}

}  // namespace rcac_replay
