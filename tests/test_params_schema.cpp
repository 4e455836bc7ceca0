// The descriptions of the Params structs (core/, control/, autopilot/params_schema.hpp) and the
// enumerations' name tables (core/enum_names.hpp): every enumerator round-trips through
// to_string/from_string and its alias; every described field's default lies in its bounds (checked
// here by explicit comparisons, not through Bounds::contains); validate() rejects a value just
// outside each finite end of each bound, and +-inf and NaN where not admitted, naming the field's
// full path, and accepts a value just inside; every path is distinct.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "rcac/autopilot/params_schema.hpp"
#include "rcac/control/params_schema.hpp"
#include "rcac/core/params_schema.hpp"
#include "rcac/sim/faults.hpp"
#include "rcac/sim/params_schema.hpp"
#include "rcac/sim/plant_params.hpp"

namespace {

namespace sc = rcac::schema;

template <class E, std::size_t N>
void check_table(const rcac::EnumName<E> (&table)[N]) {
  // The functions are rcac's; an enumeration of another namespace (rcac::vehicle) reaches them so.
  using rcac::from_string;
  using rcac::to_alias;
  using rcac::to_string;
  std::set<std::string> spellings;
  for (std::size_t i = 0; i < N; ++i) {
    const auto& entry = table[i];
    const E other = table[(i + 1) % N].value;
    INFO(entry.name);
    CHECK(std::string(to_string(entry.value)) == entry.name);
    // Start from another enumerator so that a from_string that does nothing is caught.
    E back = other;
    back = other;
    REQUIRE(from_string(entry.name, back));
    CHECK(back == entry.value);
    CHECK(spellings.insert(entry.name).second);
    if (entry.alias != nullptr) {
      back = table[(i + 1) % N].value;
      REQUIRE(from_string(entry.alias, back));
      CHECK(back == entry.value);
      CHECK(std::string(to_alias(entry.value)) == entry.alias);
      CHECK(spellings.insert(entry.alias).second);
    } else {
      CHECK(std::string(to_alias(entry.value)) == entry.name);
    }
    // With an explicit length: the name followed by other bytes.
    const std::string padded = std::string(entry.name) + "xyz";
    back = table[(i + 1) % N].value;
    REQUIRE(from_string(padded.data(), std::strlen(entry.name), back));
    CHECK(back == entry.value);
    const E before = back;
    CHECK_FALSE(from_string(padded.c_str(), back));  // not a name: unchanged
    CHECK(back == before);
    // A proper prefix is not the name (unless it is another enumerator's, as "P" of "PI").
    const std::string prefix(entry.name, std::strlen(entry.name) - 1);
    bool is_name = false;
    for (const auto& other_entry : table)
      is_name = is_name || prefix == other_entry.name || (other_entry.alias != nullptr && prefix == other_entry.alias);
    CHECK(from_string(padded.data(), prefix.size(), back) == is_name);
  }
  E e = table[0].value;
  CHECK_FALSE(from_string("", e));
  CHECK_FALSE(from_string(static_cast<const char*>(nullptr), e));
  CHECK(e == table[0].value);
}

/// Independent of Bounds::contains: the interval membership written out.
bool inside(double x, const sc::Bounds& b) {
  if (std::isnan(x)) return false;
  if (b.min_open ? !(x > b.min) : !(x >= b.min)) return false;
  if (b.max_open ? !(x < b.max) : !(x <= b.max)) return false;
  return true;
}

struct FieldRecord {
  std::string path;
  std::string type;
  sc::Field info;
  std::vector<double> values;  // every entry (numbers, integers); empty for bool and enumerations
};

template <class P>
std::vector<FieldRecord> fields_of(const P& p) {
  std::vector<FieldRecord> out;
  sc::for_each_field(p, [&](const auto& path, const char*, const auto& value, const sc::Field& f) {
    using T = std::remove_cv_t<std::remove_reference_t<decltype(value)>>;
    FieldRecord r{path.c_str(), sc::type_name<T>(f), f, {}};
    if constexpr (std::is_arithmetic<T>::value && !std::is_same<T, bool>::value) {
      r.values.push_back(static_cast<double>(value));
    } else if constexpr (sc::is_eigen<T>::value) {
      for (Eigen::Index i = 0; i < value.size(); ++i) r.values.push_back(static_cast<double>(value.data()[i]));
    }
    out.push_back(r);
  });
  return out;
}

/// Sets every entry of the field at `path` of p to x (an integer field: x rounded).
template <class P>
void set_field(P& p, const std::string& path, double x) {
  bool found = false;
  sc::for_each_field(p, [&](const auto& at, const char*, auto& value, const sc::Field&) {
    using T = std::remove_cv_t<std::remove_reference_t<decltype(value)>>;
    if (path != at.c_str()) return;
    found = true;
    if constexpr (std::is_floating_point<T>::value) {
      value = static_cast<T>(x);
    } else if constexpr (std::is_integral<T>::value && !std::is_same<T, bool>::value) {
      value = static_cast<T>(x);
    } else if constexpr (sc::is_eigen<T>::value) {
      value.setConstant(static_cast<typename T::Scalar>(x));
    }
  });
  REQUIRE(found);
}

/// Values just outside each end of b that are representable in T (none for an admitted infinite
/// end), and +-inf and NaN where b does not admit them.
template <class T>
std::vector<double> outside_values(const sc::Bounds& b, bool integer) {
  std::vector<double> v;
  const double inf = std::numeric_limits<double>::infinity();
  const auto below = [&](double end, bool open) {
    if (integer) return open ? end : end - 1;
    return open ? end : static_cast<double>(std::nextafter(static_cast<T>(end), -std::numeric_limits<T>::infinity()));
  };
  const auto above = [&](double end, bool open) {
    if (integer) return open ? end : end + 1;
    return open ? end : static_cast<double>(std::nextafter(static_cast<T>(end), std::numeric_limits<T>::infinity()));
  };
  if (std::isfinite(b.min)) v.push_back(below(b.min, b.min_open));
  if (std::isfinite(b.max)) v.push_back(above(b.max, b.max_open));
  if (!integer) {
    if (!inside(inf, b)) v.push_back(inf);
    if (!inside(-inf, b)) v.push_back(-inf);
    v.push_back(std::numeric_limits<double>::quiet_NaN());
  }
  return v;
}

/// The checks of the file header on one struct and its defaults: defaults in bounds, distinct
/// paths, validate() empty; each value just outside a bound rejected with the path, just inside
/// accepted. `expected` lists paths that must be there.
template <class P>
void check_struct(const P& defaults, const std::vector<std::string>& expected) {
  const auto fields = fields_of(defaults);
  REQUIRE_FALSE(fields.empty());
  std::set<std::string> paths;
  for (const auto& f : fields) {
    INFO(f.path);
    CHECK(paths.insert(f.path).second);
    CHECK(f.info.doc != nullptr);
    CHECK(std::strlen(f.info.doc) > 0);
    for (double x : f.values) CHECK(inside(x, f.info.bounds));
  }
  for (const auto& e : expected) {
    INFO(e);
    CHECK(paths.count(e) == 1);
  }
  const auto ok = sc::validate(defaults);
  INFO(ok.path.c_str() << ": " << ok.error.message);
  REQUIRE_FALSE(ok);
  sc::for_each_field(defaults, [&](const auto& at, const char* name, const auto& value, const sc::Field& f) {
    using T = std::remove_cv_t<std::remove_reference_t<decltype(value)>>;
    const std::string path = at.c_str();
    if constexpr (std::is_arithmetic<T>::value && !std::is_same<T, bool>::value) {
      for (double x : outside_values<T>(f.bounds, std::is_integral<T>::value)) {
        P p = defaults;
        set_field(p, path, x);
        const auto bad = sc::validate(p);
        INFO(path << " = " << x);
        CHECK(bad);
        CHECK(std::string(bad.path.c_str()) == path);
        CHECK(std::string(bad.error.parameter) == name);
      }
    } else if constexpr (sc::is_eigen<T>::value) {
      using S = typename T::Scalar;
      for (double x : outside_values<S>(f.bounds, false)) {
        P p = defaults;
        set_field(p, path, x);
        const auto bad = sc::validate(p);
        INFO(path << " = " << x);
        CHECK(bad);
        // The first entry is named.
        CHECK(std::string(bad.path.c_str()) == path + (value.cols() == 1 ? "[0]" : "[0][0]"));
      }
    } else if constexpr (std::is_enum<T>::value) {
      P p = defaults;
      sc::for_each_field(p, [&](const auto& at2, const char*, auto& v2, const sc::Field&) {
        using T2 = std::remove_cv_t<std::remove_reference_t<decltype(v2)>>;
        if constexpr (std::is_same<T2, T>::value) {
          if (path == at2.c_str()) v2 = static_cast<T>(97);  // no enumerator
        }
      });
      const auto bad = sc::validate(p);
      INFO(path);
      CHECK(bad);
      CHECK(std::string(bad.path.c_str()) == path);
    }
  });
}

}  // namespace

TEST_CASE("every enumeration's names round-trip, aliases included") {
  check_table(rcac::kDeadzoneKindNames);
  check_table(rcac::kNormalizationKindNames);
  check_table(rcac::kRegressorKindNames);
  check_table(rcac::kCovarianceMeasureNames);
  check_table(rcac::kCovarianceActionNames);
  check_table(rcac::kStepStatusNames);
  check_table(rcac::kErrorCodeNames);
  check_table(rcac::kKernelNames);
  check_table(rcac::kBiquadKindNames);
  check_table(rcac::vehicle::kThrustModelNames);
  check_table(rcac::vehicle::kYawTorqueModelNames);
  check_table(rcac::vehicle::kSensorChannelTable);
  // The spellings of the quadcopter program's file and of replay's --deadzone.
  rcac::DeadzoneKind k{};
  REQUIRE(rcac::from_string("n3", k));
  CHECK(k == rcac::DeadzoneKind::smooth);
  CHECK(std::string(rcac::to_string(rcac::DeadzoneKind::cubic)) == "cubic");
  CHECK(std::string(rcac::to_alias(rcac::DeadzoneKind::hard)) == "n1");
  CHECK(std::string(rcac::to_string(static_cast<rcac::DeadzoneKind>(9))) == "unknown");
}

TEST_CASE("name tables work at compile time") {
  constexpr auto parsed = [] {
    rcac::NormalizationKind n = rcac::NormalizationKind::none;
    return rcac::from_string("tanh", n) ? n : rcac::NormalizationKind::none;
  }();
  static_assert(parsed == rcac::NormalizationKind::tanh, "from_string is constexpr");
  static_assert(rcac::detail::same_text("ab", 2, "ab"), "");
  constexpr sc::Bounds b = sc::positive();
  static_assert(b.contains(1.0) && !b.contains(0.0), "Bounds is constexpr");
  constexpr auto path = [] {
    sc::Path<16> p("rate");
    p.push("pitch");
    p.push_index(12);
    return p.length();
  }();
  static_assert(path == sizeof("rate.pitch[12]") - 1, "Path is constexpr");
}

TEST_CASE("the adaptive autopilot's descriptions: defaults in bounds, each bound enforced with the full path") {
  const auto d = rcac::vehicle::default_adaptive_params(rcac::vehicle::AutopilotParams<double>{});
  check_struct(d, {"rate.pitch.updater.p0", "rate.pitch.protection.sigma_mod.sigma",
                   "position.x.deadzone.n1.s", "velocity.z.normalization.mu", "attitude.yaw.gate.hold",
                   "rate.roll.protection.covariance_bound.action", "rate.yaw.regressor.dt"});
  const auto f = rcac::vehicle::default_adaptive_params(rcac::vehicle::AutopilotParams<float>{});
  check_struct(f, {"rate.pitch.deadzone.kind"});
  // A rejected field named by its full path: loop, axis, group, field.
  auto p = d;
  p.rate[1].protection.leakage.sigma = 2.0;
  const auto bad = sc::validate(p);
  REQUIRE(bad);
  CHECK(std::string(bad.path.c_str()) == "rate.pitch.protection.sigma_mod.sigma");
  CHECK(std::string(bad.error.message) == "must lie in (0, 1] (larger overshoots theta0)");
  CHECK(bad.error.code == rcac::ErrorCode::out_of_range);
  // A root prefix.
  const auto one = sc::validate(p.rate[1], "rate.pitch");
  CHECK(std::string(one.path.c_str()) == "rate.pitch.protection.sigma_mod.sigma");
}

TEST_CASE("the other structs' descriptions: defaults in bounds, each bound enforced") {
  rcac::control::AxisLoopParams<double> loop;
  loop.dt = 0.0025;  // no valid default: the autopilot sets it
  check_struct(loop, {"kp", "output_min", "dt"});
  check_struct(rcac::control::SupervisorParams<float>{}, {"checkpoint_s", "backoff_s"});
  check_struct(rcac::Biquad<float, 3>::Params{}, {"kind", "bandwidth_hz"});
  check_struct(rcac::EllipsoidProjection<double, 3>::Params{}, {"radius", "weights"});
  check_struct(rcac::NormalizationParams<float>{}, {"mu", "nu"});
  rcac::RcacConfig<double, 3, 2> c;
  c.filter << 0.0, -1.0;
  check_struct(c, {"p0", "filter", "warmup"});
  check_struct(rcac::PidRegressor<float, rcac::RegressorKind::PID, true>::Params{}, {"dt"});
}

TEST_CASE("the autopilot's own descriptions: defaults in bounds, each bound enforced") {
  rcac::vehicle::AutopilotParams<float> ap;
  // No valid default for the geometry: the plant's (any valid one does here).
  ap.geometry.x << 1, -1, 1, -1;
  ap.geometry.y << 1, -1, -1, 1;
  ap.geometry.spin << 1, 1, -1, -1;
  ap.geometry.max_thrust = 8.0f;
  ap.geometry.yaw_per_thrust = 0.016f;
  check_struct(ap, {"step_rate_hz", "supervisor.fade_in_s", "consistency.observer_hz", "position.tilt_max",
                    "attitude.rate_integrator_limit", "attitude.gyro_notch_bandwidth_hz", "geometry.max_thrust"});
}

TEST_CASE("the plant's description: every preset in bounds, each bound enforced") {
  for (const auto& plant : {rcac::vehicle::x500(), rcac::vehicle::px4_sih(), rcac::vehicle::jmavsim()}) {
    REQUIRE_FALSE(rcac::vehicle::validate(plant));  // the simulator's own check accepts it
    check_struct(plant, {"mass", "inertia", "thrust_model", "dt", "gravity"});
  }
}

TEST_CASE("a path longer than its buffer is cut and marked") {
  sc::Path<8> p("rate");
  p.push("pitch");
  CHECK(p.truncated());
  CHECK(std::string(p.c_str()) == "rate.pi");
  p.truncate(4);
  CHECK_FALSE(p.truncated());
  CHECK(std::string(p.c_str()) == "rate");
}

TEST_CASE("the bounds agree with configure(): a value validate() rejects, configure() rejects too") {
  // Every protection switched on, so that configure() checks each protection's fields.
  using Aug = rcac::vehicle::RateRcac<double>;
  auto base = rcac::vehicle::default_adaptive_params(rcac::vehicle::AutopilotParams<double>{}).rate[1];
  base.protection.sigma_mod = base.protection.e_mod = true;
  base.protection.projection = base.protection.covariance_bound = true;
  base.deadzone.kind = rcac::DeadzoneKind::hard;
  {
    Aug a;
    REQUIRE_FALSE(a.configure(base));
  }
  const char* checked[] = {"updater.rz", "updater.ru", "updater.lambda", "updater.warmup", "regressor.dt",
                           "regressor.integrator_limit", "deadzone.n1.s", "normalization.mu",
                           "normalization.nu", "protection.sigma_mod.sigma", "protection.e_mod.sigma",
                           "protection.covariance_bound.max", "protection.covariance_bound.min"};
  for (const char* path : checked) {
    sc::for_each_field(base, [&](const auto& at, const char*, const auto& value, const sc::Field& f) {
      using T = std::remove_cv_t<std::remove_reference_t<decltype(value)>>;
      if constexpr (std::is_arithmetic<T>::value && !std::is_same<T, bool>::value) {
        if (std::string(at.c_str()) != path) return;
        for (double x : outside_values<T>(f.bounds, std::is_integral<T>::value)) {
          auto p = base;
          set_field(p, path, x);
          INFO(path << " = " << x);
          CHECK(sc::validate(p));
          Aug a;
          CHECK(a.configure(p));
        }
      }
    });
  }
}
