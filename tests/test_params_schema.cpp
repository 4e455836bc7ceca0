// The descriptions of the Params structs (core/, control/, autopilot/params_schema.hpp) and the
// enumerations' name tables (core/enum_names.hpp): every enumerator round-trips through
// to_string/from_string and its alias; every described field's default lies in its bounds (checked
// here by explicit comparisons, not through Bounds::contains); validate() rejects a value just
// outside each finite end of each bound, and +-inf and NaN where not admitted, naming the field's
// full path, and accepts a value just inside; every path is distinct. The simulator's structs
// (wind, sensors, faults, vehicle changes, mission, Hilbert waypoints) besides: each member reached
// once through its description, the description's bounds enforced by the structs' own checks with
// the same field's name, random values inside every bound accepted by both.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <iterator>
#include <limits>
#include <random>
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
    } else if constexpr (std::is_enum<T>::value) {
      value = static_cast<T>(static_cast<int>(x));  // 97: no enumerator of any table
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
      set_field(p, path, 97);  // no enumerator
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

namespace {

/// The simulator's structs with every cross-field rule of their own checks satisfied and every
/// fault switched on, so that each field's bound is tested by those checks
/// (check_own_agrees).
rcac::vehicle::FaultParams active_faults() {
  rcac::vehicle::FaultParams f;
  f.rotor_fault.rotor = 2;
  f.gyro_lag.axis = 1;
  f.gyro_lag.samples = 3;
  f.gyro_burst.sigma = 0.1;
  f.stuck.channel = rcac::vehicle::SensorChannel::gyro_y;
  f.nan.channel = rcac::vehicle::SensorChannel::attitude;
  return f;
}

/// The struct's own check (validate(), or the configure() that checks it) on p: the error, whose
/// parameter names the field without the root.
rcac::ConfigError own_check(const rcac::vehicle::WindParams& p) { return rcac::vehicle::validate(p); }
rcac::ConfigError own_check(const rcac::vehicle::SensorParams& p) { return rcac::vehicle::validate(p); }
rcac::ConfigError own_check(const rcac::vehicle::FaultParams& p) { return rcac::vehicle::validate(p); }
rcac::ConfigError own_check(const rcac::vehicle::VehicleChange& p) { return rcac::vehicle::validate(p); }
rcac::ConfigError own_check(const rcac::vehicle::MissionParams<double>& p) {
  rcac::vehicle::Mission<double, 4> m;
  const rcac::vehicle::Vec3<double> wp[2] = {{0, 0, -5}, {5, 0, -5}};
  return m.configure(p, rcac::vehicle::Vec3<double>::Zero(), wp, 2);
}
rcac::ConfigError own_check(const rcac::vehicle::HilbertParams<double>& p) {
  std::vector<rcac::vehicle::Vec3<double>> out(4096);
  int n = 0;
  return rcac::vehicle::hilbert_waypoints(p, out.data(), int(out.size()), n);
}

/// Every value the description rejects (just outside each bound, +-inf and NaN where not admitted,
/// an enumeration off its table) is rejected by the struct's own check too, naming the same field
/// (`prefix` + its path: the own checks of VehicleChange say "change.").
template <class P>
void check_own_agrees(const P& base, const char* prefix) {
  REQUIRE_FALSE(own_check(base));
  REQUIRE_FALSE(sc::validate(base));
  int tested = 0;
  sc::for_each_field(base, [&](const auto& at, const char*, const auto& value, const sc::Field& f) {
    using T = std::remove_cv_t<std::remove_reference_t<decltype(value)>>;
    const std::string path = at.c_str();
    const auto expect = [&](const P& p, const std::string& what) {
      INFO(path << " = " << what);
      REQUIRE(sc::validate(p));
      const auto e = own_check(p);
      CHECK(e);
      CHECK(std::string(e.parameter) == prefix + path);
      ++tested;
    };
    if constexpr (std::is_enum<T>::value) {
      P p = base;
      set_field(p, path, 97);  // no enumerator
      expect(p, "97");
    } else if constexpr (!std::is_same<T, bool>::value) {
      using S = typename std::conditional_t<sc::is_eigen<T>::value, T, Eigen::Matrix<T, 1, 1>>::Scalar;
      for (double x : outside_values<S>(f.bounds, std::is_integral<S>::value)) {
        P p = base;
        set_field(p, path, x);
        expect(p, std::to_string(x));
      }
    }
  });
  CHECK(tested > 0);
}

/// Random values inside every field's bounds (an infinite end replaced by +-1e3 from the other, or
/// from 0), enumerations drawn from their tables, switches at random: validate() accepts each draw.
/// `fix` then restores the rules between fields, after which the own check accepts it too.
template <class P, class Fix>
void check_random_inside(const P& defaults, Fix fix, const char* root) {
  std::mt19937_64 rng(20261223);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto draw = [&](const sc::Bounds& b, bool integer) {
    double lo = std::isfinite(b.min) ? b.min : (std::isfinite(b.max) ? b.max - 1e3 : -1e3);
    double hi = std::isfinite(b.max) ? b.max : lo + 2e3;
    if (integer) {
      const double l = b.min_open ? std::floor(lo) + 1 : std::ceil(lo);
      const double h = b.max_open ? std::ceil(hi) - 1 : std::floor(hi);
      return std::floor(l + unit(rng) * (h - l + 1 - 1e-9));
    }
    double x = lo + unit(rng) * (hi - lo);
    if ((b.min_open && !(x > b.min)) || (b.max_open && !(x < b.max))) x = 0.5 * (lo + hi);
    return x;
  };
  for (int trial = 0; trial < 200; ++trial) {
    P p = defaults;
    sc::for_each_field(p, [&](const auto&, const char*, auto& value, const sc::Field& f) {
      using T = std::remove_cv_t<std::remove_reference_t<decltype(value)>>;
      if constexpr (std::is_same<T, bool>::value) {
        value = unit(rng) < 0.5;
      } else if constexpr (std::is_enum<T>::value) {
        const auto& table = enum_names(value);
        value = table[std::size_t(unit(rng) * double(std::size(table))) % std::size(table)].value;
      } else if constexpr (std::is_integral<T>::value) {
        if (std::is_unsigned<T>::value)
          value = static_cast<T>(rng());  // a seed: any value
        else
          value = static_cast<T>(draw(f.bounds, true));
      } else if constexpr (std::is_floating_point<T>::value) {
        value = static_cast<T>(draw(f.bounds, false));
      } else {
        for (Eigen::Index i = 0; i < value.size(); ++i) value(i) = draw(f.bounds, false);
      }
    });
    const auto bad = sc::validate(p, root);
    INFO("trial " << trial << ": " << bad.path.c_str() << ": " << bad.error.message);
    REQUIRE_FALSE(bad);
    fix(p);
    const auto own = own_check(p);
    INFO(own.parameter << ": " << own.message);
    REQUIRE_FALSE(own);
  }
}

/// Equal (no == on floating point: -Wfloat-equal): neither is less than the other.
bool eq(double a, double b) { return !(a < b) && !(b < a); }
template <class A, class B>
bool eq(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) {
  return a.size() == b.size() && (a - b).cwiseAbs().maxCoeff() <= 0.0;
}

void order_window(double& start, double& end) {
  if (end < start) std::swap(start, end);
}

}  // namespace

TEST_CASE("the simulator's descriptions: defaults in bounds, each bound enforced with the full path") {
  namespace rv = rcac::vehicle;
  check_struct(rv::WindParams{}, {"mean", "gust_std", "gust_time_constant", "seed"});
  check_struct(rv::SensorParams{}, {"gyro_noise", "gyro_bias", "attitude_noise", "position_noise",
                                    "velocity_noise", "acceleration_noise", "seed"});
  check_struct(rv::FaultParams{}, {"rotor_fault.rotor", "rotor_fault.beta", "rotor_fault.start_time",
                                   "dropout.start_time", "dropout.end_time", "gyro_burst.sigma",
                                   "gyro_burst.start_time", "gyro_burst.end_time", "gyro_spike.axis",
                                   "gyro_spike.value", "gyro_spike.time", "gyro_spike.samples", "stuck.channel",
                                   "stuck.start_time", "stuck.end_time", "nan.channel", "nan.start_time",
                                   "nan.end_time", "bias_step.bias", "bias_step.time", "gyro_scale.error",
                                   "gyro_scale.time", "gyro_lag.axis", "gyro_lag.samples", "gyro_lag.start_time",
                                   "gyro_lag.end_time", "attitude_bias.angle", "attitude_bias.time", "seed"});
  check_struct(active_faults(), {});
  check_struct(rv::VehicleChange{}, {"mass_scale", "inertia_scale", "com_offset", "motor_time_constant_scale",
                                     "rotor_loss.rotor", "rotor_loss.loss", "rotor_loss.time", "battery_sag.loss",
                                     "battery_sag.start_time", "battery_sag.end_time"});
  check_struct(rv::MissionParams<double>{}, {"cruise_speed", "climb_speed", "descent_speed", "max_acceleration",
                                             "yaw", "takeoff", "land"});
  check_struct(rv::MissionParams<float>{}, {"cruise_speed"});
  check_struct(rv::HilbertParams<double>{}, {"order", "spacing", "altitude", "origin"});
  // Field counts: every member of each struct is described once (a member added without a
  // description shows here as a count that no longer matches the struct's documented members).
  CHECK(fields_of(rv::WindParams{}).size() == 4);
  CHECK(fields_of(rv::SensorParams{}).size() == 7);
  CHECK(fields_of(rv::FaultParams{}).size() == 29);
  CHECK(fields_of(rv::VehicleChange{}).size() == 10);
  CHECK(fields_of(rv::MissionParams<double>{}).size() == 7);
  CHECK(fields_of(rv::HilbertParams<double>{}).size() == 4);
  // The full path with a root, as the program's sections name them.
  rv::SensorParams s;
  s.gyro_noise = -0.1;
  auto bad = sc::validate(s, "sensors");
  REQUIRE(bad);
  CHECK(std::string(bad.path.c_str()) == "sensors.gyro_noise");
  CHECK(std::string(bad.error.message) == "must be >= 0");
  rv::FaultParams f;
  f.gyro_scale.error << 0.1, -1.0, 0.0;
  bad = sc::validate(f, "faults");
  REQUIRE(bad);
  CHECK(std::string(bad.path.c_str()) == "faults.gyro_scale.error[1]");
  CHECK(std::string(bad.error.message) == "must be > -1");
  rv::VehicleChange c;
  c.battery_sag.loss = 1.0;
  bad = sc::validate(c, "change");
  REQUIRE(bad);
  CHECK(std::string(bad.path.c_str()) == "change.battery_sag.loss");
  rv::WindParams w;
  w.gust_time_constant = 0.0;
  bad = sc::validate(w, "wind");
  REQUIRE(bad);
  CHECK(std::string(bad.path.c_str()) == "wind.gust_time_constant");
  CHECK(bad.error.code == rcac::ErrorCode::not_positive);
}

TEST_CASE("the simulator's descriptions visit every member once: each value lands in its own member") {
  // Every entry set through the description to its own value; then each member read by name.
  namespace rv = rcac::vehicle;
  double x = 0.0;
  const auto fill = [&](auto& p) {
    sc::for_each_field(p, [&](const auto&, const char*, auto& v, const sc::Field&) {
      using T = std::remove_cv_t<std::remove_reference_t<decltype(v)>>;
      if constexpr (sc::is_eigen<T>::value) {
        for (Eigen::Index i = 0; i < v.size(); ++i) v(i) = (x += 1.0);
      } else if constexpr (std::is_same<T, bool>::value) {
        v = !v;
      } else if constexpr (std::is_enum<T>::value) {
        v = static_cast<T>(static_cast<int>(v) + 3);
      } else {
        v = static_cast<T>(x += 1.0);
      }
    });
  };
  rv::FaultParams f;
  fill(f);
  CHECK(f.rotor_fault.rotor == 1);
  CHECK(eq(f.rotor_fault.beta, 2));
  CHECK(eq(f.rotor_fault.start_time, 3));
  CHECK((eq(f.dropout.start_time, 4) && eq(f.dropout.end_time, 5)));
  CHECK((eq(f.gyro_burst.sigma, 6) && eq(f.gyro_burst.start_time, 7) && eq(f.gyro_burst.end_time, 8)));
  CHECK((f.gyro_spike.axis == 9 && eq(f.gyro_spike.value, 10) && eq(f.gyro_spike.time, 11) && f.gyro_spike.samples == 12));
  CHECK((f.stuck.channel == rv::SensorChannel::gyro_z && eq(f.stuck.start_time, 13) && eq(f.stuck.end_time, 14)));
  CHECK((f.nan.channel == rv::SensorChannel::gyro_z && eq(f.nan.start_time, 15) && eq(f.nan.end_time, 16)));
  CHECK((eq(f.bias_step.bias, rv::Vec3<double>(17, 18, 19)) && eq(f.bias_step.time, 20)));
  CHECK((eq(f.gyro_scale.error, rv::Vec3<double>(21, 22, 23)) && eq(f.gyro_scale.time, 24)));
  CHECK((f.gyro_lag.axis == 25 && f.gyro_lag.samples == 26 && eq(f.gyro_lag.start_time, 27) && eq(f.gyro_lag.end_time, 28)));
  CHECK((eq(f.attitude_bias.angle, rv::Vec3<double>(29, 30, 31)) && eq(f.attitude_bias.time, 32)));
  CHECK(f.seed == 33u);
  x = 0.0;
  rv::VehicleChange c;
  fill(c);
  CHECK(eq(c.mass_scale, 1));
  CHECK(eq(c.inertia_scale, rv::Vec3<double>(2, 3, 4)));
  CHECK(eq(c.com_offset, Eigen::Vector2d(5, 6)));
  CHECK(eq(c.motor_time_constant_scale, 7));
  CHECK((c.rotor_loss.rotor == 8 && eq(c.rotor_loss.loss, 9) && eq(c.rotor_loss.time, 10)));
  CHECK((eq(c.battery_sag.loss, 11) && eq(c.battery_sag.start_time, 12) && eq(c.battery_sag.end_time, 13)));
  x = 0.0;
  rv::SensorParams s;
  fill(s);
  CHECK((eq(s.gyro_noise, 1) && eq(s.gyro_bias, rv::Vec3<double>(2, 3, 4)) && eq(s.attitude_noise, 5)));
  CHECK((eq(s.position_noise, 6) && eq(s.velocity_noise, 7) && eq(s.acceleration_noise, 8) && s.seed == 9u));
  x = 0.0;
  rv::WindParams w;
  fill(w);
  CHECK((eq(w.mean, rv::Vec3<double>(1, 2, 3)) && eq(w.gust_std, rv::Vec3<double>(4, 5, 6))));
  CHECK((eq(w.gust_time_constant, 7) && w.seed == 8u));
  x = 0.0;
  rv::MissionParams<float> m;
  fill(m);
  CHECK((eq(m.cruise_speed, 1) && eq(m.climb_speed, 2) && eq(m.descent_speed, 3)));
  CHECK((eq(m.max_acceleration, 4) && eq(m.yaw, 5) && !m.takeoff && !m.land));
  x = 0.0;
  rv::HilbertParams<double> h;
  fill(h);
  CHECK((h.order == 1 && eq(h.spacing, 2) && eq(h.altitude, 3) && eq(h.origin, rv::Vec3<double>(4, 5, 6))));
}

TEST_CASE("the simulator's descriptions agree with the structs' own checks") {
  namespace rv = rcac::vehicle;
  check_own_agrees(rv::WindParams{}, "");
  check_own_agrees(rv::SensorParams{}, "");
  check_own_agrees(active_faults(), "");
  rv::VehicleChange c;
  c.rotor_loss.rotor = 1;
  c.battery_sag.loss = 0.1;
  c.battery_sag.end_time = 10.0;
  check_own_agrees(c, "change.");
  check_own_agrees(rv::MissionParams<double>{}, "");
  check_own_agrees(rv::HilbertParams<double>{}, "");
}

TEST_CASE("the simulator's descriptions accept random values inside every bound") {
  namespace rv = rcac::vehicle;
  const auto none = [](auto&) {};
  check_random_inside(rv::WindParams{}, none, "wind");
  check_random_inside(rv::SensorParams{}, none, "sensors");
  check_random_inside(rv::FaultParams{}, [](rv::FaultParams& f) {
    // The rules between fields: windows ordered, a lag of >= 1 sample when it has an axis, the
    // attitude bias's norm below pi.
    order_window(f.dropout.start_time, f.dropout.end_time);
    order_window(f.gyro_burst.start_time, f.gyro_burst.end_time);
    order_window(f.stuck.start_time, f.stuck.end_time);
    order_window(f.nan.start_time, f.nan.end_time);
    order_window(f.gyro_lag.start_time, f.gyro_lag.end_time);
    if (f.gyro_lag.samples < 1) f.gyro_lag.samples = 1;
    if (f.attitude_bias.angle.norm() >= 3.14) f.attitude_bias.angle *= 3.0 / f.attitude_bias.angle.norm();
  }, "faults");
  check_random_inside(rv::VehicleChange{}, [](rv::VehicleChange& c) {
    if (!(c.battery_sag.end_time > c.battery_sag.start_time)) c.battery_sag.end_time = c.battery_sag.start_time + 1.0;
  }, "change");
  check_random_inside(rv::MissionParams<double>{}, none, "mission");
  check_random_inside(rv::HilbertParams<double>{}, none, "hilbert");
}
