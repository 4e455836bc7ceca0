// The updater's two kernels (updater.hpp: Kernel::scalar, Kernel::sse) compute the same recursion:
// same statuses step for step, θ, P and u equal to float rounding, and the same handling of
// rejected updates. (Each kernel is also checked against the batch minimiser in test_updater.cpp.)
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "rcac/core/updater.hpp"

namespace {

constexpr rcac::Kernel kDefault3 = rcac::default_kernel<float, 3>();  // sse on x86-64
constexpr bool kHaveSse = kDefault3 == rcac::Kernel::sse;

struct Mode {
  float lambda;
  float ru;
};

// The configuration type does not depend on the kernel: one configuration serves both updaters.
template <int L, int NF>
rcac::RcacConfig<float, L, NF> random_config(std::mt19937& rng, const Mode& m) {
  std::uniform_real_distribution<float> uni(-2.0f, 2.0f);
  rcac::RcacConfig<float, L, NF> c;
  for (int i = 0; i < NF; ++i) c.filter(i) = uni(rng);
  c.filter(NF - 1) = -1.5f;
  Eigen::Matrix<float, L, L> A;
  for (int i = 0; i < L; ++i)
    for (int j = 0; j < L; ++j) A(i, j) = 0.3f * uni(rng);
  c.p0 = A * A.transpose() + Eigen::Matrix<float, L, L>::Identity();
  c.p0 = (0.5f * (c.p0 + c.p0.transpose())).eval();
  for (int i = 0; i < L; ++i) c.theta0(i) = 0.5f * uni(rng);
  c.rz = 1.0f;
  c.ru = m.ru;
  c.lambda = m.lambda;
  c.warmup = 3;
  return c;
}

template <class M>
double rel_diff(const M& a, const M& b) {
  const double scale = std::max(1.0, static_cast<double>(b.cwiseAbs().maxCoeff()));
  return static_cast<double>((a - b).cwiseAbs().maxCoeff()) / scale;
}

#if defined(RCAC_HAVE_SSE)
template <int L, int NF>
void compare_kernels(std::mt19937& rng, const Mode& m) {
  const auto cfg = random_config<L, NF>(rng, m);
  rcac::Rcac<float, L, NF, rcac::Kernel::scalar> a;
  rcac::Rcac<float, L, NF, rcac::Kernel::sse> b;
  REQUIRE(a.configure(cfg).ok());
  REQUIRE(b.configure(cfg).ok());
  std::normal_distribution<float> normal(0.0f, 1.0f);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  double worst_theta = 0, worst_p = 0, worst_u = 0;
  int updated = 0;
  float ua = 0, ub = 0;  // each fed back as its own u_{k−1}
  for (int k = 0; k < 1500; ++k) {
    Eigen::Matrix<float, 1, L> phi;
    for (int i = 0; i < L; ++i) phi(i) = normal(rng);
    float z = normal(rng);
    if (k % 211 == 100) phi(k % L) = nan;  // a dropout: both restart their histories
    if (k % 307 == 200) z = std::numeric_limits<float>::infinity();
    if (k == 600) {
      a.freeze();
      b.freeze();
    }
    if (k == 650) {
      a.freeze(false);
      b.freeze(false);
    }
    const auto ra = a.step(z, phi, ua);
    const auto rb = b.step(z, phi, ub);
    REQUIRE(ra.status == rb.status);
    if (ra.updated()) ++updated;
    const double u_scale = std::max(1.0, std::fabs(double(ra.u)));
    worst_u = std::max(worst_u, std::fabs(double(ra.u) - double(rb.u)) / u_scale);
    worst_theta = std::max(worst_theta, rel_diff(b.theta(), a.theta()));
    worst_p = std::max(worst_p, rel_diff(b.covariance(), a.covariance()));
    REQUIRE(b.covariance() == b.covariance().transpose());
    ua = ra.u;
    ub = rb.u;
  }
  INFO("lθ=" << L << " nf=" << NF << " λ=" << m.lambda << " Ru=" << m.ru << ": worst relative θ "
             << worst_theta << ", P " << worst_p << ", u " << worst_u);
  CHECK(updated > 1300);
  // Float rounding, accumulated over ~1400 updates of a well-conditioned problem: measured ≤ 2e-6
  // (≈ 16 ε_f); 2e-5 leaves a factor 10. A wrong lane, sign or λ in either kernel gives
  // differences of order 1e-1.
  CHECK(worst_theta < 2e-5);
  CHECK(worst_p < 2e-5);
  CHECK(worst_u < 2e-5);
}

template <int L, int NF>
void compare_modes(std::mt19937& rng) {
  const Mode modes[] = {{1.0f, 0.0f}, {1.0f, 0.3f}, {0.995f, 0.0f}, {0.995f, 0.3f}};
  for (const Mode& m : modes) compare_kernels<L, NF>(rng, m);
}
#endif

}  // namespace

TEST_CASE("the sse and scalar kernels take the same steps to float rounding", "[updater][kernel]") {
  if (!kHaveSse) {
    WARN("this build has no sse kernel (not x86-64, or RCAC_NO_SIMD): nothing to compare");
    return;
  }
#if defined(RCAC_HAVE_SSE)
  std::mt19937 rng(2026);
  compare_modes<2, 1>(rng);
  compare_modes<2, 2>(rng);
  compare_modes<2, 3>(rng);
  compare_modes<3, 1>(rng);
  compare_modes<3, 2>(rng);
  compare_modes<3, 3>(rng);
  compare_modes<4, 1>(rng);
  compare_modes<4, 2>(rng);
  compare_modes<4, 3>(rng);
#endif
}

TEMPLATE_TEST_CASE_SIG("an update that would overflow is rejected and changes nothing, in both kernels",
                       "[updater][kernel][guard]", ((rcac::Kernel K), K), rcac::Kernel::scalar,
                       kDefault3) {
  using R = rcac::Rcac<float, 3, 2, K>;
  typename R::Config c;
  c.set_p0(1e-2f);
  c.ru = 0.1f;
  c.filter << 0.0f, -10.0f;
  c.warmup = 2;
  R r;
  REQUIRE(r.configure(c).ok());
  std::mt19937 rng(7);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  float u = 0;
  for (int k = 0; k < 50; ++k) {
    const Eigen::Matrix<float, 1, 3> phi(normal(rng), normal(rng), normal(rng));
    u = r.step(normal(rng), phi, u).u;
  }
  const auto theta = r.theta();
  const auto P = r.covariance();
  const float residual = r.residual();
  // φ of 1e30 makes b·Pb and (b·Pa)² overflow: det is inf − inf = NaN, which the guard rejects.
  const Eigen::Matrix<float, 1, 3> huge(1e30f, -1e30f, 1e30f);
  const auto r1 = r.step(0.5f, huge, u);
  CHECK(r1.status == rcac::StepStatus::numerical_guard);
  CHECK(std::memcmp(r.theta().data(), theta.data(), sizeof(float) * 3) == 0);
  const auto P1 = r.covariance();
  CHECK(std::memcmp(P1.data(), P.data(), sizeof(float) * 9) == 0);
  const float residual1 = r.residual();
  CHECK(std::memcmp(&residual1, &residual, sizeof residual) == 0);
  // The updater goes on adapting from the same state once the inputs are sane again.
  const Eigen::Matrix<float, 1, 3> phi(0.1f, -0.2f, 0.3f);
  CHECK(r.step(0.5f, phi, 0.0f).status == rcac::StepStatus::updated);
}
