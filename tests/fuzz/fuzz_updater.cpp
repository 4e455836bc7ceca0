// Fuzz target: the updater core's configure() and arbitrary step sequences (with reset, freeze and
// protections' adjust()), for every kernel: the two-row kernels (Rcac) and the block kernel (MimoRcac,
// l_z ≠ l_u included). Properties, after every call:
//   - configure() either succeeds or leaves the updater as it was (a fresh one stays unconfigured);
//   - a step that did not report `updated` left θ and P bit for bit as they were;
//   - a step that did left θ finite and P finite, exactly symmetric and positive definite (checked
//     independently: Cholesky of the exact matrix in long double).
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <type_traits>

#include "fuzz_common.hpp"
#include "pd_oracle.hpp"
#include "rcac/core/mimo_updater.hpp"
#include "rcac/core/updater.hpp"

namespace {

using rcac_fuzz::Bytes;
using rcac_fuzz::same_bits;

using rcac_oracle::finite_symmetric_pd;

// The pieces of a configuration and a step that differ between one control (scalar weights, scalar
// z and u) and l_u controls (matrix weights, vectors).
template <class T>
constexpr bool is_scalar = std::is_floating_point<T>::value;

// A weight: a number, or a diagonal of numbers (one time in four with a raw off-diagonal pair, often
// not definite).
template <class W, class Scalar>
void weight(Bytes& in, W& w, bool zero) {
  if constexpr (is_scalar<W>) {
    w = zero ? Scalar(0) : in.number<Scalar>();
  } else {
    w.setZero();
    if (zero) return;
    for (int i = 0; i < w.rows(); ++i) w(i, i) = in.number<Scalar>();
    if (w.rows() > 1 && in.byte() % 4 == 0) w(0, 1) = w(1, 0) = in.number<Scalar>();
  }
}

template <class V, class Scalar>
void numbers(Bytes& in, V& v) {
  if constexpr (is_scalar<V>) {
    v = in.number<Scalar>();
  } else {
    for (int j = 0; j < v.cols(); ++j)
      for (int i = 0; i < v.rows(); ++i) v(i, j) = in.number<Scalar>();
  }
}

template <class U>
void run(Bytes& in) {
  using Scalar = typename U::scalar_type;
  constexpr int L = U::n_theta;
  using Z = std::decay_t<typename U::ZArg>;
  using UIn = std::decay_t<typename U::UArg>;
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
  weight<decltype(c.rz), Scalar>(in, c.rz, false);
  weight<decltype(c.ru), Scalar>(in, c.ru, in.byte() & 1);
  c.lambda = (in.byte() & 1) ? Scalar(1) : in.number<Scalar>();
  numbers<decltype(c.filter), Scalar>(in, c.filter);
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
  UIn u_prev{};
  if constexpr (!is_scalar<UIn>) u_prev.setZero();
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
    typename U::Regressor phi;
    numbers<typename U::Regressor, Scalar>(in, phi);
    Z z;
    numbers<Z, Scalar>(in, z);
    const auto res = u.residual();
    const auto r = u.step(z, phi, u_prev);
    if (r.status == rcac::StepStatus::updated) {
      RCAC_FUZZ_CHECK(u.theta().allFinite());
      RCAC_FUZZ_CHECK(finite_symmetric_pd(u.covariance()));
    } else {
      const auto res2 = u.residual();
      RCAC_FUZZ_CHECK(same_bits(theta, u.theta()) && same_bits(P, u.covariance()) && same_bits(res, res2));
    }
    if (op & 1) {
      u_prev = r.u;
    } else {
      numbers<UIn, Scalar>(in, u_prev);
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Bytes in(data, size);
  // Selectors 0-7 are the single-control updaters (the committed corpus and regressions start with
  // them), 8-15 the block kernel.
  switch (in.byte() % 16) {
    case 0: run<rcac::Rcac<float, 2, 2>>(in); break;  // the flown form (sse kernel on x86-64)
    case 1: run<rcac::Rcac<float, 2, 2, rcac::Kernel::scalar>>(in); break;  // the Cortex-M kernel
    case 2: run<rcac::Rcac<float, 1, 1>>(in); break;
    case 3: run<rcac::Rcac<float, 3, 2>>(in); break;
    case 4: run<rcac::Rcac<float, 4, 3, rcac::Kernel::scalar>>(in); break;
    case 5: run<rcac::Rcac<double, 2, 2>>(in); break;
    case 6: run<rcac::Rcac<double, 3, 2>>(in); break;
    case 7: run<rcac::Rcac<float, 6, 2>>(in); break;
    case 8: run<rcac::MimoRcac<float, 1, 1, 2>>(in); break;
    case 9: run<rcac::MimoRcac<float, 2, 2, 4>>(in); break;  // the embedded benchmark's size
    case 10: run<rcac::MimoRcac<float, 2, 1, 3>>(in); break;
    case 11: run<rcac::MimoRcac<float, 1, 2, 4>>(in); break;
    case 12: run<rcac::MimoRcac<float, 2, 2, 6>>(in); break;
    case 13: run<rcac::MimoRcac<double, 2, 2, 4>>(in); break;
    case 14: run<rcac::MimoRcac<double, 2, 1, 3, 1>>(in); break;
    default: run<rcac::MimoRcac<float, 3, 3, 6, 1>>(in); break;
  }
  return 0;
}
