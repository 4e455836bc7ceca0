// The RCAC hyperparameter file of the quadcopter program (examples/quadcopter/rcac_config.hpp):
// the defaults and a document with every value changed round-trip byte for byte and land in the
// library's parameters; every field of every loop and axis, when missing, of the wrong type, out
// of range or of the wrong length, is rejected with its own path; extra keys are rejected by
// name. Wiring: tests/rcac_config.cmake.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <sstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "rcac_config.hpp"
#include "rcac_config_impl.hpp"

using quadcopter::RcacConfigError;
using Json = nlohmann::ordered_json;

namespace {

Json default_doc() { return Json::parse(quadcopter::rcac_config_text(*quadcopter::default_rcac_config())); }

/// The path parse_rcac_config rejects `doc` with ("" when it accepts it).
std::string rejected_at(const Json& doc) {
  try {
    (void)quadcopter::parse_rcac_config(doc.dump());
  } catch (const RcacConfigError& e) {
    return e.path;
  }
  return "";
}

std::string dotted(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

/// Every leaf (non-object value) of the document with its dotted path; array entries are leaves
/// of their own only through the array.
void leaves(const Json& j, const std::string& path, std::vector<std::string>& out) {
  if (!j.is_object()) {
    out.push_back(path);
    return;
  }
  for (auto it = j.begin(); it != j.end(); ++it) leaves(it.value(), dotted(path, it.key()), out);
}

void objects(const Json& j, const std::string& path, std::vector<std::string>& out) {
  if (!j.is_object()) return;
  out.push_back(path);
  for (auto it = j.begin(); it != j.end(); ++it) objects(it.value(), dotted(path, it.key()), out);
}

Json::json_pointer pointer(const std::string& dotted_path) {
  std::string p = "/" + dotted_path;
  for (char& c : p)
    if (c == '.') c = '/';
  return Json::json_pointer(dotted_path.empty() ? "" : p);
}

const std::vector<std::string> kAxes[4] = {
    {"position.x", "position.y", "position.z"},
    {"velocity.x", "velocity.y", "velocity.z"},
    {"attitude.roll", "attitude.pitch", "attitude.yaw"},
    {"rate.roll", "rate.pitch", "rate.yaw"}};

}  // namespace

TEST_CASE("the default hyperparameter file round-trips byte for byte and is the library's defaults") {
  const std::string first = quadcopter::rcac_config_text(*quadcopter::default_rcac_config());
  const auto back = quadcopter::parse_rcac_config(first);
  CHECK(quadcopter::rcac_config_text(*back) == first);
  // Resolved at the loop rates of the default autopilot, it is default_adaptive_params exactly.
  const rcac::vehicle::AutopilotParams<double> ap;
  const auto want = rcac::vehicle::default_adaptive_params(ap);
  const auto got = quadcopter::resolve(*back, ap);
  for (std::size_t i = 0; i < 3; ++i) {
    CHECK(got.rate[i].updater.p0 == want.rate[i].updater.p0);
    CHECK(got.rate[i].updater.filter == want.rate[i].updater.filter);
    CHECK(got.rate[i].updater.ru == Approx(want.rate[i].updater.ru).epsilon(0));
    CHECK(got.velocity[i].normalization.kind == want.velocity[i].normalization.kind);
    CHECK(got.position[i].regressor.dt == Approx(want.position[i].regressor.dt).epsilon(0));
    CHECK(got.rate[i].regressor.dt == Approx(want.rate[i].regressor.dt).epsilon(0));
    CHECK(got.attitude[i].updater.lambda == Approx(1.0).epsilon(0));
  }
  // "loop" follows the flown rates: at 200 Hz the rate loop's dt is 5 ms.
  rcac::vehicle::AutopilotParams<float> slow;
  slow.step_rate_hz = 200.0f;
  slow.rate_rate_hz = 200.0f;
  slow.attitude_rate_hz = 200.0f;
  CHECK(quadcopter::resolve(*back, slow).rate[1].regressor.dt == Approx(0.005f));
}

TEST_CASE("a document with every value changed round-trips and each value reaches its axis") {
  Json doc = default_doc();
  int k = 0;
  // A distinct valid value per axis and field, so that a value landing on the wrong one shows.
  for (const auto& loop : kAxes)
    for (const auto& axis : loop) {
      Json& a = doc.at(pointer(axis));
      const double x = 0.5 + 0.01 * double(++k);
      a["updater"]["p0"] = x;
      a["updater"]["rz"] = 1.0 + x;
      a["updater"]["ru"] = x / 10;
      a["updater"]["lambda"] = 0.999;
      a["updater"]["filter"][0] = 0.25 * x;
      a["updater"]["filter"][1] = -x;
      a["updater"]["theta0"][0] = x / 3;
      a["updater"]["warmup"] = 3;
      a["regressor"]["dt"] = 0.001 * x;
      a["regressor"]["integrator_limit"] = 0.2 + x;
      a["deadzone"]["kind"] = "n3";
      a["deadzone"]["in_cost"] = false;
      a["deadzone"]["n3"]["s1"] = 0.01 * x;
      a["deadzone"]["n3"]["s2"] = 0.03 * x;
      a["normalization"]["kind"] = "tanh";
      a["normalization"]["mu"] = 2 * x;
    }
  // Every protection switched on with finite bounds on one axis, another bound left infinite.
  Json& pr = doc["velocity"]["z"]["protection"];
  pr["sigma_mod"] = Json{{"on", true}, {"sigma", 0.002}};
  pr["e_mod"] = Json{{"on", true}, {"sigma", 0.003}};
  pr["projection"] = Json{{"on", true}, {"lower", Json::array({-1.0, nullptr})}, {"upper", Json::array({2.0, 3.0})}};
  pr["covariance_bound"] = Json{{"on", true}, {"max", 5.0}, {"min", 0.1}, {"measure", "max_diagonal"}, {"action", "reset"}};
  // A full (symmetric, positive definite) P0 on one PI axis.
  doc["rate"]["pitch"]["updater"]["p0"] = Json::array({Json::array({2.0, 0.5}), Json::array({0.5, 1.0})});
  const std::string text = doc.dump(2) + "\n";
  const auto h = quadcopter::parse_rcac_config(text);
  CHECK(quadcopter::rcac_config_text(*h) == text);
  const auto& p = h->params;
  CHECK(p.position[0].updater.p0(0, 0) == Approx(0.5 + 0.01 * 1.0).epsilon(0));
  CHECK(p.rate[2].updater.p0(1, 1) == Approx(0.5 + 0.01 * 12.0).epsilon(0));
  CHECK(p.rate[1].updater.p0(0, 1) == Approx(0.5).epsilon(0));
  CHECK(p.rate[1].updater.p0(0, 0) == Approx(2.0).epsilon(0));
  CHECK(p.velocity[1].updater.filter(1) == Approx(-(0.5 + 0.01 * 5.0)).epsilon(0));
  CHECK(p.attitude[2].regressor.integrator_limit == Approx(0.2 + (0.5 + 0.01 * 9.0)).epsilon(0));
  CHECK(p.velocity[0].deadzone.kind == rcac::DeadzoneKind::smooth);
  CHECK_FALSE(p.velocity[0].deadzone_in_cost);
  CHECK(p.velocity[0].deadzone_in_regressor);
  CHECK(p.attitude[0].normalization.kind == rcac::NormalizationKind::tanh);
  CHECK(p.rate[0].updater.warmup == 3);
  const auto& q = p.velocity[2].protection;
  CHECK((q.sigma_mod && q.e_mod && q.projection && q.covariance_bound));
  CHECK(q.leakage.sigma == Approx(0.002).epsilon(0));
  CHECK(q.e_modification.sigma == Approx(0.003).epsilon(0));
  CHECK(q.box.lower(0) == Approx(-1.0).epsilon(0));
  CHECK((std::isinf(q.box.lower(1)) && q.box.lower(1) < 0));
  CHECK(q.box.upper(1) == Approx(3.0).epsilon(0));
  CHECK(q.covariance.max == Approx(5.0).epsilon(0));
  CHECK(q.covariance.min == Approx(0.1).epsilon(0));
  CHECK(q.covariance.measure == rcac::CovarianceMeasure::max_diagonal);
  CHECK(q.covariance.action == rcac::CovarianceAction::reset);
  CHECK_FALSE(p.velocity[1].protection.sigma_mod);
  CHECK((std::isinf(p.velocity[1].protection.covariance.max) && p.velocity[1].protection.covariance.max > 0));
  CHECK_FALSE(h->dt_from_loop[3][0]);
  CHECK(quadcopter::resolve(*h, rcac::vehicle::AutopilotParams<double>{}).rate[0].regressor.dt ==
        Approx(0.001 * (0.5 + 0.01 * 10.0)).epsilon(0));
}

TEST_CASE("every missing field is rejected with its path") {
  const Json doc = default_doc();
  std::vector<std::string> all;
  leaves(doc, "", all);
  objects(doc, "", all);
  REQUIRE(all.size() > 12 * 20);
  for (const auto& path : all) {
    if (path.empty()) continue;
    Json d = doc;
    const auto ptr = pointer(path);
    d.at(ptr.parent_pointer()).erase(ptr.back());
    INFO(path);
    CHECK(rejected_at(d) == path);
  }
}

TEST_CASE("an extra key in any object is rejected with its path") {
  const Json doc = default_doc();
  std::vector<std::string> objs;
  objects(doc, "", objs);
  for (const auto& path : objs) {
    Json d = doc;
    d.at(pointer(path))["bogus"] = 1;
    INFO(path);
    CHECK(rejected_at(d) == dotted(path, "bogus"));
  }
}

TEST_CASE("a field of the wrong type is rejected with its path") {
  const Json doc = default_doc();
  std::vector<std::string> all;
  leaves(doc, "", all);
  objects(doc, "", all);
  for (const auto& path : all) {
    const Json& v = doc.at(pointer(path));
    // A value of another JSON type than the field's (and for dt, neither "loop" nor a number).
    std::vector<Json> wrong;
    if (v.is_number()) wrong = {Json("1"), Json(true), Json::array({1.0}), Json(nullptr)};
    else if (v.is_boolean()) wrong = {Json(1), Json("true"), Json(nullptr)};
    else if (v.is_string()) wrong = {Json(true), Json::object(), Json("bogus")};
    else if (v.is_array()) wrong = {Json(1.0), Json("x"), Json::object()};
    else if (v.is_null()) wrong = {Json("inf"), Json(true), Json::array()};  // an infinite bound
    else wrong = {Json(1.0), Json::array()};
    if (path == "warmup" || (path.size() > 6 && path.compare(path.size() - 6, 6, "warmup") == 0))
      wrong.push_back(Json(2.5));  // an integer field
    if (path.size() > 6 && path.compare(path.size() - 6, 6, "theta0") == 0)
      wrong.push_back(Json::array({Json("0")}));
    for (const auto& w : wrong) {
      if (path.empty()) continue;
      Json d = doc;
      d.at(pointer(path)) = w;
      INFO(path << " = " << w.dump());
      const std::string at = rejected_at(d);
      // An entry of an array is named with its index.
      CHECK((at == path || at.rfind(path + "[", 0) == 0));
    }
  }
}

TEST_CASE("arrays of the wrong length are rejected with their path") {
  const Json doc = default_doc();
  for (const auto& loop : kAxes)
    for (const auto& axis : loop) {
      for (const char* field : {"theta0", "filter"}) {
        const std::string path = axis + ".updater." + field;
        const std::size_t n = doc.at(pointer(path)).size();
        for (std::size_t len : {std::size_t(0), n - 1, n + 1}) {
          if (len == n) continue;
          Json d = doc;
          Json a = Json::array();
          for (std::size_t i = 0; i < len; ++i) a.push_back(-1.0);
          d.at(pointer(path)) = a;
          INFO(path << " length " << len);
          CHECK(rejected_at(d) == path);
        }
      }
      // P0 as rows: wrong number of rows, wrong row length.
      const std::string p0 = axis + ".updater.p0";
      const std::size_t n = doc.at(pointer(axis + ".updater.theta0")).size();
      Json d = doc;
      Json rows = Json::array();
      for (std::size_t r = 0; r < n + 1; ++r) rows.push_back(Json::array());
      d.at(pointer(p0)) = rows;
      CHECK(rejected_at(d) == p0);
      Json rows2 = Json::array();
      for (std::size_t r = 0; r < n; ++r) rows2.push_back(Json::array({1.0, 0.0, 0.0}));
      d.at(pointer(p0)) = rows2;
      CHECK(rejected_at(d) == p0 + "[0]");
    }
}

TEST_CASE("out-of-range values are rejected with the loop, axis and field") {
  const Json doc = default_doc();
  struct Bad {
    const char* field;
    Json value;
  };
  const std::vector<Bad> bad = {
      {"updater.p0", 0.0},
      {"updater.p0", -1.0},
      {"updater.p0", 1e-60},  // > 0 in double, 0 in float
      {"updater.rz", 0.0},
      {"updater.ru", -0.1},
      {"updater.lambda", 0.0},
      {"updater.lambda", 1.5},
      {"updater.filter", Json::array({0.0, 0.0})},
      {"updater.warmup", -1},
      {"regressor.dt", 0.0},
      {"regressor.dt", -0.01},
      {"regressor.dt", "auto"},
      {"regressor.integrator_limit", 0.0},
      {"deadzone.kind", "n4"},
      {"deadzone.n1.s", 0.0},
      {"deadzone.n2.s1", -0.02},
      {"deadzone.n2.a", 0.0},
      {"deadzone.n3.s1", 0.0},
      {"deadzone.n3.s2", 0.02},  // = s1
      {"normalization.kind", "sigmoid"},
      {"normalization.mu", 0.0},
      {"normalization.nu", -1.0},
      {"protection.sigma_mod.sigma", 0.0},
      {"protection.sigma_mod.sigma", 1.5},
      {"protection.e_mod.sigma", -1.0},
      {"protection.covariance_bound.max", 0.0},
      {"protection.covariance_bound.min", -1.0},
      {"protection.covariance_bound.measure", "determinant"},
      {"protection.covariance_bound.action", "ignore"},
  };
  for (const auto& loop : kAxes)
    for (const auto& axis : loop)
      for (const auto& b : bad) {
        Json d = doc;
        const std::string path = axis + "." + b.field;
        d.at(pointer(path)) = b.value;
        INFO(path << " = " << b.value.dump());
        CHECK(rejected_at(d) == path);
      }
  // A box whose upper bound is below its lower one, and bounds of the wrong length, on every axis.
  for (const auto& loop : kAxes)
    for (const auto& axis : loop) {
      Json d = doc;
      const std::string box = axis + ".protection.projection";
      const std::size_t n = d.at(pointer(box + ".lower")).size();
      d.at(pointer(box + ".lower")) = Json::array();
      for (std::size_t i = 0; i < n; ++i) d.at(pointer(box + ".lower")).push_back(1.0);
      d.at(pointer(box + ".upper")) = d.at(pointer(box + ".lower"));
      d.at(pointer(box + ".upper"))[n - 1] = 0.5;
      CHECK(rejected_at(d) == box + ".upper");
      d.at(pointer(box + ".upper")).push_back(nullptr);
      CHECK(rejected_at(d) == box + ".upper");
    }
  // A P0 matrix that is not positive definite, and one that is not symmetric.
  Json d = doc;
  d["rate"]["pitch"]["updater"]["p0"] = Json::array({Json::array({1.0, 2.0}), Json::array({2.0, 1.0})});
  CHECK(rejected_at(d) == "rate.pitch.updater.p0");
  d["rate"]["pitch"]["updater"]["p0"] = Json::array({Json::array({1.0, 0.5}), Json::array({0.0, 1.0})});
  CHECK(rejected_at(d) == "rate.pitch.updater.p0");
  // The message of the brief's example.
  d = doc;
  d["rate"]["pitch"]["updater"]["p0"] = -1.0;
  try {
    (void)quadcopter::parse_rcac_config(d.dump());
    FAIL("accepted");
  } catch (const RcacConfigError& e) {
    CHECK(std::string(e.what()) == "rate.pitch.updater.p0: must be > 0");
  }
}

TEST_CASE("the document's header and syntax are checked") {
  Json d = default_doc();
  d["format"] = "something-else";
  CHECK(rejected_at(d) == "format");
  d = default_doc();
  d["version"] = 2;
  CHECK(rejected_at(d) == "version");
  CHECK_THROWS_AS(quadcopter::parse_rcac_config("{\"format\": "), RcacConfigError);
  CHECK_THROWS_AS(quadcopter::parse_rcac_config("[]"), RcacConfigError);
  CHECK_THROWS_AS(quadcopter::read_rcac_config("/nonexistent/rcac.json"), RcacConfigError);
}

TEST_CASE("the PX4 parameter file has one line per MPC_RCAC_* parameter and refuses what it cannot say") {
  const auto h = quadcopter::default_rcac_config();
  const std::string px4 = quadcopter::px4_params_text(*h);
  // Lines of the QGroundControl format: 1 <tab> 1 <tab> NAME <tab> VALUE <tab> TYPE.
  std::vector<std::string> names;
  std::size_t pos = 0;
  while (pos < px4.size()) {
    const std::size_t end = px4.find('\n', pos);
    const std::string line = px4.substr(pos, end - pos);
    pos = end + 1;
    if (line.empty() || line[0] == '#') continue;
    REQUIRE(line.rfind("1\t1\tMPC_RCAC_", 0) == 0);
    const std::size_t a = 4, b = line.find('\t', a);
    names.push_back(line.substr(a, b - a));
    CHECK(names.back().size() <= 16);  // PX4's parameter name limit
  }
  CHECK(std::find(names.begin(), names.end(), "MPC_RCAC_RAT_P0") != names.end());
  CHECK(std::find(names.begin(), names.end(), "MPC_RCAC_DZ_K") != names.end());
  CHECK(px4.find("MPC_RCAC_RAT_P0\t0.0011\t9") != std::string::npos);
  CHECK(px4.find("MPC_RCAC_RAT_N2\t-10\t9") != std::string::npos);
  // A per-axis value, a deadzone off the pitch rate axis, a fixed dt: refused with the field.
  Json d = default_doc();
  d["rate"]["yaw"]["updater"]["ru"] = 0.2;
  try {
    (void)quadcopter::px4_params_text(*quadcopter::parse_rcac_config(d.dump()));
    FAIL("exported");
  } catch (const RcacConfigError& e) {
    CHECK(e.path == "rate.yaw.updater.ru");
  }
  d = default_doc();
  d["attitude"]["roll"]["deadzone"]["kind"] = "n1";
  CHECK_THROWS_AS(quadcopter::px4_params_text(*quadcopter::parse_rcac_config(d.dump())), RcacConfigError);
  d = default_doc();
  d["rate"]["pitch"]["deadzone"]["kind"] = "n2";
  CHECK(quadcopter::px4_params_text(*quadcopter::parse_rcac_config(d.dump())).find("MPC_RCAC_DZ_K\t2\t6") !=
        std::string::npos);
}

TEST_CASE("an augmentation's parameters reach the other precision field by field") {
  // Every entry of a double augmentation set to its own value (switches alternating, kinds the
  // last enumerator), converted to float, and each member compared by name with float(value).
  using AugD = rcac::vehicle::RateRcac<double>;
  using AugF = rcac::vehicle::RateRcac<float>;
  typename AugD::Params d;
  double x = 0.0;
  int flag = 0;
  rcac::schema::for_each_field(d, [&](const auto&, const char*, auto& v, const rcac::schema::Field&) {
    using T = std::remove_cv_t<std::remove_reference_t<decltype(v)>>;
    if constexpr (rcac::schema::is_eigen<T>::value) {
      for (Eigen::Index i = 0; i < v.size(); ++i) v.data()[i] = (x += 1.125) / 3.0;
    } else if constexpr (std::is_same<T, bool>::value) {
      v = (flag++ % 2) == 0;
    } else if constexpr (std::is_enum<T>::value) {
      v = static_cast<T>(1);
    } else if constexpr (std::is_integral<T>::value) {
      v = 7 + flag++;
    } else {
      v = (x += 1.125) / 3.0;
    }
  });
  typename AugF::Params f;
  quadcopter::detail::cast_augmentation(f, d);
  const auto same = [](float a, double b) {
    const float fb = float(b);
    return std::memcmp(&a, &fb, sizeof a) == 0;
  };
  CHECK(f.enabled == d.enabled);
  for (int i = 0; i < 4; ++i) CHECK(same(f.updater.p0.data()[i], d.updater.p0.data()[i]));
  for (int i = 0; i < 2; ++i) {
    CHECK(same(f.updater.theta0(i), d.updater.theta0(i)));
    CHECK(same(f.updater.filter(i), d.updater.filter(i)));
    CHECK(same(f.protection.box.lower(i), d.protection.box.lower(i)));
    CHECK(same(f.protection.box.upper(i), d.protection.box.upper(i)));
  }
  CHECK(same(f.updater.rz, d.updater.rz));
  CHECK(same(f.updater.ru, d.updater.ru));
  CHECK(same(f.updater.lambda, d.updater.lambda));
  CHECK(f.updater.warmup == d.updater.warmup);
  CHECK(same(f.regressor.dt, d.regressor.dt));
  CHECK(same(f.regressor.integrator_limit, d.regressor.integrator_limit));
  CHECK(f.deadzone.kind == d.deadzone.kind);
  CHECK(same(f.deadzone.hard.s, d.deadzone.hard.s));
  CHECK(same(f.deadzone.cubic.s1, d.deadzone.cubic.s1));
  CHECK(same(f.deadzone.cubic.a, d.deadzone.cubic.a));
  CHECK(same(f.deadzone.smooth.s1, d.deadzone.smooth.s1));
  CHECK(same(f.deadzone.smooth.s2, d.deadzone.smooth.s2));
  CHECK(f.deadzone_in_cost == d.deadzone_in_cost);
  CHECK(f.deadzone_in_regressor == d.deadzone_in_regressor);
  CHECK(f.normalization.kind == d.normalization.kind);
  CHECK(same(f.normalization.mu, d.normalization.mu));
  CHECK(same(f.normalization.nu, d.normalization.nu));
  CHECK(f.gate.enabled == d.gate.enabled);
  CHECK(same(f.gate.max_measurement, d.gate.max_measurement));
  CHECK(same(f.gate.max_slew, d.gate.max_slew));
  CHECK(f.gate.hold == d.gate.hold);
  const auto& q = f.protection;
  const auto& r = d.protection;
  CHECK((q.sigma_mod == r.sigma_mod && q.e_mod == r.e_mod && q.projection == r.projection &&
         q.covariance_bound == r.covariance_bound));
  CHECK(same(q.leakage.sigma, r.leakage.sigma));
  CHECK(same(q.e_modification.sigma, r.e_modification.sigma));
  CHECK(same(q.covariance.max, r.covariance.max));
  CHECK(same(q.covariance.min, r.covariance.min));
  CHECK(q.covariance.measure == r.covariance.measure);
  CHECK(q.covariance.action == r.covariance.action);
  // Every value distinct, so that two fields swapped would show.
  CHECK(d.updater.rz < d.updater.ru);
  CHECK(d.gate.hold != d.updater.warmup);
}

namespace {

/// The lines of a PX4 parameter file: name -> (value, type); a name written twice fails.
std::map<std::string, std::pair<std::string, int>> px4_lines_of(const std::string& text) {
  std::map<std::string, std::pair<std::string, int>> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream f(line);
    std::string vehicle, component, name, value, type;
    REQUIRE(std::getline(f, vehicle, '\t'));
    REQUIRE(std::getline(f, component, '\t'));
    REQUIRE(std::getline(f, name, '\t'));
    REQUIRE(std::getline(f, value, '\t'));
    REQUIRE(std::getline(f, type, '\t'));
    INFO(line);
    CHECK(vehicle == "1");
    CHECK(component == "1");
    CHECK(out.count(name) == 0);
    out[name] = {value, std::stoi(type)};
  }
  return out;
}

/// Equal bit for bit (no == on floating point: -Wfloat-equal).
bool same_float(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

/// `pattern` with '#' replaced by `index` (written here again: the test's own reading of
/// `rcac::schema::Px4Name`).
std::string expand_px4(const char* pattern, long index) {
  std::string s(pattern);
  const auto hash = s.find('#');
  return hash == std::string::npos ? s : s.substr(0, hash) + std::to_string(index) + s.substr(hash + 1);
}

}  // namespace

TEST_CASE("every field of the description with a PX4 name is written, once, with its own value") {
  // Every entry of every loop set to its own value (one per loop: the PX4 set keeps one per loop;
  // infinite bounds among them), P0 = c I, the deadzone on the pitch rate axis only. Then each
  // field with a PX4 name (per loop: each loop's first axis, the rate loop without the vehicle's
  // fields; per vehicle: the pitch rate axis) must be in the file with its value, and the file
  // must hold nothing else.
  auto h = *quadcopter::default_rcac_config();
  double x = 0.0;
  int counter = 0;
  const auto fill = [&](auto& a, bool pitch_rate) {
    rcac::schema::for_each_field(a, [&](const auto& path, const char*, auto& v, const rcac::schema::Field& f) {
      using T = std::remove_cv_t<std::remove_reference_t<decltype(v)>>;
      if constexpr (rcac::schema::is_eigen<T>::value) {
        if (f.shape == rcac::schema::Shape::spd) {
          v.setIdentity();
          v *= typename T::Scalar((x += 0.375) / 7.0);
        } else {
          for (Eigen::Index i = 0; i < v.size(); ++i) v(i) = (x += 0.375) / 7.0;
          if (std::string(path.c_str()) == "protection.projection.lower") v(0) = -std::numeric_limits<double>::infinity();
        }
      } else if constexpr (std::is_same<T, bool>::value) {
        v = (++counter % 3) != 0;
      } else if constexpr (std::is_enum<T>::value) {
        if constexpr (std::is_same<T, rcac::DeadzoneKind>::value)
          v = pitch_rate ? rcac::DeadzoneKind::cubic : rcac::DeadzoneKind::none;
        else
          v = static_cast<T>(++counter % 2);
      } else if constexpr (std::is_integral<T>::value) {
        v = 3 + ++counter;
      } else {
        v = std::string(path.c_str()) == "protection.covariance_bound.max" ? std::numeric_limits<double>::infinity()
                                                                          : (x += 0.375) / 7.0;
      }
    });
  };
  const auto fill_loop = [&](auto& axes, int loop) {
    const double x0 = x;
    const int c0 = counter;
    for (std::size_t i = 0; i < 3; ++i) {
      x = x0;  // the same values on every axis of a loop
      counter = c0;
      fill(axes[i], loop == 3 && i == 1);
    }
  };
  fill_loop(h.params.position, 0);
  fill_loop(h.params.velocity, 1);
  fill_loop(h.params.attitude, 2);
  fill_loop(h.params.rate, 3);
  // The pitch rate axis's deadzone maps: values of its own (the vehicle's parameters).
  h.params.rate[1].deadzone.hard.s = 0.123;
  h.params.rate[1].deadzone.cubic.s1 = 0.234;
  h.params.rate[1].deadzone.smooth.s2 = 0.345;
  h.params.rate[1].deadzone_in_cost = !h.params.rate[0].deadzone_in_cost;

  const auto lines = px4_lines_of(quadcopter::px4_params_text(h));
  std::size_t expected = 0;
  const auto expect = [&](const std::string& name, const auto& value) {
    using T = std::remove_cv_t<std::remove_reference_t<decltype(value)>>;
    ++expected;
    INFO(name);
    const auto it = lines.find(name);
    REQUIRE(it != lines.end());
    if constexpr (std::is_floating_point<T>::value) {
      CHECK(it->second.second == 9);
      const float want = std::isinf(value) ? std::copysign(std::numeric_limits<float>::max(), float(value)) : float(value);
      CHECK(same_float(std::strtof(it->second.first.c_str(), nullptr), want));
    } else {
      CHECK(it->second.second == 6);
      CHECK(std::stol(it->second.first) == static_cast<long>(value));
    }
  };
  const auto walk = [&](const auto& a, const std::string& prefix, bool per_vehicle, bool rate_loop) {
    rcac::schema::for_each_field(a, [&](const auto&, const char*, const auto& v, const rcac::schema::Field& f) {
      using T = std::remove_cv_t<std::remove_reference_t<decltype(v)>>;
      const char* name = per_vehicle ? f.px4.vehicle : (rate_loop && f.px4.vehicle ? nullptr : f.px4.loop);
      if (name == nullptr) return;
      if constexpr (rcac::schema::is_eigen<T>::value) {
        if (f.shape == rcac::schema::Shape::spd)
          expect(prefix + expand_px4(name, f.px4.first_index), v(0, 0));
        else
          for (Eigen::Index i = 0; i < v.size(); ++i) expect(prefix + expand_px4(name, long(i) + f.px4.first_index), v(i));
      } else {
        expect(prefix + name, v);
      }
    });
  };
  walk(h.params.position[0], "MPC_RCAC_POS_", false, false);
  walk(h.params.velocity[0], "MPC_RCAC_VEL_", false, false);
  walk(h.params.attitude[0], "MPC_RCAC_ATT_", false, false);
  walk(h.params.rate[0], "MPC_RCAC_RAT_", false, true);
  walk(h.params.rate[1], "MPC_RCAC_", true, false);
  CHECK(lines.size() == expected);
  CHECK(expected > 100);  // 4 loops of about 30 and the deadzone's 8
  // Two fields spot-checked against the struct, by name (not through the description).
  CHECK(same_float(std::strtof(lines.at("MPC_RCAC_VEL_RZ").first.c_str(), nullptr), float(h.params.velocity[0].updater.rz)));
  CHECK(lines.at("MPC_RCAC_DZ_K").first == "2");
  CHECK(lines.at("MPC_RCAC_DZ2_S1").first == "0.234");
  CHECK(lines.at("MPC_RCAC_ATT_PL0").first == "-3.4028235e+38");
}

TEST_CASE("every field of an augmentation has a PX4 name, but the regressor's dt and the gate") {
  // A field added to the description must be given a PX4 name or be added here, knowingly.
  rcac::vehicle::RateRcac<double>::Params p;
  rcac::schema::for_each_field(p, [&](const auto& path, const char*, const auto&, const rcac::schema::Field& f) {
    const std::string s = path.c_str();
    INFO(s);
    const bool exported = f.px4.loop != nullptr || f.px4.vehicle != nullptr;
    CHECK(exported == !(s == "regressor.dt" || s.rfind("gate.", 0) == 0));
  });
}

TEST_CASE("the committed PX4 export of the tuned set is what the program writes") {
  const std::string dir = std::string(RCAC_SOURCE_DIR) + "/docs/tuning/";
  std::ifstream params(dir + "best.px4.params", std::ios::binary);
  REQUIRE(params);
  const std::string committed((std::istreambuf_iterator<char>(params)), std::istreambuf_iterator<char>());
  CHECK(quadcopter::px4_params_text(*quadcopter::read_rcac_config(dir + "best.json")) == committed);
}
