// The contract of the updater core (updater_core.hpp), written once and instantiated for every kernel
// and several sizes, l_z ≠ l_u included: the recursion is the batch least-squares minimiser of J_k
// (batch_reference_mimo.hpp, long double, from scratch at every step); a committed P is finite, exactly
// symmetric and positive definite in exact arithmetic (long double Cholesky of the stored entries); a
// refused step and a non-finite input leave θ, P and the residual bit for bit; configure() applies one
// set of ranges; Protected<> composes with every updater.
#include <Eigen/Cholesky>
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <type_traits>

#include "batch_reference_mimo.hpp"
#include "bit_identical.hpp"
#include "fuzz/pd_oracle.hpp"
#include "rcac/core/mimo_updater.hpp"
#include "rcac/core/protection.hpp"
#include "rcac/core/updater.hpp"

namespace {

using rcac::Kernel;
using rcac::StepStatus;
using rcac_test::bit_identical;
using Ld = long double;
using MatL = Eigen::Matrix<Ld, Eigen::Dynamic, Eigen::Dynamic>;
using VecL = Eigen::Matrix<Ld, Eigen::Dynamic, 1>;

// The sizes and kernels under contract: the two-row kernels at the flown sizes (scalar and, on
// x86-64, sse), and the block kernel from l_z = l_u = 1 to (2, 2, 6), with l_z ≠ l_u both ways.
#define RCAC_CONTRACT_TYPES                                                                                 \
  (rcac::Rcac<float, 2, 2, Kernel::scalar>), (rcac::Rcac<float, 3, 2>), (rcac::Rcac<double, 3, 2>),         \
      (rcac::MimoRcac<float, 1, 1, 2>), (rcac::MimoRcac<float, 2, 2, 4>), (rcac::MimoRcac<float, 2, 1, 3>), \
      (rcac::MimoRcac<float, 1, 2, 4>), (rcac::MimoRcac<float, 2, 2, 6>), (rcac::MimoRcac<double, 2, 2, 4>)

// What differs between the single-control and the block updaters' interfaces, in one place: how z and
// u are passed and returned, and how the weights and taps are set.
template <class U>
struct Io {
  using S = typename U::scalar_type;
  static constexpr int LZ = U::n_z, LU = U::n_u, LT = U::n_theta, NF = U::n_filter;
  static constexpr bool scalar_weights = std::is_floating_point<decltype(typename U::Config{}.rz)>::value;
  using ZV = Eigen::Matrix<S, LZ, 1>;
  using UV = Eigen::Matrix<S, LU, 1>;

  static typename U::ZArg z(const ZV& v) {
    if constexpr (scalar_weights) {
      return v(0);
    } else {
      return v;
    }
  }
  static typename U::UArg u(const UV& v) {
    if constexpr (scalar_weights) {
      return v(0);
    } else {
      return v;
    }
  }
  template <class Result>
  static UV control(const Result& r) {
    UV v;
    if constexpr (scalar_weights) {
      v(0) = r.u;
    } else {
      v = r.u;
    }
    return v;
  }
  static VecL residual(const U& upd) {
    VecL v(LZ);
    if constexpr (scalar_weights) {
      v(0) = static_cast<Ld>(upd.residual());
    } else {
      for (int i = 0; i < LZ; ++i) v(i) = static_cast<Ld>(upd.residual()(i));
    }
    return v;
  }
  // R_z = rz·I, R_u = ru·I (0: no control rows), P₀ = p0·I.
  static void weights(typename U::Config& c, S rz, S ru) {
    if constexpr (scalar_weights) {
      c.rz = rz;
      c.ru = ru;
    } else {
      c.rz = rz * decltype(c.rz)::Identity();
      c.ru = ru * decltype(c.ru)::Identity();
    }
  }
  // The scale w of a weight w·I.
  template <class W>
  static Ld weight(const W& w) {
    if constexpr (std::is_floating_point<W>::value) {
      return static_cast<Ld>(w);
    } else {
      return static_cast<Ld>(w(0, 0));
    }
  }
  // Tap t (1-based), entry (i, j).
  static S& tap(typename U::Config& c, int t, int i, int j) {
    if constexpr (scalar_weights) {
      (void)i;
      (void)j;
      return c.filter(t - 1);
    } else {
      return c.filter(i, (t - 1) * LU + j);
    }
  }
  // The flown rate loop's shape: N_1 = 0, N_2 = −10 on the "diagonal" (−1 off it), P₀ = 1.1e−3·I,
  // R_z = 1, R_u = 0.1, warm-up 2.
  static typename U::Config flown() {
    typename U::Config c;
    c.set_p0(S(1.1e-3));
    weights(c, S(1), S(0.1));
    for (int i = 0; i < LZ; ++i)
      for (int j = 0; j < LU; ++j) tap(c, 2, i, j) = i == j ? S(-10) : S(-1);
    c.warmup = 2;
    return c;
  }
};

template <class A>
bool same_bits(const A& a, const A& b) {
  return std::memcmp(&a, &b, sizeof(a)) == 0;
}

// Independent of the updater's own test (fuzz/pd_oracle.hpp).
using rcac_oracle::finite_symmetric_pd;

// Steps an updater and checks the contract after every step: updated ⇒ θ finite, P finite, symmetric,
// positive definite; any other status ⇒ θ, P and the residual bit-identical to before.
template <class U>
struct Checked {
  using S = typename U::scalar_type;
  U upd;
  long updated = 0, refused = 0, bad = 0;

  template <class Phi>
  void step(const typename Io<U>::ZV& z, const Phi& phi, const typename Io<U>::UV& u_prev) {
    const auto theta = upd.theta();
    const auto P = upd.covariance();
    const auto res = upd.residual();
    const auto r = upd.step(Io<U>::z(z), phi, Io<U>::u(u_prev));
    if (r.status == StepStatus::updated) {
      ++updated;
      if (!upd.theta().allFinite() || !finite_symmetric_pd(upd.covariance())) ++bad;
    } else {
      if (r.status == StepStatus::numerical_guard) ++refused;
      const auto res2 = upd.residual();
      if (!same_bits(theta, upd.theta()) || !same_bits(P, upd.covariance()) || !same_bits(res, res2)) ++bad;
    }
  }
};

}  // namespace

// The recursion is the minimiser of J_k: θ_k against the batch minimiser of the same (rounded) data
// after every step, for both forms, with and without forgetting.
TEMPLATE_TEST_CASE("contract: every kernel and size computes the batch minimiser of J_k", "[contract][batch]",
                   RCAC_CONTRACT_TYPES) {
  using U = TestType;
  using IO = Io<U>;
  using S = typename U::scalar_type;
  constexpr int LZ = IO::LZ, LU = IO::LU, LT = IO::LT, NF = IO::NF;
  // Float keeps about 1e-4 relative over 60 steps of these well-conditioned problems (ε_f·cond);
  // double 1e-9. A wrong index, sign or weight gives errors of order 1.
  const Ld tol = std::is_same<S, float>::value ? 2e-3L : 1e-9L;
  std::mt19937_64 rng(20);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int run = 0; run < 6; ++run) {
    const bool control_rows = run % 2 == 1;
    const double lambda = run < 2 ? 1.0 : 0.95 + 0.05 * u01(rng);
    typename U::Config cfg;
    rcac_test::MimoBatchProblem pb;
    cfg.set_p0(static_cast<S>(0.5 + u01(rng)));
    IO::weights(cfg, static_cast<S>(0.5 + u01(rng)),
                control_rows ? static_cast<S>(0.05 + 0.2 * u01(rng)) : S(0));
    pb.taps.clear();
    for (int t = 1; t <= NF; ++t) {
      MatL N(LZ, LU);
      for (int i = 0; i < LZ; ++i)
        for (int j = 0; j < LU; ++j) {
          IO::tap(cfg, t, i, j) = static_cast<S>(n01(rng));
          N(i, j) = static_cast<Ld>(IO::tap(cfg, t, i, j));
        }
      pb.taps.push_back(N);
    }
    for (int i = 0; i < LT; ++i) cfg.theta0(i) = static_cast<S>(0.3 * n01(rng));
    cfg.lambda = static_cast<S>(lambda);
    cfg.warmup = run % 3;
    pb.p0 = cfg.p0.template cast<Ld>();
    pb.theta0 = cfg.theta0.template cast<Ld>();
    pb.rz = MatL::Identity(LZ, LZ) * IO::weight(cfg.rz);
    pb.ru = MatL::Identity(LU, LU) * IO::weight(cfg.ru);
    pb.lambda = static_cast<Ld>(cfg.lambda);
    pb.warmup = cfg.warmup;
    U upd;
    REQUIRE_FALSE(upd.configure(cfg));
    CHECK(upd.control_rows() == control_rows);
    rcac_test::MimoLoggedSteps log;
    Ld worst = 0;
    for (int k = 0; k < 60; ++k) {
      typename IO::ZV z;
      typename IO::UV u;
      typename U::Regressor phi;
      for (int i = 0; i < LZ; ++i) z(i) = static_cast<S>(n01(rng));
      for (int i = 0; i < LU; ++i) u(i) = static_cast<S>(n01(rng));
      for (int i = 0; i < LU; ++i)
        for (int j = 0; j < LT; ++j) phi(i, j) = static_cast<S>(n01(rng));
      log.z.push_back(z.template cast<Ld>());
      log.phi.push_back(phi.template cast<Ld>());
      log.u_prev.push_back(u.template cast<Ld>());
      const auto r = upd.step(IO::z(z), phi, IO::u(u));
      REQUIRE(r.status == (k < cfg.warmup ? StepStatus::warming_up : StepStatus::updated));
      const VecL ref = rcac_test::mimo_batch_minimiser(pb, log, k);
      const VecL got = upd.theta().template cast<Ld>();
      worst = std::max(worst, (got - ref).norm() / std::max<Ld>(1, ref.norm()));
      // u_k = Φ_k θ_k with the new θ_k.
      const VecL expect = phi.template cast<Ld>() * got;
      const auto uk = IO::control(r);
      for (int i = 0; i < LU; ++i)
        REQUIRE(std::fabs(static_cast<double>(static_cast<Ld>(uk(i)) - expect(i))) <=
                1e-4 * (1 + std::fabs(static_cast<double>(expect(i)))));
    }
    INFO("run " << run << ": worst relative error " << static_cast<double>(worst));
    CHECK(worst < tol);
  }
}

// Randomised: regressor magnitudes from 1e-6 to 1e6 (bursts), forgetting, both forms. No committed P
// may be indefinite in exact arithmetic, no refused step may change the state.
TEMPLATE_TEST_CASE("contract: every committed P is finite, symmetric and positive definite", "[contract][pd]",
                   RCAC_CONTRACT_TYPES) {
  using U = TestType;
  using IO = Io<U>;
  using S = typename U::scalar_type;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::normal_distribution<double> n01(0.0, 1.0);
  long bad = 0, updated = 0, refused = 0;
  for (int run = 0; run < 30; ++run) {
    Checked<U> c;
    auto cfg = IO::flown();
    cfg.set_p0(static_cast<S>(std::pow(10.0, -4.0 + 6.0 * u01(rng))));
    IO::weights(cfg, S(1), run % 3 == 0 ? S(0) : static_cast<S>(std::pow(10.0, -3.0 + 4.0 * u01(rng))));
    cfg.lambda = run % 2 == 0 ? S(1) : static_cast<S>(0.5 + 0.5 * u01(rng));
    for (int i = 0; i < IO::LZ; ++i)
      for (int j = 0; j < IO::LU; ++j) {
        IO::tap(cfg, 1, i, j) = static_cast<S>(n01(rng));
        IO::tap(cfg, 2, i, j) = static_cast<S>(-10.0 * u01(rng) - 0.1);
      }
    REQUIRE_FALSE(c.upd.configure(cfg));
    double scale = 1.0;
    typename IO::UV u = IO::UV::Zero();
    for (int k = 0; k < 400; ++k) {
      if (k % 37 == 0) scale = std::pow(10.0, -6.0 + 12.0 * u01(rng));
      typename U::Regressor phi;
      for (int i = 0; i < IO::LU; ++i)
        for (int j = 0; j < IO::LT; ++j) phi(i, j) = static_cast<S>(scale * (k % 5 == 0 ? 1.0 : n01(rng)));
      typename IO::ZV z;
      for (int i = 0; i < IO::LZ; ++i) z(i) = static_cast<S>(scale * n01(rng));
      c.step(z, phi, u);
      for (int i = 0; i < IO::LU; ++i) u(i) = static_cast<S>(scale * n01(rng));
    }
    bad += c.bad;
    updated += c.updated;
    refused += c.refused;
  }
  INFO(updated << " updates, " << refused << " refused");
  CHECK(bad == 0);
  CHECK(updated > 1000);
}

// The probe that found the block kernel accepting indefinite P: float-like flown configuration
// (P₀ = 1.1e-3·I, R_u = 0.1), a smooth excitation, and two regressor samples of 1e4 at steps 100-101.
// Before the updaters shared the acceptance test, l_z = l_u = 1, lθ = 2 committed 3898 indefinite P
// in 3996 updates, (2, 2, 4) 41, and (2, 2, 6) 2. Also: P₀ = 3e38·I was accepted and stored non-finite.
TEMPLATE_TEST_CASE("contract: the burst probe commits no indefinite P; P0 = 3e38 I is rejected",
                   "[contract][pd][probe]", RCAC_CONTRACT_TYPES) {
  using U = TestType;
  using IO = Io<U>;
  using S = typename U::scalar_type;
  Checked<U> c;
  REQUIRE_FALSE(c.upd.configure(IO::flown()));
  const int steps = 4000;
  for (int k = 0; k < steps; ++k) {
    const double t = static_cast<double>(k);
    const bool burst = k == 100 || k == 101;
    typename U::Regressor phi;
    for (int i = 0; i < IO::LU; ++i)
      for (int j = 0; j < IO::LT; ++j)
        phi(i, j) = burst ? S(1e4) : static_cast<S>(std::sin((0.1 + 0.27 * j + 0.13 * i) * t + j));
    typename IO::ZV z;
    for (int i = 0; i < IO::LZ; ++i) z(i) = static_cast<S>(0.1 * std::sin((0.05 + 0.02 * i) * t));
    c.step(z, phi, IO::UV::Zero());
  }
  INFO("updated " << c.updated << ", refused " << c.refused);
  CHECK(c.bad == 0);
  CHECK(c.updated > steps / 2);  // the guard refuses the unsafe steps, not the adaptation

  auto huge = IO::flown();
  // 3e38 for float; for double the same place beyond its bound (2^512 ≈ 1.3e154).
  huge.set_p0(std::is_same<S, float>::value ? S(3e38f) : static_cast<S>(1e300));
  U r;
  const auto err = r.configure(huge);
  CHECK(err.code == rcac::ErrorCode::out_of_range);
  CHECK(std::string(err.parameter) == "p0");
  CHECK_FALSE(r.configured());
}

// Every entry of z, Φ_k and u_{k−1}, set to NaN, +inf or −inf in turn, in a state reached by adapting:
// the step reports non_finite_input, θ, P and the residual stay bit for bit, the controls whose row of
// Φ_k is finite are Φ_k θ (the others 0), and the histories restart (warm-up, then updates again).
TEMPLATE_TEST_CASE("contract: a non-finite input leaves the state bit-identical", "[contract][nonfinite]",
                   RCAC_CONTRACT_TYPES) {
  using U = TestType;
  using IO = Io<U>;
  using S = typename U::scalar_type;
  constexpr int LZ = IO::LZ, LU = IO::LU, LT = IO::LT;
  auto cfg = IO::flown();
  cfg.set_p0(S(0.05));
  U r;
  REQUIRE_FALSE(r.configure(cfg));
  std::mt19937 rng(3);
  std::normal_distribution<double> n01(0.0, 1.0);
  const auto draw = [&] {
    typename U::Regressor phi;
    for (int i = 0; i < LU; ++i)
      for (int j = 0; j < LT; ++j) phi(i, j) = static_cast<S>(n01(rng));
    return phi;
  };
  typename IO::UV u = IO::UV::Zero();
  for (int k = 0; k < 50; ++k) {
    typename IO::ZV z;
    for (int i = 0; i < LZ; ++i) z(i) = static_cast<S>(n01(rng));
    u = IO::control(r.step(IO::z(z), draw(), IO::u(u)));
  }
  REQUIRE(r.theta().norm() > S(0));
  const S bad_values[] = {std::numeric_limits<S>::quiet_NaN(), std::numeric_limits<S>::infinity(),
                          -std::numeric_limits<S>::infinity()};
  const int entries = LZ + LU * LT + LU;
  long checked = 0;
  for (const S v : bad_values) {
    for (int e = 0; e < entries; ++e) {
      typename IO::ZV z;
      for (int i = 0; i < LZ; ++i) z(i) = static_cast<S>(n01(rng));
      typename U::Regressor phi = draw();
      typename IO::UV up;
      for (int i = 0; i < LU; ++i) up(i) = static_cast<S>(n01(rng));
      int bad_row = -1;
      if (e < LZ) {
        z(e) = v;
      } else if (e < LZ + LU * LT) {
        bad_row = (e - LZ) / LT;
        phi(bad_row, (e - LZ) % LT) = v;
      } else {
        up(e - LZ - LU * LT) = v;
      }
      INFO("entry " << e << " = " << static_cast<double>(v));
      U copy = r;
      const auto res = copy.step(IO::z(z), phi, IO::u(up));
      CHECK(res.status == StepStatus::non_finite_input);
      CHECK(bit_identical(copy.theta(), r.theta()));
      CHECK(bit_identical(copy.covariance(), r.covariance()));
      CHECK(same_bits(copy.residual(), r.residual()));
      CHECK(copy.samples() == 0);
      const auto uk = IO::control(res);
      for (int i = 0; i < LU; ++i) {
        if (i == bad_row) {
          CHECK(bit_identical(uk(i), S(0)));
        } else {
          CHECK(static_cast<double>(uk(i)) ==
                Approx(static_cast<double>(phi.row(i).dot(r.theta().transpose()))).margin(1e-6));
        }
      }
      for (int k = 0; k < cfg.warmup; ++k)
        CHECK(copy.step(IO::z(IO::ZV::Constant(S(0.1))), draw(), IO::u(IO::UV::Zero())).status ==
              StepStatus::warming_up);
      CHECK(copy.step(IO::z(IO::ZV::Constant(S(0.1))), draw(), IO::u(IO::UV::Zero())).status ==
            StepStatus::updated);
      ++checked;
    }
  }
  CHECK(checked == 3 * entries);
}

// One set of ranges for every size: λ ∈ [0.5, 1], the magnitude bounds of config_max(), P₀ positive
// definite by the step's test; a rejected configuration names its parameter and changes nothing.
TEMPLATE_TEST_CASE("contract: configure applies the same ranges to every size", "[contract][config]",
                   RCAC_CONTRACT_TYPES) {
  using U = TestType;
  using IO = Io<U>;
  using S = typename U::scalar_type;
  const S hi = U::config_max();
  const auto good = IO::flown();
  U r;
  REQUIRE_FALSE(r.configure(good));
  struct Bad {
    const char* what;
    typename U::Config cfg;
    const char* parameter;
  };
  std::vector<Bad> bad;
  const auto with = [&](const char* what, auto&& edit, const char* parameter) {
    auto c = good;
    edit(c);
    bad.push_back({what, c, parameter});
  };
  with(
      "lambda 0.4", [](auto& c) { c.lambda = S(0.4); }, "lambda");
  with(
      "lambda 0", [](auto& c) { c.lambda = S(0); }, "lambda");
  with(
      "lambda above 1", [](auto& c) { c.lambda = S(1.0001); }, "lambda");
  with(
      "lambda NaN", [](auto& c) { c.lambda = std::numeric_limits<S>::quiet_NaN(); }, "lambda");
  with(
      "P0 above the bound", [&](auto& c) { c.set_p0(S(2) * hi); }, "p0");
  with(
      "P0 indefinite", [](auto& c) { c.p0(0, 0) = S(-1e-3); }, "p0");
  with(
      "theta0 above the bound", [&](auto& c) { c.theta0(0) = S(2) * hi; }, "theta0");
  with(
      "R_z above the bound", [&](auto& c) { IO::weights(c, S(2) * hi, S(0.1)); }, "rz");
  with(
      "R_z subnormal", [](auto& c) { IO::weights(c, std::numeric_limits<S>::denorm_min(), S(0.1)); }, "rz");
  with(
      "R_u above the bound", [&](auto& c) { IO::weights(c, S(1), S(2) * hi); }, "ru");
  with(
      "N subnormal", [](auto& c) { IO::tap(c, 1, 0, 0) = std::numeric_limits<S>::denorm_min(); }, "filter");
  with(
      "filter zero", [](auto& c) { c.filter.setZero(); }, "filter");
  with(
      "warmup negative", [](auto& c) { c.warmup = -1; }, "warmup");
  for (const Bad& b : bad) {
    INFO(b.what);
    U copy = r;
    const auto err = copy.configure(b.cfg);
    CHECK(err);
    CHECK(std::string(err.parameter) == b.parameter);
    CHECK(std::string(err.message).size() > 5);
    CHECK(copy.configured());
    CHECK(bit_identical(copy.config().p0, good.p0));
  }
  // The edges themselves are accepted.
  auto edge = good;
  edge.lambda = S(0.5);
  edge.set_p0(hi);
  CHECK_FALSE(r.configure(edge));
}

// Protected<> takes every updater: a box keeps θ inside after every step that updated, the control
// returned is Φ_k θ_k with the protected θ, and P stays positive definite.
TEMPLATE_TEST_CASE("contract: Protected<> with a box works for every updater", "[contract][protection]",
                   RCAC_CONTRACT_TYPES) {
  using U = TestType;
  using IO = Io<U>;
  using S = typename U::scalar_type;
  constexpr int LT = IO::LT;
  using Box = rcac::BoxProjection<S, LT>;
  using V = Eigen::Matrix<S, LT, 1>;
  auto cfg = IO::flown();
  cfg.set_p0(S(1));
  const S bound = S(0.02);
  Box box;
  typename Box::Params bp;
  bp.lower = V::Constant(-bound);
  bp.upper = V::Constant(bound);
  REQUIRE_FALSE(box.configure(bp));
  rcac::Protected<U, Box> prot(box);
  U plain;
  REQUIRE_FALSE(prot.configure(cfg));
  REQUIRE_FALSE(plain.configure(cfg));
  std::mt19937 rng(11);
  std::normal_distribution<double> n01(0.0, 1.0);
  int updated = 0;
  S plain_max = 0;
  for (int k = 0; k < 300; ++k) {
    typename U::Regressor phi;
    for (int i = 0; i < IO::LU; ++i)
      for (int j = 0; j < LT; ++j) phi(i, j) = static_cast<S>(n01(rng));
    typename IO::ZV z;
    for (int i = 0; i < IO::LZ; ++i) z(i) = static_cast<S>(1 + n01(rng));
    const auto res = prot.step(IO::z(z), phi, IO::u(IO::UV::Zero()));
    (void)plain.step(IO::z(z), phi, IO::u(IO::UV::Zero()));
    plain_max = std::max(plain_max, plain.theta().cwiseAbs().maxCoeff());
    if (res.status == StepStatus::updated) ++updated;
    CHECK(prot.template protection<0>().contains(prot.theta()));
    const auto uk = IO::control(res);
    for (int i = 0; i < IO::LU; ++i)
      CHECK(static_cast<double>(uk(i)) ==
            Approx(static_cast<double>(phi.row(i).dot(prot.theta().transpose()))).margin(1e-5));
  }
  CHECK(updated > 250);
  CHECK(prot.rejected() == 0);
  CHECK(plain_max > S(2) * bound);  // the box is active: the unprotected gains leave it
  CHECK(finite_symmetric_pd(prot.covariance()));
}
