// Kalman identification (report Eqns 6.12-6.40, Table 6.1) and LMS identification (6.41-6.49)
// on synthetic linear plants Z = Z0 + T theta + noise.
#include "hhc/control/identifier.hpp"
#include "hhc/control/synthetic_plant.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include "control_test_util.hpp"

using namespace hhc::control;

namespace {

using hhc::test_util::randn;

struct Truth {
  Eigen::VectorXd Z0;
  Eigen::MatrixXd T;
};

Truth make_truth(int m, int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  return {randn(m, 1, rng), randn(m, n, rng)};
}

// Noise sigma of the synthetic measurements; N samples of unit-variance excitation. The posterior
// standard deviation of each parameter is then about sigma / sqrt(N) = 7e-5.
constexpr double kSigma = 1e-3;
constexpr int kSamples = 200;

KalmanNoise rls_noise(double V) {
  KalmanNoise k;
  k.V = V;
  k.W0 = k.WT = 0.0;   // constant truth: no random walk, the filter is recursive least squares
  k.P0_Z0 = k.P0_T = 1.0;  // prior spread matching the initial error (O(1) for Z0, 0.3 for T)
  return k;
}

// Every identified parameter within 5 posterior standard deviations of the truth (a 5-sigma
// Gaussian bound: false-alarm probability 6e-7 per parameter), and the posterior standard
// deviation below 3 sigma / sqrt(N) (the filter has converged at the rate of least squares).
void expect_converged(const KalmanIdentifier& id, const Eigen::MatrixXd& X_true) {
  const Eigen::MatrixXd& X = id.states();
  ASSERT_EQ(X.rows(), X_true.rows());
  ASSERT_EQ(X.cols(), X_true.cols());
  double worst = 0.0, max_err = 0.0;
  for (int j = 0; j < X.rows(); ++j) {
    const Eigen::MatrixXd P = id.row_covariance(j);
    for (int k = 0; k < X.cols(); ++k) {
      const double sd = std::sqrt(P(k, k));
      EXPECT_LT(sd, 3.0 * kSigma / std::sqrt(double(kSamples)));
      const double err = std::abs(X(j, k) - X_true(j, k));
      EXPECT_LT(err, 5.0 * sd) << "row " << j << " col " << k;
      worst = std::max(worst, err / sd);
      max_err = std::max(max_err, err);
    }
  }
  std::printf("[measured] %s: max |error| = %.3e, max |error|/sd = %.2f\n", id.name().c_str(),
              max_err, worst);
}

}  // namespace

TEST(controlIdentification, PresetsFromSection93) {
  // Section 9.3, first study: W0 = WT = P0 = 0.5e-2, V = 0.3e-7.
  const KalmanNoise a = KalmanNoise::first_study();
  EXPECT_EQ(a.W0, 0.5e-2);
  EXPECT_EQ(a.WT, 0.5e-2);
  EXPECT_EQ(a.P0_Z0, 0.5e-2);
  EXPECT_EQ(a.P0_T, 0.5e-2);
  EXPECT_EQ(a.V, 0.3e-7);
  // Later study: V = W = W0 = 0.3e-7, P0 = 0.3e-5.
  const KalmanNoise b = KalmanNoise::later_study();
  EXPECT_EQ(b.V, 0.3e-7);
  EXPECT_EQ(b.WT, 0.3e-7);
  EXPECT_EQ(b.W0, 0.3e-7);
  EXPECT_EQ(b.P0_Z0, 0.3e-5);
  EXPECT_EQ(b.P0_T, 0.3e-5);
}

// Each case of Table 6.1, per-row and shared, converges to the true parameters.
class controlKalmanCase : public ::testing::TestWithParam<std::tuple<int, CovarianceForm>> {};

TEST_P(controlKalmanCase, ConvergesToTruth) {
  const int case_number = std::get<0>(GetParam());
  const CovarianceForm form = std::get<1>(GetParam());
  const int m = 6, n = 6;
  const Truth truth = make_truth(m, n, 100 + std::uint64_t(case_number));
  LinearPlant plant(truth.Z0, truth.T, kSigma, 7);
  std::mt19937_64 rng(200 + std::uint64_t(case_number));
  const Eigen::MatrixXd T_init = truth.T + 0.3 * randn(m, n, rng);
  const KalmanCase kc = static_cast<KalmanCase>(case_number);

  // Known parameters are exact (case 2 knows Z0, case 3 knows T); estimated ones start wrong.
  const Eigen::VectorXd Z0_start = kc == KalmanCase::kGlobalT ? truth.Z0 : Eigen::VectorXd::Zero(m);
  const Eigen::MatrixXd T_start = kc == KalmanCase::kGlobalZ0 ? truth.T : T_init;
  // Case 1 observes dy = T dtheta + v(i) - v(i-1): variance 2 sigma^2. Its excitation is a random
  // walk in theta, so the dtheta are independent and the lag-1 noise correlation averages out.
  const double V = kc == KalmanCase::kLocalT ? 2 * kSigma * kSigma : kSigma * kSigma;
  KalmanIdentifier id(kc, form, rls_noise(V), Z0_start, T_start);

  Eigen::VectorXd theta = Eigen::VectorXd::Zero(n);
  for (int k = 0; k <= kSamples; ++k) {
    const Eigen::VectorXd step = randn(n, 1, rng);
    theta = kc == KalmanCase::kLocalT ? Eigen::VectorXd(theta + step) : step;
    const UpdateStatus s = id.update(theta, plant(theta));
    if (k == 0 && kc == KalmanCase::kLocalT) {
      EXPECT_EQ(s, UpdateStatus::kFirstSample);
    } else {
      EXPECT_EQ(s, UpdateStatus::kUpdated);
    }
  }
  Eigen::MatrixXd X_true;
  switch (kc) {
    case KalmanCase::kLocalT:
    case KalmanCase::kGlobalT: X_true = truth.T; break;
    case KalmanCase::kGlobalZ0: X_true = truth.Z0; break;
    case KalmanCase::kGlobalZ0T:
      X_true.resize(m, n + 1);
      X_true << truth.Z0, truth.T;
      break;
  }
  expect_converged(id, X_true);
  const Estimate e = id.estimate();
  EXPECT_EQ(e.model, kc == KalmanCase::kLocalT ? Model::kLocal : Model::kGlobal);
  if (kc == KalmanCase::kGlobalZ0) {
    EXPECT_EQ(e.T, truth.T);  // T known, not touched
  }
  if (kc == KalmanCase::kGlobalT) {
    EXPECT_EQ(e.Z0, truth.Z0);  // Z0 known, not touched
  }
  ASSERT_EQ(e.P.size(), std::size_t(m));
  // Covariance blocks of unidentified parameters are zero.
  if (kc != KalmanCase::kGlobalZ0T && kc != KalmanCase::kGlobalZ0) {
    EXPECT_EQ(e.P11(0), 0.0);
  }
  if (kc == KalmanCase::kGlobalZ0) {
    EXPECT_EQ(e.P22(0).norm(), 0.0);
  }
}

INSTANTIATE_TEST_SUITE_P(controlTable61, controlKalmanCase,
                         ::testing::Combine(::testing::Values(1, 2, 3, 4),
                                            ::testing::Values(CovarianceForm::kPerRow,
                                                              CovarianceForm::kShared)));

TEST(controlIdentification, KalmanEqualsBatchLeastSquaresWithoutProcessNoise) {
  // With Q = 0 the filter is recursive weighted least squares (remark after 6.18):
  //   x_N = (P0^-1 + sum h h'/R)^-1 (P0^-1 x0 + sum h z / R)  for every row.
  const int m = 4, n = 3;
  const Truth truth = make_truth(m, n, 5);
  const double sigma = 1e-2;
  LinearPlant plant(truth.Z0, truth.T, sigma, 9);
  std::mt19937_64 rng(6);
  KalmanNoise noise = rls_noise(sigma * sigma);
  noise.P0_Z0 = 2.0;
  noise.P0_T = 0.5;
  const Eigen::MatrixXd T0 = randn(m, n, rng);
  const Eigen::VectorXd Z00 = randn(m, 1, rng);
  KalmanIdentifier id(KalmanCase::kGlobalZ0T, CovarianceForm::kPerRow, noise, Z00, T0);
  Eigen::MatrixXd info = Eigen::MatrixXd::Zero(n + 1, n + 1);
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n + 1, m);
  for (int k = 0; k < 30; ++k) {
    const Eigen::VectorXd th = randn(n, 1, rng);
    const Eigen::VectorXd y = plant(th);
    id.update(th, y);
    Eigen::VectorXd h(n + 1);
    h << 1.0, th;
    info += h * h.transpose() / noise.V;
    rhs += h * y.transpose() / noise.V;
  }
  Eigen::VectorXd p0(n + 1);
  p0 << noise.P0_Z0, Eigen::VectorXd::Constant(n, noise.P0_T);
  Eigen::MatrixXd X0(m, n + 1);
  X0 << Z00, T0;
  const Eigen::MatrixXd A = info + Eigen::MatrixXd(p0.cwiseInverse().asDiagonal());
  const Eigen::MatrixXd batch =
      A.ldlt().solve(rhs + p0.cwiseInverse().asDiagonal() * X0.transpose()).transpose();
  // Both are double-precision solutions of the same system (condition number of A ~ 1e2 relative
  // to its 3e5 scale); the recursion's rounding is ~1e-13 per step.
  EXPECT_LT((id.states() - batch).cwiseAbs().maxCoeff(), 1e-10);
  // And the posterior covariance is A^-1 (same for every row).
  EXPECT_LT((id.row_covariance(2) - A.inverse()).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(controlIdentification, SharedFormEqualsPerRowWhenRatioQoverRIsCommon) {
  // The assumption before 6.24: Q_j / R_j equal for every row. With row_scale s_j the shared form
  // (one gain K) and the per-row form give the same estimates, and P_j = s_j P.
  const int m = 6, n = 6;
  const Truth truth = make_truth(m, n, 21);
  std::mt19937_64 rng(22);
  KalmanNoise noise = KalmanNoise::first_study();
  noise.row_scale.resize(m);
  noise.row_scale << 1, 2, 0.5, 3, 1, 0.1;
  for (int c = 1; c <= 4; ++c) {
    const KalmanCase kc = static_cast<KalmanCase>(c);
    KalmanIdentifier a(kc, CovarianceForm::kPerRow, noise, Eigen::VectorXd::Zero(m), truth.T * 0.9);
    KalmanIdentifier b(kc, CovarianceForm::kShared, noise, Eigen::VectorXd::Zero(m), truth.T * 0.9);
    LinearPlant pa(truth.Z0, truth.T, 1e-4, 3), pb(truth.Z0, truth.T, 1e-4, 3);
    for (int k = 0; k < 20; ++k) {
      const Eigen::VectorXd th = 0.01 * randn(n, 1, rng);
      a.update(th, pa(th));
      b.update(th, pb(th));
    }
    // Same arithmetic up to the order of operations: agreement to rounding.
    EXPECT_LT((a.states() - b.states()).cwiseAbs().maxCoeff(), 1e-12) << "case " << c;
    for (int j = 0; j < m; ++j) {
      EXPECT_LT((a.row_covariance(j) - b.row_covariance(j)).cwiseAbs().maxCoeff(), 1e-15)
          << "case " << c << " row " << j;
    }
  }
}

TEST(controlIdentification, TableCaseNumberingCase2IdentifiesTCase3IdentifiesZ0) {
  // Table 6.1 / 6.25-6.32 (not the swapped list of 6.3.1): case 2 = T with Z0 known,
  // case 3 = Z0 with T known.
  const Truth truth = make_truth(3, 2, 31);
  KalmanIdentifier c2(KalmanCase::kGlobalT, CovarianceForm::kPerRow, KalmanNoise::first_study(),
                      truth.Z0, Eigen::MatrixXd::Zero(3, 2));
  KalmanIdentifier c3(KalmanCase::kGlobalZ0, CovarianceForm::kPerRow, KalmanNoise::first_study(),
                      Eigen::VectorXd::Zero(3), truth.T);
  EXPECT_EQ(c2.state_size(), 2);  // x = T_j
  EXPECT_EQ(c3.state_size(), 1);  // x = Z0_j
  EXPECT_EQ(static_cast<int>(KalmanCase::kGlobalT), 2);
  EXPECT_EQ(static_cast<int>(KalmanCase::kGlobalZ0), 3);
}

TEST(controlIdentification, DegenerateMeasurementsNeverProduceNaN) {
  const int m = 3, n = 2;
  const Truth truth = make_truth(m, n, 41);
  KalmanNoise noise;
  noise.V = 0.0;  // R = 0
  noise.W0 = noise.WT = 1e-3;
  noise.P0_Z0 = noise.P0_T = 1.0;
  KalmanIdentifier id(KalmanCase::kLocalT, CovarianceForm::kPerRow, noise, Eigen::VectorXd(), truth.T);
  const Eigen::VectorXd th = Eigen::VectorXd::Ones(n);
  EXPECT_EQ(id.update(th, truth.Z0), UpdateStatus::kFirstSample);
  // Same theta again: dtheta = 0 and R = 0 -> h'Ph + R = 0. No gain, P grows by Q.
  EXPECT_EQ(id.update(th, truth.Z0), UpdateStatus::kNotInformative);
  EXPECT_TRUE(id.states().allFinite());
  EXPECT_NEAR(id.row_covariance(0)(0, 0), 1.0 + 1e-3, 1e-15);
  // Non-finite measurement: ignored, state unchanged.
  const Eigen::MatrixXd before = id.states();
  Eigen::VectorXd bad = truth.Z0;
  bad(1) = std::nan("");
  EXPECT_EQ(id.update(th, bad), UpdateStatus::kInvalidInput);
  EXPECT_EQ(id.states(), before);
  // Zero prior covariance and R = 0 in case 4 (P0 = 0): nothing to learn, no NaN.
  KalmanNoise zero;
  zero.V = zero.W0 = zero.WT = zero.P0_Z0 = zero.P0_T = 0.0;
  KalmanIdentifier z(KalmanCase::kGlobalZ0T, CovarianceForm::kShared, zero, truth.Z0, truth.T);
  EXPECT_EQ(z.update(th, truth.Z0), UpdateStatus::kNotInformative);
  EXPECT_TRUE(z.states().allFinite());
  EXPECT_THROW(z.update(Eigen::VectorXd::Ones(n + 1), truth.Z0), std::invalid_argument);
}

TEST(controlIdentification, DeterminantRatioOfDualProbingTerm) {
  // 6.71-6.72: without process noise, |P(i)| / |P(i+1)| = 1 + h'P(i)h / R, h = [1; theta] (global).
  const int m = 2, n = 3;
  const Truth truth = make_truth(m, n, 51);
  KalmanNoise noise;
  noise.V = 0.04;
  noise.W0 = noise.WT = 0.0;
  noise.P0_Z0 = 0.3;
  noise.P0_T = 0.7;
  KalmanIdentifier id(KalmanCase::kGlobalZ0T, CovarianceForm::kShared, noise, truth.Z0, truth.T);
  Eigen::VectorXd th(n);
  th << 0.4, -0.2, 0.9;
  const Eigen::MatrixXd P_before = id.row_covariance(0);
  id.update(th, truth.Z0 + truth.T * th);
  const Eigen::MatrixXd P_after = id.row_covariance(0);
  Eigen::VectorXd h(n + 1);
  h << 1.0, th;
  const double predicted = 1.0 + h.dot(P_before * h) / noise.V;
  // Determinants of 4x4 O(1) matrices: relative rounding ~1e-15.
  EXPECT_NEAR(P_before.determinant() / P_after.determinant(), predicted, 1e-12 * predicted);
}

TEST(controlIdentification, LmsConvergesToInverse) {
  // Noise-free plant, persistently exciting dtheta, the report's gain K_s = 0.3 (section 9.3).
  // dtheta uniform in [-0.3, 0.3]^6 and |T| <= 1 keep 2 K_s |dZ|^2 <= 0.33 < 2 (stability of
  // 6.47). C = T^-1 exactly is the fixed point; the error contracts geometrically.
  const int n = 6;
  std::mt19937_64 rng(61);
  const Eigen::MatrixXd Q = randn(n, n, rng).householderQr().householderQ();
  Eigen::VectorXd s(n);
  s << 1.0, 0.9, 0.8, 0.7, 0.6, 0.5;
  const Eigen::MatrixXd T = Q * s.asDiagonal();
  const Eigen::VectorXd Z0 = randn(n, 1, rng);
  LinearPlant plant(Z0, T);
  const Eigen::MatrixXd C_true = T.inverse();
  LmsOptions opt;
  opt.Ks = 0.3;
  LmsIdentifier lms(Eigen::MatrixXd::Zero(n, n), opt);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  Eigen::VectorXd th = Eigen::VectorXd::Zero(n);
  int iterations_to_1e6 = -1;
  for (int k = 0; k < 6000; ++k) {
    for (int i = 0; i < n; ++i) th(i) += u(rng);
    lms.update(th, plant(th));
    const double err = (lms.C() - C_true).norm() / C_true.norm();
    if (iterations_to_1e6 < 0 && err < 1e-6) iterations_to_1e6 = k;
  }
  const double err = (lms.C() - C_true).norm() / C_true.norm();
  std::printf("[measured] LMS K_s=0.3: relative error %.3e after 6000, reached 1e-6 at %d\n", err,
              iterations_to_1e6);
  // Expected slowest contraction per step ~ 2 K_s s_min^2 var(dtheta) = 4.5e-3, i.e. 1e-6 after
  // ~3100 steps; 6000 steps must reach it.
  EXPECT_LT(err, 1e-6);
  EXPECT_GT(iterations_to_1e6, 0);

  // Normalized LMS (extension): independent of the scale of Z, converges much faster.
  LmsOptions nopt;
  nopt.Ks = 0.25;
  nopt.normalized = true;
  LmsIdentifier nlms(Eigen::MatrixXd::Zero(n, n), nopt);
  LinearPlant scaled(Z0 * 1e-3, T * 1e-3);  // shears of the report are O(1e-3)
  th.setZero();
  for (int k = 0; k < 600; ++k) {
    for (int i = 0; i < n; ++i) th(i) += u(rng);
    nlms.update(th, scaled(th));
  }
  EXPECT_LT((nlms.C() - C_true * 1e3).norm() / (C_true.norm() * 1e3), 1e-6);
}

TEST(controlIdentification, RandomWalkModelTracksDriftingPlant) {
  // 6.5-6.6: T and Z0 drift as random walks with known variance q per step. A filter told the
  // truth (W0 = WT = q) tracks them; one with W = 0 (a least-squares fit of a constant) falls
  // behind. Tolerance: the tracking filter's normalized error squared, averaged over the last 100
  // steps and all 42 parameters, must be consistent with its covariance: mean NEES per parameter
  // within [0.5, 1.5] (its expectation is 1; the average of 4200 correlated chi-square terms
  // has a spread of 0.06 over seeds 1-10 of the same set-up, measured: 0.87-1.09).
  const int m = 6, n = 6, steps = 400;
  const double sigma = 1e-3, q = 1e-6;  // drift 1e-3 per step ~ noise level
  std::mt19937_64 rng(71);
  Truth truth = make_truth(m, n, 70);
  KalmanNoise walk = rls_noise(sigma * sigma);
  walk.W0 = walk.WT = q;
  KalmanIdentifier tracker(KalmanCase::kGlobalZ0T, CovarianceForm::kShared, walk, truth.Z0, truth.T);
  KalmanIdentifier frozen(KalmanCase::kGlobalZ0T, CovarianceForm::kShared, rls_noise(sigma * sigma),
                          truth.Z0, truth.T);
  std::normal_distribution<double> nd(0.0, 1.0);
  double nees = 0.0, err_tracker = 0.0, err_frozen = 0.0;
  int count = 0;
  for (int k = 0; k < steps; ++k) {
    truth.Z0 += std::sqrt(q) * randn(m, 1, rng);
    truth.T += std::sqrt(q) * randn(m, n, rng);
    if (k >= steps - 100) {
      // The stored P is the projected covariance P(i+1) = P - K h'P + Q (6.18): the covariance of
      // the estimate's error against the truth after the next drift step, i.e. now.
      Eigen::MatrixXd X(m, n + 1);
      X << truth.Z0, truth.T;
      const Eigen::MatrixXd Et = tracker.states() - X, Ef = frozen.states() - X;
      const Eigen::MatrixXd Pinv = tracker.row_covariance(0).inverse();
      for (int j = 0; j < m; ++j) nees += Et.row(j) * Pinv * Et.row(j).transpose();
      count += m * (n + 1);
      err_tracker += Et.squaredNorm();
      err_frozen += Ef.squaredNorm();
    }
    const Eigen::VectorXd th = randn(n, 1, rng);
    Eigen::VectorXd y = truth.Z0 + truth.T * th;
    for (int j = 0; j < m; ++j) y(j) += sigma * nd(rng);
    tracker.update(th, y);
    frozen.update(th, y);
  }
  nees /= count;
  std::printf("[measured] random-walk tracking: mean NEES per parameter %.3f, rms error tracker %.2e, "
              "frozen %.2e\n", nees, std::sqrt(err_tracker / count), std::sqrt(err_frozen / count));
  EXPECT_GT(nees, 0.5);
  EXPECT_LT(nees, 1.5);
  EXPECT_LT(err_tracker, 0.5 * err_frozen);
}
