// rcac-replay (shared by its translation units): runs the RCAC updater over a CSV log of steps,
// so that hyperparameters can be tuned offline on flight data before flying.
//
//   rcac-replay [options] INPUT.csv|-
//
// INPUT (a file, or - for stdin): a header line, then one row per step: z, phi_0 … phi_{lθ−1},
// u_prev (u_prev is the control applied at the previous step). lθ = columns − 2, from 1 to 12.
// "nan" and "inf" are accepted as values (a sensor dropout) and are handled as the updater handles
// them. OUTPUT (stdout or --output): a header, then per step u, theta_0 … theta_{lθ−1} (printed so
// that they round-trip) and status, what the step did (rcac::StepStatus: updated, warming_up,
// frozen, non_finite_input, numerical_guard). On stderr, one line of counts: rows, rows rejected
// (non_finite_input or numerical_guard: the gains were held) and rows per status.
//
// The log is streamed: one row is read, replayed and written before the next is read, so memory
// does not grow with the log (docs/benchmarks.md, "rcac-replay"). The pieces:
//   LineReader   lines of a file or stdin, from a fixed buffer;
//   parse_row()  one CSV line into numbers, with the line number in every error;
//   RowWriter    buffered output rows (numbers, then a word), to stdout or an OutputFile;
//   SisoFormat   the row format above: its columns from the header, and the replay loop.
// A second row format (another column layout, another updater) is one more struct like
// SisoFormat with its own header check and replay loop over the same reader and writer.
#pragma once

#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <limits>
#include <memory>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "../common/output_file.hpp"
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

inline constexpr int kMaxColumns = kMaxTheta + 2;

/// Lines of a file (or stdin for "-"), read through one buffer that only grows for a line longer
/// than it. A line returned by next() stays valid until the following call.
class LineReader {
 public:
  explicit LineReader(const std::string& path) : path_(path == "-" ? "stdin" : path) {
    if (path == "-") {
      f_ = stdin;
    } else {
      if (rcac_examples::is_directory(path)) fail(path + ": is a folder, not a CSV log");
      f_ = std::fopen(path.c_str(), "rb");
      if (f_ == nullptr) fail(path + ": cannot open file: " + std::strerror(errno));
      owned_ = true;
    }
    buf_.resize(1 << 20);
  }
  ~LineReader() {
    if (owned_) std::fclose(f_);
  }
  LineReader(const LineReader&) = delete;
  LineReader& operator=(const LineReader&) = delete;

  const std::string& name() const { return path_; }
  long line_no() const { return line_no_; }

  /// The next line without its end of line ('\n' or "\r\n"); false at the end of the input.
  bool next(std::string_view& line) {
    for (;;) {
      const void* nl = std::memchr(buf_.data() + begin_, '\n', end_ - begin_);
      if (nl != nullptr) {
        const std::size_t at = static_cast<std::size_t>(static_cast<const char*>(nl) - buf_.data());
        line = std::string_view(buf_.data() + begin_, at - begin_);
        begin_ = at + 1;
        return finish(line);
      }
      if (eof_) {
        if (begin_ == end_) return false;
        line = std::string_view(buf_.data() + begin_, end_ - begin_);  // last line, no '\n'
        begin_ = end_;
        return finish(line);
      }
      // Keep the partial line, grow the buffer if it fills it, and read more.
      std::memmove(buf_.data(), buf_.data() + begin_, end_ - begin_);
      end_ -= begin_;
      begin_ = 0;
      if (end_ == buf_.size()) buf_.resize(buf_.size() * 2);
      const std::size_t got = std::fread(buf_.data() + end_, 1, buf_.size() - end_, f_);
      if (got == 0) {
        if (std::ferror(f_) != 0) fail(path_ + ": read error");
        eof_ = true;
      }
      end_ += got;
    }
  }

 private:
  bool finish(std::string_view& line) {
    ++line_no_;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    return true;
  }
  std::string path_;
  std::FILE* f_ = nullptr;
  bool owned_ = false, eof_ = false;
  std::vector<char> buf_;
  std::size_t begin_ = 0, end_ = 0;
  long line_no_ = 0;
};

inline std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

/// The comma-separated fields of a line (views into it); returns how many there are (only the
/// first kMaxColumns + 1 are stored).
inline int split(std::string_view line, std::array<std::string_view, kMaxColumns + 1>& out) {
  int n = 0;
  for (;;) {
    const std::size_t comma = line.find(',');
    if (n <= kMaxColumns) out[static_cast<std::size_t>(n)] = line.substr(0, comma);
    ++n;
    if (comma == std::string_view::npos) return n;
    line.remove_prefix(comma + 1);
  }
}

/// A number as the updater takes it: decimal or "nan"/"inf" (a dropout), an optional sign,
/// surrounding blanks; out-of-range values are refused.
inline bool parse_number(std::string_view text, double& out) {
  std::string_view t = trim(text);
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  if (t.empty()) return false;
  const auto r = std::from_chars(t.data(), t.data() + t.size(), out);
  return r.ec == std::errc() && r.ptr == t.data() + t.size();
}

/// One data line into `columns` numbers; fails naming the line and column.
inline void parse_row(const LineReader& in, std::string_view line, int columns, double* values) {
  std::array<std::string_view, kMaxColumns + 1> f;
  const int n = split(line, f);
  const auto where = [&] { return in.name() + ":" + std::to_string(in.line_no()) + ": "; };
  if (n != columns) fail(where() + std::to_string(n) + " fields, expected " + std::to_string(columns));
  for (int c = 0; c < columns; ++c)
    if (!parse_number(f[static_cast<std::size_t>(c)], values[c]))
      fail(where() + "column " + std::to_string(c + 1) + " ('" +
           std::string(trim(f[static_cast<std::size_t>(c)])) + "') is not a number");
}

/// Output rows through a 64 KiB buffer, to stdout or to an OutputFile renamed onto the path by
/// finish() (so a failed replay leaves an existing output file as it was).
class RowWriter {
 public:
  explicit RowWriter(const std::string& path) {
    if (!path.empty()) {
      try {
        file_ = std::make_unique<rcac_examples::OutputFile>(path);
      } catch (const std::exception& e) {
        fail(std::string("--output: ") + e.what());
      }
    }
    f_ = file_ ? file_->get() : stdout;
    buf_.reserve(1 << 16);
  }
  void text(std::string_view s) { buf_.append(s.data(), s.size()); }
  /// Shortest text that reads back to the same value (float or double).
  template <class Scalar>
  void number(Scalar v) {
    char tmp[40];
    const auto r = std::to_chars(tmp, tmp + sizeof tmp, v);
    buf_.append(tmp, r.ptr);
  }
  void end_row() {
    buf_ += '\n';
    if (buf_.size() > (1u << 16) - 1024) flush();
  }
  void finish() {
    flush();
    if (file_) {
      try {
        file_->commit();
      } catch (const std::exception& e) {
        fail(std::string("--output: ") + e.what());
      }
    } else if (std::fflush(stdout) != 0) {
      fail("write error on stdout");
    }
  }

 private:
  void flush() {
    if (std::fwrite(buf_.data(), 1, buf_.size(), f_) != buf_.size())
      fail(file_ ? "--output: write error on " + file_->path() : std::string("write error on stdout"));
    buf_.clear();
  }
  std::unique_ptr<rcac_examples::OutputFile> file_;
  std::FILE* f_ = nullptr;
  std::string buf_;
};

/// How many rows ended with each rcac::StepStatus (indexed by its value).
struct Counts {
  long rows = 0;
  std::array<long, 8> by_status{};
  void add(rcac::StepStatus s) {
    ++rows;
    ++by_status[static_cast<std::size_t>(s)];
  }
  long rejected() const {
    return by_status[static_cast<std::size_t>(rcac::StepStatus::non_finite_input)] +
           by_status[static_cast<std::size_t>(rcac::StepStatus::numerical_guard)];
  }
  /// "N rows, R rejected (updated a, warming_up b, ...)": the statuses that occurred.
  std::string text() const {
    std::string t = std::to_string(rows) + " rows, " + std::to_string(rejected()) + " rejected (";
    bool first = true;
    for (std::size_t i = 0; i < by_status.size(); ++i)
      if (by_status[i] > 0) {
        t += (first ? "" : ", ") + std::string(rcac::to_string(static_cast<rcac::StepStatus>(i))) +
             " " + std::to_string(by_status[i]);
        first = false;
      }
    return t + ")";
  }
};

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
  // Either spelling ("hard" or the quadcopter program's "n1"): the library's name table.
  if (!rcac::from_string(o.deadzone.c_str(), dz.kind))
    fail("--deadzone: unknown deadzone '" + o.deadzone + "'");
  dz.hard.s = narrow<Scalar>(o.dz_s, "--dz-s");
  dz.cubic.s1 = narrow<Scalar>(o.dz_s1, "--dz-s1");
  dz.cubic.a = narrow<Scalar>(o.dz_a, "--dz-a");
  dz.smooth.s1 = narrow<Scalar>(o.dz_s1, "--dz-s1");
  dz.smooth.s2 = narrow<Scalar>(o.dz_s2, "--dz-s2");
  check(m.deadzone.configure(dz));
  typename rcac::Normalization<Scalar>::Params np;
  if (!rcac::from_string(o.normalize.c_str(), np.kind))
    fail("--normalize: unknown normalisation '" + o.normalize + "'");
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

/// The whole log in memory, for the fuzz target of the reader (tests/fuzz/fuzz_replay.cpp); the
/// program itself streams (SisoFormat::replay).
struct Log {
  int n_theta = 0;
  std::vector<std::vector<double>> rows;  // z, phi…, u_prev
};

/// The row format z, phi_0 … phi_{lθ−1}, u_prev (see the top of this file).
struct SisoFormat {
  int n_theta = 0;

  /// Reads and checks the header line.
  static SisoFormat from_header(LineReader& in) {
    std::string_view line;
    if (!in.next(line)) fail(in.name() + ": empty file (expected a header line)");
    std::array<std::string_view, kMaxColumns + 1> f;
    const int columns = split(line, f);
    if (columns < 3 || columns > kMaxColumns)
      fail(in.name() + ":1: header has " + std::to_string(columns) +
           " columns; expected z, 1 to 12 phi columns, u_prev");
    return SisoFormat{columns - 2};
  }

  template <class Scalar, int L, int NF>
  static Counts replay(const Options& o, LineReader& in, RowWriter& out) {
    rcac::Rcac<Scalar, L, NF> updater;
    check(updater.configure(make_config<Scalar, L, NF>(o)));
    const auto error_map = make_error_map<Scalar>(o);
    out.text("u");
    for (int i = 0; i < L; ++i) out.text(",theta_" + std::to_string(i));
    out.text(",status");
    out.end_row();
    Counts counts;
    std::string_view line;
    double row[static_cast<std::size_t>(L) + 2];
    while (in.next(line)) {
      if (trim(line).empty()) continue;
      parse_row(in, line, L + 2, row);
      Eigen::Matrix<Scalar, 1, L> phi;
      for (int i = 0; i < L; ++i) phi(i) = to_scalar<Scalar>(row[i + 1]);
      const Scalar z = error_map(to_scalar<Scalar>(row[0]));
      const auto res = updater.step(z, phi, to_scalar<Scalar>(row[L + 1]));
      counts.add(res.status);
      out.number(res.u);
      for (int i = 0; i < L; ++i) {
        out.text(",");
        out.number(updater.theta()(i));
      }
      out.text(",");
      out.text(rcac::to_string(res.status));
      out.end_row();
    }
    if (counts.rows == 0) fail(in.name() + ": no data rows after the header");
    return counts;
  }
};

/// Reads a whole log with the streaming reader (the fuzz target's entry point).
inline Log read_log(const std::string& path) {
  LineReader in(path);
  Log log;
  log.n_theta = SisoFormat::from_header(in).n_theta;
  const int columns = log.n_theta + 2;
  std::string_view line;
  while (in.next(line)) {
    if (trim(line).empty()) continue;
    std::vector<double> row(static_cast<std::size_t>(columns));
    parse_row(in, line, columns, row.data());
    log.rows.push_back(std::move(row));
  }
  if (log.rows.empty()) fail(in.name() + ": no data rows after the header");
  return log;
}

template <class Scalar, int... Ls>
Counts dispatch(const Options& o, const SisoFormat& f, LineReader& in, RowWriter& out,
                std::integer_sequence<int, Ls...>) {
  Counts c;
  static_cast<void>(((Ls + 1 == f.n_theta
                          ? (c = SisoFormat::replay<Scalar, Ls + 1, kMaxFilter>(o, in, out), true)
                          : false) ||
                     ...));
  return c;
}

Counts replay_float(const Options& o, const SisoFormat& f, LineReader& in, RowWriter& out);
Counts replay_double(const Options& o, const SisoFormat& f, LineReader& in, RowWriter& out);

}  // namespace rcac_replay
