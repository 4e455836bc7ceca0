// quadcopter program: reading, validating and writing the RCAC hyperparameter file, and its PX4
// parameter export (rcac_config.hpp; docs/tuning.md).
#include "rcac_config.hpp"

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
#include "rcac_config_impl.hpp"

namespace quadcopter {

namespace {

using Json = nlohmann::ordered_json;
namespace rv = rcac::vehicle;

constexpr const char* kFormat = "rcac-hyperparameters";
constexpr int kVersion = 1;
constexpr const char* kLoops[4] = {"position", "velocity", "attitude", "rate"};
constexpr const char* kLinearAxes[3] = {"x", "y", "z"};
constexpr const char* kAngularAxes[3] = {"roll", "pitch", "yaw"};
constexpr const char* kPx4Loops[4] = {"POS", "VEL", "ATT", "RAT"};
const char* const* axes_of(int loop) { return loop < 2 ? kLinearAxes : kAngularAxes; }

const char* deadzone_name(rcac::DeadzoneKind k) {
  switch (k) {
    case rcac::DeadzoneKind::none: return "none";
    case rcac::DeadzoneKind::hard: return "n1";
    case rcac::DeadzoneKind::cubic: return "n2";
    case rcac::DeadzoneKind::smooth: return "n3";
  }
  return "none";
}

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

/// An object with exactly the keys `keys` (each must be there, no other).
const Json& object(const Json& j, const std::string& path, std::initializer_list<const char*> keys) {
  if (!j.is_object()) reject(path, "must be an object, got " + type_name(j));
  std::set<std::string> allowed;
  for (const char* k : keys) {
    allowed.insert(k);
    if (!j.contains(k)) reject(join(path, k), "missing");
  }
  for (auto it = j.begin(); it != j.end(); ++it)
    if (allowed.count(it.key()) == 0) reject(join(path, it.key()), "unknown key");
  return j;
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

template <class Aug>
void read_axis(const Json& j, const std::string& path, typename Aug::Params& a, bool& dt_loop) {
  using M = typename Aug::Updater::Matrix;
  constexpr int n = Aug::n_theta;
  object(j, path, {"enabled", "updater", "regressor", "deadzone", "normalization", "protection"});
  a.enabled = boolean(j["enabled"], join(path, "enabled"));

  const std::string up = join(path, "updater");
  const Json& u = object(j["updater"], up, {"p0", "theta0", "rz", "ru", "lambda", "filter", "warmup"});
  const Json& p0 = u["p0"];
  if (p0.is_number()) {
    const double v = number(p0, join(up, "p0"));
    if (!(v > 0)) reject(join(up, "p0"), "must be > 0");
    a.updater.p0 = v * M::Identity();
  } else if (p0.is_array()) {
    if (p0.size() != std::size_t(n))
      reject(join(up, "p0"), "must be a number or " + std::to_string(n) + " rows of " +
                                 std::to_string(n) + ", got " + std::to_string(p0.size()) + " rows");
    for (int r = 0; r < n; ++r) {
      Eigen::Matrix<double, 1, n> row;
      vector(p0[std::size_t(r)], join(up, "p0") + "[" + std::to_string(r) + "]", row);
      a.updater.p0.row(r) = row;
    }
  } else {
    reject(join(up, "p0"), "must be a number or an array of rows, got " + type_name(p0));
  }
  vector(u["theta0"], join(up, "theta0"), a.updater.theta0);
  a.updater.rz = number(u["rz"], join(up, "rz"));
  a.updater.ru = number(u["ru"], join(up, "ru"));
  a.updater.lambda = number(u["lambda"], join(up, "lambda"));
  vector(u["filter"], join(up, "filter"), a.updater.filter);
  a.updater.warmup = integer(u["warmup"], join(up, "warmup"));

  const std::string rp = join(path, "regressor");
  const Json& r = object(j["regressor"], rp, {"dt", "integrator_limit"});
  if (r["dt"].is_string()) {
    if (r["dt"].get<std::string>() != "loop")
      reject(join(rp, "dt"), "must be \"loop\" or a number of seconds, got \"" +
                                 r["dt"].get<std::string>() + "\"");
    dt_loop = true;
    a.regressor.dt = 0.0025;  // placeholder: resolve() sets the loop's period
  } else {
    if (!r["dt"].is_number())
      reject(join(rp, "dt"), "must be \"loop\" or a number of seconds, got " + type_name(r["dt"]));
    dt_loop = false;
    a.regressor.dt = number(r["dt"], join(rp, "dt"));
  }
  a.regressor.integrator_limit = number(r["integrator_limit"], join(rp, "integrator_limit"));

  const std::string dp = join(path, "deadzone");
  const Json& d = object(j["deadzone"], dp, {"kind", "in_cost", "in_regressor", "n1", "n2", "n3"});
  const std::string kind = text(d["kind"], join(dp, "kind"));
  if (kind == "none") a.deadzone.kind = rcac::DeadzoneKind::none;
  else if (kind == "n1") a.deadzone.kind = rcac::DeadzoneKind::hard;
  else if (kind == "n2") a.deadzone.kind = rcac::DeadzoneKind::cubic;
  else if (kind == "n3") a.deadzone.kind = rcac::DeadzoneKind::smooth;
  else reject(join(dp, "kind"), "must be none, n1, n2 or n3, got \"" + kind + "\"");
  a.deadzone_in_cost = boolean(d["in_cost"], join(dp, "in_cost"));
  a.deadzone_in_regressor = boolean(d["in_regressor"], join(dp, "in_regressor"));
  const Json& n1 = object(d["n1"], join(dp, "n1"), {"s"});
  a.deadzone.hard.s = number(n1["s"], join(dp, "n1.s"));
  const Json& n2 = object(d["n2"], join(dp, "n2"), {"s1", "a"});
  a.deadzone.cubic.s1 = number(n2["s1"], join(dp, "n2.s1"));
  a.deadzone.cubic.a = number(n2["a"], join(dp, "n2.a"));
  const Json& n3 = object(d["n3"], join(dp, "n3"), {"s1", "s2"});
  a.deadzone.smooth.s1 = number(n3["s1"], join(dp, "n3.s1"));
  a.deadzone.smooth.s2 = number(n3["s2"], join(dp, "n3.s2"));

  const std::string np = join(path, "normalization");
  const Json& g = object(j["normalization"], np, {"kind", "mu", "nu"});
  const std::string nk = text(g["kind"], join(np, "kind"));
  bool known = false;
  for (auto k : {rcac::NormalizationKind::none, rcac::NormalizationKind::rational,
                 rcac::NormalizationKind::arctangent, rcac::NormalizationKind::algebraic,
                 rcac::NormalizationKind::tanh, rcac::NormalizationKind::erf})
    if (nk == rcac::to_string(k)) {
      a.normalization.kind = k;
      known = true;
    }
  if (!known)
    reject(join(np, "kind"),
           "must be none, rational, arctangent, algebraic, tanh or erf, got \"" + nk + "\"");
  a.normalization.mu = number(g["mu"], join(np, "mu"));
  a.normalization.nu = number(g["nu"], join(np, "nu"));

  // Drift protections; null stands for an infinite bound (JSON has no infinity).
  const std::string pp = join(path, "protection");
  const Json& pr = object(j["protection"], pp, {"sigma_mod", "e_mod", "projection", "covariance_bound"});
  auto& q = a.protection;
  const Json& sm = object(pr["sigma_mod"], join(pp, "sigma_mod"), {"on", "sigma"});
  q.sigma_mod = boolean(sm["on"], join(pp, "sigma_mod.on"));
  q.leakage.sigma = number(sm["sigma"], join(pp, "sigma_mod.sigma"));
  const Json& em = object(pr["e_mod"], join(pp, "e_mod"), {"on", "sigma"});
  q.e_mod = boolean(em["on"], join(pp, "e_mod.on"));
  q.e_modification.sigma = number(em["sigma"], join(pp, "e_mod.sigma"));
  const Json& bx = object(pr["projection"], join(pp, "projection"), {"on", "lower", "upper"});
  q.projection = boolean(bx["on"], join(pp, "projection.on"));
  bounds(bx["lower"], join(pp, "projection.lower"), q.box.lower, -1.0);
  bounds(bx["upper"], join(pp, "projection.upper"), q.box.upper, 1.0);
  const Json& cb = object(pr["covariance_bound"], join(pp, "covariance_bound"),
                          {"on", "max", "min", "measure", "action"});
  q.covariance_bound = boolean(cb["on"], join(pp, "covariance_bound.on"));
  q.covariance.max = cb["max"].is_null() ? std::numeric_limits<double>::infinity()
                                         : number(cb["max"], join(pp, "covariance_bound.max"));
  q.covariance.min = number(cb["min"], join(pp, "covariance_bound.min"));
  const std::string measure = text(cb["measure"], join(pp, "covariance_bound.measure"));
  if (measure == "trace") q.covariance.measure = rcac::CovarianceMeasure::trace;
  else if (measure == "max_diagonal") q.covariance.measure = rcac::CovarianceMeasure::max_diagonal;
  else reject(join(pp, "covariance_bound.measure"), "must be trace or max_diagonal, got \"" + measure + "\"");
  const std::string action = text(cb["action"], join(pp, "covariance_bound.action"));
  if (action == "rescale") q.covariance.action = rcac::CovarianceAction::rescale;
  else if (action == "reset") q.covariance.action = rcac::CovarianceAction::reset;
  else reject(join(pp, "covariance_bound.action"), "must be rescale or reset, got \"" + action + "\"");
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

/// Bit-for-bit equality (the export keeps one value per loop: equal means the same number).
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
template <class A, class B>
bool same_bits(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) {
  for (Eigen::Index r = 0; r < a.rows(); ++r)
    for (Eigen::Index c = 0; c < a.cols(); ++c)
      if (!same_bits(double(a(r, c)), double(b(r, c)))) return false;
  return true;
}

Json number_json(double v) { return Json(v); }

template <class V>
Json vector_json(const V& v) {
  Json a = Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(number_json(double(v(i))));
  return a;
}

template <class Aug>
Json axis_json(const typename Aug::Params& a, bool dt_loop) {
  using M = typename Aug::Updater::Matrix;
  Json j;
  j["enabled"] = a.enabled;
  Json u;
  const double d = a.updater.p0(0, 0);
  // P0 = p0 I is written as the number p0 (bit for bit), any other matrix as its rows.
  bool scalar = true;
  for (Eigen::Index r = 0; r < M::RowsAtCompileTime; ++r)
    for (Eigen::Index c = 0; c < M::ColsAtCompileTime; ++c) {
      scalar = scalar && same_bits(a.updater.p0(r, c), r == c ? d : 0.0);
    }
  if (scalar) {
    u["p0"] = number_json(d);
  } else {
    Json rows = Json::array();
    for (Eigen::Index r = 0; r < M::RowsAtCompileTime; ++r)
      rows.push_back(vector_json(a.updater.p0.row(r)));
    u["p0"] = rows;
  }
  u["theta0"] = vector_json(a.updater.theta0);
  u["rz"] = number_json(a.updater.rz);
  u["ru"] = number_json(a.updater.ru);
  u["lambda"] = number_json(a.updater.lambda);
  u["filter"] = vector_json(a.updater.filter);
  u["warmup"] = a.updater.warmup;
  j["updater"] = u;
  Json r;
  if (dt_loop) r["dt"] = "loop";
  else r["dt"] = number_json(a.regressor.dt);
  r["integrator_limit"] = number_json(a.regressor.integrator_limit);
  j["regressor"] = r;
  Json dz;
  dz["kind"] = deadzone_name(a.deadzone.kind);
  dz["in_cost"] = a.deadzone_in_cost;
  dz["in_regressor"] = a.deadzone_in_regressor;
  dz["n1"] = Json{{"s", number_json(a.deadzone.hard.s)}};
  dz["n2"] = Json{{"s1", number_json(a.deadzone.cubic.s1)}, {"a", number_json(a.deadzone.cubic.a)}};
  dz["n3"] = Json{{"s1", number_json(a.deadzone.smooth.s1)}, {"s2", number_json(a.deadzone.smooth.s2)}};
  j["deadzone"] = dz;
  Json g;
  g["kind"] = rcac::to_string(a.normalization.kind);
  g["mu"] = number_json(a.normalization.mu);
  g["nu"] = number_json(a.normalization.nu);
  j["normalization"] = g;
  const auto& q = a.protection;
  const auto finite_or_null = [](double v) { return std::isfinite(v) ? number_json(v) : Json(nullptr); };
  const auto bound_json = [&](const auto& v) {
    Json b = Json::array();
    for (Eigen::Index i = 0; i < v.size(); ++i) b.push_back(finite_or_null(double(v(i))));
    return b;
  };
  Json pr;
  pr["sigma_mod"] = Json{{"on", q.sigma_mod}, {"sigma", number_json(q.leakage.sigma)}};
  pr["e_mod"] = Json{{"on", q.e_mod}, {"sigma", number_json(q.e_modification.sigma)}};
  pr["projection"] =
      Json{{"on", q.projection}, {"lower", bound_json(q.box.lower)}, {"upper", bound_json(q.box.upper)}};
  pr["covariance_bound"] =
      Json{{"on", q.covariance_bound},
           {"max", finite_or_null(q.covariance.max)},
           {"min", number_json(q.covariance.min)},
           {"measure", q.covariance.measure == rcac::CovarianceMeasure::trace ? "trace" : "max_diagonal"},
           {"action", q.covariance.action == rcac::CovarianceAction::rescale ? "rescale" : "reset"}};
  j["protection"] = pr;
  return j;
}

using PosD = rv::PositionRcac<double>;
using VelD = rv::VelocityRcac<double>;
using AttD = rv::AttitudeRcac<double>;
using RatD = rv::RateRcac<double>;

/// f(loop index, loop name, axis index, axis name, params of that loop type, Aug tag)
template <class H, class F>
void for_each_axis(H& h, F&& f) {
  for (int l = 0; l < 4; ++l)
    for (std::size_t i = 0; i < 3; ++i) {
      const char* loop = kLoops[l];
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

std::shared_ptr<const RcacHyperparameters> parse_rcac_config(const std::string& text_in) {
  Json doc;
  try {
    doc = Json::parse(text_in);
  } catch (const Json::parse_error& e) {
    reject("", std::string("not valid JSON: ") + e.what());
  }
  object(doc, "", {"format", "version", "position", "velocity", "attitude", "rate"});
  if (text(doc["format"], "format") != kFormat)
    reject("format", std::string("must be \"") + kFormat + "\"");
  if (integer(doc["version"], "version") != kVersion)
    reject("version", "must be " + std::to_string(kVersion) + " (the only version this program reads)");
  auto h = std::make_shared<RcacHyperparameters>();
  for (int l = 0; l < 4; ++l) {
    const char* const* ax = axes_of(l);
    object(doc[kLoops[l]], kLoops[l], {ax[0], ax[1], ax[2]});
  }
  for_each_axis(*h, [&](int l, const char* loop, std::size_t i, const char* axis, auto& a, auto* tag) {
    using Aug = std::remove_pointer_t<decltype(tag)>;
    const std::string path = std::string(loop) + "." + axis;
    bool dt_loop = false;
    read_axis<Aug>(doc[loop][axis], path, a, dt_loop);
    h->dt_from_loop[std::size_t(l)][i] = dt_loop;
    check_both<Aug>(a, path);
  });
  return h;
}

std::shared_ptr<const RcacHyperparameters> read_rcac_config(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) reject("", "cannot read " + file);
  std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) reject("", "cannot read " + file);
  return parse_rcac_config(s);
}

std::string rcac_config_text(const RcacHyperparameters& h_in) {
  Json doc;
  doc["format"] = kFormat;
  doc["version"] = kVersion;
  RcacHyperparameters h = h_in;
  for_each_axis(h, [&](int l, const char* loop, std::size_t i, const char* axis, auto& a, auto* tag) {
    using Aug = std::remove_pointer_t<decltype(tag)>;
    doc[loop][axis] = axis_json<Aug>(a, h.dt_from_loop[std::size_t(l)][i]);
  });
  return doc.dump(2) + "\n";
}

namespace {

/// One line of a QGroundControl parameter file: vehicle 1, component 1, name, value, type
/// (6: INT32, 9: REAL32). REAL32 values in the shortest form that reads back to the same float.
struct Px4Writer {
  std::string out;
  void real(const std::string& name, double v) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, float(v));
    line(name, std::string(buf, r.ptr), 9);
  }
  void integer(const std::string& name, long v) { line(name, std::to_string(v), 6); }
  void line(const std::string& name, const std::string& value, int type) {
    if (name.size() > 16) throw std::logic_error("PX4 parameter name longer than 16: " + name);
    out += "1\t1\t" + name + "\t" + value + "\t" + std::to_string(type) + "\n";
  }
};

}  // namespace

std::string px4_params_text(const RcacHyperparameters& h) {
  Px4Writer w;
  w.out =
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
    const bool pitch_rate = l == 3 && i == 1;
    if (!pitch_rate && a.deadzone.kind != rcac::DeadzoneKind::none)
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
    const auto same = [&](bool eq, const char* field) {
      if (!eq)
        reject(path + "." + field,
               "differs from " + other + " (the PX4 set keeps one value per loop)");
    };
    same(a.enabled == first.enabled, "enabled");
    same(same_bits(a.updater.p0, first.updater.p0), "updater.p0");
    same(same_bits(a.updater.theta0, first.updater.theta0), "updater.theta0");
    same(same_bits(a.updater.rz, first.updater.rz), "updater.rz");
    same(same_bits(a.updater.ru, first.updater.ru), "updater.ru");
    same(same_bits(a.updater.lambda, first.updater.lambda), "updater.lambda");
    same(same_bits(a.updater.filter, first.updater.filter), "updater.filter");
    same(a.updater.warmup == first.updater.warmup, "updater.warmup");
    same(same_bits(a.regressor.integrator_limit, first.regressor.integrator_limit), "regressor.integrator_limit");
    same(pitch_rate || a.deadzone_in_cost == first.deadzone_in_cost, "deadzone.in_cost");
    same(pitch_rate || a.deadzone_in_regressor == first.deadzone_in_regressor, "deadzone.in_regressor");
    same(a.normalization.kind == first.normalization.kind, "normalization.kind");
    same(same_bits(a.normalization.mu, first.normalization.mu), "normalization.mu");
    same(same_bits(a.normalization.nu, first.normalization.nu), "normalization.nu");
    const auto& q = a.protection;
    const auto& f0 = first.protection;
    same(q.sigma_mod == f0.sigma_mod, "protection.sigma_mod.on");
    same(same_bits(q.leakage.sigma, f0.leakage.sigma), "protection.sigma_mod.sigma");
    same(q.e_mod == f0.e_mod, "protection.e_mod.on");
    same(same_bits(q.e_modification.sigma, f0.e_modification.sigma), "protection.e_mod.sigma");
    same(q.projection == f0.projection, "protection.projection.on");
    same(same_bits(q.box.lower, f0.box.lower), "protection.projection.lower");
    same(same_bits(q.box.upper, f0.box.upper), "protection.projection.upper");
    same(q.covariance_bound == f0.covariance_bound, "protection.covariance_bound.on");
    same(same_bits(q.covariance.max, f0.covariance.max), "protection.covariance_bound.max");
    same(same_bits(q.covariance.min, f0.covariance.min), "protection.covariance_bound.min");
    same(q.covariance.measure == f0.covariance.measure, "protection.covariance_bound.measure");
    same(q.covariance.action == f0.covariance.action, "protection.covariance_bound.action");
  });
  for_each_axis(copy, [&](int l, const char*, std::size_t i, const char*, auto& a, auto*) {
    if (i != 0) return;
    const std::string p = std::string("MPC_RCAC_") + kPx4Loops[l] + "_";
    w.integer(p + "EN", a.enabled ? 1 : 0);
    w.real(p + "P0", a.updater.p0(0, 0));
    for (Eigen::Index k = 0; k < a.updater.theta0.size(); ++k)
      w.real(p + "TH" + std::to_string(k), a.updater.theta0(k));
    w.real(p + "RZ", a.updater.rz);
    w.real(p + "RU", a.updater.ru);
    w.real(p + "LAM", a.updater.lambda);
    for (Eigen::Index k = 0; k < a.updater.filter.size(); ++k)
      w.real(p + "N" + std::to_string(k + 1), a.updater.filter(k));
    w.integer(p + "WUP", a.updater.warmup);
    w.real(p + "IMX", a.regressor.integrator_limit);
    w.integer(p + "NRM", long(a.normalization.kind));
    w.real(p + "NMU", a.normalization.mu);
    w.real(p + "NNU", a.normalization.nu);
    // Protections: switches (0/1) and values; an infinite bound as the largest float.
    const auto& q = a.protection;
    const auto bound = [](double v) {
      const double big = double(std::numeric_limits<float>::max());
      return std::isfinite(v) ? v : (v > 0 ? big : -big);
    };
    w.integer(p + "SMO", q.sigma_mod ? 1 : 0);
    w.real(p + "SMS", q.leakage.sigma);
    w.integer(p + "EMO", q.e_mod ? 1 : 0);
    w.real(p + "EMS", q.e_modification.sigma);
    w.integer(p + "PJO", q.projection ? 1 : 0);
    for (Eigen::Index k = 0; k < q.box.lower.size(); ++k) {
      w.real(p + "PL" + std::to_string(k), bound(q.box.lower(k)));
      w.real(p + "PU" + std::to_string(k), bound(q.box.upper(k)));
    }
    w.integer(p + "CBO", q.covariance_bound ? 1 : 0);
    w.real(p + "CBX", bound(q.covariance.max));
    w.real(p + "CBN", q.covariance.min);
    w.integer(p + "CBM", long(q.covariance.measure));
    w.integer(p + "CBA", long(q.covariance.action));
    if (l != 3) {
      w.integer(p + "DZC", a.deadzone_in_cost ? 1 : 0);
      w.integer(p + "DZR", a.deadzone_in_regressor ? 1 : 0);
    }
  });
  const auto& dz = copy.params.rate[1];
  w.integer("MPC_RCAC_DZ_K", long(dz.deadzone.kind));
  w.integer("MPC_RCAC_DZ_C", dz.deadzone_in_cost ? 1 : 0);
  w.integer("MPC_RCAC_DZ_R", dz.deadzone_in_regressor ? 1 : 0);
  w.real("MPC_RCAC_DZ1_S", dz.deadzone.hard.s);
  w.real("MPC_RCAC_DZ2_S1", dz.deadzone.cubic.s1);
  w.real("MPC_RCAC_DZ2_A", dz.deadzone.cubic.a);
  w.real("MPC_RCAC_DZ3_S1", dz.deadzone.smooth.s1);
  w.real("MPC_RCAC_DZ3_S2", dz.deadzone.smooth.s2);
  return w.out;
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
