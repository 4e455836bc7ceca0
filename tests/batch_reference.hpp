// Independent reference for the RCAC updater: the minimiser of the retrospective cost J_k
// (docs/algorithm.md §1) solved from its normal equations in long double, from scratch at every step.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <vector>

namespace rcac_test {

using Ld = long double;
using VecL = Eigen::Matrix<Ld, Eigen::Dynamic, 1>;
using MatL = Eigen::Matrix<Ld, Eigen::Dynamic, Eigen::Dynamic>;

struct LoggedSteps {
  std::vector<Ld> z;            // z_k
  std::vector<VecL> phi;        // φ_k (as a column)
  std::vector<Ld> u_prev;       // u_{k−1}, what step k was given as the applied control
};

struct BatchProblem {
  MatL p0;
  VecL theta0;
  Ld rz = 1, ru = 0, lambda = 1;
  VecL filter;                  // N_1 … N_nf
  int warmup = 0;
};

// u_{j} for j ≥ −1 as seen by the updater: step k receives u_{k−1}; earlier values are zero.
inline Ld applied(const LoggedSteps& s, int j) { return (j + 1 >= 0) ? s.u_prev[static_cast<size_t>(j + 1)] : 0; }

/// argmin_θ J_k(θ) after steps 0..k (θ₀ when no step has updated yet).
inline VecL batch_minimiser(const BatchProblem& pb, const LoggedSteps& s, int k) {
  const auto n = pb.theta0.size();
  const int nf = static_cast<int>(pb.filter.size());
  const int first = pb.warmup;
  if (k < first) return pb.theta0;
  const int m = k - first + 1;  // number of updates so far
  const MatL p0_inv = pb.p0.inverse();
  const Ld reg = std::pow(pb.lambda, static_cast<Ld>(m));
  MatL H = reg * p0_inv;
  VecL g = reg * (p0_inv * pb.theta0);
  for (int j = first; j <= k; ++j) {
    const Ld w = std::pow(pb.lambda, static_cast<Ld>(k - j));
    VecL a = VecL::Zero(n);
    Ld uf = 0;
    for (int i = 1; i <= nf; ++i) {
      const Ld Ni = pb.filter(i - 1);
      if (j - i >= 0) a += Ni * s.phi[static_cast<size_t>(j - i)];
      uf += Ni * applied(s, j - i);
    }
    const VecL& b = s.phi[static_cast<size_t>(j)];
    H += w * (pb.rz * a * a.transpose() + pb.ru * b * b.transpose());
    g -= w * pb.rz * a * (s.z[static_cast<size_t>(j)] - uf);
  }
  return H.ldlt().solve(g);
}

/// 2-norm condition number of the Hessian of J_k (for tolerances that scale with conditioning).
inline Ld hessian_condition(const BatchProblem& pb, const LoggedSteps& s, int k) {
  const auto n = pb.theta0.size();
  const int nf = static_cast<int>(pb.filter.size());
  const int first = pb.warmup;
  const int m = std::max(0, k - first + 1);
  MatL H = std::pow(pb.lambda, static_cast<Ld>(m)) * pb.p0.inverse();
  for (int j = first; j <= k; ++j) {
    const Ld w = std::pow(pb.lambda, static_cast<Ld>(k - j));
    VecL a = VecL::Zero(n);
    for (int i = 1; i <= nf; ++i)
      if (j - i >= 0) a += pb.filter(i - 1) * s.phi[static_cast<size_t>(j - i)];
    const VecL& b = s.phi[static_cast<size_t>(j)];
    H += w * (pb.rz * a * a.transpose() + pb.ru * b * b.transpose());
  }
  Eigen::SelfAdjointEigenSolver<MatL> es(H);
  return es.eigenvalues().maxCoeff() / es.eigenvalues().minCoeff();
}

}  // namespace rcac_test
