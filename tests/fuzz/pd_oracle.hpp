// The tests' and the fuzz targets' own judgement of a stored covariance, independent of the
// updater's acceptance test: every entry finite, the matrix exactly symmetric, and positive definite
// by Eigen's Cholesky factorisation of the exact matrix in long double (every float and double is
// exact there). Header-only; the fuzz targets include it from this folder, the tests as
// "fuzz/pd_oracle.hpp".
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <cstring>

namespace rcac_oracle {

template <class Matrix>
bool finite_symmetric_pd(const Matrix& P) {
  for (int i = 0; i < P.rows(); ++i)
    for (int j = 0; j < P.cols(); ++j) {
      const auto a = P(i, j), b = P(j, i);
      if (!std::isfinite(a) || std::memcmp(&a, &b, sizeof a) != 0) return false;
    }
  using ML = Eigen::Matrix<long double, Matrix::RowsAtCompileTime, Matrix::ColsAtCompileTime>;
  Eigen::LLT<ML> llt(P.template cast<long double>());
  if (llt.info() != Eigen::Success) return false;
  const ML L = llt.matrixL();
  for (int i = 0; i < P.rows(); ++i)
    if (!(L(i, i) > 0.0L)) return false;
  return true;
}

}  // namespace rcac_oracle
