// quadcopter program: reading, validating and writing the RCAC hyperparameter file, and its PX4
// parameter export (rcac_config.hpp; docs/tuning.md).
#include "rcac_config.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <vector>

#include "../common/output_file.hpp"
#include "rcac/autopilot/params_schema.hpp"
#include "rcac_config_impl.hpp"

namespace quadcopter {

namespace {

using Json = nlohmann::ordered_json;
namespace rv = rcac::vehicle;

constexpr const char* kFormat = "rcac-hyperparameters";
constexpr int kVersion = 1;
constexpr const char* kPx4Loops[4] = {"POS", "VEL", "ATT", "RAT"};
/// The loop and axis names of the document (the library's: rcac/autopilot/params_schema.hpp).
const char* loop_name(int loop) { return rv::kAdaptiveLoops[loop].name; }
const char* const* axes_of(int loop) { return rv::kAdaptiveLoops[loop].axes; }

[[noreturn]] void reject(const std::string& path, const std::string& message) {
  throw RcacConfigError(path, message);
}

std::string join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

std::string type_name(const Json& j) {
  if (j.is_boolean()) return "a boolean";
  if (j.is_number()) return "a number";
  if (j.is_string()) return "a string";
  if (j.is_array()) return "an array";
  if (j.is_object()) return "an object";
  return "null";
}

double number(const Json& j, const std::string& path) {
  if (!j.is_number()) reject(path, "must be a number, got " + type_name(j));
  const double v = j.get<double>();
  if (!std::isfinite(v)) reject(path, "must be finite");
  return v;
}

bool boolean(const Json& j, const std::string& path) {
  if (!j.is_boolean()) reject(path, "must be true or false, got " + type_name(j));
  return j.get<bool>();
}

int integer(const Json& j, const std::string& path) {
  if (!j.is_number_integer()) reject(path, "must be an integer, got " + type_name(j));
  const auto v = j.get<long long>();
  if (v < -1000000000LL || v > 1000000000LL) reject(path, "is out of range");
  return int(v);
}

std::string text(const Json& j, const std::string& path) {
  if (!j.is_string()) reject(path, "must be a string, got " + type_name(j));
  return j.get<std::string>();
}

/// A vector of exactly n numbers.
template <class V>
void vector(const Json& j, const std::string& path, V& out) {
  const auto n = std::size_t(out.size());
  if (!j.is_array()) reject(path, "must be an array of " + std::to_string(n) + " numbers, got " + type_name(j));
  if (j.size() != n)
    reject(path, "must have " + std::to_string(n) + " entries, got " + std::to_string(j.size()));
  for (std::size_t i = 0; i < n; ++i)
    out(Eigen::Index(i)) = number(j[i], path + "[" + std::to_string(i) + "]");
}

/// A vector of n bounds, each a number or null (infinite, with the sign `inf_sign`).
template <class V>
void bounds(const Json& j, const std::string& path, V& out, double inf_sign) {
  const auto n = std::size_t(out.size());
  if (!j.is_array())
    reject(path, "must be an array of " + std::to_string(n) + " numbers or nulls, got " + type_name(j));
  if (j.size() != n)
    reject(path, "must have " + std::to_string(n) + " entries, got " + std::to_string(j.size()));
  for (std::size_t i = 0; i < n; ++i)
    out(Eigen::Index(i)) = j[i].is_null() ? inf_sign * std::numeric_limits<double>::infinity()
                                          : number(j[i], path + "[" + std::to_string(i) + "]");
}

/// The library's name of a rejected parameter, as a place in the axis object.
std::string field_of(const std::string& part, const char* parameter) {
  return part + "." + parameter;
}

/// Every value of one axis through the library's own checks, in precision S. Each deadzone shape
/// is checked whichever is selected (a file keeps all three), the normalisation's mu and nu even
/// when its kind is none (as erf, the flown map).
template <class S, class Aug>
struct Rebind;
template <class S, class S0, rcac::RegressorKind K, int NF, bool FF, rcac::Kernel KK>
struct Rebind<S, rcac::control::RcacAugmentation<S0, K, NF, FF, KK>> {
  using type = rcac::control::RcacAugmentation<S, K, NF, FF>;  // S's own default kernel
};

template <class S, class AugD>
void check_axis(const typename AugD::Params& ad, const std::string& path, const char* precision) {
  using Aug = typename Rebind<S, AugD>::type;
  typename Aug::Params a;
  detail::cast_augmentation(a, ad);
  const auto fail = [&](const std::string& where, const rcac::ConfigError& e) {
    std::string msg = e.message;
    if (std::string(precision) == "float") msg += " (in single precision, as --float flies it)";
    reject(join(path, where), msg);
  };
  typename Aug::Updater updater;
  if (auto e = updater.configure(a.updater)) fail(field_of("updater", e.parameter), e);
  typename Aug::Regressor regressor;
  if (auto e = regressor.configure(a.regressor)) fail(field_of("regressor", e.parameter), e);
  rcac::HardDeadzone<S> hard;
  if (auto e = hard.configure(a.deadzone.hard)) fail(field_of("deadzone.n1", e.parameter), e);
  rcac::CubicDeadzone<S> cubic;
  if (auto e = cubic.configure(a.deadzone.cubic)) fail(field_of("deadzone.n2", e.parameter), e);
  rcac::SmoothDeadzone<S> smooth;
  if (auto e = smooth.configure(a.deadzone.smooth)) fail(field_of("deadzone.n3", e.parameter), e);
  typename rcac::Normalization<S>::Params np = a.normalization;
  if (np.kind == rcac::NormalizationKind::none) np.kind = rcac::NormalizationKind::erf;
  rcac::Normalization<S> norm;
  if (auto e = norm.configure(np)) fail(field_of("normalization", e.parameter), e);
  typename Aug::Params all_on = a;  // every protection's values, whether switched on or not
  all_on.protection.sigma_mod = all_on.protection.e_mod = true;
  all_on.protection.projection = all_on.protection.covariance_bound = true;
  Aug protected_one;
  if (auto e = protected_one.configure(all_on)) fail(e.parameter, e);
  Aug whole;  // anything the parts do not check on their own
  if (auto e = whole.configure(a)) fail(e.parameter, e);
}

template <class AugD>
void check_both(const typename AugD::Params& a, const std::string& path) {
  check_axis<double, AugD>(a, path, "double");
  check_axis<float, AugD>(a, path, "float");
}

/// Bit-for-bit equality (P0 = p I is written as the number p only when it is exactly that).
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

/// The names a file spells an enumeration's values with, for a message: "none, n1, n2 or n3".
template <class E>
std::string spellings(E) {
  const auto& table = enum_names(E{});
  std::string s;
  const std::size_t n = std::size(table);
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0) s += i + 1 == n ? " or " : ", ";
    s += rcac::to_alias(table[i].value);
  }
  return s;
}

/// A field of bounds b may hold an infinity (written null).
bool admits_infinity(const rcac::schema::Bounds& b) {
  return b.admits_plus_infinity() || b.admits_minus_infinity();
}

/// The infinity a null stands for in a field of bounds b (0 when b admits none): null is the file's
/// spelling of an infinite bound (JSON has no infinity).
double null_value(const rcac::schema::Bounds& b) {
  if (b.admits_plus_infinity()) return std::numeric_limits<double>::infinity();
  if (b.admits_minus_infinity()) return -std::numeric_limits<double>::infinity();
  return 0.0;
}

/// The visit of the library's description of AdaptiveParams (rcac/autopilot/params_schema.hpp)
/// that fills it from the document: each group is an object with exactly the group's keys (each
/// required, no other), each field a value of its type. What the file format adds to the
/// description: "dt": "loop" (the loop's period, resolve()), P0 as a number p (P0 = p I) or rows,
/// null for an infinite bound. The plausibility gate is not in the file format (a file's flight
/// has it off): its group is skipped and keeps the in-memory default.
class FileReader {
 public:
  FileReader(const Json& doc, RcacHyperparameters& h) : h_(h) {
    frames_.push_back(Frame{&doc, "", {"format", "version"}});
  }

  bool begin(const char* name) {
    const std::size_t depth = frames_.size() - 1;  // 0: the document, 1: a loop, 2: an axis
    if (depth == 2 && std::strcmp(name, "gate") == 0) return false;
    if (depth == 0) loop_ = index_in_loops(name);
    if (depth == 1) axis_ = index_in_axes(name);
    const Json& child = member(name);
    const std::string path = join(frames_.back().path, name);
    if (!child.is_object()) reject(path, "must be an object, got " + type_name(child));
    frames_.push_back(Frame{&child, path, {}});
    return true;
  }

  void end() {
    const Frame& f = frames_.back();
    for (auto it = f.json->begin(); it != f.json->end(); ++it)
      if (f.seen.count(it.key()) == 0) reject(join(f.path, it.key()), "unknown key");
    frames_.pop_back();
  }

  template <class T>
  void field(const char* name, T& value, const rcac::schema::Field& info) {
    const Json& j = member(name);
    const std::string path = join(frames_.back().path, name);
    if constexpr (std::is_same<T, bool>::value) {
      value = boolean(j, path);
    } else if constexpr (std::is_enum<T>::value) {
      const std::string s = text(j, path);
      if (!rcac::from_string(s.c_str(), value))
        reject(path, "must be " + spellings(value) + ", got \"" + s + "\"");
    } else if constexpr (std::is_integral<T>::value) {
      value = integer(j, path);
    } else if constexpr (std::is_floating_point<T>::value) {
      if (is_regressor_dt(name)) {
        read_dt(j, path, value);
      } else if (j.is_null() && admits_infinity(info.bounds)) {
        value = null_value(info.bounds);
      } else {
        value = number(j, path);
      }
    } else if (info.shape == rcac::schema::Shape::spd) {
      read_spd(j, path, value);
    } else if (admits_infinity(info.bounds)) {
      bounds(j, path, value, null_value(info.bounds) > 0 ? 1.0 : -1.0);
    } else {
      vector(j, path, value);
    }
  }

  /// The document's own keys not in the description are unknown.
  void finish() { end(); }

 private:
  struct Frame {
    const Json* json;
    std::string path;
    std::set<std::string> seen;
  };

  /// The member `name` of the current object (missing: rejected), marked as seen.
  const Json& member(const char* name) {
    Frame& f = frames_.back();
    f.seen.insert(name);
    if (!f.json->contains(name)) reject(join(f.path, name), "missing");
    return (*f.json)[name];
  }

  static std::size_t index_in_loops(const char* name) {
    for (std::size_t l = 0; l < 4; ++l)
      if (std::strcmp(rv::kAdaptiveLoops[l].name, name) == 0) return l;
    return 0;
  }
  std::size_t index_in_axes(const char* name) const {
    for (std::size_t i = 0; i < 3; ++i)
      if (std::strcmp(rv::kAdaptiveLoops[loop_].axes[i], name) == 0) return i;
    return 0;
  }

  /// The regressor's dt of an axis (document, loop, axis, "regressor"): "loop" or seconds.
  bool is_regressor_dt(const char* name) const {
    return frames_.size() == 4 && std::strcmp(name, "dt") == 0 &&
           frames_.back().path.size() >= 10 &&
           frames_.back().path.compare(frames_.back().path.size() - 10, 10, ".regressor") == 0;
  }

  void read_dt(const Json& j, const std::string& path, double& dt) {
    bool& from_loop = h_.dt_from_loop[loop_][axis_];
    if (j.is_string()) {
      if (j.get<std::string>() != "loop")
        reject(path, "must be \"loop\" or a number of seconds, got \"" + j.get<std::string>() + "\"");
      from_loop = true;
      dt = 0.0025;  // placeholder: resolve() sets the loop's period
    } else {
      if (!j.is_number()) reject(path, "must be \"loop\" or a number of seconds, got " + type_name(j));
      from_loop = false;
      dt = number(j, path);
    }
  }

  /// A symmetric positive definite matrix: a number p > 0 (p I) or its rows.
  template <class M>
  void read_spd(const Json& j, const std::string& path, M& m) {
    constexpr int n = M::RowsAtCompileTime;
    if constexpr (n != M::ColsAtCompileTime) {
      // Instantiated for every matrix field; the descriptions mark square ones only.
      throw std::logic_error(path + ": a symmetric positive definite field that is not square");
    } else if (j.is_number()) {
      const double v = number(j, path);
      if (!(v > 0)) reject(path, "must be > 0");
      m = v * M::Identity();
    } else if (j.is_array()) {
      if (j.size() != std::size_t(n))
        reject(path, "must be a number or " + std::to_string(n) + " rows of " + std::to_string(n) +
                         ", got " + std::to_string(j.size()) + " rows");
      for (int r = 0; r < n; ++r) {
        Eigen::Matrix<double, 1, n> row;
        vector(j[std::size_t(r)], path + "[" + std::to_string(r) + "]", row);
        m.row(r) = row;
      }
    } else {
      reject(path, "must be a number or an array of rows, got " + type_name(j));
    }
  }

  RcacHyperparameters& h_;
  std::vector<Frame> frames_;
  std::size_t loop_ = 0, axis_ = 0;
};

/// The visit of the same description that writes the document: the keys in the description's
/// order, enumerations by the file's spelling (rcac::to_alias: "n1" for the hard deadzone),
/// infinite bounds as null, P0 = p I as the number p (bit for bit) and any other P0 as its rows.
class FileWriter {
 public:
  FileWriter(Json& doc, const RcacHyperparameters& h) : h_(h) { stack_.push_back(&doc); }

  bool begin(const char* name) {
    const std::size_t depth = stack_.size() - 1;
    if (depth == 2 && std::strcmp(name, "gate") == 0) return false;
    if (depth == 0) ++loop_, axis_ = 0;
    if (depth == 1) ++axis_;
    Json& parent = *stack_.back();
    parent[name] = Json::object();
    stack_.push_back(&parent[name]);
    path_.push_back(name);
    return true;
  }
  void end() {
    stack_.pop_back();
    path_.pop_back();
  }

  template <class T>
  void field(const char* name, const T& value, const rcac::schema::Field& info) {
    Json& out = (*stack_.back())[name];
    if constexpr (std::is_same<T, bool>::value || std::is_integral<T>::value) {
      out = value;
    } else if constexpr (std::is_enum<T>::value) {
      out = rcac::to_alias(value);
    } else if constexpr (std::is_floating_point<T>::value) {
      const bool dt = stack_.size() == 4 && path_.back() == "regressor" && std::strcmp(name, "dt") == 0;
      if (dt && h_.dt_from_loop[loop_ - 1][axis_ - 1]) out = "loop";
      else out = number_or_null(double(value), info.bounds);
    } else if (info.shape == rcac::schema::Shape::spd && scalar_identity(value)) {
      out = Json(double(value(0, 0)));
    } else if (info.shape == rcac::schema::Shape::spd) {
      out = Json::array();
      for (Eigen::Index r = 0; r < value.rows(); ++r) out.push_back(entries(value.row(r), info.bounds));
    } else {
      out = entries(value, info.bounds);
    }
  }

 private:
  static Json number_or_null(double v, const rcac::schema::Bounds& b) {
    return !std::isfinite(v) && admits_infinity(b) ? Json(nullptr) : Json(v);
  }
  template <class V>
  static Json entries(const V& v, const rcac::schema::Bounds& b) {
    Json a = Json::array();
    for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(number_or_null(double(v(i)), b));
    return a;
  }
  template <class M>
  static bool scalar_identity(const M& m) {
    const double d = m(0, 0);
    for (Eigen::Index r = 0; r < m.rows(); ++r)
      for (Eigen::Index c = 0; c < m.cols(); ++c)
        if (!same_bits(double(m(r, c)), r == c ? d : 0.0)) return false;
    return true;
  }

  const RcacHyperparameters& h_;
  std::vector<Json*> stack_;
  std::vector<std::string> path_;
  std::size_t loop_ = 0, axis_ = 0;
};

using PosD = rv::PositionRcac<double>;
using VelD = rv::VelocityRcac<double>;
using AttD = rv::AttitudeRcac<double>;
using RatD = rv::RateRcac<double>;

/// f(loop index, loop name, axis index, axis name, params of that loop type, Aug tag)
template <class H, class F>
void for_each_axis(H& h, F&& f) {
  for (int l = 0; l < 4; ++l)
    for (std::size_t i = 0; i < 3; ++i) {
      const char* loop = loop_name(l);
      const char* axis = axes_of(l)[i];
      switch (l) {
        case 0: f(l, loop, i, axis, h.params.position[i], static_cast<PosD*>(nullptr)); break;
        case 1: f(l, loop, i, axis, h.params.velocity[i], static_cast<VelD*>(nullptr)); break;
        case 2: f(l, loop, i, axis, h.params.attitude[i], static_cast<AttD*>(nullptr)); break;
        default: f(l, loop, i, axis, h.params.rate[i], static_cast<RatD*>(nullptr)); break;
      }
    }
}

}  // namespace

std::shared_ptr<const RcacHyperparameters> default_rcac_config() {
  auto h = std::make_shared<RcacHyperparameters>();
  h->params = rv::default_adaptive_params(rv::AutopilotParams<double>{});
  for (auto& loop : h->dt_from_loop) loop = {{true, true, true}};
  return h;
}

std::shared_ptr<const RcacHyperparameters> with_paper_widths(const RcacHyperparameters& h) {
  auto out = std::make_shared<RcacHyperparameters>(h);
  const rcac::Deadzone<double>::Params paper{};  // the library's defaults: the paper's figures
  for (auto& a : out->params.rate) {
    const rcac::DeadzoneKind kind = a.deadzone.kind;
    a.deadzone = paper;
    a.deadzone.kind = kind;
  }
  return out;
}

std::shared_ptr<const RcacHyperparameters> parse_rcac_config(const std::string& text_in) {
  Json doc;
  try {
    doc = Json::parse(text_in);
  } catch (const Json::parse_error& e) {
    reject("", std::string("not valid JSON: ") + e.what());
  }
  if (!doc.is_object()) reject("", "must be an object, got " + type_name(doc));
  for (const char* key : {"format", "version"})
    if (!doc.contains(key)) reject(key, "missing");
  if (text(doc["format"], "format") != kFormat)
    reject("format", std::string("must be \"") + kFormat + "\"");
  if (integer(doc["version"], "version") != kVersion)
    reject("version", "must be " + std::to_string(kVersion) + " (the only version this program reads)");
  auto h = std::make_shared<RcacHyperparameters>();
  // The document's structure and types, through the library's description of the parameters.
  FileReader reader(doc, *h);
  describe(reader, h->params);
  reader.finish();
  // Each field in its documented bounds, named by its full path ("rate.pitch.updater.lambda").
  if (const auto bad = rcac::schema::validate(h->params)) reject(bad.path.c_str(), bad.error.message);
  // What the bounds cannot say (rules between fields, the float range): the library's configure().
  for_each_axis(*h, [&](int, const char* loop, std::size_t, const char* axis, auto& a, auto* tag) {
    using Aug = std::remove_pointer_t<decltype(tag)>;
    check_both<Aug>(a, std::string(loop) + "." + axis);
  });
  return h;
}

namespace {

/// The visit that lists every field of the file (the description without the gate, which the file
/// does not hold) with its path, type, unit, bounds, documentation and default (from `defaults`,
/// the written default document).
class SchemaWriter {
 public:
  SchemaWriter(Json& fields, const Json& defaults) : fields_(fields), defaults_(defaults) {}

  bool begin(const char* name) {
    if (path_.size() == 2 && std::strcmp(name, "gate") == 0) return false;
    path_.push_back(name);
    return true;
  }
  void end() { path_.pop_back(); }

  template <class T>
  void field(const char* name, const T& value, const rcac::schema::Field& info) {
    std::string path;
    const Json* d = &defaults_;
    for (const auto& p : path_) {
      path += p + ".";
      d = &(*d)[p];
    }
    path += name;
    Json f;
    f["path"] = path;
    f["type"] = rcac::schema::type_name<T>(info);
    if constexpr (rcac::schema::is_eigen<T>::value) f["size"] = Json::array({value.rows(), value.cols()});
    f["unit"] = info.unit;
    if constexpr (std::is_enum<T>::value) {
      // The spellings the file writes (the library's aliases where there are) and the other ones
      // it also reads (the canonical names).
      Json values = Json::array(), other = Json::object();
      for (const auto& e : enum_names(T{})) {
        values.push_back(rcac::to_alias(e.value));
        if (e.alias != nullptr) other[e.name] = e.alias;
      }
      f["values"] = values;
      f["also_accepted"] = other;
    } else if constexpr (!std::is_same<T, bool>::value) {
      const auto& b = info.bounds;
      f["min"] = std::isfinite(b.min) ? Json(b.min) : Json(nullptr);
      f["min_open"] = b.min_open;
      f["max"] = std::isfinite(b.max) ? Json(b.max) : Json(nullptr);
      f["max_open"] = b.max_open;
      f["bounds_message"] = b.message;
      f["null"] = admits_infinity(b) ? (b.admits_plus_infinity() ? "+inf" : "-inf") : "not allowed";
    }
    if (info.shape == rcac::schema::Shape::spd)
      f["shape"] = "symmetric positive definite; a number p > 0 stands for p I";
    if (path_.size() == 3 && path_.back() == "regressor" && std::strcmp(name, "dt") == 0)
      f["also"] = "\"loop\": the period of the loop at the flown rates";
    f["doc"] = info.doc;
    f["default"] = (*d)[name];
    fields_.push_back(f);
  }

 private:
  Json& fields_;
  const Json& defaults_;
  std::vector<std::string> path_;
};

}  // namespace

std::string rcac_config_schema_text() {
  const auto h = default_rcac_config();
  const Json defaults = Json::parse(rcac_config_text(*h));
  Json doc;
  doc["format"] = "rcac-hyperparameters-schema";
  doc["version"] = 1;
  doc["document"] = Json{{"format", kFormat}, {"version", kVersion}};
  doc["note"] =
      "every field of a hyperparameter file (--rcac-config): each key required, no other key; "
      "min/max null: unbounded on that side; each field is also checked by the library's "
      "configure() (rules between fields, the float range)";
  Json fields = Json::array();
  SchemaWriter writer(fields, defaults);
  describe(writer, h->params);
  doc["fields"] = fields;
  return doc.dump(2) + "\n";
}

std::shared_ptr<const RcacHyperparameters> read_rcac_config(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) reject("", "cannot read " + file);
  std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) reject("", "cannot read " + file);
  return parse_rcac_config(s);
}

std::string rcac_config_text(const RcacHyperparameters& h) {
  Json doc;
  doc["format"] = kFormat;
  doc["version"] = kVersion;
  FileWriter writer(doc, h);
  describe(writer, h.params);
  return doc.dump(2) + "\n";
}

namespace {

/// Every field of one augmentation (its description's order) with the bytes of its value: equal
/// bytes mean the same number (bit for bit), switch or kind.
template <class P>
std::vector<std::pair<std::string, std::string>> field_bytes(const P& a) {
  std::vector<std::pair<std::string, std::string>> out;
  rcac::schema::for_each_field(a, [&](const auto& path, const char*, const auto& value, const rcac::schema::Field&) {
    using T = std::remove_cv_t<std::remove_reference_t<decltype(value)>>;
    std::string bytes;
    if constexpr (rcac::schema::is_eigen<T>::value) {
      for (Eigen::Index i = 0; i < value.size(); ++i) {
        const double v = double(value.data()[i]);
        bytes.append(reinterpret_cast<const char*>(&v), sizeof v);
      }
    } else {
      bytes.assign(reinterpret_cast<const char*>(&value), sizeof value);
    }
    out.emplace_back(path.c_str(), std::move(bytes));
  });
  return out;
}

/// The rate loop's pitch axis: the axis whose deadzone the PX4 set holds (its per-vehicle
/// parameters, Px4Name::vehicle).
constexpr int kPx4VehicleLoop = 3;
constexpr std::size_t kPx4VehicleAxis = 1;

/// One line of a QGroundControl parameter file (vehicle 1, component 1, name, value, type) with
/// its place: the per-loop parameters of a loop are sorted by (order, entry index), the order of
/// the description breaking ties.
struct Px4Line {
  int order;
  long index;
  std::string text;
};

/// The value of one entry as a PX4 parameter: INT32 (type 6) for switches, enumerations (their
/// value) and integers; REAL32 (type 9) for numbers, in the shortest form that reads back to the
/// same float, an infinite bound as the largest float.
template <class T>
std::pair<std::string, int> px4_value(const T& v) {
  if constexpr (std::is_same<T, bool>::value) {
    return {v ? "1" : "0", 6};
  } else if constexpr (std::is_enum<T>::value) {
    return {std::to_string(long(v)), 6};
  } else if constexpr (std::is_integral<T>::value) {
    return {std::to_string(long(v)), 6};
  } else {
    const double big = double(std::numeric_limits<float>::max());
    const double x = std::isfinite(double(v)) ? double(v) : (v > 0 ? big : -big);
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, float(x));
    return {std::string(buf, r.ptr), 9};
  }
}

/// `pattern` with '#' replaced by `index`.
std::string px4_name(const char* pattern, long index) {
  std::string out;
  for (const char* c = pattern; *c != '\0'; ++c) out += *c == '#' ? std::to_string(index) : std::string(1, *c);
  return out;
}

/// The PX4 lines of augmentation `a`'s fields, walking its description: with `prefix`
/// ("MPC_RCAC_RAT_") the per-loop parameters (Px4Name::loop; without those that are the vehicle's
/// when `vehicle_axis_loop`), with an empty prefix the per-vehicle ones (Px4Name::vehicle).
template <class A>
std::vector<Px4Line> px4_lines(const A& a, const std::string& prefix, bool vehicle_axis_loop) {
  std::vector<Px4Line> lines;
  rcac::schema::for_each_field(a, [&](const auto& path, const char*, const auto& value, const rcac::schema::Field& f) {
    using T = std::remove_cv_t<std::remove_reference_t<decltype(value)>>;
    const char* suffix = nullptr;
    std::string head;
    if (prefix.empty()) {
      suffix = f.px4.vehicle;
      head = "MPC_RCAC_";
    } else if (f.px4.loop != nullptr && !(vehicle_axis_loop && f.px4.vehicle != nullptr)) {
      suffix = f.px4.loop;
      head = prefix;
    }
    if (suffix == nullptr) return;
    const auto add = [&](long index, const auto& entry) {
      const std::string name = head + px4_name(suffix, index + f.px4.first_index);
      if (name.size() > 16)
        throw std::logic_error("PX4 parameter name longer than 16: " + name + " (" + path.c_str() + ")");
      const auto v = px4_value(entry);
      lines.push_back({f.px4.order, index, "1\t1\t" + name + "\t" + v.first + "\t" + std::to_string(v.second) + "\n"});
    };
    if constexpr (rcac::schema::is_eigen<T>::value) {
      if (f.shape == rcac::schema::Shape::spd) {
        add(0, value(0, 0));  // c of c·I (px4_params_text refuses any other P0)
      } else {
        if (value.cols() != 1) throw std::logic_error(std::string("a PX4 parameter of a matrix: ") + path.c_str());
        for (Eigen::Index k = 0; k < value.size(); ++k) add(long(k), value(k));
      }
    } else {
      add(0, value);
    }
  });
  if (!prefix.empty())
    std::stable_sort(lines.begin(), lines.end(), [](const Px4Line& x, const Px4Line& y) {
      return x.order != y.order ? x.order < y.order : x.index < y.index;
    });
  return lines;
}

}  // namespace

std::string px4_params_text(const RcacHyperparameters& h) {
  std::string out =
      "# RCAC hyperparameters of the adaptive autopilot (quadcopter --write-px4-params)\n"
      "# MPC_RCAC_<LOOP>_<FIELD>, LOOP: POS (G_r) VEL (G_v) ATT (G_q) RAT (G_omega), one value\n"
      "# per loop; MPC_RCAC_DZ*: the deadzone of the rate loop's pitch axis (docs/tuning.md)\n"
      "#\n# Vehicle-Id\tComponent-Id\tName\tValue\tType\n";
  // Values that the PX4 set keeps once per loop: every axis must agree with the first.
  RcacHyperparameters copy = h;
  for_each_axis(copy, [&](int l, const char* loop, std::size_t i, const char* axis, auto& a, auto* tag) {
    using Aug = std::remove_pointer_t<decltype(tag)>;
    const std::string path = std::string(loop) + "." + axis;
    const bool dt_loop = h.dt_from_loop[std::size_t(l)][i];
    if (!dt_loop)
      reject(path + ".regressor.dt",
             "PX4 integrates over the loop's measured period: only \"loop\" can be exported");
    const bool vehicle_axis = l == kPx4VehicleLoop && i == kPx4VehicleAxis;
    if (!vehicle_axis && a.deadzone.kind != rcac::DeadzoneKind::none)
      reject(path + ".deadzone.kind",
             "the PX4 set has a deadzone on the rate loop's pitch axis only");
    const double d = a.updater.p0(0, 0);
    using M = typename Aug::Updater::Matrix;
    if (!(a.updater.p0 - d * M::Identity()).isZero(0.0))
      reject(path + ".updater.p0", "the PX4 set takes P0 = p0 I (a number), not a matrix");
    if (i == 0) return;
    // Compare the fields the PX4 set keeps per loop with the loop's first axis.
    // (G_r and G_q share a type, as do G_v and G_omega: the loop index picks the array.)
    const auto& first = [&]() -> const typename Aug::Params& {
      if constexpr (std::is_same<Aug, PosD>::value) return l == 0 ? copy.params.position[0] : copy.params.attitude[0];
      else return l == 1 ? copy.params.velocity[0] : copy.params.rate[0];
    }();
    const std::string other = std::string(loop) + "." + axes_of(l)[0];
    // Every field with a per-loop PX4 name (Px4Name::loop) but, on the pitch rate axis, those
    // the vehicle's parameters hold (its deadzone placement).
    std::vector<char> per_loop;
    rcac::schema::for_each_field(a, [&](const auto&, const char*, const auto&, const rcac::schema::Field& f) {
      per_loop.push_back(f.px4.loop != nullptr && !(vehicle_axis && f.px4.vehicle != nullptr));
    });
    const auto mine = field_bytes(a), theirs = field_bytes(first);
    for (std::size_t k = 0; k < mine.size(); ++k)
      if (per_loop[k] && mine[k].second != theirs[k].second)
        reject(path + "." + mine[k].first, "differs from " + other + " (the PX4 set keeps one value per loop)");
  });
  for_each_axis(copy, [&](int l, const char*, std::size_t i, const char*, auto& a, auto*) {
    if (i != 0) return;
    for (const auto& line : px4_lines(a, std::string("MPC_RCAC_") + kPx4Loops[l] + "_", l == kPx4VehicleLoop))
      out += line.text;
  });
  for (const auto& line : px4_lines(copy.params.rate[kPx4VehicleAxis], "", false)) out += line.text;
  return out;
}

void write_text_file(const std::string& file, const std::string& content) {
  if (file == "-") {
    if (std::fwrite(content.data(), 1, content.size(), stdout) != content.size() || std::fflush(stdout) != 0)
      throw std::runtime_error("write error on stdout");
    return;
  }
  rcac_examples::write_file(file, content);  // all or nothing (../common/output_file.hpp)
}

}  // namespace quadcopter
