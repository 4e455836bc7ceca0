// rcac-replay's MIMO row format (--lz LZ --lu LU): the MIMO updater (rcac/core/mimo_updater.hpp)
// over a CSV log, one row per step, streamed (one row read, replayed and written before the next).
//
//   input header:  z_0 … z_{LZ−1}, phi_<r>_<c> … (r = 0 … LU−1, c = 0 … lθ−1),
//                  u_prev_0 … u_prev_{LU−1}   (lθ from the number of phi columns; matched by name,
//                  in any order; other columns only with --pass, copied to the front of the output)
//   output header: [pass-through columns,] u_0 … u_{LU−1}, theta_0 … theta_{lθ−1}, status
//
// Rows are read, refused or skipped (--bad-rows) and written as in the SISO format (replay_core.hpp).
// --filter gives n_f·LZ·LU numbers, tap by tap (N_1 first), each tap row-major; --rz, --ru a scalar
// (times the identity) or the whole matrix row-major; --p0 and --theta0 as in the SISO format. The
// error map (--deadzone, --normalize) is applied to every z entry. Sizes are compile-time in the
// library, so the tool carries a few instantiations (RCAC_REPLAY_MIMO_SIZES below, with up to
// kMaxFilter taps: the fast path); any other l_z, l_u, lθ or n_f runs on DynamicRcac
// (dynamic_updater.hpp), the same recursion with run-time sizes.
#pragma once

#include <algorithm>
#include <limits>
#include <string>
#include <vector>

#include "dynamic_updater.hpp"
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

/// The format's input names for these sizes, in canonical order.
inline std::vector<std::string> mimo_input_header(int lz, int lu, int n_theta) {
  std::vector<std::string> h;
  for (int i = 0; i < lz; ++i) h.push_back("z_" + std::to_string(i));
  for (int r = 0; r < lu; ++r)
    for (int c = 0; c < n_theta; ++c) h.push_back("phi_" + std::to_string(r) + "_" + std::to_string(c));
  for (int i = 0; i < lu; ++i) h.push_back("u_prev_" + std::to_string(i));
  return h;
}

/// The output names: u_0 … u_{LU−1}, theta_0 … theta_{lθ−1}, status.
inline std::vector<std::string> mimo_output_names(int lu, int n_theta) {
  std::vector<std::string> h;
  for (int i = 0; i < lu; ++i) h.push_back("u_" + std::to_string(i));
  for (int i = 0; i < n_theta; ++i) h.push_back("theta_" + std::to_string(i));
  h.emplace_back("status");
  return h;
}

/// The MIMO row format for --lz/--lu: lθ is the number of phi_<row>_<col> columns over l_u, and the
/// columns are matched by name (any order; other names only through --pass).
struct MimoFormat {
  int lz = 0, lu = 0, n_theta = 0;
  Columns columns;

  static MimoFormat from_header(LineReader& in, int lz, int lu, const std::vector<std::string>& pass = {}) {
    std::string_view line;
    if (!in.next(line)) fail(in.name() + ": empty file (expected a header line)");
    std::vector<std::string> header = header_fields(line);
    const int phi = static_cast<int>(
        std::count_if(header.begin(), header.end(), [](const std::string& h) { return is_phi_name(h, 2); }));
    if (phi < lu || phi % lu != 0)
      fail(in.name() + ":1: header has " + std::to_string(phi) + " phi_<row>_<col> columns; expected z_0..z_" +
           std::to_string(lz - 1) + ", " + std::to_string(lu) + " x ltheta phi_<row>_<col> columns (row 0.." +
           std::to_string(lu - 1) + "), u_prev_0..u_prev_" + std::to_string(lu - 1));
    MimoFormat f;
    f.lz = lz;
    f.lu = lu;
    f.n_theta = phi / lu;
    f.columns = match_columns(in.name(), std::move(header), mimo_input_header(lz, lu, f.n_theta), pass);
    return f;
  }
};

/// n_f from --filter: n_f·l_z·l_u values, n_f ≥ 1 (at most kMaxFilter for the compiled sizes; the
/// run-time-size updater takes any n_f).
inline int mimo_taps(const Options& o, int lz, int lu) {
  const size_t tap = static_cast<size_t>(lz) * static_cast<size_t>(lu);
  if (o.filter.empty() || o.filter.size() % tap != 0)
    fail("--filter: expected n_f*" + std::to_string(lz) + "*" + std::to_string(lu) +
         " values (n_f >= 1 taps, each row-major), got " + std::to_string(o.filter.size()));
  return static_cast<int>(o.filter.size() / tap);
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
  const int nf = mimo_taps(o, LZ, LU);  // at most NF: the caller chose this instantiation for it
  c.filter.setZero();
  for (int t = 0; t < nf; ++t)
    for (int i = 0; i < LZ; ++i)
      for (int j = 0; j < LU; ++j)
        c.tap(t + 1)(i, j) = static_cast<Scalar>(o.filter[static_cast<size_t>(t) * tap + static_cast<size_t>(i * LU + j)]);
  c.warmup = o.warmup < 0 ? nf : o.warmup;
  return c;
}

/// The rows after the header through `updater` (the compiled MimoRcac or the run-time-size
/// DynamicRcac), with z, phi and u_prev of the updater's sizes as the buffers: a gap left by a
/// skipped bad row is one step of NaN inputs (the library's dropout), each row's u, theta and
/// status are written after the passed-through columns, and the statuses counted.
template <class Scalar, class Updater, class ZVec, class PhiMat, class UVec>
Counts replay_mimo_rows(const Options& o, const MimoFormat& f, LineReader& in, RowWriter& out,
                        Updater& updater, ZVec& z, PhiMat& phi, UVec& u_prev) {
  const int LZ = static_cast<int>(z.size()), LU = static_cast<int>(u_prev.size());
  const int L = static_cast<int>(phi.cols());
  const auto error_map = make_error_map<Scalar>(o);
  write_header(out, f.columns, mimo_output_names(LU, L));
  Counts counts;
  RowReader rows(in, f.columns, o.bad_rows == "skip" ? BadRows::skip : BadRows::refuse);
  while (rows.next()) {
    const double* row = rows.values();
    constexpr Scalar nan = std::numeric_limits<Scalar>::quiet_NaN();
    if (rows.gap()) {
      z.setConstant(nan);
      phi.setConstant(nan);
      u_prev.setConstant(nan);
      gap_step(updater, z, phi, u_prev);
    }
    for (int i = 0; i < LZ; ++i) z(i) = error_map(to_scalar<Scalar>(row[i]));
    for (int r = 0; r < LU; ++r)
      for (int c = 0; c < L; ++c) phi(r, c) = to_scalar<Scalar>(row[LZ + r * L + c]);
    for (int i = 0; i < LU; ++i) u_prev(i) = to_scalar<Scalar>(row[LZ + LU * L + i]);
    const auto res = updater.step(z, phi, u_prev);
    counts.add(res.status);
    write_pass(out, rows);
    for (int i = 0; i < LU; ++i) {
      if (i > 0) out.text(",");
      out.number_digits(res.u(i));
    }
    for (int i = 0; i < L; ++i) {
      out.text(",");
      out.number_digits(updater.theta()(i));
    }
    out.text(",");
    out.text(rcac::to_string(res.status));
    out.end_row();
  }
  if (o.bad_rows == "skip") counts.skipped = rows.skipped();
  if (counts.rows == 0) fail(in.name() + ": no data rows after the header");
  return counts;
}

/// Replays the rows after the header with the compiled MimoRcac; the missing taps up to kMaxFilter
/// are zero (as in the SISO format: the result is that of the shorter filter).
template <class Scalar, int LZ, int LU, int L>
Counts replay_mimo(const Options& o, const MimoOptions& m, const MimoFormat& f, LineReader& in, RowWriter& out) {
  using R = rcac::MimoRcac<Scalar, LZ, LU, L, kMaxFilter>;
  R updater;
  check(updater.configure(make_mimo_config<Scalar, LZ, LU, L, kMaxFilter>(o, m)));
  typename R::ZVector z;
  typename R::Regressor phi;
  typename R::UVector u_prev;
  return replay_mimo_rows<Scalar>(o, f, in, out, updater, z, phi, u_prev);
}

/// The run-time-size updater's configuration from the flags, as make_mimo_config() reads them
/// (P₀ and θ₀ as in the SISO format, R_z and R_u one value times I or the matrix row-major).
template <class Scalar>
typename DynamicRcac<Scalar>::Config make_dynamic_config(const Options& o, const MimoOptions& m, int n) {
  using D = DynamicRcac<Scalar>;
  typename D::Config c;
  c.lz = m.lz;
  c.lu = m.lu;
  c.n = n;
  const auto un = static_cast<size_t>(n);
  c.p0 = D::Matrix::Zero(n, n);
  if (o.p0.size() == 1) {
    c.p0.diagonal().setConstant(narrow<Scalar>(o.p0[0], "--p0"));
  } else if (o.p0.size() == un) {
    for (int i = 0; i < n; ++i) c.p0(i, i) = narrow<Scalar>(o.p0[static_cast<size_t>(i)], "--p0");
  } else if (o.p0.size() == un * un) {
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) c.p0(i, j) = narrow<Scalar>(o.p0[static_cast<size_t>(i * n + j)], "--p0");
  } else {
    fail("--p0: expected 1, " + std::to_string(n) + " (diagonal) or " + std::to_string(un * un) +
         " (row-major matrix) values for " + std::to_string(n) + " gains, got " + std::to_string(o.p0.size()));
  }
  c.theta0 = D::Vector::Zero(n);
  if (!o.theta0.empty()) {
    if (o.theta0.size() != un)
      fail("--theta0: expected " + std::to_string(n) + " values, got " + std::to_string(o.theta0.size()));
    for (int i = 0; i < n; ++i) c.theta0(i) = narrow<Scalar>(o.theta0[static_cast<size_t>(i)], "--theta0");
  }
  c.rz = D::Matrix::Zero(m.lz, m.lz);
  c.ru = D::Matrix::Zero(m.lu, m.lu);
  square_from(m.rz, m.lz, "--rz", c.rz);
  square_from(m.ru, m.lu, "--ru", c.ru);
  c.lambda = to_scalar<Scalar>(o.lambda);
  const int nf = mimo_taps(o, m.lz, m.lu);
  const size_t tap = static_cast<size_t>(m.lz) * static_cast<size_t>(m.lu);
  for (int t = 0; t < nf; ++t) {
    typename D::Matrix N(m.lz, m.lu);
    for (int i = 0; i < m.lz; ++i)
      for (int j = 0; j < m.lu; ++j)
        N(i, j) = to_scalar<Scalar>(o.filter[static_cast<size_t>(t) * tap + static_cast<size_t>(i * m.lu + j)]);
    c.taps.push_back(N);
  }
  c.warmup = o.warmup < 0 ? nf : o.warmup;
  return c;
}

/// Replays the rows after the header with the run-time-size updater (DynamicRcac): the sizes the
/// tool has no compiled instantiation for. Rows, output and counts as replay_mimo().
template <class Scalar>
Counts replay_mimo_dynamic(const Options& o, const MimoOptions& m, const MimoFormat& f, LineReader& in,
                           RowWriter& out) {
  using D = DynamicRcac<Scalar>;
  const int LZ = m.lz, LU = m.lu, L = f.n_theta;
  D updater;
  check(updater.configure(make_dynamic_config<Scalar>(o, m, L)));
  typename D::Vector z(LZ), u_prev(LU);
  typename D::Matrix phi(LU, L);
  return replay_mimo_rows<Scalar>(o, f, in, out, updater, z, phi, u_prev);
}

Counts replay_mimo_float(const Options& o, const MimoOptions& m, const MimoFormat& f, LineReader& in, RowWriter& out);
Counts replay_mimo_double(const Options& o, const MimoOptions& m, const MimoFormat& f, LineReader& in, RowWriter& out);

/// The compiled instantiation for (l_z, l_u, lθ) when there is one and n_f ≤ kMaxFilter (the fast
/// path), else the run-time-size updater.
template <class Scalar>
Counts replay_mimo_any(const Options& o, const MimoOptions& m, const MimoFormat& f, LineReader& in, RowWriter& out) {
  const int nf = mimo_taps(o, m.lz, m.lu);
#define RCAC_REPLAY_MIMO_CASE(a, b, c)                                     \
  if (nf <= kMaxFilter && m.lz == a && m.lu == b && f.n_theta == c)        \
    return replay_mimo<Scalar, a, b, c>(o, m, f, in, out);
  RCAC_REPLAY_MIMO_SIZES(RCAC_REPLAY_MIMO_CASE)
#undef RCAC_REPLAY_MIMO_CASE
  return replay_mimo_dynamic<Scalar>(o, m, f, in, out);
}

}  // namespace rcac_replay
