// Mission planner: Hilbert waypoints are a Hilbert curve, the trapezoidal profile against its
// closed form, the whole mission's duration, rejection of invalid missions.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <limits>
#include <set>
#include <type_traits>
#include <utility>

#include "rcac/sim/mission.hpp"

using namespace rcac;
using namespace rcac::vehicle;

TEMPLATE_TEST_CASE("mission: Hilbert waypoints form a Hilbert curve", "[mission]", float, double) {
  using S = TestType;
  for (int order = 1; order <= 3; ++order) {
    HilbertParams<S> hp;
    hp.order = order;
    hp.spacing = S(2.5);
    hp.altitude = S(7);
    hp.origin = Vec3<S>(S(1), S(-2), S(0.5));
    std::array<Vec3<S>, 64> wp{};
    int n = 0;
    REQUIRE(hilbert_waypoints<S>(hp, wp.data(), 64, n).ok());
    const int side = 1 << order;
    REQUIRE(n == side * side);
    std::set<std::pair<int, int>> cells;
    for (int i = 0; i < n; ++i) {
      const Vec3<S> c = (wp[std::size_t(i)] - hp.origin) / hp.spacing;
      const int x = int(std::lround(double(c.x())));
      const int y = int(std::lround(double(c.y())));
      CHECK(double(c.x()) == Approx(x).margin(1e-5));  // on the grid
      CHECK(double(c.y()) == Approx(y).margin(1e-5));
      CHECK(double(wp[std::size_t(i)].z()) == Approx(0.5 - 7).margin(1e-5));
      CHECK(x >= 0);
      CHECK(x < side);
      CHECK(y >= 0);
      CHECK(y < side);
      cells.insert({x, y});
      if (i > 0) {  // consecutive points are grid neighbours
        CHECK(double((wp[std::size_t(i)] - wp[std::size_t(i - 1)]).norm()) ==
              Approx(2.5).epsilon(1e-5));
      }
    }
    CHECK(int(cells.size()) == n);  // every cell exactly once
    // A Hilbert curve starts and ends at adjacent corners of the square.
    const Vec3<S> first = (wp[0] - hp.origin) / hp.spacing;
    const Vec3<S> last = (wp[std::size_t(n - 1)] - hp.origin) / hp.spacing;
    CHECK(double(first.template head<2>().norm()) == Approx(0).margin(1e-5));
    CHECK(double(last.template head<2>().norm()) == Approx(side - 1).epsilon(1e-5));
  }
  // Order 1 is the "U": (0,0) (0,1) (1,1) (1,0).
  int x = 0, y = 0;
  const int expect[4][2] = {{0, 0}, {0, 1}, {1, 1}, {1, 0}};
  for (int d = 0; d < 4; ++d) {
    hilbert_cell(1, d, x, y);
    CHECK(x == expect[d][0]);
    CHECK(y == expect[d][1]);
  }
  HilbertParams<S> bad;
  std::array<Vec3<S>, 16> wp{};
  int n = 0;
  bad.order = 0;
  CHECK(std::string(hilbert_waypoints<S>(bad, wp.data(), 16, n).parameter) == "order");
  bad = HilbertParams<S>{};
  bad.spacing = S(0);
  CHECK(std::string(hilbert_waypoints<S>(bad, wp.data(), 16, n).parameter) == "spacing");
  bad = HilbertParams<S>{};
  bad.altitude = std::numeric_limits<S>::quiet_NaN();
  CHECK(std::string(hilbert_waypoints<S>(bad, wp.data(), 16, n).parameter) == "altitude");
  bad = HilbertParams<S>{};
  bad.order = 3;
  CHECK(std::string(hilbert_waypoints<S>(bad, wp.data(), 16, n).parameter) == "capacity");
}

TEMPLATE_TEST_CASE("mission: trapezoidal and triangular profiles", "[mission]", float, double) {
  using S = TestType;
  // L = 10, v = 2, a = 1: ramps of 2 s covering 2 m each, cruise 6 m in 3 s; T = L/v + v/a = 7.
  auto p = TrapezoidProfile<S>::make(S(10), S(2), S(1));
  CHECK_FALSE(p.triangular());
  CHECK(p.duration == Approx(7.0));
  CHECK(p.peak_speed == Approx(2.0));
  S vmax = S(0);
  S prev_s = S(0), prev_v = S(0);
  const S h = S(0.001);
  for (int k = 1; k <= 7000; ++k) {
    const S t = S(k) * h;
    const auto x = p.sample(t);
    vmax = x.v > vmax ? x.v : vmax;
    CHECK(x.v <= S(2) + S(1e-5));
    CHECK(std::abs(double(x.a)) <= 1.0 + 1e-6);
    // Consistency: v is ds/dt and |dv/dt| <= a_max (the feedforward matches the position).
    // (trapezoid rule: exact for the piecewise-linear speed, up to float rounding of s ~ 10 m)
    const double tol = std::is_same<S, float>::value ? 5e-3 : 1e-6;
    CHECK(double(x.s - prev_s) / double(h) == Approx(0.5 * double(x.v + prev_v)).margin(tol));
    CHECK(std::abs(double(x.v - prev_v)) / double(h) <= 1.0 + 1e-2);
    prev_s = x.s;
    prev_v = x.v;
  }
  CHECK(vmax == Approx(2.0));
  CHECK(p.sample(S(3.5)).s == Approx(5.0));  // symmetric
  CHECK(p.sample(S(8)).s == Approx(10.0));
  CHECK(p.sample(S(8)).v == Approx(0.0));
  // L = 2 < v^2 / a = 4: triangular, peak sqrt(L a) = sqrt 2, T = 2 sqrt(L / a).
  p = TrapezoidProfile<S>::make(S(2), S(2), S(1));
  CHECK(p.triangular());
  CHECK(p.peak_speed == Approx(std::sqrt(2.0)));
  CHECK(p.duration == Approx(2 * std::sqrt(2.0)));
  CHECK(p.sample(S(std::sqrt(2.0))).v == Approx(std::sqrt(2.0)).epsilon(1e-5));
  CHECK(p.sample(S(std::sqrt(2.0))).s == Approx(1.0).epsilon(1e-5));
  // Exactly v^2 / a: the boundary case reaches v_max with no cruise.
  p = TrapezoidProfile<S>::make(S(4), S(2), S(1));
  CHECK(p.duration == Approx(4.0));
  CHECK(p.peak_speed == Approx(2.0));
}

TEMPLATE_TEST_CASE("mission: the order-2 Hilbert mission, timing and setpoints", "[mission]",
                   float, double) {
  using S = TestType;
  HilbertParams<S> hp;  // order 2, 5 m grid, 10 m altitude
  std::array<Vec3<S>, 16> wp{};
  int n = 0;
  REQUIRE(hilbert_waypoints<S>(hp, wp.data(), 16, n).ok());
  Mission<S, 16> m;
  MissionParams<S> mp;  // cruise 2, climb 1.5, descent 1, a_max 1
  REQUIRE(m.configure(mp, Vec3<S>::Zero(), wp.data(), n).ok());
  // take-off 10 m at 1.5: 10/1.5 + 1.5; 15 legs of 5 m: 5/2 + 2; landing 10 m at 1: 10 + 1.
  const double expected = (10.0 / 1.5 + 1.5) + 15 * 4.5 + 11.0;
  CHECK(m.duration() == Approx(expected).epsilon(1e-6));
  CHECK(m.segment_count() == 18);  // take-off, zero-length leg to waypoint 0, 15 legs, landing
  // Each waypoint is reached, at rest, at the start of its outgoing segment.
  for (int k = 2; k < 17; ++k) {
    const auto& seg = m.segment(k);
    const auto sp = m.setpoint(seg.start_time);
    CHECK(double((sp.position - wp[std::size_t(k - 2)]).norm()) == Approx(0).margin(1e-4));
    CHECK(double(sp.velocity.norm()) == Approx(0).margin(1e-4));
  }
  // Mid-leg: cruising at 2 m/s along the leg with zero acceleration.
  const auto& leg = m.segment(5);
  const auto mid = m.setpoint(leg.start_time + leg.profile.duration / S(2));
  CHECK(double(mid.velocity.norm()) == Approx(2.0).epsilon(1e-5));
  CHECK(double(mid.acceleration.norm()) == Approx(0).margin(1e-6));
  // Take-off climbs straight up at most at climb_speed; landing ends on the ground at rest.
  const auto up = m.setpoint(S(4));
  CHECK(double(up.velocity.z()) == Approx(-1.5).epsilon(1e-5));
  CHECK(double(up.position.template head<2>().norm()) == Approx(0).margin(1e-6));
  const auto end = m.setpoint(m.duration() + S(5));
  CHECK(double((end.position - Vec3<S>(wp[15].x(), wp[15].y(), S(0))).norm()) ==
        Approx(0).margin(1e-4));
  CHECK(double(end.velocity.norm()) == Approx(0).margin(1e-9));
  const auto before = m.setpoint(S(-1));
  CHECK(double(before.position.norm()) == Approx(0).margin(1e-9));
  CHECK(before.yaw == Approx(0));
  // The position setpoint is continuous over the whole mission (no jumps between segments).
  Vec3<S> prev = m.setpoint(S(0)).position;
  for (int k = 1; k <= 9000; ++k) {
    const Vec3<S> p = m.setpoint(S(k) * S(0.01)).position;
    CHECK(double((p - prev).norm()) <= 0.0201);
    prev = p;
  }
}

TEMPLATE_TEST_CASE("mission: invalid missions are rejected, naming the parameter", "[mission]",
                   float, double) {
  using S = TestType;
  Mission<S, 4> m;
  MissionParams<S> mp;
  std::array<Vec3<S>, 5> wp{};
  for (int i = 0; i < 5; ++i) wp[std::size_t(i)] = Vec3<S>(S(i), S(0), S(-5));
  REQUIRE(m.configure(mp, Vec3<S>::Zero(), wp.data(), 4).ok());
  const S good_duration = m.duration();
  CHECK(std::string(m.configure(mp, Vec3<S>::Zero(), wp.data(), 0).parameter) == "waypoints");
  CHECK(std::string(m.configure(mp, Vec3<S>::Zero(), nullptr, 3).parameter) == "waypoints");
  CHECK(std::string(m.configure(mp, Vec3<S>::Zero(), wp.data(), 5).parameter) == "waypoints");
  wp[2].y() = std::numeric_limits<S>::infinity();
  CHECK(m.configure(mp, Vec3<S>::Zero(), wp.data(), 4).code == ErrorCode::non_finite);
  wp[2].y() = S(0);
  const Vec3<S> bad_home(S(0), std::numeric_limits<S>::quiet_NaN(), S(0));
  CHECK(std::string(m.configure(mp, bad_home, wp.data(), 4).parameter) == "home");
  auto p = mp;
  p.cruise_speed = S(0);
  CHECK(std::string(m.configure(p, Vec3<S>::Zero(), wp.data(), 4).parameter) == "cruise_speed");
  p = mp;
  p.max_acceleration = S(-1);
  CHECK(std::string(m.configure(p, Vec3<S>::Zero(), wp.data(), 4).parameter) ==
        "max_acceleration");
  p = mp;
  p.climb_speed = std::numeric_limits<S>::quiet_NaN();
  CHECK(std::string(m.configure(p, Vec3<S>::Zero(), wp.data(), 4).parameter) == "climb_speed");
  p = mp;
  p.descent_speed = S(0);
  CHECK(std::string(m.configure(p, Vec3<S>::Zero(), wp.data(), 4).parameter) == "descent_speed");
  CHECK(m.duration() == Approx(double(good_duration)));  // the valid mission is kept
}
