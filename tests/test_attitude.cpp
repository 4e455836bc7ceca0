// Attitude: e_q for known rotations, the yaw-weighted (reduced) attitude, the attitude setpoint
// from a thrust vector, and the G_q / G_omega wiring.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>

#include "rcac/autopilot/attitude_control.hpp"

using namespace rcac;
using namespace rcac::vehicle;

namespace {
template <class S>
Quat<S> axis_angle(S angle, const Vec3<S>& axis) {
  return Quat<S>(Eigen::AngleAxis<S>(angle, axis.normalized()));
}
template <class S>
void check_vec(const Vec3<S>& a, const Vec3<S>& b, double tol) {
  for (int i = 0; i < 3; ++i) CHECK(double(a[i]) == Approx(double(b[i])).margin(tol));
}
}  // namespace

TEMPLATE_TEST_CASE("attitude: e_q of known rotations", "[attitude]", float, double) {
  using S = TestType;
  const double tol = 1e-5;
  const Quat<S> I = Quat<S>::Identity();
  // Roll error of 0.3 rad: e_q = 2 sin(0.15) x.
  check_vec<S>(quaternion_error<S>(I, axis_angle<S>(S(0.3), Vec3<S>::UnitX())),
               Vec3<S>(S(2 * std::sin(0.15)), S(0), S(0)), tol);
  // Expressed in the body frame: a vehicle yawed by 0.5 with a pitch error about its own y.
  const Quat<S> q = axis_angle<S>(S(0.5), Vec3<S>::UnitZ());
  check_vec<S>(quaternion_error<S>(q, q * axis_angle<S>(S(-0.2), Vec3<S>::UnitY())),
               Vec3<S>(S(0), S(-2 * std::sin(0.1)), S(0)), tol);
  // q and -q are the same attitude: the sign(q_e,w) makes e_q insensitive to that.
  Quat<S> neg = axis_angle<S>(S(0.3), Vec3<S>::UnitX());
  neg.coeffs() = -neg.coeffs();
  check_vec<S>(quaternion_error<S>(I, neg), Vec3<S>(S(2 * std::sin(0.15)), S(0), S(0)), tol);
  // Beyond half a turn the short way round is taken: 3.5 rad about +y is 2 pi - 3.5 about -y.
  check_vec<S>(quaternion_error<S>(I, axis_angle<S>(S(3.5), Vec3<S>::UnitY())),
               Vec3<S>(S(0), S(-2 * std::sin(M_PI - 1.75)), S(0)), tol);
}

TEMPLATE_TEST_CASE("attitude: reduced attitude with yaw weight", "[attitude]", float, double) {
  using S = TestType;
  const Quat<S> q = axis_angle<S>(S(0.2), Vec3<S>(S(1), S(2), S(0)));
  // Pure yaw error 0.8 rad (about body z) with weight 0.4: tracked error 0.32 rad about z.
  const Quat<S> q_sp = q * axis_angle<S>(S(0.8), Vec3<S>::UnitZ());
  const Vec3<S> e = quaternion_error<S>(q, weighted_attitude_setpoint<S>(q, q_sp, S(0.4)));
  check_vec<S>(e, Vec3<S>(S(0), S(0), S(2 * std::sin(0.16))), 1e-5);
  // Pure tilt error (a world rotation about an axis orthogonal to the current thrust axis, i.e.
  // the shortest arc between the two thrust axes): untouched by the weight.
  const Vec3<S> e_z = q * Vec3<S>::UnitZ();
  const Quat<S> tilt = axis_angle<S>(S(0.3), Vec3<S>(e_z.cross(Vec3<S>(S(1), S(-1), S(0))))) * q;
  const Vec3<S> e2 = quaternion_error<S>(q, weighted_attitude_setpoint<S>(q, tilt, S(0.4)));
  const Vec3<S> e2_full = quaternion_error<S>(q, tilt);
  check_vec<S>(e2, e2_full, 1e-5);
  CHECK(double(e2.norm()) == Approx(2 * std::sin(0.15)).epsilon(1e-5));
  // Weight 1 reproduces the full setpoint.
  const Quat<S> mixed = q * axis_angle<S>(S(0.7), Vec3<S>(S(0.3), S(-0.5), S(1)));
  check_vec<S>(quaternion_error<S>(q, weighted_attitude_setpoint<S>(q, mixed, S(1))),
               quaternion_error<S>(q, mixed), 1e-5);
}

TEMPLATE_TEST_CASE("attitude: setpoint from a thrust vector and yaw", "[attitude]", float, double) {
  using S = TestType;
  // Hover: level, heading = yaw, collective = |thrust|.
  AttitudeSetpoint<S> sp = attitude_from_thrust<S>(Vec3<S>(S(0), S(0), S(-0.5)), S(0.7));
  CHECK(sp.collective == Approx(0.5));
  CHECK(sp.attitude.angularDistance(axis_angle<S>(S(0.7), Vec3<S>::UnitZ())) == Approx(0).margin(1e-5));
  // Tilted: body z along -thrust, body x's horizontal part along the heading.
  const Vec3<S> thrust(S(0.2), S(-0.1), S(-0.5));
  for (S yaw : {S(0.3), S(-2.5), S(3.0)}) {
    sp = attitude_from_thrust<S>(thrust, yaw);
    const Vec3<S> z = sp.attitude * Vec3<S>::UnitZ();
    check_vec<S>(z, Vec3<S>(-thrust.normalized()), 1e-5);
    const Vec3<S> x = sp.attitude * Vec3<S>::UnitX();
    CHECK(double(std::atan2(x.y(), x.x())) == Approx(double(yaw)).margin(1e-5));
    CHECK(sp.collective == Approx(double(thrust.norm())));
    CHECK(double(sp.attitude.norm()) == Approx(1.0).epsilon(1e-6));
  }
  // No thrust: level.
  sp = attitude_from_thrust<S>(Vec3<S>::Zero(), S(0));
  CHECK(sp.attitude.angularDistance(Quat<S>::Identity()) == Approx(0).margin(1e-6));
}

TEMPLATE_TEST_CASE("attitude: G_q and G_omega outputs", "[attitude]", float, double) {
  using S = TestType;
  AttitudeControl<S> ac;
  AttitudeControlParams<S> p;
  // The PID arithmetic on the gyro as measured (the gyro low-pass is tested in test_signal_path).
  p.gyro_cutoff_hz = S(0);
  REQUIRE(ac.configure(p).ok());
  const Quat<S> I = Quat<S>::Identity();
  // Roll error 0.1 rad -> omega_sp = 6.5 * 2 sin(0.05).
  Vec3<S> w = ac.update_attitude(I, axis_angle<S>(S(0.1), Vec3<S>::UnitX()), S(0), false);
  CHECK(w[0] == Approx(6.5 * 2 * std::sin(0.05)).epsilon(1e-5));
  // Yaw error 0.1 -> 2.8 * (2 sin(0.02) / 0.4) ~ 2.8 * 0.1: MC_YAW_P keeps its meaning.
  w = ac.update_attitude(I, axis_angle<S>(S(0.1), Vec3<S>::UnitZ()), S(0), false);
  CHECK(w[2] == Approx(2.8 * 2 * std::sin(0.02) / 0.4).epsilon(1e-5));
  // Large error: rate-limited to 220 deg/s; yaw-rate feedforward added through the body z.
  w = ac.update_attitude(I, axis_angle<S>(S(2), Vec3<S>::UnitY()), S(0), false);
  CHECK(w[1] == Approx(220 * M_PI / 180).epsilon(1e-5));
  const Quat<S> rolled = axis_angle<S>(S(0.5), Vec3<S>::UnitX());
  w = ac.update_attitude(rolled, rolled, S(1), false);
  // World z in body axes of a vehicle rolled by 0.5: (0, sin 0.5, cos 0.5).
  check_vec<S>(w, Vec3<S>(S(0), S(std::sin(0.5)), S(std::cos(0.5))), 1e-5);
  // Rate loop: first step P only (no derivative history), then D on the measured rate change.
  Vec3<S> m = ac.update_rate(Vec3<S>(S(1), S(0), S(0)), Vec3<S>::Zero(), false);
  CHECK(m[0] == Approx(0.15));
  m = ac.update_rate(Vec3<S>(S(1), S(0), S(0)), Vec3<S>(S(0.1), S(0), S(0)), false);
  const double k = 1 - std::exp(-2 * M_PI * 30 * 0.0025);
  const double acc = k * 0.1 / 0.0025;
  CHECK(m[0] == Approx(0.15 * 0.9 + 0.2 * 0.0025 - 0.003 * acc).epsilon(1e-4));
  // On the ground the integrator holds.
  AttitudeControl<S> ground;
  REQUIRE(ground.configure(p).ok());
  for (int i = 0; i < 100; ++i) ground.update_rate(Vec3<S>(S(1), S(1), S(1)), Vec3<S>::Zero(), true);
  CHECK(ground.rate_loop().integrator().isZero());
  // Integrator clamp +-0.3 in flight.
  for (int i = 0; i < 10000; ++i) ground.update_rate(Vec3<S>(S(1), S(0), S(0)), Vec3<S>(S(0.5), S(0), S(0)), false);
  CHECK(ground.rate_loop().integrator()[0] == Approx(0.3));
  // Validation names the field.
  p.yaw_weight = S(0);
  CHECK(std::string(ac.configure(p).parameter) == "yaw_weight");
  p = AttitudeControlParams<S>{};
  p.rate_i[1] = S(-1);
  CHECK(std::string(ac.configure(p).parameter) == "rate_i");
  p = AttitudeControlParams<S>{};
  p.rate_limit[2] = S(0);
  CHECK(std::string(ac.configure(p).parameter) == "rate_limit");
}

TEMPLATE_TEST_CASE("attitude: the yaw-weighted setpoint equals PX4's acos/asin form", "[attitude]", float,
                   double) {
  // PX4 AttitudeControl: q_mix = q_red^-1 q_sp (canonical), q_d = q_red (cos(w acos(q_mix.w)), 0, 0,
  // sin(w asin(q_mix.z))), written out here in double from the same reduced attitude; the library
  // takes one atan2 for both angles.
  using S = TestType;
  const double tol = std::is_same<S, float>::value ? 5e-6 : 1e-12;
  std::mt19937 rng(17);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> w(0.0, 1.0);
  for (int k = 0; k < 3000; ++k) {
    const Quat<double> q = Quat<double>(n(rng), n(rng), n(rng), n(rng)).normalized();
    const Quat<double> q_sp = Quat<double>(n(rng), n(rng), n(rng), n(rng)).normalized();
    const double yw = w(rng);
    const Vec3<double> e_z = q * Vec3<double>::UnitZ(), e_z_sp = q_sp * Vec3<double>::UnitZ();
    if (e_z.dot(e_z_sp) < -0.99) continue;  // near a half turn of the thrust axis: another branch
    const Quat<double> q_red = Quat<double>::FromTwoVectors(e_z, e_z_sp) * q;
    Quat<double> q_mix = q_red.conjugate() * q_sp;
    if (q_mix.w() < 0) q_mix.coeffs() = -q_mix.coeffs();
    const double cw = std::min(1.0, q_mix.w()), cz = std::max(-1.0, std::min(1.0, q_mix.z()));
    const Quat<double> px4 =
        q_red * Quat<double>(std::cos(yw * std::acos(cw)), 0.0, 0.0, std::sin(yw * std::asin(cz)));
    const Quat<S> got = weighted_attitude_setpoint<S>(q.cast<S>(), q_sp.cast<S>(), S(yw));
    // Same rotation: |<q1, q2>| = 1.
    CHECK(std::abs(got.template cast<double>().coeffs().dot(px4.normalized().coeffs())) ==
          Approx(1.0).margin(tol));
    CHECK(double(got.norm()) == Approx(1.0).margin(tol));
  }
}
