// The MIMO regressors against independent per-channel PidRegressors.
#include <catch2/catch.hpp>

#include <limits>
#include <random>
#include <string>

#include "bit_identical.hpp"
#include "rcac/core/mimo_regressor.hpp"

using rcac::RegressorKind;

// The regressors compute the same expressions: equal bit for bit.
using rcac_test::bit_identical;

TEST_CASE("block_regressor places each row on its own block", "[mimo][regressor]") {
  const Eigen::RowVector2d a(1, 2);
  const Eigen::Matrix<double, 1, 3> b(3, 4, 5);
  const Eigen::Matrix<double, 1, 1> c(6);
  const auto phi = rcac::block_regressor(a, b, c);
  STATIC_REQUIRE(decltype(phi)::RowsAtCompileTime == 3);
  STATIC_REQUIRE(decltype(phi)::ColsAtCompileTime == 6);
  Eigen::Matrix<double, 3, 6> expect;
  expect << 1, 2, 0, 0, 0, 0,  //
      0, 0, 3, 4, 5, 0,        //
      0, 0, 0, 0, 0, 6;
  CHECK(bit_identical(phi, expect));
}

TEST_CASE("BlockPidRegressor is blkdiag of per-channel PID regressors", "[mimo][regressor]") {
  using Block = rcac::BlockPidRegressor<double, RegressorKind::PID, 3>;
  STATIC_REQUIRE(Block::size == 9);
  Block block;
  rcac::PidRegressor<double, RegressorKind::PID> single[3];
  Block::Params p;
  p.dt = 0.01;
  p.integrator_limit = 0.5;
  REQUIRE_FALSE(block.configure(p));
  for (auto& s : single) REQUIRE_FALSE(s.configure(p));
  std::mt19937 rng(4);
  std::normal_distribution<double> n01(0.0, 1.0);
  for (int k = 0; k < 50; ++k) {
    Block::Error e(n01(rng), n01(rng), n01(rng));
    if (k == 20) e(1) = std::numeric_limits<double>::quiet_NaN();
    const Block::Phi phi = block.step(e);
    Block::Phi expect = Block::Phi::Zero();
    for (int i = 0; i < 3; ++i) expect.block<1, 3>(i, 3 * i) = single[i].step(e(i));
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 9; ++j) {
        INFO("k=" << k << " (" << i << "," << j << ")");
        if (std::isnan(expect(i, j))) CHECK(std::isnan(phi(i, j)));
        else CHECK(bit_identical(phi(i, j), expect(i, j)));
      }
  }
  for (int i = 0; i < 3; ++i) CHECK(bit_identical(block.channel(i).integral(), single[i].integral()));
  Block::Params bad = p;
  bad.dt = -1;
  const auto err = block.configure(bad);
  CHECK(std::string(err.parameter) == "dt");
  block.reset();
  CHECK(bit_identical(block.channel(0).integral(), 0.0));
}

TEST_CASE("SharedPidRegressor gives every control every channel's regressor", "[mimo][regressor]") {
  using Shared = rcac::SharedPidRegressor<float, RegressorKind::PI, 2, 3>;
  STATIC_REQUIRE(Shared::shared == 4);
  STATIC_REQUIRE(Shared::size == 12);
  Shared shared;
  rcac::PidRegressor<float, RegressorKind::PI> single[2];
  REQUIRE_FALSE(shared.configure({}));
  std::mt19937 rng(9);
  std::normal_distribution<float> n01(0.0f, 1.0f);
  for (int k = 0; k < 30; ++k) {
    const Shared::Error e(n01(rng), n01(rng));
    const Shared::Phi phi = shared.step(e);
    Eigen::Matrix<float, 1, 4> bar;
    bar.segment<2>(0) = single[0].step(e(0));
    bar.segment<2>(2) = single[1].step(e(1));
    Shared::Phi expect = Shared::Phi::Zero();  // I_3 ⊗ φ̄
    for (int i = 0; i < 3; ++i) expect.block<1, 4>(i, 4 * i) = bar;
    CHECK(bit_identical(phi, expect));
  }
  Shared::Params bad;
  bad.integrator_limit = 0;
  CHECK(std::string(shared.configure(bad).parameter) == "integrator_limit");
}
