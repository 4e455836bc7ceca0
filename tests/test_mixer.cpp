// Quad-X allocation: demand reproduced from the rotor thrusts (recomputed with the plant's moment
// model, independently of the mixer's matrices), saturation inside [0, 1] with roll/pitch first.
#include <catch2/catch.hpp>

#include <random>

#include "rcac/autopilot/mixer.hpp"
#include "rcac/sim/plant_params.hpp"

using namespace rcac;
using namespace rcac::vehicle;

namespace {

template <class S>
RotorGeometry<S> x500_geometry() {
  const RotorGeometry<double> g = geometry(x500());
  RotorGeometry<S> out;
  out.x = g.x.cast<S>();
  out.y = g.y.cast<S>();
  out.spin = g.spin.cast<S>();
  out.max_thrust = S(g.max_thrust);
  out.yaw_per_thrust = S(g.yaw_per_thrust);
  return out;
}

// Total thrust (N) and moment (N m) of rotor thrusts t (normalised), plant_params.hpp's model:
// tau_i = (-y_i T_i, x_i T_i, spin_i k_q T_i).
template <class S>
Eigen::Matrix<double, 4, 1> physical_wrench(const RotorGeometry<S>& g, const RotorCommand<S>& t) {
  Eigen::Matrix<double, 4, 1> w = Eigen::Matrix<double, 4, 1>::Zero();
  for (int i = 0; i < 4; ++i) {
    const double T = double(t[i]) * double(g.max_thrust);
    w[0] += T;
    w[1] += -double(g.y[i]) * T;
    w[2] += double(g.x[i]) * T;
    w[3] += double(g.spin[i]) * double(g.yaw_per_thrust) * T;
  }
  return w;
}

}  // namespace

TEMPLATE_TEST_CASE("mixer: normalisation from the geometry", "[mixer]", float, double) {
  using S = TestType;
  Mixer<S> m;
  const auto g = x500_geometry<S>();
  REQUIRE(m.configure(g).ok());
  const double tmax = 8.54858e-6 * 1e6;
  // One side full, the other off: 2 rotors * 0.174 m * T_max; yaw: 2 rotors * k_q * T_max.
  CHECK(m.max_moment()[0] == Approx(2 * 0.174 * tmax).epsilon(1e-5));
  CHECK(m.max_moment()[1] == Approx(2 * 0.174 * tmax).epsilon(1e-5));
  CHECK(m.max_moment()[2] == Approx(2 * 0.016 * tmax).epsilon(1e-5));
  // Symmetric quad-X: every entry is 1 (collective) or +-1/2 (moments).
  for (int i = 0; i < 4; ++i) {
    CHECK(m.allocation()(i, 0) == Approx(1.0).epsilon(1e-5));
    for (int j = 1; j < 4; ++j) CHECK(std::abs(double(m.allocation()(i, j))) == Approx(0.5).epsilon(1e-5));
  }
  // Rotor 0 is front-right, spin +1: positive pitch and yaw raise it, positive roll lowers it.
  CHECK(m.allocation()(0, 1) < S(0));
  CHECK(m.allocation()(0, 2) > S(0));
  CHECK(m.allocation()(0, 3) > S(0));
}

TEMPLATE_TEST_CASE("mixer: unsaturated demand is reproduced", "[mixer]", float, double) {
  using S = TestType;
  Mixer<S> m;
  const auto g = x500_geometry<S>();
  REQUIRE(m.configure(g).ok());
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> c(0.4, 0.6), mo(-0.13, 0.13);
  for (int k = 0; k < 500; ++k) {
    const S coll = S(c(rng));
    const Vec3<S> mom(S(mo(rng)), S(mo(rng)), S(mo(rng)));
    const MixerOutput<S> out = m.mix(coll, mom);
    CHECK_FALSE(out.saturated);
    const auto w = physical_wrench(g, out.rotors);
    const double tol = std::is_same<S, float>::value ? 2e-5 : 1e-10;
    CHECK(w[0] == Approx(4.0 * double(coll) * double(g.max_thrust)).epsilon(tol));
    for (int j = 0; j < 3; ++j)
      CHECK(w[j + 1] == Approx(double(mom[j]) * double(m.max_moment()[j])).margin(tol * 10));
    CHECK(out.collective == Approx(double(coll)).epsilon(tol));
    // What the mixer reports as achieved is what the rotors produce (the plant's wrench model).
    CHECK(double(out.collective) == Approx(w[0] / (4.0 * double(g.max_thrust))).epsilon(tol));
    for (int j = 0; j < 3; ++j)
      CHECK(double(out.moment[j]) == Approx(w[j + 1] / double(m.max_moment()[j])).margin(tol * 10));
  }
}

TEMPLATE_TEST_CASE("mixer: saturation stays in [0, 1] and keeps roll/pitch first", "[mixer]",
                   float, double) {
  using S = TestType;
  Mixer<S> m;
  REQUIRE(m.configure(x500_geometry<S>()).ok());
  // Full roll and full yaw at mid thrust: roll fits exactly (rotors 0 and 1), yaw gets nothing.
  MixerOutput<S> out = m.mix(S(0.5), Vec3<S>(S(1), S(0), S(1)));
  CHECK(out.saturated);
  CHECK(out.moment[0] == Approx(1.0).epsilon(1e-5));
  CHECK(out.moment[2] == Approx(0.0).margin(1e-5));
  CHECK(out.collective == Approx(0.5).epsilon(1e-5));
  // Roll 0.4 and yaw 1: roll puts rotors 1, 2 at 0.7 and 0, 3 at 0.3; yaw raises 0, 1 and lowers
  // 2, 3 by 0.5 per unit, so rotors 1 (to 1) and 3 (to 0) allow 0.3 / 0.5 = 0.6 of it.
  out = m.mix(S(0.5), Vec3<S>(S(0.4), S(0), S(1)));
  CHECK(out.moment[0] == Approx(0.4).epsilon(1e-5));
  CHECK(out.moment[2] == Approx(0.6).epsilon(1e-4));
  CHECK(out.rotors[1] == Approx(1.0).epsilon(1e-5));
  CHECK(out.rotors[3] == Approx(0.0).margin(1e-5));
  // High thrust and roll: the collective gives way, roll does not.
  out = m.mix(S(0.9), Vec3<S>(S(0.5), S(0), S(0)));
  CHECK(out.moment[0] == Approx(0.5).epsilon(1e-5));
  CHECK(out.collective == Approx(0.75).epsilon(1e-5));
  // Zero thrust and pitch: the collective is raised to make room (attitude first).
  out = m.mix(S(0), Vec3<S>(S(0), S(-0.2), S(0)));
  CHECK(out.moment[1] == Approx(-0.2).epsilon(1e-5));
  CHECK(out.collective == Approx(0.1).epsilon(1e-5));
  // Roll and pitch beyond the range: scaled together, the ratio (tilt direction) is kept.
  out = m.mix(S(0.5), Vec3<S>(S(0.9), S(-0.6), S(0)));
  CHECK(out.moment[0] / out.moment[1] == Approx(-1.5).epsilon(1e-5));
  CHECK(out.moment[0] == Approx(0.6).epsilon(1e-5));  // spread 1.5 scaled to 1
  // Any demand, even absurd: rotors in [0, 1], never NaN.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> c(-0.5, 1.5), mo(-2, 2);
  for (int k = 0; k < 2000; ++k) {
    out = m.mix(S(c(rng)), Vec3<S>(S(mo(rng)), S(mo(rng)), S(mo(rng))));
    CHECK(out.rotors.minCoeff() >= S(0));
    CHECK(out.rotors.maxCoeff() <= S(1));
  }
  out = m.mix(std::numeric_limits<S>::quiet_NaN(), Vec3<S>::Zero());
  CHECK(out.rotors.isZero());
}

TEMPLATE_TEST_CASE("mixer: rejects a bad geometry, naming it", "[mixer]", float, double) {
  using S = TestType;
  Mixer<S> m;
  auto g = x500_geometry<S>();
  g.max_thrust = S(0);
  CHECK(std::string(m.configure(g).parameter) == "max_thrust");
  g = x500_geometry<S>();
  g.x.setZero();  // all rotors on the y axis: no pitch authority
  CHECK(m.configure(g).code == ErrorCode::inconsistent);
  g = x500_geometry<S>();
  g.spin.setOnes();  // no negative yaw
  CHECK(std::string(m.configure(g).parameter) == "spin");
  g = x500_geometry<S>();
  g.y[2] = std::numeric_limits<S>::quiet_NaN();
  CHECK(std::string(m.configure(g).parameter) == "y");
}

TEMPLATE_TEST_CASE("mixer: yaw gets the largest share that fits", "[mixer]", float, double) {
  // The yaw scale s is the largest in [0, 1] that keeps every rotor in [0, 1] (compared crosswise in
  // the mixer). Independent check: the achieved yaw has the demand's sign and at most its size, and
  // when it falls short, some rotor sits at a bound, and a slightly larger yaw would leave [0, 1].
  using S = TestType;
  const double tol = std::is_same<S, float>::value ? 2e-5 : 1e-10;
  Mixer<S> m;
  REQUIRE(m.configure(x500_geometry<S>()).ok());
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> c(0.0, 1.0), rp(-0.6, 0.6), yw(-1.0, 1.0);
  int short_of_demand = 0;
  for (int k = 0; k < 5000; ++k) {
    const double yaw = yw(rng);
    const MixerOutput<S> out = m.mix(S(c(rng)), Vec3<S>(S(rp(rng)), S(rp(rng)), S(yaw)));
    const double got = double(out.moment[2]);
    CHECK(got * yaw >= -tol);
    CHECK(std::abs(got) <= std::abs(yaw) + tol);
    if (std::abs(got) < std::abs(yaw) - 1e-3) {
      ++short_of_demand;
      const double lo = double(out.rotors.minCoeff()), hi = double(out.rotors.maxCoeff());
      CHECK((lo <= tol || hi >= 1 - tol));
      // One percent more of the yaw column would push that rotor out.
      const Vec4<S> more = out.rotors + S(0.01 * yaw) * m.allocation().col(3);
      CHECK((double(more.minCoeff()) < 0 || double(more.maxCoeff()) > 1));
    }
  }
  CHECK(short_of_demand > 200);
}
