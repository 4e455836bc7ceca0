// The RCAC updater against the batch minimiser of its cost, and its behaviour on bad input.
#include <catch2/catch.hpp>

#include <cstring>
#include <limits>
#include <random>

#include "batch_reference.hpp"
#include "rcac/core/updater.hpp"

using rcac_test::Ld;
using rcac_test::MatL;
using rcac_test::VecL;

namespace {

struct Case {
  Ld lambda;
  Ld ru;
  int warmup;
};

template <class Scalar>
Ld round_to(Ld x) {
  return static_cast<Ld>(static_cast<Scalar>(x));
}

// The kernel under test: Simd = kDefault, the default one (sse for float, 2 <= lθ <= 4, on x86-64);
// kScalar, the scalar one.
enum SimdChoice { kDefault, kScalar };
template <class Scalar, int L, int Simd>
constexpr rcac::Kernel kernel_for() {
  return Simd == kDefault ? rcac::default_kernel<Scalar, L>() : rcac::Kernel::scalar;
}

// Runs the recursive updater over K random steps and returns the largest error against the batch
// minimiser, relative to max(1, |θ*|), over all steps, together with the largest condition number.
template <class Scalar, int L, int NF, int Simd>
std::pair<Ld, Ld> batch_error(std::mt19937_64& rng, const Case& c, int K) {
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uni(-2.0, 2.0);
  using R = rcac::Rcac<Scalar, L, NF, kernel_for<Scalar, L, Simd>()>;
  typename R::Config cfg;
  rcac_test::BatchProblem pb;
  pb.filter = VecL::Zero(NF);
  for (int i = 0; i < NF; ++i) {
    const Ld v = round_to<Scalar>(uni(rng));
    pb.filter(i) = v;
    cfg.filter(i) = static_cast<Scalar>(v);
  }
  if (std::fabs(static_cast<double>(pb.filter(NF - 1))) < 0.5) {
    pb.filter(NF - 1) = -1;
    cfg.filter(NF - 1) = Scalar(-1);
  }
  // A random symmetric positive definite P0, and a random θ0.
  MatL A = MatL::Zero(L, L);
  for (int i = 0; i < L; ++i)
    for (int j = 0; j < L; ++j) A(i, j) = static_cast<Ld>(0.3 * normal(rng));
  MatL p0 = A * A.transpose() + MatL::Identity(L, L);
  for (int i = 0; i < L; ++i)
    for (int j = 0; j <= i; ++j) {
      const Ld v = round_to<Scalar>(p0(i, j));
      p0(i, j) = p0(j, i) = v;
      cfg.p0(i, j) = cfg.p0(j, i) = static_cast<Scalar>(v);
    }
  pb.p0 = p0;
  pb.theta0 = VecL::Zero(L);
  for (int i = 0; i < L; ++i) {
    const Ld v = round_to<Scalar>(0.5 * normal(rng));
    pb.theta0(i) = v;
    cfg.theta0(i) = static_cast<Scalar>(v);
  }
  pb.rz = 1;
  pb.ru = round_to<Scalar>(c.ru);
  pb.lambda = round_to<Scalar>(c.lambda);
  pb.warmup = c.warmup;
  cfg.rz = Scalar(1);
  cfg.ru = static_cast<Scalar>(c.ru);
  cfg.lambda = static_cast<Scalar>(c.lambda);
  cfg.warmup = c.warmup;

  R rcac;
  const auto err = rcac.configure(cfg);
  REQUIRE_FALSE(err);

  rcac_test::LoggedSteps log;
  Ld worst = 0;
  Ld worst_cond = 0;
  for (int k = 0; k < K; ++k) {
    const Ld z = round_to<Scalar>(normal(rng));
    const Ld u = round_to<Scalar>(normal(rng));
    VecL phi(L);
    Eigen::Matrix<Scalar, 1, L> phis;
    for (int i = 0; i < L; ++i) {
      phi(i) = round_to<Scalar>(normal(rng));
      phis(i) = static_cast<Scalar>(phi(i));
    }
    log.z.push_back(z);
    log.phi.push_back(phi);
    log.u_prev.push_back(u);
    const auto res = rcac.step(static_cast<Scalar>(z), phis, static_cast<Scalar>(u));
    REQUIRE(res.status == (k < c.warmup ? rcac::StepStatus::warming_up : rcac::StepStatus::updated));

    const VecL ref = rcac_test::batch_minimiser(pb, log, k);
    VecL got(L);
    for (int i = 0; i < L; ++i) got(i) = static_cast<Ld>(rcac.theta()(i));
    const Ld e = (got - ref).norm() / std::max<Ld>(1, ref.norm());
    worst = std::max(worst, e);
    // u_k = φ_k θ_k exactly as returned.
    const Ld u_expect = phi.dot(got);
    REQUIRE(std::fabs(static_cast<double>(static_cast<Ld>(res.u) - u_expect)) <=
            1e-5 * (1 + std::fabs(static_cast<double>(u_expect))));
    if (k % 16 == 0) worst_cond = std::max(worst_cond, rcac_test::hessian_condition(pb, log, k));
  }
  return {worst, worst_cond};
}

template <class Scalar, int L, int NF, int Simd>
void check_all_cases(std::mt19937_64& rng) {
  const Case cases[] = {{1, 0, 0},    {1, 0, 4},    {1, 0.3L, 0},    {1, 0.3L, 4},
                        {0.98L, 0, 0}, {0.98L, 0, 4}, {0.98L, 0.3L, 0}, {0.98L, 0.3L, 4}};
  for (const Case& c : cases) {
    INFO("lθ=" << L << " nf=" << NF << " λ=" << static_cast<double>(c.lambda)
               << " Ru=" << static_cast<double>(c.ru) << " warmup=" << c.warmup);
    const auto [err, cond] = batch_error<Scalar, L, NF, Simd>(rng, c, 120);
    INFO("worst relative error " << static_cast<double>(err) << ", Hessian condition "
                                 << static_cast<double>(cond));
    if (std::is_same<Scalar, double>::value) {
      CHECK(err < 1e-9L);
    } else {
      // Float: the recursion's error is O(ε_f · κ(H)) in the first-order perturbation of a
      // least-squares solution; 120 steps accumulate a few more ε_f. ε_f = 6e-8 and κ stays below a
      // few hundred on this data, so 50·ε_f·κ (≈ 3e-4 at κ = 100) bounds it with room, while any
      // algebraic error in the update (a wrong sign, a missing λ) gives errors of order 1e-1.
      const Ld eps = std::numeric_limits<float>::epsilon();
      CHECK(err < 50 * eps * std::max<Ld>(cond, 10));
    }
  }
}

template <class Scalar, int L, int Simd>
void check_all_filters(std::mt19937_64& rng) {
  check_all_cases<Scalar, L, 1, Simd>(rng);
  check_all_cases<Scalar, L, 2, Simd>(rng);
  check_all_cases<Scalar, L, 3, Simd>(rng);
}

template <class Scalar, int Simd = kDefault>
void check_all_sizes() {
  std::mt19937_64 rng(12345);
  check_all_filters<Scalar, 1, Simd>(rng);
  check_all_filters<Scalar, 2, Simd>(rng);
  check_all_filters<Scalar, 3, Simd>(rng);
  check_all_filters<Scalar, 4, Simd>(rng);
}

}  // namespace

TEST_CASE("RCAC recursion equals the batch minimiser of J_k, double", "[updater][batch]") {
  check_all_sizes<double>();
}

TEST_CASE("RCAC recursion equals the batch minimiser of J_k, float", "[updater][batch]") {
  check_all_sizes<float>();  // the default kernels: sse for 2 <= lθ <= 4 on x86-64
}

TEST_CASE("RCAC recursion equals the batch minimiser of J_k, float, scalar kernel", "[updater][batch]") {
  check_all_sizes<float, kScalar>();
}

