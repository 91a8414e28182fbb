// Helpers shared by the control tests (synthetic plants).
#pragma once

#include <Eigen/Dense>

#include <random>

namespace hhc::test_util {

// An r x c matrix of independent standard normal entries (column-major fill order, reproducible).
inline Eigen::MatrixXd randn(int r, int c, std::mt19937_64& rng) {
  std::normal_distribution<double> nd(0.0, 1.0);
  Eigen::MatrixXd A(r, c);
  for (int j = 0; j < c; ++j)
    for (int i = 0; i < r; ++i) A(i, j) = nd(rng);
  return A;
}

}  // namespace hhc::test_util
