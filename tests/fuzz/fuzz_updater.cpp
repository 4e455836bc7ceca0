// Fuzz target: the updater's configure() and arbitrary step sequences (with reset, freeze and
// protections' adjust()). Properties, after every call:
//   - configure() either succeeds or leaves the updater as it was (a fresh one stays unconfigured);
//   - a step that did not report `updated` left θ and P bit for bit as they were;
//   - a step that did left θ finite and P finite, exactly symmetric and positive definite (checked
//     independently: Cholesky of the exact matrix in long double).
#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "fuzz_common.hpp"
#include "rcac/core/updater.hpp"

namespace {

using rcac_fuzz::Bytes;
using rcac_fuzz::same_bits;

template <class Matrix>
bool finite_symmetric_pd(const Matrix& P) {
  for (int i = 0; i < P.rows(); ++i)
    for (int j = 0; j < P.cols(); ++j)
      if (!std::isfinite(P(i, j)) || !same_bits(P(i, j), P(j, i))) return false;
  using ML = Eigen::Matrix<long double, Matrix::RowsAtCompileTime, Matrix::ColsAtCompileTime>;
  Eigen::LLT<ML> llt(P.template cast<long double>());
  if (llt.info() != Eigen::Success) return false;
  const ML L = llt.matrixL();
  for (int i = 0; i < P.rows(); ++i)
    if (!(L(i, i) > 0.0L)) return false;
  return true;
}

template <class U>
void run(Bytes& in) {
  using Scalar = typename U::scalar_type;
  constexpr int L = U::n_theta, NF = U::n_filter;
  typename U::Config c;
  // P0: a diagonal or, one time in four, a Gram matrix A·Aᵀ (+ a raw entry, often not PD).
  const std::uint8_t form = in.byte();
  if (form % 4 == 0) {
    Eigen::Matrix<Scalar, L, L> A;
    for (int i = 0; i < L; ++i)
      for (int j = 0; j < L; ++j) A(i, j) = in.number<Scalar>();
    c.p0 = A * A.transpose();
    if (form & 4) c.p0(0, L - 1) = c.p0(L - 1, 0) = in.number<Scalar>();
  } else {
    c.p0.setZero();
    for (int i = 0; i < L; ++i) c.p0(i, i) = in.number<Scalar>();
  }
  for (int i = 0; i < L; ++i) c.theta0(i) = in.number<Scalar>();
  c.rz = in.number<Scalar>();
  c.ru = (in.byte() & 1) ? Scalar(0) : in.number<Scalar>();
  c.lambda = (in.byte() & 1) ? Scalar(1) : in.number<Scalar>();
  for (int i = 0; i < NF; ++i) c.filter(i) = in.number<Scalar>();
  c.warmup = in.byte() % 4;

  U u;
  if (u.configure(c)) {
    RCAC_FUZZ_CHECK(!u.configured());
    return;
  }
  RCAC_FUZZ_CHECK(u.configured());
  RCAC_FUZZ_CHECK(finite_symmetric_pd(u.covariance()));
  // A rejected reconfiguration changes nothing.
  {
    typename U::Config bad = c;
    bad.lambda = Scalar(2);
    const auto theta = u.theta();
    const auto P = u.covariance();
    RCAC_FUZZ_CHECK(bool(u.configure(bad)));
    RCAC_FUZZ_CHECK(same_bits(theta, u.theta()) && same_bits(P, u.covariance()));
  }
  Scalar u_prev = Scalar(0);
  for (int k = 0; k < 64 && !in.empty(); ++k) {
    const std::uint8_t op = in.byte();
    const auto theta = u.theta();
    const auto P = u.covariance();
    if (op == 0xff) {
      u.reset();
      RCAC_FUZZ_CHECK(same_bits(u.theta(), u.config().theta0));
      continue;
    }
    if (op == 0xfe) {
      u.freeze(!u.frozen());
      continue;
    }
    if (op == 0xfd) {  // an arbitrary adjustment (as a protection would): committed only if valid
      const Scalar s = in.number<Scalar>(), t = in.number<Scalar>();
      const bool ok = u.adjust([&](auto& th, auto& p) {
        th *= t;
        p *= s;
      });
      if (ok) {
        RCAC_FUZZ_CHECK(u.theta().allFinite());
        RCAC_FUZZ_CHECK(finite_symmetric_pd(u.covariance()));
      } else {
        RCAC_FUZZ_CHECK(same_bits(theta, u.theta()) && same_bits(P, u.covariance()));
      }
      continue;
    }
    Eigen::Matrix<Scalar, L, 1> phi;
    for (int i = 0; i < L; ++i) phi(i) = in.number<Scalar>();
    const Scalar z = in.number<Scalar>();
    const auto r = u.step(z, phi, u_prev);
    if (r.status == rcac::StepStatus::updated) {
      RCAC_FUZZ_CHECK(u.theta().allFinite());
      RCAC_FUZZ_CHECK(finite_symmetric_pd(u.covariance()));
    } else {
      RCAC_FUZZ_CHECK(same_bits(theta, u.theta()) && same_bits(P, u.covariance()));
    }
    u_prev = (op & 1) ? r.u : in.number<Scalar>();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Bytes in(data, size);
  switch (in.byte() % 8) {
    case 0: run<rcac::Rcac<float, 2, 2>>(in); break;  // the flown form (sse kernel on x86-64)
    case 1: run<rcac::Rcac<float, 2, 2, rcac::Kernel::scalar>>(in); break;  // the Cortex-M kernel
    case 2: run<rcac::Rcac<float, 1, 1>>(in); break;
    case 3: run<rcac::Rcac<float, 3, 2>>(in); break;
    case 4: run<rcac::Rcac<float, 4, 3, rcac::Kernel::scalar>>(in); break;
    case 5: run<rcac::Rcac<double, 2, 2>>(in); break;
    case 6: run<rcac::Rcac<double, 3, 2>>(in); break;
    default: run<rcac::Rcac<float, 6, 2>>(in); break;
  }
  return 0;
}
