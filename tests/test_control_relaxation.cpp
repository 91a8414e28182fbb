// Relaxed HHC (beyond the report; docs/hhc.md section 10): the predicted convergence region of
// theta(i+1) = (I - alpha K T) theta(i) - alpha K Z0 checked against closed loops (HhcLoop,
// RelaxedController around FixedGainController) on synthetic linear plants with errors in T_hat of
// 10-50 % in gain and 15-120 deg in phase, inside, outside and at the boundary of the region.
#include "hhc/control/control.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <functional>
#include <memory>
#include <random>
#include <vector>

#include "control_test_util.hpp"

using namespace hhc::control;
using hhc::test_util::randn;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// The gains (T_hat / T: 10-50 % under- and over-estimated) and phase errors of the checks.
const std::vector<double> kGains = {0.5, 0.7, 0.9, 1.1, 1.3, 1.5};
const std::vector<double> kPhases = {15, 30, 45, 60, 75, 90, 105, 120};

struct LoopRun {
  std::vector<double> err;  // |theta(i) - theta*| for i = 0..N
};

// Closed loop of the relaxed fixed-gain controller built on T_hat, on the noise-free plant
// Z = Z0 + T theta, from theta = 0; theta* is the least-squares optimum of the true plant (the
// fixed point: K (Z0 + T theta*) = 0 for T_hat = g T R, see rotate_transfer_inputs).
LoopRun run_loop(const Eigen::VectorXd& Z0, const Eigen::MatrixXd& T, const Eigen::MatrixXd& T_hat, double alpha, int N,
             const Eigen::VectorXd& theta_star) {
  const int m = static_cast<int>(T.rows()), n = static_cast<int>(T.cols());
  NoIdentification id(Estimate::known(Model::kLocal, Eigen::VectorXd::Zero(m), T_hat));
  RelaxedController ctl(std::make_unique<FixedGainController>(T_hat, Weights::vibration_only(m, n)), alpha);
  LoopOptions lo;
  lo.cost_weights = Weights::vibration_only(m, n);
  HhcLoop loop(id, ctl, lo);
  LinearPlant plant(Z0, T);
  const auto hist = loop.run([&](const Eigen::VectorXd& th) { return plant(th); }, Eigen::VectorXd::Zero(n), N);
  LoopRun r;
  for (const auto& h : hist) r.err.push_back((h.theta - theta_star).norm());
  return r;
}

Eigen::VectorXd ls_optimum(const Eigen::VectorXd& Z0, const Eigen::MatrixXd& T) {
  return -(T.transpose() * T).ldlt().solve(T.transpose() * Z0);
}

// Iterations for a factor `factor` change at rate rho (rho != 1), plus a margin of 5.
int iterations_for(double rho, double factor) {
  return static_cast<int>(std::ceil(std::log(factor) / std::abs(std::log(rho)))) + 5;
}

struct Plant2 {
  Eigen::VectorXd Z0;
  Eigen::MatrixXd T;
};
// One channel (sine, cosine of one input -> of one load): a general invertible 2x2 T.
Plant2 single_channel() {
  Plant2 p;
  p.T.resize(2, 2);
  p.T << 0.8, -0.3, 0.45, 0.6;
  p.Z0 = Eigen::Vector2d(1.0, -0.4);
  return p;
}

}  // namespace

TEST(controlRelaxation, RejectsInvalidAlpha) {
  const Eigen::MatrixXd T = Eigen::MatrixXd::Identity(2, 2);
  for (double a : {0.0, -0.5, 1.0000001, 2.0, std::numeric_limits<double>::quiet_NaN(),
                   std::numeric_limits<double>::infinity()}) {
    EXPECT_FALSE(valid_relaxation(a)) << a;
    EXPECT_THROW(RelaxedController(std::make_unique<FixedGainController>(T, Weights::vibration_only(2, 2)), a),
                 std::invalid_argument)
        << a;
  }
  EXPECT_TRUE(valid_relaxation(1.0));
  EXPECT_TRUE(valid_relaxation(1e-9));
  EXPECT_THROW(RelaxedController(nullptr, 0.5), std::invalid_argument);
  EXPECT_THROW(rotate_transfer_inputs(Eigen::MatrixXd::Identity(3, 3), 0.1), std::invalid_argument);
  EXPECT_THROW(rotate_transfer_inputs(T, 0.1, 0.0), std::invalid_argument);
}

// The relaxed update is theta + alpha (theta_opt - theta) for every controller form: checked to
// round-off against the inner controller's command, and alpha = 1 reproduces it exactly.
TEST(controlRelaxation, RelaxedUpdateForEveryControllerForm) {
  std::mt19937_64 rng(17);
  const int m = 6, n = 6;
  Eigen::MatrixXd T = randn(m, n, rng) + 3.0 * Eigen::MatrixXd::Identity(m, n);
  const Eigen::VectorXd Z0 = randn(m, 1, rng), theta = randn(n, 1, rng), Z = Z0 + T * theta;
  Estimate e = Estimate::known(Model::kGlobal, Z0, T);
  e.C = pseudo_inverse(T);
  std::vector<std::unique_ptr<Controller>> inner;
  std::vector<std::function<std::unique_ptr<Controller>()>> make = {
      [&] { return std::make_unique<FixedGainController>(T, Weights::vibration_only(m, n)); },
      [&] { return std::make_unique<LmsInverseController>(1.0); },
  };
  for (Model mod : {Model::kLocal, Model::kGlobal})
    for (Caution c : {Caution::kDeterministic, Caution::kCautious, Caution::kDual}) {
      MinVarianceOptions o;
      o.model = mod;
      o.caution = c;
      o.weights = Weights::vibration_only(m, n);
      make.push_back([o] { return std::make_unique<MinVarianceController>(o); });
    }
  for (const auto& mk : make) {
    const ControlResult u = mk()->command(e, theta, Z);
    for (double alpha : {0.3, 0.75, 1.0}) {
      RelaxedController rc(mk(), alpha);
      const ControlResult r = rc.command(e, theta, Z);
      // Round-off of one subtraction and one axpy on O(1) numbers.
      EXPECT_LT((r.theta - (theta + alpha * (u.theta - theta))).norm(), 1e-13 * (1.0 + u.theta.norm())) << rc.name();
      EXPECT_LT((r.delta_theta - alpha * u.delta_theta).norm(), 1e-13 * (1.0 + u.theta.norm())) << rc.name();
      EXPECT_EQ(r.status, u.status);
      if (alpha == 1.0) {
        EXPECT_EQ((r.theta - u.theta).norm(), 0.0) << rc.name();
      }
    }
  }
  // Relaxed LMS = LMS with the control relaxation K_cr of 6.84.
  RelaxedController lms(std::make_unique<LmsInverseController>(1.0), 0.4);
  EXPECT_LT((lms.command(e, theta, Z).theta - LmsInverseController(0.4).command(e, theta, Z).theta).norm(), 1e-14);
}

// Closed form for one channel with T_hat = g T R(phi): K T = R(-phi)/g, eigenvalues e^(-+i phi)/g,
// alpha_max = 2 g cos(phi) (region empty for phi >= 90 deg), best alpha g cos(phi), best rho sin(phi).
TEST(controlRelaxation, PredictionMatchesClosedFormSingleChannel) {
  const Plant2 p = single_channel();
  for (double g : kGains)
    for (double ph : kPhases) {
      const Eigen::MatrixXd T_hat = rotate_transfer_inputs(p.T, ph * kDeg, g);
      const RelaxationPrediction pr = predict_relaxation(fixed_gain_iteration_matrix(T_hat, p.T, Weights::vibration_only(2, 2)));
      const double amax = 2.0 * g * std::cos(ph * kDeg);
      // Eigenvalues of a 2x2 built from one least-squares solve: round-off ~1e-15; 1e-12 allows
      // for the conditioning of T (cond ~ 2).
      for (Eigen::Index k = 0; k < 2; ++k) EXPECT_NEAR(std::abs(pr.eigenvalues(k)), 1.0 / g, 1e-12);
      if (ph < 90) {
        EXPECT_TRUE(pr.small_alpha_converges);
        EXPECT_NEAR(pr.alpha_max, amax, 1e-12) << g << " " << ph;
        // rho is quadratic at its minimum, so a ternary search on rho values resolves alpha only to
        // ~sqrt(eps) ~ 1e-8 (rho itself to round-off, next line).
        EXPECT_NEAR(pr.alpha_best, g * std::cos(ph * kDeg), 1e-7) << g << " " << ph;
        EXPECT_NEAR(pr.rho_best, std::sin(ph * kDeg), 1e-12) << g << " " << ph;
      } else if (ph > 90) {
        EXPECT_FALSE(pr.small_alpha_converges) << g << " " << ph;
        EXPECT_EQ(pr.alpha_max, 0.0);
      } else {
        // 90 deg: Re lambda = cos(pi/2)/g = 6e-17/g, the boundary itself; alpha_max is round-off.
        EXPECT_LT(pr.alpha_max, 1e-12);
      }
    }
}

// Inside the predicted region the loop converges, outside it diverges, for every alpha in
// {0.1, 0.25, 0.5, 0.75, 1} and every (gain, phase) error; the observed rate per iteration equals
// the predicted rho (I - alpha K T is a scaled rotation for one channel, so |e| changes by exactly
// rho each iteration).
TEST(controlRelaxation, LoopConvergesInsideDivergesOutsideSingleChannel) {
  const Plant2 p = single_channel();
  const Eigen::VectorXd ts = ls_optimum(p.Z0, p.T);
  int converged = 0, diverged = 0;
  for (double g : kGains)
    for (double ph : kPhases)
      for (double alpha : {0.1, 0.25, 0.5, 0.75, 1.0}) {
        const Eigen::MatrixXd T_hat = rotate_transfer_inputs(p.T, ph * kDeg, g);
        const RelaxationPrediction pr = predict_relaxation(fixed_gain_iteration_matrix(T_hat, p.T, Weights::vibration_only(2, 2)));
        const double rho = pr.spectral_radius(alpha);
        ASSERT_NEAR(rho, std::abs(1.0 - alpha * std::polar(1.0 / g, ph * kDeg)), 1e-12);
        if (std::abs(rho - 1.0) < 1e-3) continue;  // at the boundary: the next test
        const int N = std::min(iterations_for(rho, 1e6), 20000);
        const LoopRun r = run_loop(p.Z0, p.T, T_hat, alpha, N, ts);
        const double ratio = r.err.back() / r.err.front();
        if (pr.converges(alpha)) {
          EXPECT_LT(ratio, 1e-6) << "g " << g << " phase " << ph << " alpha " << alpha << " rho " << rho;
          ++converged;
        } else {
          EXPECT_GT(ratio, 1e6) << "g " << g << " phase " << ph << " alpha " << alpha << " rho " << rho;
          ++diverged;
        }
        // Observed rate over the first k <= 20 iterations, k such that rho^k >= 1e-4 (the error stays
        // far above its round-off floor): exactly rho to the round-off of k matrix-vector products.
        const int k = std::min({20, N, rho < 1.0 ? std::max(1, static_cast<int>(-4.0 / std::log10(rho))) : 20});
        EXPECT_NEAR(std::pow(r.err[static_cast<std::size_t>(k)] / r.err[0], 1.0 / k), rho, 1e-10);
      }
  std::printf("[measured] single channel: %d (gain, phase, alpha) points converged, %d diverged, as predicted\n",
              converged, diverged);
  EXPECT_GT(converged, 50);
  EXPECT_GT(diverged, 50);
}

// At the boundary alpha = alpha_max (rho = 1) the error neither grows nor decays: after 2000
// iterations |e| is |e_0| to round-off; 2 % inside it converges and 2 % outside it diverges.
TEST(controlRelaxation, BoundaryOfTheRegionSingleChannel) {
  const Plant2 p = single_channel();
  const Eigen::VectorXd ts = ls_optimum(p.Z0, p.T);
  int checked = 0;
  for (double g : kGains)
    for (double ph : kPhases) {
      const double amax = 2.0 * g * std::cos(ph * kDeg);
      if (!(amax > 1e-6) || amax / 0.98 > 1.0) continue;  // boundary outside (0, 1] (90 deg: amax is round-off)
      const Eigen::MatrixXd T_hat = rotate_transfer_inputs(p.T, ph * kDeg, g);
      const LoopRun at = run_loop(p.Z0, p.T, T_hat, amax, 2000, ts);
      // 2000 steps of round-off 1e-16 each: drift below 1e-11 relative.
      EXPECT_NEAR(at.err.back() / at.err.front(), 1.0, 1e-11) << g << " " << ph;
      const LoopRun in = run_loop(p.Z0, p.T, T_hat, 0.98 * amax, 4000, ts);
      const LoopRun out = run_loop(p.Z0, p.T, T_hat, amax / 0.98, 4000, ts);
      EXPECT_LT(in.err.back() / in.err.front(), 1e-3) << g << " " << ph;
      EXPECT_GT(out.err.back() / out.err.front(), 1e3) << g << " " << ph;
      ++checked;
    }
  EXPECT_GE(checked, 8);  // e.g. (0.5, 15..60), (0.7, 45..75), (0.9, 60, 75), (1.1..1.5, 75)
}

// The observed boundary (bisection on alpha over closed loops: converged or not after 3000
// iterations) against the predicted alpha_max = 2 g cos(phi), printed as a table.
TEST(controlRelaxation, ObservedRegionMatchesPredictedSingleChannel) {
  const Plant2 p = single_channel();
  const Eigen::VectorXd ts = ls_optimum(p.Z0, p.T);
  std::printf("[measured] gain  phase  alpha_max predicted  observed\n");
  for (double g : {0.5, 0.9, 1.5})
    for (double ph : {30.0, 60.0, 75.0}) {
      const double amax = 2.0 * g * std::cos(ph * kDeg);
      const Eigen::MatrixXd T_hat = rotate_transfer_inputs(p.T, ph * kDeg, g);
      // Search (0, 2 amax): the relaxed update accepts alpha <= 1 only, so the loop beyond 1 is run
      // as alpha' = alpha / s with T_hat / s (K scales by s: the same iteration).
      double lo = 0.0, hi = 2.0 * amax;
      for (int it = 0; it < 30; ++it) {
        const double a = 0.5 * (lo + hi);
        const double s = std::max(1.0, a);
        const LoopRun r = run_loop(p.Z0, p.T, T_hat / s, a / s, 3000, ts);
        (r.err.back() < r.err.front() ? lo : hi) = a;
      }
      const double obs = 0.5 * (lo + hi);
      std::printf("[measured] %4.1f  %5.0f  %9.6f  %9.6f\n", g, ph, amax, obs);
      // 3000 iterations resolve |rho - 1| ~ 1 / 3000 in growth, i.e. alpha to ~1e-3 relative.
      EXPECT_NEAR(obs, amax, 2e-3 * amax) << g << " " << ph;
    }
}

// Six channels (the 6x6 of 6.93) and twelve measurements (10.2), errors that are not a pure phase
// rotation: T_hat = T (blockdiag(g_k R(phi_k)) + E) with a random E, so K T is non-normal. Predicted
// alpha_max from the eigenvalues; the loop converges at 0.9 alpha_max and diverges at 1.1 alpha_max.
TEST(controlRelaxation, MultiChannelNonNormalPrediction) {
  std::mt19937_64 rng(2005);
  int checked = 0;
  for (int m : {6, 12})
    for (int trial = 0; trial < 6; ++trial) {
      const int n = 6;
      Eigen::MatrixXd T = randn(m, n, rng);
      T.topRows(n) += 3.0 * Eigen::MatrixXd::Identity(n, n);
      const Eigen::VectorXd Z0 = randn(m, 1, rng);
      Eigen::MatrixXd B = Eigen::MatrixXd::Zero(n, n);
      for (int k = 0; k < 3; ++k) {
        const double g = 0.5 + 1.0 * std::uniform_real_distribution<double>(0, 1)(rng);    // 0.5-1.5
        const double ph = (15.0 + 65.0 * std::uniform_real_distribution<double>(0, 1)(rng)) * kDeg;  // 15-80 deg
        B.block<2, 2>(2 * k, 2 * k) << g * std::cos(ph), -g * std::sin(ph), g * std::sin(ph), g * std::cos(ph);
      }
      B += 0.1 * randn(n, n, rng);
      const Eigen::MatrixXd T_hat = T * B;
      const RelaxationPrediction pr = predict_relaxation(fixed_gain_iteration_matrix(T_hat, T, Weights::vibration_only(m, n)));
      if (!pr.small_alpha_converges || pr.alpha_max > 0.9) continue;  // need 1.1 alpha_max <= 1
      // Transients of a non-normal iteration are bounded by cond(V) rho^N: allow for them.
      Eigen::EigenSolver<Eigen::MatrixXd> es(fixed_gain_iteration_matrix(T_hat, T, Weights::vibration_only(m, n)));
      const Eigen::JacobiSVD<Eigen::MatrixXcd> sv(es.eigenvectors());
      const double kappa = sv.singularValues()(0) / sv.singularValues()(n - 1);
      // theta* of the fixed-gain fixed point: K (Z0 + T theta) = 0 <=> theta = -(K T)^-1 K Z0.
      const FixedGainController fg(T_hat, Weights::vibration_only(m, n));
      const Eigen::VectorXd ts = -(fg.gain() * T).lu().solve(fg.gain() * Z0);
      const double a_in = 0.9 * pr.alpha_max, a_out = 1.1 * pr.alpha_max;
      const double r_in = pr.spectral_radius(a_in), r_out = pr.spectral_radius(a_out);
      const LoopRun in = run_loop(Z0, T, T_hat, a_in, std::min(iterations_for(r_in, 1e3 * kappa), 50000), ts);
      // Growth: the start's component on the dominant eigenvector may be small; 1e6 kappa covers it.
      const LoopRun out = run_loop(Z0, T, T_hat, a_out, std::min(iterations_for(r_out, 1e6 * kappa), 50000), ts);
      EXPECT_LT(in.err.back() / in.err.front(), 1e-3) << m << " " << trial << " rho " << r_in;
      EXPECT_GT(out.err.back() / out.err.front(), 1e3) << m << " " << trial << " rho " << r_out;
      std::printf("[measured] %dx6 trial %d: alpha_max %.4f, rho(0.9 a) %.4f, rho(1.1 a) %.4f, kappa %.1f\n", m, trial,
                  pr.alpha_max, r_in, r_out, kappa);
      ++checked;
    }
  EXPECT_GE(checked, 4);
}
