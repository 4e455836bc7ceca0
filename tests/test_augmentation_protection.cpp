// The drift protections inside the RCAC augmentation (control/rcac_augmentation.hpp,
// Params::protection): off by default and then bit for bit the unprotected step; each one switched
// on equals the hand-driven core pipeline followed by the protection's formula written out here
// (not the core functor), alone, all four together and with a deadzone; each does what it promises
// (sigma-mod and e-mod bound the gains where the unprotected ones drift, the box holds theta, the
// covariance bound holds P); configure names the rejected parameter.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>

#include "rcac/control/rcac_augmentation.hpp"

using namespace rcac;
using namespace rcac::control;

namespace {

template <class S>
using Aug = RcacAugmentation<S, RegressorKind::PI>;

template <class S>
typename Aug<S>::Params base_params() {
  typename Aug<S>::Params p;
  p.updater.set_p0(S(1e-2));
  p.updater.ru = S(0.1);
  p.updater.filter << S(0), S(-10);
  p.regressor.dt = S(0.0025);
  p.normalization.kind = NormalizationKind::erf;
  p.normalization.nu = S(1.1);
  return p;
}

template <class T>
bool same(T a, T b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

/// The augmentation's pipeline by hand (core parts), then the protections written out.
template <class S>
struct Reference {
  using A = Aug<S>;
  typename A::Params p;
  Rcac<S, 2, 2> rcac;
  PidRegressor<S, RegressorKind::PI> reg;
  Deadzone<S> dz;
  Normalization<S> g;

  explicit Reference(const typename A::Params& params) : p(params) {
    REQUIRE(rcac.configure(p.updater).ok());
    REQUIRE(reg.configure(p.regressor).ok());
    REQUIRE(dz.configure(p.deadzone).ok());
    REQUIRE(g.configure(p.normalization).ok());
  }

  S step(S e, S v_prev) {
    const S d = dz(e);
    const S z = g(d);
    const auto phi = reg.step(d);
    const auto r = rcac.step(z, phi, v_prev);
    if (r.status != StepStatus::updated) return r.u;
    const auto& pr = p.protection;
    const auto& c = rcac.config();
    if (pr.sigma_mod)
      rcac.adjust([&](auto& th, auto&) { th = th - pr.leakage.sigma * (th - c.theta0); });
    if (pr.e_mod)
      rcac.adjust([&](auto& th, auto&) {
        th = th - std::min(S(1), pr.e_modification.sigma * std::abs(z)) * (th - c.theta0);
      });
    if (pr.projection)
      rcac.adjust([&](auto& th, auto&) {
        for (int i = 0; i < 2; ++i) th(i) = std::min(std::max(th(i), pr.box.lower(i)), pr.box.upper(i));
      });
    if (pr.covariance_bound)
      rcac.adjust([&](auto&, auto& P) {
        if (P.trace() > pr.covariance.max) P *= pr.covariance.max / P.trace();
      });
    return phi(0) * rcac.theta()(0) + phi(1) * rcac.theta()(1);
  }
};

/// Drives the augmentation and the reference with the same noisy error; the adaptive share handed
/// back is the augmentation's own output. Returns false at the first mismatch.
template <class S>
bool matches_reference(const typename Aug<S>::Params& p, int steps, unsigned seed) {
  Aug<S> aug;
  REQUIRE(aug.configure(p).ok());
  Reference<S> ref(p);
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 0.3);
  S v = S(0);
  const S tol = S(64) * std::numeric_limits<S>::epsilon();
  for (int k = 0; k < steps; ++k) {
    const S e = S(n(rng)) + S(0.2) * S(std::sin(0.01 * k));
    const S u = aug.step_adaptive(e, S(0), v);
    const S ur = ref.step(e, v);
    const auto dth = (aug.theta() - ref.rcac.theta()).cwiseAbs().maxCoeff();
    const auto dP = (aug.updater().covariance() - ref.rcac.covariance()).cwiseAbs().maxCoeff();
    if (!(std::abs(u - ur) <= tol * (S(1) + std::abs(ur))) || !(dth <= tol) || !(dP <= tol)) {
      INFO("step " << k << ": u " << u << " vs " << ur << ", |dtheta| " << dth << ", |dP| " << dP);
      return false;
    }
    v = u;
  }
  return true;
}

}  // namespace

TEMPLATE_TEST_CASE("augmentation protections: off by default and then the unprotected step bit for bit",
                   "[aug_protection]", float, double) {
  using S = TestType;
  auto p = base_params<S>();
  CHECK_FALSE(p.protection.any());
  // Protection parameters that would act strongly (and one invalid), all switched off.
  auto q = p;
  q.protection.leakage.sigma = S(0.5);
  q.protection.e_modification.sigma = S(-1);  // invalid, but not validated while off
  q.protection.box.lower.setConstant(S(-1e-6));
  q.protection.box.upper.setConstant(S(1e-6));
  q.protection.covariance.max = S(1e-9);
  Aug<S> a, b;
  REQUIRE(a.configure(p).ok());
  REQUIRE(b.configure(q).ok());
  Reference<S> ref(p);
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 0.3);
  S v = S(0);
  for (int k = 0; k < 2000; ++k) {
    const S e = S(n(rng));
    const S ua = a.step_adaptive(e, S(0), v);
    const S ub = b.step_adaptive(e, S(0), v);
    const S ur = ref.rcac.step(ref.g(e), ref.reg.step(e), v).u;  // no protection at all
    REQUIRE(same(ua, ub));
    REQUIRE(same(ua, ur));
    v = ua;
  }
  CHECK(a.theta() == b.theta());
  CHECK(a.theta() == ref.rcac.theta());
  CHECK(a.updater().covariance() == b.updater().covariance());
  CHECK(a.theta().norm() > S(0));
}

TEMPLATE_TEST_CASE("augmentation protections: each one is the core step followed by its formula",
                   "[aug_protection]", float, double) {
  using S = TestType;
  auto p = base_params<S>();
  SECTION("sigma-modification") {
    p.protection.sigma_mod = true;
    p.protection.leakage.sigma = S(1e-3);
    p.updater.theta0 << S(0.05), S(-0.02);  // the pull is toward theta0, not zero
  }
  SECTION("e-modification") {
    p.protection.e_mod = true;
    p.protection.e_modification.sigma = S(0.05);
    p.updater.theta0 << S(0.05), S(-0.02);
  }
  SECTION("e-modification with a factor that saturates at 1") {
    p.protection.e_mod = true;
    p.protection.e_modification.sigma = S(3);
  }
  SECTION("box projection") {
    p.protection.projection = true;
    p.protection.box.lower << S(-0.002), S(-0.001);
    p.protection.box.upper << S(0.002), S(0.001);
  }
  SECTION("covariance bound") {
    p.updater.lambda = S(0.995);  // forgetting: P winds up
    p.protection.covariance_bound = true;
    p.protection.covariance.max = S(0.01);  // below tr P0 = 0.02: active from the first update
  }
  SECTION("all four, with the hard deadzone in the cost and the regressor") {
    p.deadzone.kind = DeadzoneKind::hard;
    p.deadzone.hard.s = S(0.2);
    p.updater.lambda = S(0.995);
    p.protection.sigma_mod = true;
    p.protection.leakage.sigma = S(1e-3);
    p.protection.e_mod = true;
    p.protection.e_modification.sigma = S(0.05);
    p.protection.projection = true;
    p.protection.box.lower << S(-0.002), S(-0.001);
    p.protection.box.upper << S(0.002), S(0.001);
    p.protection.covariance_bound = true;
    p.protection.covariance.max = S(0.03);
  }
  INFO("sigma_mod " << p.protection.sigma_mod << ", e_mod " << p.protection.e_mod << ", projection "
                     << p.protection.projection << ", covariance_bound " << p.protection.covariance_bound);
  CHECK(matches_reference<S>(p, 3000, 11));
  // The check can fail: the same run against a reference without the protection differs.
  auto unprotected = p;
  unprotected.protection = {};
  Aug<S> a, b;
  REQUIRE(a.configure(p).ok());
  REQUIRE(b.configure(unprotected).ok());
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, 0.3);
  S va = S(0), vb = S(0);
  for (int k = 0; k < 3000; ++k) {
    const S e = S(n(rng)) + S(0.2) * S(std::sin(0.01 * k));
    va = a.step_adaptive(e, S(0), va);
    vb = b.step_adaptive(e, S(0), vb);
  }
  CHECK((a.theta() - b.theta()).norm() + (a.updater().covariance() - b.updater().covariance()).norm() >
        S(1e-4));
  CHECK(a.protections_rejected() == 0);
}

namespace {

// A drift scenario: the error is small noise around zero (nothing to learn), the adaptive share
// is fed back as applied. Without protection the gains random-walk; returns max |theta_i| over
// the run and, through the pointers, the largest tr P and whether theta stayed in `box`.
double drift_run(const Aug<double>::Params& p, double* max_trace = nullptr,
                 const BoxProjection<double, 2>* box = nullptr, bool* in_box = nullptr) {
  Aug<double> aug;
  REQUIRE(aug.configure(p).ok());
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 0.05);
  double v = 0, worst = 0, tr = 0;
  if (in_box) *in_box = true;
  for (int k = 0; k < 40000; ++k) {
    v = aug.step_adaptive(n(rng), 0.0, v);
    worst = std::max(worst, aug.theta().cwiseAbs().maxCoeff());
    tr = std::max(tr, aug.updater().covariance().trace());
    if (box && in_box && !box->contains(aug.theta())) *in_box = false;
    if (box && in_box && aug.status() == StepStatus::updated) {
      // u is phi theta with the projected theta (the gains flown satisfy the box).
      const double u = aug.regressor().previous_error() * aug.theta()(0) +
                       aug.regressor().integral() * aug.theta()(1);
      if (!(std::abs(u - aug.output()) <= 1e-12 * (1 + std::abs(u)))) *in_box = false;
    }
  }
  if (max_trace) *max_trace = tr;
  return worst;
}

}  // namespace

TEST_CASE("augmentation protections: each does what it promises where the gains drift",
          "[aug_protection]") {
  auto p = base_params<double>();
  p.updater.set_p0(1.0);
  p.updater.lambda = 0.999;  // forgetting with little excitation: P and theta wind up
  double tr_free = 0;
  const double free = drift_run(p, &tr_free);
  INFO("unprotected: max |theta| " << free << ", max tr P " << tr_free);
  REQUIRE(free > 0.01);

  SECTION("sigma-modification and e-modification bound the gains") {
    auto sigma = p, emod = p;
    sigma.protection.sigma_mod = true;
    sigma.protection.leakage.sigma = 5e-2;
    emod.protection.e_mod = true;
    emod.protection.e_modification.sigma = 1.0;
    for (const auto& q : {sigma, emod}) {
      const double bounded = drift_run(q);
      INFO("sigma-mod " << q.protection.sigma_mod << ", e-mod " << q.protection.e_mod << ": " << bounded);
      CHECK(bounded < 0.5 * free);
    }
  }
  SECTION("the box holds theta at every step, and u uses the projected theta") {
    auto q = p;
    q.protection.projection = true;
    q.protection.box.lower << -0.1 * free, -0.1 * free;
    q.protection.box.upper << 0.1 * free, 0.1 * free;
    BoxProjection<double, 2> box;
    REQUIRE(box.configure(q.protection.box).ok());
    bool inside = false;
    drift_run(q, nullptr, &box, &inside);
    CHECK(inside);
    bool free_inside = true;
    drift_run(p, nullptr, &box, &free_inside);
    CHECK_FALSE(free_inside);  // the unprotected run leaves it
  }
  SECTION("the covariance bound holds tr P") {
    REQUIRE(tr_free > 2.5);  // P0 = I: tr P0 = 2; forgetting winds it above that
    auto q = p;
    q.protection.covariance_bound = true;
    q.protection.covariance.max = 2.2;
    double tr = 0;
    drift_run(q, &tr);
    CHECK(tr <= 2.2 * (1 + 1e-12));
  }
}

TEST_CASE("augmentation protections: configure names the rejected parameter and keeps the old one",
          "[aug_protection]") {
  Aug<double> aug;
  auto p = base_params<double>();
  p.protection.sigma_mod = true;
  p.protection.leakage.sigma = 0.01;
  REQUIRE(aug.configure(p).ok());
  const auto name = [&](const Aug<double>::Params& bad) {
    const ConfigError e = aug.configure(bad);
    CHECK(e.code != ErrorCode::ok);
    return std::string(e.parameter);
  };
  auto bad = p;
  bad.protection.leakage.sigma = 0;
  CHECK(name(bad) == "protection.sigma_mod.sigma");
  bad.protection.leakage.sigma = 2;
  CHECK(name(bad) == "protection.sigma_mod.sigma");
  bad = p;
  bad.protection.e_mod = true;
  bad.protection.e_modification.sigma = std::nan("");
  CHECK(name(bad) == "protection.e_mod.sigma");
  bad = p;
  bad.protection.projection = true;
  bad.protection.box.lower << 0.0, 1.0;
  bad.protection.box.upper << 1.0, 0.5;
  CHECK(name(bad) == "protection.projection.upper");
  bad.protection.box.lower(0) = std::nan("");
  CHECK(name(bad) == "protection.projection.lower");
  bad = p;
  bad.protection.covariance_bound = true;
  bad.protection.covariance.max = -1;
  CHECK(name(bad) == "protection.covariance_bound.max");
  bad.protection.covariance.max = 1;
  bad.protection.covariance.min = 2;
  CHECK(name(bad) == "protection.covariance_bound.min");
  // Unchanged: still the sigma-mod configuration accepted first.
  CHECK(aug.params().protection.sigma_mod);
  CHECK_FALSE(aug.params().protection.projection);
  CHECK(aug.params().protection.leakage.sigma == Approx(0.01));
}

// ---------------------------------------------------------------------------------------------
// The deadzone's width from the noise floor (configure_auto_width, core/noise_floor.hpp).

TEST_CASE("auto width: the deadzone follows 3 sigma of the error and applies it", "[auto_width]") {
  using A = Aug<double>;
  for (const rcac::DeadzoneKind kind : {DeadzoneKind::hard, DeadzoneKind::cubic, DeadzoneKind::smooth}) {
    CAPTURE(int(kind));
    A::Params p = base_params<double>();
    p.normalization.kind = NormalizationKind::none;
    p.deadzone.kind = kind;
    p.deadzone.hard.s = 0.02;
    p.deadzone.cubic.s1 = 0.02;
    p.deadzone.smooth.s1 = 0.02;
    p.deadzone.smooth.s2 = 0.05;
    A a;
    REQUIRE(a.configure(p).ok());
    NoiseFloorParams<double> nf;
    nf.initial_width = 0.02;
    REQUIRE(a.configure_auto_width(true, nf).ok());
    std::mt19937 rng(11);
    const double sigma = 0.04;
    std::normal_distribution<double> g(0.0, sigma);
    double v = 0.0;
    for (int i = 0; i < 3000; ++i) {
      const double e = g(rng);
      v = 0.9 * a.step_adaptive(e, 0.01, v);
      // z is the deadzone of the width in force (NoiseFloor's, updated before the map), written
      // out here for N1; for all kinds, inside the band z = 0.
      const auto& d = a.deadzone_params();
      const double s = kind == DeadzoneKind::hard ? d.hard.s : kind == DeadzoneKind::cubic ? d.cubic.s1 : d.smooth.s1;
      REQUIRE(same(s, a.noise_floor().width()));
      if (kind == DeadzoneKind::hard) REQUIRE(same(a.performance(), std::abs(e) <= s ? 0.0 : e));
      if (std::abs(e) <= s) REQUIRE_FALSE(std::abs(a.performance()) > 0.0);  // +0 or -0
      if (kind == DeadzoneKind::smooth) REQUIRE(d.smooth.s2 - d.smooth.s1 == Approx(0.03).epsilon(1e-12));
    }
    REQUIRE(a.noise_floor().ready());
    CHECK(a.noise_floor().width() == Approx(3.0 * sigma).epsilon(0.12));
    // Take-off: back to the initial width.
    a.reset();
    CHECK(same(a.noise_floor().width(), 0.02));
    const auto& d = a.deadzone_params();
    CHECK(same(kind == DeadzoneKind::hard ? d.hard.s : kind == DeadzoneKind::cubic ? d.cubic.s1 : d.smooth.s1, 0.02));
  }
}

TEST_CASE("auto width: off by default, a NaN freezes it, bad parameters are refused", "[auto_width]") {
  using A = Aug<float>;
  A::Params p = base_params<float>();
  p.deadzone.kind = DeadzoneKind::hard;
  p.deadzone.hard.s = 0.02f;
  A off, on;
  REQUIRE(off.configure(p).ok());
  REQUIRE(on.configure(p).ok());
  // Configured but not on: the width stays, the output is the plain augmentation's.
  A plain;
  REQUIRE(plain.configure(p).ok());
  NoiseFloorParams<float> nf;
  REQUIRE(off.configure_auto_width(false, nf).ok());
  REQUIRE(on.configure_auto_width(true, nf).ok());
  std::mt19937 rng(2);
  std::normal_distribution<float> g(0.f, 0.05f);
  float v = 0.f;
  for (int i = 0; i < 2000; ++i) {
    const float e = g(rng);
    const float u0 = plain.step_adaptive(e, 0.f, v), u1 = off.step_adaptive(e, 0.f, v);
    REQUIRE(same(u0, u1));
    on.step_adaptive(e, 0.f, v);
    if (i % 101 == 7) {
      const NoiseFloor<float> before = on.noise_floor();
      on.step_adaptive(std::numeric_limits<float>::quiet_NaN(), 0.f, v);
      REQUIRE(std::memcmp(&before, &on.noise_floor(), sizeof before) == 0);
    }
    v = 0.5f * u0;
  }
  CHECK(same(off.deadzone_params().hard.s, 0.02f));
  CHECK(on.deadzone_params().hard.s > 0.1f);  // 3 sigma = 0.15
  // Bad parameters: named, nothing changes.
  NoiseFloorParams<float> bad;
  bad.c = -1.f;
  const ConfigError e = on.configure_auto_width(true, bad);
  CHECK(std::string(e.parameter) == "c");
  CHECK(on.deadzone_params().hard.s > 0.1f);
  // configure() switches it off.
  REQUIRE(on.configure(p).ok());
  CHECK(same(on.deadzone_params().hard.s, 0.02f));
}
