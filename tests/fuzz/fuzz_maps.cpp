// Fuzz target: every map (deadzones 𝒩₁–𝒩₃ and the run-time Deadzone, every normalisation and the
// run-time Normalization) and every protection, with arbitrary parameters. Properties:
//   - a rejected configure() leaves the object as it was (same outputs as before);
//   - a configured map gives a finite value and a finite derivative for every finite input, and
//     passes a non-finite input through as non-finite (so that the updater can reject the step);
//   - odd maps are odd bit for bit (up to the sign of a zero);
//   - a protection given a finite θ, a finite positive definite P and θ₀, P₀ within the updater's
//     accepted ranges returns a finite θ and P (Leakage and EModification: when |θ| ≤ max/4); the
//     covariance bound keeps P positive definite (exactly, in long double; unless one of its entries
//     underflowed, as rescaling a P of condition ~1e60 does, where the updater's own test then drops
//     the adjustment); the
//     projections land inside their sets.
// Every value is read in its own statement: the order in which a constructor's arguments are
// evaluated is unspecified, and an input must decode alike under GCC (CTest) and clang (libFuzzer).
#include <Eigen/Core>

#include "fuzz_common.hpp"
#include "rcac/core/deadzone.hpp"
#include "rcac/core/normalization.hpp"
#include "rcac/core/protection.hpp"

namespace {

using rcac_fuzz::Bytes;
using rcac_fuzz::same_bits;

template <class Map, class Scalar>
void check_map(const Map& m, Bytes& in, bool odd) {
  for (int k = 0; k < 8; ++k) {
    const Scalar x = in.number<Scalar>();
    const Scalar y = m(x);
    if (std::isfinite(x)) {
      RCAC_FUZZ_CHECK(std::isfinite(y));
      RCAC_FUZZ_CHECK(std::isfinite(m.derivative(x)));
      if (odd) {
        const Scalar ym = m(-x);
        const Scalar neg = -y;
        // Odd bit for bit, except that 0 may come out as +0 for both ±x.
        RCAC_FUZZ_CHECK(same_bits(ym, neg) || (std::fpclassify(ym) == FP_ZERO && std::fpclassify(neg) == FP_ZERO));
      }
    } else {
      RCAC_FUZZ_CHECK(!std::isfinite(y));
    }
  }
}

// configure() with fuzzed parameters; on rejection, the map's outputs at a few points are unchanged.
template <class Map, class Params, class Scalar>
void fuzz_configure(Map& m, const Params& p, Bytes& in, bool odd) {
  const Scalar probe[] = {Scalar(0.01), Scalar(0.03), Scalar(-0.7), Scalar(5), Scalar(1e6)};
  Scalar before[5];
  for (int i = 0; i < 5; ++i) before[i] = m(probe[i]);
  if (m.configure(p)) {
    for (int i = 0; i < 5; ++i) {
      const Scalar after = m(probe[i]);
      RCAC_FUZZ_CHECK(same_bits(after, before[i]));
    }
  }
  check_map<Map, Scalar>(m, in, odd);
}

template <class Scalar>
void maps(Bytes& in) {
  switch (in.byte() % 12) {
    case 0: {
      rcac::HardDeadzone<Scalar> m;
      fuzz_configure<decltype(m), typename decltype(m)::Params, Scalar>(m, {in.number<Scalar>()}, in, true);
      break;
    }
    case 1: {
      rcac::CubicDeadzone<Scalar> m;
      const Scalar s1 = in.number<Scalar>(), a = in.number<Scalar>();
      fuzz_configure<decltype(m), typename decltype(m)::Params, Scalar>(m, {s1, a}, in, true);
      break;
    }
    case 2: {
      rcac::SmoothDeadzone<Scalar> m;
      const Scalar s1 = in.number<Scalar>(), s2 = in.number<Scalar>();
      fuzz_configure<decltype(m), typename decltype(m)::Params, Scalar>(m, {s1, s2}, in, true);
      break;
    }
    case 3: {
      rcac::Deadzone<Scalar> m;
      typename rcac::Deadzone<Scalar>::Params p;
      p.kind = static_cast<rcac::DeadzoneKind>(in.byte() % 5);  // 4: not a kind, rejected
      p.hard.s = in.number<Scalar>();
      p.cubic.s1 = in.number<Scalar>();
      p.cubic.a = in.number<Scalar>();
      p.smooth.s1 = in.number<Scalar>();
      p.smooth.s2 = in.number<Scalar>();
      fuzz_configure<decltype(m), decltype(p), Scalar>(m, p, in, true);
      break;
    }
    case 4: {
      rcac::Normalization<Scalar> m;
      typename rcac::Normalization<Scalar>::Params p;
      p.kind = static_cast<rcac::NormalizationKind>(in.byte() % 7);  // 6: not a kind, rejected
      p.mu = in.number<Scalar>();
      p.nu = in.number<Scalar>();
      fuzz_configure<decltype(m), decltype(p), Scalar>(m, p, in, true);
      break;
    }
    default: {
      const rcac::NormalizationParams<Scalar> p{in.number<Scalar>(), in.number<Scalar>()};
      switch (in.byte() % 5) {
        case 0: { rcac::RationalNormalization<Scalar> m; fuzz_configure<decltype(m), decltype(p), Scalar>(m, p, in, true); break; }
        case 1: { rcac::AtanNormalization<Scalar> m; fuzz_configure<decltype(m), decltype(p), Scalar>(m, p, in, true); break; }
        case 2: { rcac::AlgebraicNormalization<Scalar> m; fuzz_configure<decltype(m), decltype(p), Scalar>(m, p, in, true); break; }
        case 3: { rcac::TanhNormalization<Scalar> m; fuzz_configure<decltype(m), decltype(p), Scalar>(m, p, in, true); break; }
        default: { rcac::ErfNormalization<Scalar> m; fuzz_configure<decltype(m), decltype(p), Scalar>(m, p, in, true); break; }
      }
      break;
    }
  }
}

// Finite, exactly symmetric and positive definite, the products formed in long double (exact for
// float, and without underflow for double).
template <class Scalar>
bool pd2(const Eigen::Matrix<Scalar, 2, 2>& P) {
  using L = long double;
  return P.allFinite() && same_bits(P(0, 1), P(1, 0)) && P(0, 0) > Scalar(0) &&
         L(P(0, 0)) * L(P(1, 1)) > L(P(0, 1)) * L(P(1, 0));
}

// Whether an entry of `after` underflowed: subnormal, or zero where `before` was not.
template <class Scalar>
bool underflowed(const Eigen::Matrix<Scalar, 2, 2>& before, const Eigen::Matrix<Scalar, 2, 2>& after) {
  for (int i = 0; i < 4; ++i) {
    const int c = std::fpclassify(after(i));
    if (c == FP_SUBNORMAL || (c == FP_ZERO && std::fpclassify(before(i)) != FP_ZERO)) return true;
  }
  return false;
}

template <class Scalar>
void protections(Bytes& in) {
  using Vec = Eigen::Matrix<Scalar, 2, 1>;
  using Mat = Eigen::Matrix<Scalar, 2, 2>;
  const Scalar hi = std::ldexp(Scalar(1), std::numeric_limits<Scalar>::max_exponent / 2);
  Vec theta;
  theta(0) = in.number<Scalar>();
  theta(1) = in.number<Scalar>();
  // A finite PD P: positive diagonal, correlation in (−1/2, 1/2).
  Scalar d0 = std::abs(in.number<Scalar>()), d1 = std::abs(in.number<Scalar>());
  if (!(d0 > Scalar(0)) || !std::isfinite(d0)) d0 = Scalar(1);
  if (!(d1 > Scalar(0)) || !std::isfinite(d1)) d1 = Scalar(2);
  const Scalar rho = static_cast<Scalar>(in.byte()) / Scalar(256) - Scalar(0.5);
  const Scalar off = rho * std::sqrt(d0) * std::sqrt(d1);
  Mat P;
  P << d0, off, off, d1;
  Vec theta0;
  theta0(0) = in.number<Scalar>();
  theta0(1) = in.number<Scalar>();
  for (int i = 0; i < 2; ++i)
    if (!(std::abs(theta0(i)) <= hi)) theta0(i) = Scalar(0);
  const Mat p0 = Mat::Identity();
  if (!theta.allFinite()) return;
  const Scalar z = in.number<Scalar>();
  const bool moderate = theta.cwiseAbs().maxCoeff() <= std::numeric_limits<Scalar>::max() / 4;
  switch (in.byte() % 5) {
    case 0: {
      rcac::Leakage<Scalar> m;
      if (m.configure({in.number<Scalar>()})) return;
      m(theta, P, theta0, p0, z);
      if (moderate) RCAC_FUZZ_CHECK(theta.allFinite());
      break;
    }
    case 1: {
      rcac::EModification<Scalar> m;
      if (m.configure({in.number<Scalar>()})) return;
      m(theta, P, theta0, p0, z);
      if (moderate && std::isfinite(z)) RCAC_FUZZ_CHECK(theta.allFinite());
      break;
    }
    case 2: {
      rcac::BoxProjection<Scalar, 2> m;
      typename rcac::BoxProjection<Scalar, 2>::Params p;
      p.lower << in.number<Scalar>(), in.number<Scalar>();
      p.upper << in.number<Scalar>(), in.number<Scalar>();
      if (m.configure(p)) return;
      m(theta, P, theta0, p0, z);
      RCAC_FUZZ_CHECK(theta.allFinite());
      RCAC_FUZZ_CHECK(m.contains(theta));
      break;
    }
    case 3: {
      rcac::EllipsoidProjection<Scalar, 2> m;
      typename rcac::EllipsoidProjection<Scalar, 2>::Params p;
      p.center << in.number<Scalar>(), in.number<Scalar>();
      p.weights << in.number<Scalar>(), in.number<Scalar>();
      p.radius = in.number<Scalar>();
      if (m.configure(p)) return;
      m(theta, P, theta0, p0, z);
      // Also where θ − c overflows (θ near ±max, c of the other sign): then θ = c.
      RCAC_FUZZ_CHECK(theta.allFinite());
      RCAC_FUZZ_CHECK(m.contains(theta));
      break;
    }
    default: {
      rcac::CovarianceBound<Scalar> m;
      typename rcac::CovarianceBound<Scalar>::Params p;
      p.max = in.number<Scalar>();
      p.min = in.number<Scalar>();
      p.measure = static_cast<rcac::CovarianceMeasure>(in.byte() % 3);
      p.action = static_cast<rcac::CovarianceAction>(in.byte() % 3);
      if (m.configure(p)) return;
      if (!pd2(P)) return;  // the rounding of P's construction (not a state the updater holds)
      const Mat before = P;
      m(theta, P, theta0, p0, z);
      if (!underflowed(before, P)) RCAC_FUZZ_CHECK(pd2(P));
      RCAC_FUZZ_CHECK(P.allFinite());
      break;
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Bytes in(data, size);
  switch (in.byte() % 4) {
    case 0: maps<float>(in); break;
    case 1: maps<double>(in); break;
    case 2: protections<float>(in); break;
    default: protections<double>(in); break;
  }
  return 0;
}
