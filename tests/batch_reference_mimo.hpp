// Independent reference for the MIMO RCAC updater: the minimiser of
//   J_k(θ) = Σ_j λ^{k−j} [ ẑ_jᵀ R_z ẑ_j + (Φ_jθ)ᵀ R_u (Φ_jθ) ] + λ^m (θ − θ₀)ᵀ P₀⁻¹ (θ − θ₀)
// from its normal equations in long double, from scratch at every step, with the index convention
// of batch_reference.hpp (the sum over j = warmup … k, m = k − warmup + 1; Φ_{j−i} = 0 for j − i < 0;
// step k is given u_{k−1}, and u_j = 0 for j < −1).
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <vector>

namespace rcac_test {

struct MimoLoggedSteps {
  std::vector<Eigen::Matrix<long double, Eigen::Dynamic, 1>> z;       // z_k
  std::vector<Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>> phi;  // Φ_k
  std::vector<Eigen::Matrix<long double, Eigen::Dynamic, 1>> u_prev;  // u_{k−1}
};

struct MimoBatchProblem {
  using MatL = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
  MatL p0;
  Eigen::Matrix<long double, Eigen::Dynamic, 1> theta0;
  MatL rz, ru;
  long double lambda = 1;
  std::vector<MatL> taps;  // N_1 … N_nf, each l_z × l_u
  int warmup = 0;
};

/// argmin_θ J_k(θ) after steps 0..k (θ₀ when no step has updated yet).
inline Eigen::Matrix<long double, Eigen::Dynamic, 1> mimo_batch_minimiser(const MimoBatchProblem& pb,
                                                                          const MimoLoggedSteps& s, int k) {
  using Ld = long double;
  using MatL = MimoBatchProblem::MatL;
  using VecL = Eigen::Matrix<Ld, Eigen::Dynamic, 1>;
  const auto n = pb.theta0.size();
  const auto lz = pb.rz.rows();
  const int nf = static_cast<int>(pb.taps.size());
  if (k < pb.warmup) return pb.theta0;
  const int m = k - pb.warmup + 1;
  const MatL p0_inv = pb.p0.inverse();
  const Ld reg = std::pow(pb.lambda, static_cast<Ld>(m));
  MatL H = reg * p0_inv;
  VecL g = reg * (p0_inv * pb.theta0);
  for (int j = pb.warmup; j <= k; ++j) {
    const Ld w = std::pow(pb.lambda, static_cast<Ld>(k - j));
    MatL phif = MatL::Zero(lz, n);
    VecL uf = VecL::Zero(lz);
    for (int i = 1; i <= nf; ++i) {
      const MatL& Ni = pb.taps[static_cast<size_t>(i - 1)];
      if (j - i >= 0) phif += Ni * s.phi[static_cast<size_t>(j - i)];
      if (j - i + 1 >= 0) uf += Ni * s.u_prev[static_cast<size_t>(j - i + 1)];
    }
    const MatL& phij = s.phi[static_cast<size_t>(j)];
    H += w * (phif.transpose() * pb.rz * phif + phij.transpose() * pb.ru * phij);
    g -= w * phif.transpose() * pb.rz * (s.z[static_cast<size_t>(j)] - uf);
  }
  return H.ldlt().solve(g);
}

}  // namespace rcac_test
