// Regressors Φ_k ∈ R^{l_u×lθ} for the MIMO updater (mimo_updater.hpp), built from the per-channel
// digital PID regressors of regressor.hpp.
//
//   block:   Φ = blkdiag(φ¹, …, φ^{l_u}),  φ^i the PID regressor of error e^i. Control i sees only its
//            own error; θ = [θ¹; …; θ^{l_u}] holds l_u independent sets of gains (lθ = l_u·n), and the
//            coupling enters only through the cost (R_z, R_u and the MIMO target filter).
//   shared:  Φ = I_{l_u} ⊗ φ̄,  φ̄ = [φ¹ … φ^{l_e}] the regressors of all l_e errors side by side. Each
//            control sees every channel's error (cross gains); lθ = l_u·l_e·n.
//
// Both keep one PidRegressor per error channel; a non-finite error enters Φ and leaves that channel's
// state untouched (as PidRegressor does), so the updater rejects the step.
#pragma once

#include <Eigen/Core>

#include "rcac/core/error.hpp"
#include "rcac/core/regressor.hpp"

namespace rcac {

/// Φ = blkdiag(rows…) from row vectors of any fixed sizes: row i of Φ holds rows[i] at the columns
/// after those of rows[0 … i−1], zeros elsewhere.
template <class First, class... Rest>
auto block_regressor(const Eigen::MatrixBase<First>& first, const Eigen::MatrixBase<Rest>&... rest) noexcept {
  using Scalar = typename First::Scalar;
  constexpr int rows = 1 + int{sizeof...(Rest)};
  constexpr int cols = First::ColsAtCompileTime + (0 + ... + Rest::ColsAtCompileTime);
  static_assert(First::RowsAtCompileTime == 1 && ((Rest::RowsAtCompileTime == 1) && ...),
                "block_regressor takes row vectors");
  Eigen::Matrix<Scalar, rows, cols> phi = Eigen::Matrix<Scalar, rows, cols>::Zero();
  int row = 0, col = 0;
  const auto place = [&](const auto& r) {
    for (int j = 0; j < r.cols(); ++j) phi(row, col + j) = r(0, j);
    ++row;
    col += static_cast<int>(r.cols());
  };
  place(first.derived());
  (place(rest.derived()), ...);
  return phi;
}

namespace detail {
/// N PID regressors of one kind and one parameter set: what the block and shared regressors share.
template <class Scalar, RegressorKind Kind, int N>
class PidChannels {
 public:
  using Channel = PidRegressor<Scalar, Kind>;
  using Params = typename Channel::Params;
  static constexpr int per_channel = Channel::size;

  /// The same parameters for every channel; on error nothing changes.
  ConfigError configure(const Params& p) noexcept {
    Channel probe;
    if (auto e = probe.configure(p)) return e;
    for (Channel& c : channels_) c.configure(p);
    return config_ok();
  }
  void reset() noexcept {
    for (Channel& c : channels_) c.reset();
  }
  const Channel& channel(int i) const noexcept { return channels_[i]; }

 protected:
  Channel channels_[dim(N)];
};
}  // namespace detail

/// l_u PID regressors of the same kind, one per error channel, stacked as Φ = blkdiag(φ¹, …, φ^{l_u}).
/// configure(p) (the same PidRegressor::Params for every channel; on error nothing changes), reset()
/// and channel(i) (the i-th PidRegressor, read-only) are those of the shared base.
template <class Scalar, RegressorKind Kind, int LU>
class BlockPidRegressor : public detail::PidChannels<Scalar, Kind, LU> {
  using Base = detail::PidChannels<Scalar, Kind, LU>;
  using Base::channels_;

 public:
  using Base::per_channel;
  /// lθ of the MIMO updater: l_u · n.
  static constexpr int size = LU * per_channel;
  using Error = Eigen::Matrix<Scalar, LU, 1>;  ///< e_k, one error per control
  using Phi = Eigen::Matrix<Scalar, LU, size>;  ///< Φ_k, l_u × lθ

  /// Φ_k from e_k, and advance every channel.
  Phi step(const Error& e) noexcept {
    Phi phi = Phi::Zero();
    for (int i = 0; i < LU; ++i) phi.template block<1, per_channel>(i, i * per_channel) = channels_[i].step(e(i));
    return phi;
  }
};

/// l_e PID regressors (one per error channel) whose rows, side by side, form φ̄ = [φ¹ … φ^{l_e}];
/// every one of the l_u controls sees φ̄: Φ = I_{l_u} ⊗ φ̄ (control i has its own gains on every error).
/// configure(p), reset() and channel(i) as for BlockPidRegressor.
template <class Scalar, RegressorKind Kind, int LE, int LU>
class SharedPidRegressor : public detail::PidChannels<Scalar, Kind, LE> {
  using Base = detail::PidChannels<Scalar, Kind, LE>;
  using Base::channels_;

 public:
  using Base::per_channel;
  static constexpr int shared = LE * per_channel;  ///< entries of φ̄
  /// lθ of the MIMO updater: l_u · l_e · n.
  static constexpr int size = LU * shared;
  using Error = Eigen::Matrix<Scalar, LE, 1>;  ///< e_k, the l_e errors
  using Phi = Eigen::Matrix<Scalar, LU, size>;  ///< Φ_k, l_u × lθ

  /// Φ_k from e_k (all l_e errors), and advance every channel.
  Phi step(const Error& e) noexcept {
    Eigen::Matrix<Scalar, 1, shared> bar;
    for (int i = 0; i < LE; ++i) bar.template segment<per_channel>(i * per_channel) = channels_[i].step(e(i));
    Phi phi = Phi::Zero();
    for (int i = 0; i < LU; ++i) phi.template block<1, shared>(i, i * shared) = bar;
    return phi;
  }
};

}  // namespace rcac
