// Mission planner: waypoints -> position, velocity and acceleration feedforward and yaw setpoints
// (docs/quadcopter.md "Autopilot / Mission").
//
// The mission is take-off (vertical, from `home` to the first waypoint's altitude), straight legs
// through the waypoints in order, stopping at each, and landing (vertical, down to home's
// altitude below the last waypoint). Every segment follows a trapezoidal speed profile:
// accelerate at a_max to v_max, cruise, decelerate at a_max; when the segment is too short to
// reach v_max (L < v_max^2 / a_max) the profile is triangular with peak speed sqrt(L a_max).
// The setpoint is a pure function of time, so replaying a log never depends on call history.
//
// Fixed capacity, no heap: Mission<Scalar, Capacity> holds at most Capacity waypoints.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>

#include "rcac/core/error.hpp"
#include "rcac/core/numeric.hpp"
#include "rcac/autopilot/types.hpp"

namespace rcac::vehicle {

/// Position, speed and acceleration along one straight segment of length L.
template <class Scalar>
struct TrapezoidSample {
  Scalar s = Scalar(0);  ///< distance travelled, m
  Scalar v = Scalar(0);  ///< speed, m/s
  Scalar a = Scalar(0);  ///< acceleration along the segment, m/s^2
};

template <class Scalar>
struct TrapezoidProfile {
  Scalar length = Scalar(0);        ///< m
  Scalar acceleration = Scalar(0);  ///< a_max, m/s^2
  Scalar peak_speed = Scalar(0);    ///< v_max, or sqrt(L a_max) when triangular
  Scalar accel_time = Scalar(0);    ///< duration of each ramp, s
  Scalar cruise_time = Scalar(0);   ///< s (0 when triangular)
  Scalar duration = Scalar(0);      ///< 2 accel_time + cruise_time, s

  bool triangular() const noexcept { return !(cruise_time > Scalar(0)); }

  /// Requires length >= 0, v_max > 0, a_max > 0 (the mission validates them).
  static TrapezoidProfile make(Scalar length, Scalar v_max, Scalar a_max) noexcept {
    TrapezoidProfile p;
    p.length = length;
    p.acceleration = a_max;
    if (length * a_max >= v_max * v_max) {
      p.peak_speed = v_max;
      p.accel_time = v_max / a_max;
      p.cruise_time = (length - v_max * v_max / a_max) / v_max;
    } else {
      p.peak_speed = std::sqrt(length * a_max);
      p.accel_time = p.peak_speed / a_max;
      p.cruise_time = Scalar(0);
    }
    p.duration = Scalar(2) * p.accel_time + p.cruise_time;
    return p;
  }

  TrapezoidSample<Scalar> sample(Scalar t) const noexcept {
    TrapezoidSample<Scalar> x;
    if (!(t > Scalar(0))) return x;
    if (!(t < duration)) {
      x.s = length;
      return x;
    }
    const Scalar ramp_distance = Scalar(0.5) * acceleration * accel_time * accel_time;
    if (t < accel_time) {
      x.a = acceleration;
      x.v = acceleration * t;
      x.s = Scalar(0.5) * acceleration * t * t;
    } else if (t < accel_time + cruise_time) {
      x.v = peak_speed;
      x.s = ramp_distance + peak_speed * (t - accel_time);
    } else {
      const Scalar r = duration - t;  // time left: the deceleration mirrors the acceleration
      x.a = -acceleration;
      x.v = acceleration * r;
      x.s = length - Scalar(0.5) * acceleration * r * r;
    }
    return x;
  }
};

template <class Scalar>
struct MissionParams {
  Scalar cruise_speed = Scalar(2);      ///< v_max along legs, m/s (also bounds legs' 3-D speed)
  Scalar climb_speed = Scalar(1.5);     ///< vertical speed limit going up, m/s
  Scalar descent_speed = Scalar(1);     ///< vertical speed limit going down, m/s
  Scalar max_acceleration = Scalar(1);  ///< a_max, m/s^2
  Scalar yaw = Scalar(0);               ///< heading held throughout, rad
  bool takeoff = true;  ///< start with a vertical climb from home; else start at waypoint 0
  bool land = true;     ///< end with a vertical descent to home's altitude
};

template <class Scalar>
struct MissionSegment {
  Vec3<Scalar> start = Vec3<Scalar>::Zero();
  Vec3<Scalar> direction = Vec3<Scalar>::Zero();  ///< unit (zero for a zero-length segment)
  TrapezoidProfile<Scalar> profile{};
  Scalar start_time = Scalar(0);
};

template <class Scalar, int Capacity = 64>
class Mission {
  static_assert(Capacity >= 1, "a mission needs room for one waypoint");

 public:
  using Params = MissionParams<Scalar>;
  using Segment = MissionSegment<Scalar>;
  static constexpr int max_segments = Capacity + 2;

  /// home: where the vehicle stands at t = 0 (world NED). waypoints: `count` points in order.
  /// A rejected mission leaves the previous one in place.
  ConfigError configure(const Params& p, const Vec3<Scalar>& home, const Vec3<Scalar>* waypoints,
                        int count) noexcept {
    if (auto e = check_positive(p.cruise_speed, "cruise_speed")) return e;
    if (auto e = check_positive(p.climb_speed, "climb_speed")) return e;
    if (auto e = check_positive(p.descent_speed, "descent_speed")) return e;
    if (auto e = check_positive(p.max_acceleration, "max_acceleration")) return e;
    if (auto e = check_finite(p.yaw, "yaw")) return e;
    if (auto e = check_finite(home, "home")) return e;
    if (waypoints == nullptr || count < 1)
      return config_error(ErrorCode::out_of_range, "waypoints", "must hold at least one waypoint");
    if (count > Capacity)
      return config_error(ErrorCode::out_of_range, "waypoints", "more waypoints than Capacity");
    for (int i = 0; i < count; ++i)
      if (!all_finite(waypoints[i]))
        return config_error(ErrorCode::non_finite, "waypoints", "every waypoint must be finite");

    params_ = p;
    n_ = 0;
    Scalar t = Scalar(0);
    Vec3<Scalar> at = home;
    if (p.takeoff) {
      const Vec3<Scalar> top(home.x(), home.y(), waypoints[0].z());
      add(at, top, t);
      at = top;
    } else {
      at = waypoints[0];
    }
    for (int i = 0; i < count; ++i) {
      if (!p.takeoff && i == 0) continue;
      add(at, waypoints[i], t);
      at = waypoints[i];
    }
    if (p.land) add(at, Vec3<Scalar>(at.x(), at.y(), home.z()), t);
    start_ = p.takeoff ? home : waypoints[0];
    end_ = at;
    if (p.land) end_.z() = home.z();
    duration_ = t;
    return config_ok();
  }

  /// Setpoint at time t (s since the mission started). Before 0: the start; after the end: the
  /// final point, at rest.
  TrajectorySetpoint<Scalar> setpoint(Scalar t) const noexcept {
    TrajectorySetpoint<Scalar> sp;
    sp.yaw = params_.yaw;
    sp.position = start_;
    if (n_ == 0 || !(t > Scalar(0))) return sp;
    if (!(t < duration_)) {
      sp.position = end_;
      return sp;
    }
    int k = 0;
    while (k + 1 < n_ && !(t < segments_[idx(k + 1)].start_time)) ++k;
    const Segment& s = segments_[idx(k)];
    const TrapezoidSample<Scalar> x = s.profile.sample(t - s.start_time);
    sp.position = s.start + x.s * s.direction;
    sp.velocity = x.v * s.direction;
    sp.acceleration = x.a * s.direction;
    return sp;
  }

  Scalar duration() const noexcept { return duration_; }
  int segment_count() const noexcept { return n_; }
  const Segment& segment(int i) const noexcept { return segments_[idx(i)]; }
  const Params& params() const noexcept { return params_; }
  const Vec3<Scalar>& start() const noexcept { return start_; }
  const Vec3<Scalar>& end() const noexcept { return end_; }

 private:
  static constexpr std::size_t idx(int i) noexcept { return static_cast<std::size_t>(i); }

  // Speed limit along a direction: cruise, and the vertical limits on its vertical component.
  Scalar speed_limit(const Vec3<Scalar>& d) const noexcept {
    Scalar v = params_.cruise_speed;
    const Scalar dz = d.z();
    if (dz < Scalar(0) && params_.climb_speed < v * -dz) v = params_.climb_speed / -dz;
    if (dz > Scalar(0) && params_.descent_speed < v * dz) v = params_.descent_speed / dz;
    return v;
  }

  void add(const Vec3<Scalar>& from, const Vec3<Scalar>& to, Scalar& t) noexcept {
    Segment s;
    s.start = from;
    const Vec3<Scalar> d = to - from;
    const Scalar length = d.norm();
    s.direction = length > Scalar(0) ? Vec3<Scalar>(d / length) : Vec3<Scalar>::Zero();
    s.profile = TrapezoidProfile<Scalar>::make(length, speed_limit(s.direction),
                                               params_.max_acceleration);
    s.start_time = t;
    t += s.profile.duration;
    segments_[idx(n_++)] = s;
  }

  Params params_{};
  std::array<Segment, static_cast<std::size_t>(max_segments)> segments_{};
  int n_ = 0;
  Vec3<Scalar> start_ = Vec3<Scalar>::Zero();
  Vec3<Scalar> end_ = Vec3<Scalar>::Zero();
  Scalar duration_ = Scalar(0);
};

/// Cell (x, y) of the d-th point (0 <= d < 4^order) of the order-`order` Hilbert curve on a
/// 2^order x 2^order grid (the classic iterative construction: descend the quadrants, rotating
/// and reflecting the sub-curve so that consecutive cells are always neighbours).
inline void hilbert_cell(int order, int d, int& x, int& y) noexcept {
  x = 0;
  y = 0;
  int t = d;
  for (int s = 1; s < (1 << order); s *= 2) {
    const int rx = 1 & (t / 2);
    const int ry = 1 & (t ^ rx);
    if (ry == 0) {
      if (rx == 1) {
        x = s - 1 - x;
        y = s - 1 - y;
      }
      const int tmp = x;
      x = y;
      y = tmp;
    }
    x += s * rx;
    y += s * ry;
    t /= 4;
  }
}

template <class Scalar>
struct HilbertParams {
  int order = 2;                   ///< 1..6; order 2 = 16 points on a 4 x 4 grid (the paper's)
  Scalar spacing = Scalar(5);      ///< grid step, m
  Scalar altitude = Scalar(10);    ///< height above origin, m (NED z = origin.z - altitude)
  Vec3<Scalar> origin = Vec3<Scalar>::Zero();  ///< the grid's (0, 0) corner at ground level
};

/// Writes the 4^order waypoints of the Hilbert curve into `out` (capacity `capacity`) and their
/// number into `count`. Grid x runs north, y east.
template <class Scalar>
ConfigError hilbert_waypoints(const HilbertParams<Scalar>& p, Vec3<Scalar>* out, int capacity,
                              int& count) noexcept {
  count = 0;
  if (p.order < 1 || p.order > 6)
    return config_error(ErrorCode::out_of_range, "order", "must be in 1..6");
  if (auto e = check_positive(p.spacing, "spacing")) return e;
  if (auto e = check_positive(p.altitude, "altitude")) return e;
  if (auto e = check_finite(p.origin, "origin")) return e;
  const int n = 1 << (2 * p.order);
  if (out == nullptr || capacity < n)
    return config_error(ErrorCode::out_of_range, "capacity", "must hold 4^order waypoints");
  for (int d = 0; d < n; ++d) {
    int x = 0, y = 0;
    hilbert_cell(p.order, d, x, y);
    out[d] = p.origin + Vec3<Scalar>(p.spacing * Scalar(x), p.spacing * Scalar(y), -p.altitude);
  }
  count = n;
  return config_ok();
}

}  // namespace rcac::vehicle
