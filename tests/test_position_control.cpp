// The thrust side of the outer loop, against definitions written independently of the library's
// trigonometry-free forms: the tilt limit by its angle (acos), acceleration_to_thrust by its
// inverse map, and the precomputed ThrustMap against the map derived on every call.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "rcac/autopilot/position_control.hpp"

using namespace rcac::vehicle;

namespace {
double angle_between(const Vec3<double>& a, const Vec3<double>& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}
}  // namespace

TEMPLATE_TEST_CASE("position: limit_tilt by the angle it is defined by", "[position]", float, double) {
  using S = TestType;
  const double tol = std::is_same<S, float>::value ? 2e-6 : 1e-12;
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> lim(0.05, 1.5);
  const Vec3<S> up = Vec3<S>::UnitZ();
  int limited = 0, kept = 0;
  for (int k = 0; k < 5000; ++k) {
    const Vec3<double> d = Vec3<double>(n(rng), n(rng), n(rng)).normalized();
    const double max_angle = lim(rng);
    Vec3<S> v = d.cast<S>();
    const Vec3<S> before = v;
    const bool did = limit_tilt<S>(v, up, S(max_angle));
    const double angle = angle_between(before.template cast<double>(), Vec3<double>::UnitZ());
    if (std::abs(angle - max_angle) < 1e-4) continue;  // too close to call in float
    CHECK(did == (angle > max_angle));
    if (did) {
      ++limited;
      // Exactly at the limit, still a unit vector, same azimuth.
      CHECK(angle_between(v.template cast<double>(), Vec3<double>::UnitZ()) ==
            Approx(max_angle).margin(10 * tol));
      CHECK(double(v.norm()) == Approx(1.0).margin(10 * tol));
      const double az0 = std::atan2(double(before.y()), double(before.x()));
      const double az1 = std::atan2(double(v.y()), double(v.x()));
      if (std::hypot(double(before.x()), double(before.y())) > 1e-3)
        CHECK(std::remainder(az1 - az0, 2 * M_PI) == Approx(0.0).margin(1e3 * tol));
    } else {
      ++kept;
      CHECK(v == before);
    }
  }
  CHECK(limited > 1000);
  CHECK(kept > 500);
  // The overload taking the precomputed limit is the same function.
  Vec3<S> a = Vec3<S>(S(1), S(0.5), S(0.2)).normalized(), b = a;
  limit_tilt<S>(a, up, S(0.4));
  limit_tilt<S>(b, up, TiltLimit<S>::of(S(0.4)));
  CHECK(a == b);
}

TEMPLATE_TEST_CASE("position: acceleration_to_thrust inverts exactly when nothing limits", "[position]",
                   float, double) {
  using S = TestType;
  const double tol = std::is_same<S, float>::value ? 1e-4 : 1e-10;
  PositionControlParams<S> p;
  const ThrustMap<S> map = ThrustMap<S>::of(p);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> xy(-12, 12), z(-6, 6);
  int unlimited = 0;
  for (int k = 0; k < 5000; ++k) {
    const Vec3<S> a(S(xy(rng)), S(xy(rng)), S(z(rng)));
    const ThrustResult<S> r = acceleration_to_thrust<S>(a, p, map);
    // The per-call form derives the same map: bit-identical results.
    const ThrustResult<S> r2 = acceleration_to_thrust<S>(a, p);
    CHECK(r.thrust == r2.thrust);
    CHECK(r.acceleration == r2.acceleration);
    // Always within the thrust and tilt limits.
    CHECK(double(r.thrust.norm()) <= double(p.thrust_max) * (1 + 1e-5));
    CHECK(double(-r.thrust.z()) >= double(p.thrust_min) * (1 - 1e-5) * std::cos(double(p.tilt_max)));
    const double tilt = angle_between(-r.thrust.template cast<double>(), Vec3<double>::UnitZ());
    CHECK(tilt <= double(p.tilt_max) + 1e-5);
    if (!r.limited_xy && !r.limited_z) {
      ++unlimited;
      // Unlimited: PX4's map written out in double (body axis normalise(-a_x, -a_y, g), vertical
      // thrust a_z h/g - h), and the acceleration handed back unchanged.
      const Vec3<double> ad = a.template cast<double>();
      const Vec3<double> dir = Vec3<double>(-ad.x(), -ad.y(), double(p.gravity)).normalized();
      const double h = double(p.hover_thrust), g = double(p.gravity);
      const double collective = (ad.z() * h / g - h) / dir.z();
      const Vec3<double> expected = collective * dir;
      for (int i = 0; i < 3; ++i) CHECK(double(r.thrust[i]) == Approx(expected[i]).margin(tol));
      CHECK(r.acceleration == a);
    }
  }
  CHECK(unlimited > 500);
}
