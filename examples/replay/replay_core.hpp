// rcac-replay (shared by its translation units): runs the RCAC updater over a CSV log of steps,
// so that hyperparameters can be tuned offline on flight data before flying.
//
//   rcac-replay [options] INPUT.csv|-
//
// INPUT (a file, or - for stdin): a header line naming the columns, then one row per step. The
// columns are matched by name, in any order: z, phi_0 … phi_{lθ−1} (lθ, from 1 to 12, is the number
// of phi_<i> columns), u_prev (the adaptive share of the control applied at the previous step:
// what the flown loop feeds back to the updater and what the retrospective cost uses, not the
// total control). A column of another name is refused unless --pass names it; such columns (e.g.
// a time stamp) are copied as text to the front of each output row. "nan" and "inf" are accepted as
// values (a sensor dropout) and are handled as the updater handles them. A row that cannot be read
// (ragged, an empty or non-numeric field, or the last line of a file that does not end with a new
// line: a log cut while written, whose last number may be incomplete) is reported with file:line;
// --bad-rows refuse (default) stops with exit status 2, skip skips it and counts it.
// OUTPUT (stdout or --output): a header, then per step the pass-through columns, u,
// theta_0 … theta_{lθ−1} (printed so that they round-trip) and status, what the step did
// (rcac::StepStatus: updated, warming_up, frozen, non_finite_input, numerical_guard). Nothing is
// written unless the whole replay succeeds (RowWriter). On stderr, one line of counts: rows, rows
// rejected (non_finite_input or numerical_guard: the gains were held), rows per status and, with
// --bad-rows skip, the rows skipped.
//
// The log is streamed: one row is read, replayed and written before the next is read, so memory
// does not grow with the log (docs/benchmarks.md, "rcac-replay"). The pieces:
//   LineReader   lines of a file or stdin, from a fixed buffer;
//   Columns      the header's names matched to the format's (match_columns());
//   RowReader    the data rows through the Columns, bad rows refused or skipped, file:line named;
//   RowWriter    buffered output rows (numbers, then a word), to a spool of stdout or an OutputFile;
//   SisoFormat   the row format above: its columns from the header, and the replay loop.
// The MIMO format (mimo_format.hpp) is a second format over the same reader and writer.
// A flight log (a folder of ulog2csv files, --rcac-config) is read by flight_log.hpp and replayed
// with the flown configuration by flown.hpp (docs/replay.md).
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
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
  std::vector<std::string> pass;     // --pass: input columns copied to the front of each output row
  std::string bad_rows = "refuse";  // --bad-rows: refuse or skip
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

/// Lines of a file (or stdin for "-"), read through one buffer that only grows for a line longer
/// than it. A line returned by next() stays valid until the following call.
class LineReader {
 public:
  explicit LineReader(const std::string& path) : path_(path == "-" ? "stdin" : path) {
    if (path == "-") {
      f_ = stdin;
    } else {
      if (rcac_examples::is_directory(path)) fail(path + ": is a folder, not a CSV log (a folder of ulog2csv files is a flight log: --rcac-config FILE LOOP.AXIS)");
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
  /// False when the line last returned by next() is the end of the input without its '\n': the
  /// file stops inside that line (a log cut while it was written), so its last field may be a cut
  /// number, which its text cannot show ("3.1" left of "3.14159" is a number).
  bool terminated() const { return terminated_; }

  /// The next line without its end of line ('\n' or "\r\n"); false at the end of the input.
  bool next(std::string_view& line) {
    for (;;) {
      const void* nl = std::memchr(buf_.data() + begin_, '\n', end_ - begin_);
      if (nl != nullptr) {
        const std::size_t at = static_cast<std::size_t>(static_cast<const char*>(nl) - buf_.data());
        line = std::string_view(buf_.data() + begin_, at - begin_);
        begin_ = at + 1;
        terminated_ = true;
        return finish(line);
      }
      if (eof_) {
        if (begin_ == end_) return false;
        line = std::string_view(buf_.data() + begin_, end_ - begin_);  // last line, no '\n'
        begin_ = end_;
        terminated_ = false;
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
  bool owned_ = false, eof_ = false, terminated_ = true;
  std::vector<char> buf_;
  std::size_t begin_ = 0, end_ = 0;
  long line_no_ = 0;
};

inline std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

/// The comma-separated fields of a line (views into it) into `out`, which is reused from row to row
/// (it only allocates when a line has more fields than any before).
inline void split(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  for (;;) {
    const std::size_t comma = line.find(',');
    out.push_back(line.substr(0, comma));
    if (comma == std::string_view::npos) return;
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

/// "phi_" followed by the decimal indices given (one for the SISO format, two for MIMO), e.g.
/// phi_3 or phi_1_2: the regressor columns, counted in the header to find lθ.
inline bool is_phi_name(std::string_view name, int indices) {
  if (name.substr(0, 4) != "phi_") return false;
  name.remove_prefix(4);
  for (int k = 0; k < indices; ++k) {
    std::size_t d = 0;
    while (d < name.size() && name[d] >= '0' && name[d] <= '9') ++d;
    if (d == 0) return false;
    name.remove_prefix(d);
    if (k + 1 < indices) {
      if (name.empty() || name.front() != '_') return false;
      name.remove_prefix(1);
    }
  }
  return name.empty();
}

/// How the fields of a row map onto the replay's numbers, from the header line: the header names
/// every column; each must be one of the format's names (in any order, each once) or one the user
/// passes through with --pass. Pass-through columns are copied, as text, to the front of each
/// output row in their order in the file.
struct Columns {
  std::vector<std::string> names;       // the format's names, canonical order (numbers[i] is names[i])
  std::vector<int> slot;                // per field of a row: i >= 0 numbers[i]; −1 − k pass column k
  std::vector<std::string> pass_names;  // the pass-through columns, in file order
  std::vector<std::string> header;      // the header's fields as read
  int fields() const { return static_cast<int>(slot.size()); }
  int numbers() const { return static_cast<int>(names.size()); }
};

inline std::string join(const std::vector<std::string>& v) {
  std::string t;
  for (const auto& s : v) t += (t.empty() ? "" : ", ") + s;
  return t;
}

/// The header's fields, trimmed.
inline std::vector<std::string> header_fields(std::string_view line) {
  std::vector<std::string_view> f;
  split(line, f);
  std::vector<std::string> out;
  for (auto v : f) out.emplace_back(trim(v));
  return out;
}

/// Matches the header against the format's names `expected` and the --pass names; refuses an
/// unknown, missing or repeated column with the names it expects.
inline Columns match_columns(const std::string& file, std::vector<std::string> header,
                             std::vector<std::string> expected, const std::vector<std::string>& pass) {
  Columns c;
  const std::string where = file + ":1: ";
  const std::string expect_text =
      "the columns are " + join(expected) + " (in any order; pass other columns through with --pass NAME)";
  for (const auto& p : pass) {
    if (std::find(expected.begin(), expected.end(), p) != expected.end())
      fail("--pass: '" + p + "' is an input column of the replay, not one to pass through");
    if (std::find(header.begin(), header.end(), p) == header.end())
      fail("--pass: no column '" + p + "' in the header of " + file);
  }
  std::vector<bool> seen(expected.size(), false);
  for (std::size_t f = 0; f < header.size(); ++f) {
    const std::string& h = header[f];
    if (std::find(header.begin(), header.begin() + static_cast<std::ptrdiff_t>(f), h) !=
        header.begin() + static_cast<std::ptrdiff_t>(f))
      fail(where + "column '" + h + "' appears twice");
    const auto e = std::find(expected.begin(), expected.end(), h);
    if (e != expected.end()) {
      const auto i = static_cast<std::size_t>(e - expected.begin());
      seen[i] = true;
      c.slot.push_back(static_cast<int>(i));
    } else if (std::find(pass.begin(), pass.end(), h) != pass.end()) {
      c.slot.push_back(-1 - static_cast<int>(c.pass_names.size()));
      c.pass_names.push_back(h);
    } else {
      fail(where + (h.empty() ? std::string("column ") + std::to_string(f + 1) + " has no name"
                              : "unknown column '" + h + "'") +
           "; " + expect_text);
    }
  }
  for (std::size_t i = 0; i < expected.size(); ++i)
    if (!seen[i]) fail(where + "no column '" + expected[i] + "'; " + expect_text);
  c.names = std::move(expected);
  c.header = std::move(header);
  return c;
}

/// What --bad-rows says to do with a row that cannot be read (ragged, an empty or non-numeric
/// field, the file cut inside its last line): refuse the log (exit 2, nothing written) or skip
/// the row and count it.
enum class BadRows { refuse, skip };

/// The data rows of a log through its Columns: next() gives each readable row's numbers (in the
/// format's order) and pass-through fields (views into the line, valid until the next call), and
/// deals with each unreadable row as --bad-rows says. Blank lines are not rows.
class RowReader {
 public:
  RowReader(LineReader& in, const Columns& columns, BadRows policy)
      : in_(in), columns_(columns), policy_(policy),
        values_(static_cast<std::size_t>(columns.numbers())),
        pass_(columns.pass_names.size()) {}

  bool next() {
    std::string_view line;
    gap_ = false;
    while (in_.next(line)) {
      if (trim(line).empty()) continue;
      if (read(line)) return true;
      // read() has refused (policy refuse: it does not return) or counted the row.
    }
    return false;
  }
  const double* values() const { return values_.data(); }
  const std::vector<std::string_view>& pass() const { return pass_; }
  long skipped() const { return skipped_; }
  /// True when rows were skipped between the previous row and this one: the log has a gap there,
  /// which the replay tells the updater of as the library handles a dropout (gap_step()).
  bool gap() const { return gap_; }

 private:
  bool read(std::string_view line) {
    split(line, fields_);
    const int n = static_cast<int>(fields_.size());
    if (!in_.terminated()) return bad("the file ends inside this line (no end of line after it: it was cut, and "
                                      "its last number may be incomplete)");
    if (n != columns_.fields())
      return bad(std::to_string(n) + " fields, expected " + std::to_string(columns_.fields()));
    for (int f = 0; f < n; ++f) {
      const int s = columns_.slot[static_cast<std::size_t>(f)];
      const std::string_view text = fields_[static_cast<std::size_t>(f)];
      if (s < 0) {
        pass_[static_cast<std::size_t>(-1 - s)] = trim(text);
        continue;
      }
      if (!parse_number(text, values_[static_cast<std::size_t>(s)])) {
        const std::string col = "column " + std::to_string(f + 1) + " (" +
                                columns_.header[static_cast<std::size_t>(f)] + ")";
        return bad(trim(text).empty() ? col + " is empty"
                                      : col + " is not a number: '" + std::string(trim(text)) + "'");
      }
    }
    return true;
  }
  bool bad(const std::string& why) {
    const std::string msg = in_.name() + ":" + std::to_string(in_.line_no()) + ": " + why;
    if (policy_ == BadRows::refuse) fail(msg + " (--bad-rows skip skips such rows)");
    ++skipped_;
    gap_ = true;
    // The first few skipped rows are named on stderr; the summary line counts them all.
    if (skipped_ <= kListed) std::cerr << "rcac-replay: skipped " << msg << "\n";
    if (skipped_ == kListed + 1) std::cerr << "rcac-replay: further bad rows are skipped without being listed\n";
    return false;
  }
  static constexpr long kListed = 10;
  LineReader& in_;
  const Columns& columns_;
  BadRows policy_;
  std::vector<std::string_view> fields_;
  std::vector<double> values_;
  std::vector<std::string_view> pass_;
  long skipped_ = 0;
  bool gap_ = false;
};

/// A gap in the log (rows skipped by --bad-rows skip) given to an updater as one step of non-finite
/// inputs, which is how the library takes a dropout: the target-filter history and the warm-up
/// restart, θ and P stay bit for bit as they were. Without it, the rows either side of the gap would
/// be paired in the retrospective cost as if consecutive. The step's result is not written or counted.
template <class Updater, class Z, class Phi, class U>
void gap_step(Updater& updater, Z z, Phi phi, U u_prev) {
  static_cast<void>(updater.step(z, phi, u_prev));
}

/// Output rows through a 64 KiB buffer. Nothing reaches the destination unless the whole replay
/// succeeds: to --output through an OutputFile renamed onto the path by finish() (an existing file
/// stays as it was on failure); to stdout through an unnamed temporary file (tmpfile(), removed by
/// the system however the program ends) copied to stdout by finish(). So a log refused at its last
/// row has written nothing anywhere, and memory stays constant (the spool is on disk).
class RowWriter {
 public:
  explicit RowWriter(const std::string& path) {
    if (!path.empty()) {
      try {
        file_ = std::make_unique<rcac_examples::OutputFile>(path);
      } catch (const std::exception& e) {
        fail(std::string("--output: ") + e.what());
      }
      f_ = file_->get();
    } else {
      f_ = std::tmpfile();
      if (f_ == nullptr) fail(std::string("cannot create a temporary file for stdout: ") + std::strerror(errno));
    }
    buf_.reserve(1 << 16);
  }
  ~RowWriter() {
    if (!file_ && f_ != nullptr) std::fclose(f_);
  }
  RowWriter(const RowWriter&) = delete;
  RowWriter& operator=(const RowWriter&) = delete;

  void text(std::string_view s) { buf_.append(s.data(), s.size()); }
  /// Shortest text that reads back to the same value (float or double).
  template <class Scalar>
  void number(Scalar v) {
    char tmp[40];
    const auto r = std::to_chars(tmp, tmp + sizeof tmp, v);
    buf_.append(tmp, r.ptr);
  }
  /// max_digits10 significant digits (%g), which read back to the same Scalar (the MIMO format's
  /// numbers, as it has always printed them).
  template <class Scalar>
  void number_digits(Scalar v) {
    char tmp[48];
    const int n = std::snprintf(tmp, sizeof tmp, "%.*g", std::numeric_limits<Scalar>::max_digits10,
                                static_cast<double>(v));
    buf_.append(tmp, static_cast<std::size_t>(n));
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
      return;
    }
    // Copy the spool to stdout.
    if (std::fflush(f_) != 0 || std::fseek(f_, 0, SEEK_SET) != 0) fail("write error on the temporary file for stdout");
    std::vector<char> chunk(1 << 16);
    for (;;) {
      const std::size_t got = std::fread(chunk.data(), 1, chunk.size(), f_);
      if (got > 0 && std::fwrite(chunk.data(), 1, got, stdout) != got) fail("write error on stdout");
      if (got < chunk.size()) break;
    }
    if (std::ferror(f_) != 0) fail("read error on the temporary file for stdout");
    if (std::fflush(stdout) != 0) fail("write error on stdout");
  }

 private:
  void flush() {
    if (std::fwrite(buf_.data(), 1, buf_.size(), f_) != buf_.size())
      fail(file_ ? "--output: write error on " + file_->path() : std::string("write error on the temporary file for stdout"));
    buf_.clear();
  }
  std::unique_ptr<rcac_examples::OutputFile> file_;
  std::FILE* f_ = nullptr;
  std::string buf_;
};

/// The pass-through columns' names, then the format's output names, as the output header.
inline void write_header(RowWriter& out, const Columns& c, const std::vector<std::string>& names) {
  bool first = true;
  for (const auto& n : c.pass_names) {
    out.text(first ? "" : ",");
    out.text(n);
    first = false;
  }
  for (const auto& n : names) {
    out.text(first ? "" : ",");
    out.text(n);
    first = false;
  }
  out.end_row();
}

/// The pass-through fields of the row just read, each followed by a comma (they lead the row).
inline void write_pass(RowWriter& out, const RowReader& rows) {
  for (const auto& p : rows.pass()) {
    out.text(p);
    out.text(",");
  }
}

/// How many rows ended with each rcac::StepStatus (indexed by its value).
struct Counts {
  long rows = 0;
  long skipped = -1;  // bad rows skipped (--bad-rows skip); −1: not skipping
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
    t += ")";
    if (skipped >= 0) t += ", " + std::to_string(skipped) + " bad rows skipped";
    return t;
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

/// The row format z, phi_0 … phi_{lθ−1}, u_prev (see the top of this file), its columns matched by
/// name in the header.
struct SisoFormat {
  int n_theta = 0;
  Columns columns;

  /// The format's input names for lθ gains, in canonical order.
  static std::vector<std::string> names(int n_theta) {
    std::vector<std::string> n{"z"};
    for (int i = 0; i < n_theta; ++i) n.push_back("phi_" + std::to_string(i));
    n.emplace_back("u_prev");
    return n;
  }

  /// Reads the header line: lθ is the number of phi_<i> columns (phi_0 … phi_{lθ−1}, 1 to 12),
  /// and every column must be one of the format's or a --pass column.
  static SisoFormat from_header(LineReader& in, const std::vector<std::string>& pass = {}) {
    std::string_view line;
    if (!in.next(line)) fail(in.name() + ": empty file (expected a header line)");
    std::vector<std::string> header = header_fields(line);
    const int n = static_cast<int>(
        std::count_if(header.begin(), header.end(), [](const std::string& h) { return is_phi_name(h, 1); }));
    if (n < 1 || n > kMaxTheta)
      fail(in.name() + ":1: header has " + std::to_string(n) +
           " phi_<i> columns; expected z, phi_0 .. phi_{n-1} (n = 1 to 12), u_prev");
    SisoFormat f;
    f.n_theta = n;
    f.columns = match_columns(in.name(), std::move(header), names(n), pass);
    return f;
  }

  template <class Scalar, int L, int NF>
  static Counts replay(const Options& o, const Columns& columns, LineReader& in, RowWriter& out) {
    rcac::Rcac<Scalar, L, NF> updater;
    check(updater.configure(make_config<Scalar, L, NF>(o)));
    const auto error_map = make_error_map<Scalar>(o);
    std::vector<std::string> out_names{"u"};
    for (int i = 0; i < L; ++i) out_names.push_back("theta_" + std::to_string(i));
    out_names.emplace_back("status");
    write_header(out, columns, out_names);
    Counts counts;
    RowReader rows(in, columns, o.bad_rows == "skip" ? BadRows::skip : BadRows::refuse);
    while (rows.next()) {
      const double* row = rows.values();
      constexpr Scalar nan = std::numeric_limits<Scalar>::quiet_NaN();
      if (rows.gap()) gap_step(updater, nan, Eigen::Matrix<Scalar, 1, L>::Constant(nan), nan);
      Eigen::Matrix<Scalar, 1, L> phi;
      for (int i = 0; i < L; ++i) phi(i) = to_scalar<Scalar>(row[i + 1]);
      const Scalar z = error_map(to_scalar<Scalar>(row[0]));
      const auto res = updater.step(z, phi, to_scalar<Scalar>(row[L + 1]));
      counts.add(res.status);
      write_pass(out, rows);
      out.number(res.u);
      for (int i = 0; i < L; ++i) {
        out.text(",");
        out.number(updater.theta()(i));
      }
      out.text(",");
      out.text(rcac::to_string(res.status));
      out.end_row();
    }
    if (o.bad_rows == "skip") counts.skipped = rows.skipped();
    if (counts.rows == 0) fail(in.name() + ": no data rows after the header");
    return counts;
  }
};

/// Reads a whole log with the streaming reader (the fuzz target's entry point); bad rows refused.
inline Log read_log(const std::string& path) {
  LineReader in(path);
  Log log;
  const SisoFormat format = SisoFormat::from_header(in);
  log.n_theta = format.n_theta;
  RowReader rows(in, format.columns, BadRows::refuse);
  while (rows.next())
    log.rows.emplace_back(rows.values(), rows.values() + format.columns.numbers());
  if (log.rows.empty()) fail(in.name() + ": no data rows after the header");
  return log;
}

template <class Scalar, int... Ls>
Counts dispatch(const Options& o, const SisoFormat& f, LineReader& in, RowWriter& out,
                std::integer_sequence<int, Ls...>) {
  Counts c;
  static_cast<void>(((Ls + 1 == f.n_theta
                          ? (c = SisoFormat::replay<Scalar, Ls + 1, kMaxFilter>(o, f.columns, in, out), true)
                          : false) ||
                     ...));
  return c;
}

Counts replay_float(const Options& o, const SisoFormat& f, LineReader& in, RowWriter& out);
Counts replay_double(const Options& o, const SisoFormat& f, LineReader& in, RowWriter& out);

}  // namespace rcac_replay
