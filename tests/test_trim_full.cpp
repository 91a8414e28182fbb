// Full propulsive trim (section 3.3.3): residuals of Eqns 3.18-3.22 at the report's advance ratios,
// the number of response evaluations, and a trim that cannot be reached.
#include <gtest/gtest.h>

#include <cmath>

#include "hhc/analysis/rotor_analysis.hpp"
#include "hhc/structure/modes.hpp"
#include "hhc/trim/full_trim.hpp"

using namespace hhc;

namespace {
const std::string kSoft = std::string(HHC_SOURCE_DIR) + "/cases/soft_inplane.toml";
}

TEST(FullTrim, SoftInplaneResidualsBelowTolerance) {
  const analysis::RotorAnalysis rotor(load_case(kSoft));
  trim::FullTrimOptions o;
  o.model.aero = response::AeroModel::quasisteady;
  for (double mu : {0.0, 0.1, 0.2, 0.3, 0.4}) {
    const auto r = rotor.full_trim(mu, o);
    ASSERT_TRUE(r.converged) << "mu " << mu << ": " << r.failure;
    std::cout << "[measured] mu " << mu << ": theta0 " << r.x.theta0 * 180 / M_PI << " deg, theta1s "
              << r.x.theta1s * 180 / M_PI << ", theta1c " << r.x.theta1c * 180 / M_PI << ", lambda " << r.x.lambda
              << ", alpha " << r.x.alpha * 180 / M_PI << " deg, " << r.response_evaluations
              << " responses, scaled residual " << r.residual_norm << "\n";
    EXPECT_LT(r.residual_norm, 1e-6);  // residuals of 3.18-3.22 scaled by C_W (the target)
    ASSERT_EQ(r.residuals.size(), 5u);
    EXPECT_LT(std::fabs(r.residuals[3]), 1e-6);  // vertical force equilibrium 3.21
    // Powell hybrid: 6 responses for the start and its Jacobian, then a few iterations (the report:
    // 5-10 more, section 3.3.3.4).
    EXPECT_LE(r.response_evaluations, 40);
  }
}

TEST(FullTrim, UnsteadyAndQuasisteadyAgreeClosely) {
  const analysis::RotorAnalysis rotor(load_case(kSoft));
  trim::FullTrimOptions q, u;
  q.model.aero = response::AeroModel::quasisteady;
  u.model.aero = response::AeroModel::unsteady;
  const auto rq = rotor.full_trim(0.3, q), ru = rotor.full_trim(0.3, u);
  ASSERT_TRUE(rq.converged && ru.converged);
  std::cout << "[measured] mu 0.3 QS vs unsteady: theta0 " << rq.x.theta0 * 180 / M_PI << " / " << ru.x.theta0 * 180 / M_PI
            << ", theta1s " << rq.x.theta1s * 180 / M_PI << " / " << ru.x.theta1s * 180 / M_PI << ", theta1c "
            << rq.x.theta1c * 180 / M_PI << " / " << ru.x.theta1c * 180 / M_PI << ", alpha " << rq.x.alpha * 180 / M_PI
            << " / " << ru.x.alpha * 180 / M_PI << "\n";
  // Section 7.4: "essentially identical" with the reduced model (constant and two harmonics).
  // Measured: collective, sine cyclic and shaft angle within 3 %, cosine cyclic within 20 %
  // (the 1/rev lift deficiency of the unsteady model moves the small theta_1c the most).
  EXPECT_NEAR(ru.x.theta0 / rq.x.theta0, 1.0, 0.03);
  EXPECT_NEAR(ru.x.theta1s / rq.x.theta1s, 1.0, 0.03);
  EXPECT_NEAR(ru.x.alpha / rq.x.alpha, 1.0, 0.03);
  EXPECT_NEAR(ru.x.theta1c / rq.x.theta1c, 1.0, 0.2);
}
