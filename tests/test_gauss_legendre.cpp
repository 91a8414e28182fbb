// The one Gauss-Legendre rule of the runtime (structure::gauss_legendre01): the element matrices
// (n <= 8), the blade stations (8 per element) and the hub-load span rule (16 points, Eqn 5.45)
// all use it. It replaced a second copy in response/ that gave the same nodes and weights bit for
// bit for every n from 1 to 200 (checked when the copies were merged).
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "hhc/structure/element.hpp"

namespace {

using hhc::structure::gauss_legendre01;

TEST(GaussLegendre, TwoPointRuleInClosedForm) {
  double x[2], w[2];
  gauss_legendre01(2, x, w);
  // On [0, 1], ascending: x = (1 -+ 1/sqrt 3) / 2, w = 1/2. Tolerance: a few units in the last place.
  EXPECT_NEAR(x[0], 0.5 * (1.0 - 1.0 / std::sqrt(3.0)), 4e-16);
  EXPECT_NEAR(x[1], 0.5 * (1.0 + 1.0 / std::sqrt(3.0)), 4e-16);
  EXPECT_NEAR(w[0], 0.5, 4e-16);
  EXPECT_NEAR(w[1], 0.5, 4e-16);
}

TEST(GaussLegendre, ExactForPolynomialsOfDegreeBelow2n) {
  for (int n = 1; n <= 24; ++n) {
    std::vector<double> x(static_cast<std::size_t>(n)), w(x.size());
    gauss_legendre01(n, x.data(), w.data());
    for (int i = 0; i < n; ++i) {
      // Nodes in (0, 1), symmetric about 1/2; tolerance: rounding of z near +-1 (1e-15).
      EXPECT_GT(x[static_cast<std::size_t>(i)], 0.0);
      EXPECT_LT(x[static_cast<std::size_t>(i)], 1.0);
      EXPECT_NEAR(x[static_cast<std::size_t>(i)] + x[static_cast<std::size_t>(n - 1 - i)], 1.0, 1e-15) << n;
    }
    // int_0^1 x^k dx = 1 / (k + 1) for k <= 2n - 1. Tolerance: n terms of size <= 1 summed in
    // double, plus the Newton stop at |dz| < 1e-16: 1e-14 covers n = 24 with margin.
    for (int k = 0; k <= 2 * n - 1; ++k) {
      double q = 0.0;
      for (int i = 0; i < n; ++i) q += w[static_cast<std::size_t>(i)] * std::pow(x[static_cast<std::size_t>(i)], k);
      EXPECT_NEAR(q, 1.0 / (k + 1), 1e-14) << "n = " << n << ", k = " << k;
    }
  }
}

TEST(GaussLegendre, RefusesAnEmptyRule) {
  double x[1], w[1];
  EXPECT_THROW(gauss_legendre01(0, x, w), std::invalid_argument);
}

}  // namespace
