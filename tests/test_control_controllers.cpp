// Minimum-variance, fixed-gain and LMS-inverse controllers (report section 6.4, Eqn 9.1), each
// checked against an independent minimization of the cost it is derived from (docs/hhc.md s. 4).
#include "hhc/control/controller.hpp"
#include "hhc/control/identifier.hpp"
#include "hhc/control/synthetic_plant.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include "control_test_util.hpp"

using namespace hhc::control;

namespace {

using hhc::test_util::randn;

Eigen::MatrixXd random_spd(int n, double scale, std::mt19937_64& rng) {
  const Eigen::MatrixXd A = randn(n, n, rng);
  return scale * (A * A.transpose() / n + 0.1 * Eigen::MatrixXd::Identity(n, n));
}

Eigen::MatrixXd random_diag(int n, double lo, double hi, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(lo, hi);
  Eigen::VectorXd d(n);
  for (int i = 0; i < n; ++i) d(i) = u(rng);
  return d.asDiagonal();
}

Eigen::MatrixXd sqrtm(const Eigen::MatrixXd& P) {  // symmetric PSD square root
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(P);
  return es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal() *
         es.eigenvectors().transpose();
}

struct Problem {
  Estimate e;       // global estimate with full (n+1)x(n+1) row covariances
  Weights w;
  Eigen::VectorXd theta, Z;
};

Problem make_problem(int m, int n, std::uint64_t seed, bool with_weights = true) {
  std::mt19937_64 rng(seed);
  Problem p;
  p.e.model = Model::kGlobal;
  p.e.T = randn(m, n, rng);
  p.e.Z0 = randn(m, 1, rng);
  for (int j = 0; j < m; ++j) p.e.P.push_back(random_spd(n + 1, 0.05, rng));
  p.w.W_Z = random_diag(m, 0.5, 2.0, rng);
  p.w.W_theta = with_weights ? random_diag(n, 0.01, 0.3, rng) : Eigen::MatrixXd::Zero(n, n);
  p.w.W_dtheta = with_weights ? random_diag(n, 0.01, 0.3, rng) : Eigen::MatrixXd::Zero(n, n);
  p.theta = 0.3 * randn(n, 1, rng);
  p.Z = randn(m, 1, rng);
  return p;
}

// Local estimate from a global one: only the T-row covariances P22_j.
Estimate local_of(const Estimate& g) {
  Estimate e = g;
  e.model = Model::kLocal;
  for (auto& B : e.P) {
    B.row(0).setZero();
    B.col(0).setZero();
  }
  return e;
}

// The cost of the report written out directly in the test (independent of the library):
//   local : 6.53 with 6.62 (c = lambda_c) or 6.71 (c = -lambda_D/R over the mean P)
//   global: 6.52 with 6.1 and 6.67 or 6.72/6.77
double test_cost(const Problem& p, Model model, double c, const Eigen::VectorXd& x /*theta(i+1)*/) {
  const Estimate& e = p.e;
  const Eigen::VectorXd dth = x - p.theta;
  Eigen::VectorXd Zp, h(e.n() + 1);
  if (model == Model::kLocal) {
    Zp = p.Z + e.T * dth;
    h << 0.0, dth;
  } else {
    Zp = e.Z0 + e.T * x;
    h << 1.0, x;
  }
  double J = Zp.dot(p.w.W_Z * Zp) + x.dot(p.w.W_theta * x) + dth.dot(p.w.W_dtheta * dth);
  for (int j = 0; j < e.m(); ++j) {
    Eigen::MatrixXd Pj = e.P[std::size_t(j)];
    if (model == Model::kLocal) {
      Pj.row(0).setZero();
      Pj.col(0).setZero();
    }
    J += c * p.w.W_Z(j, j) * h.dot(Pj * h);
  }
  return J;
}

// Independent minimizer for c >= 0: the cost is a sum of squares |A x - b|^2; solve the stacked
// least-squares problem by column-pivoted QR.
Eigen::VectorXd stacked_minimizer(const Problem& p, Model model, double c) {
  const Estimate& e = p.e;
  const int m = e.m(), n = e.n();
  std::vector<Eigen::MatrixXd> As;
  std::vector<Eigen::VectorXd> bs;
  const Eigen::MatrixXd sWZ = sqrtm(p.w.W_Z), sWt = sqrtm(p.w.W_theta), sWd = sqrtm(p.w.W_dtheta);
  // In the unknown x = theta(i+1):
  if (model == Model::kLocal) {  // Z + T (x - theta)
    As.push_back(sWZ * e.T);
    bs.push_back(-sWZ * (p.Z - e.T * p.theta));
  } else {  // Z0 + T x
    As.push_back(sWZ * e.T);
    bs.push_back(-sWZ * e.Z0);
  }
  As.push_back(sWt);
  bs.push_back(Eigen::VectorXd::Zero(n));
  As.push_back(sWd);
  bs.push_back(sWd * p.theta);
  for (int j = 0; j < m; ++j) {
    const Eigen::MatrixXd M = std::sqrt(c * p.w.W_Z(j, j)) * sqrtm(e.P[std::size_t(j)]);
    if (model == Model::kLocal) {  // M22 (x - theta)
      const Eigen::MatrixXd M22 = std::sqrt(c * p.w.W_Z(j, j)) *
                                  sqrtm(e.P[std::size_t(j)].bottomRightCorner(n, n));
      As.push_back(M22);
      bs.push_back(M22 * p.theta);
    } else {  // M [1; x]
      As.push_back(M.rightCols(n));
      bs.push_back(-M.col(0));
    }
  }
  Eigen::Index rows = 0;
  for (const auto& A : As) rows += A.rows();
  Eigen::MatrixXd A(rows, n);
  Eigen::VectorXd b(rows);
  Eigen::Index r = 0;
  for (std::size_t k = 0; k < As.size(); ++k) {
    A.middleRows(r, As[k].rows()) = As[k];
    b.segment(r, As[k].rows()) = bs[k];
    r += As[k].rows();
  }
  return A.colPivHouseholderQr().solve(b);
}

// Central-difference gradient of a quadratic: exact up to rounding ~eps |J| / h.
Eigen::VectorXd num_gradient(const std::function<double(const Eigen::VectorXd&)>& J,
                             const Eigen::VectorXd& x) {
  const double h = 1e-4;
  Eigen::VectorXd g(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    Eigen::VectorXd xp = x, xm = x;
    xp(i) += h;
    xm(i) -= h;
    g(i) = (J(xp) - J(xm)) / (2 * h);
  }
  return g;
}

MinVarianceOptions opts(Model model, Caution caution, const Weights& w, double lambda = 1.0) {
  MinVarianceOptions o;
  o.model = model;
  o.caution = caution;
  o.weights = w;
  o.lambda = lambda;
  return o;
}

// Controller vs independent minimizer: both solve the same well-conditioned (cond < 1e3 for these
// random problems) n x n system in double precision, so they agree to ~1e-12; 1e-9 leaves margin
// for the conditioning while being far below any formula error (O(1e-2) or more).
constexpr double kSolveTol = 1e-9;

}  // namespace

TEST(controlControllers, DeterministicAndCautiousAreMinimizersOfTheirCosts) {
  for (int shape = 0; shape < 2; ++shape) {
    const int m = shape == 0 ? 6 : 12, n = 6;  // 6.93 shears and 10.2 shears + moments
    const Problem p = make_problem(m, n, 300 + std::uint64_t(shape));
    for (Model model : {Model::kLocal, Model::kGlobal}) {
      for (Caution caution : {Caution::kDeterministic, Caution::kCautious}) {
        for (double lambda : {1.0, 0.5}) {
          const MinVarianceController ctl(opts(model, caution, p.w, lambda));
          const Estimate e = model == Model::kLocal ? local_of(p.e) : p.e;
          const ControlResult r = ctl.command(e, p.theta, p.Z);
          ASSERT_EQ(r.status, ControlStatus::kOk);
          const double c = caution == Caution::kCautious ? lambda : 0.0;
          const Eigen::VectorXd ref = stacked_minimizer(p, model, c);
          EXPECT_LT((r.theta - ref).cwiseAbs().maxCoeff(), kSolveTol)
              << ctl.name() << " m=" << m << " lambda=" << lambda;
          EXPECT_LT((r.delta_theta - (r.theta - p.theta)).norm(), 1e-14);
          // Gradient zero of the test's own cost (rounding eps*J/h ~ 1e-11).
          const auto J = [&](const Eigen::VectorXd& x) { return test_cost(p, model, c, x); };
          EXPECT_LT(num_gradient(J, r.theta).norm(), 1e-8) << ctl.name();
          // The library's cost() is the same function.
          EXPECT_NEAR(ctl.cost(e, p.theta, p.Z, r.theta), J(r.theta), 1e-12 * J(r.theta));
          EXPECT_NEAR(r.predicted_cost, J(r.theta), 1e-12 * J(r.theta));
        }
      }
    }
  }
}

TEST(controlControllers, DualIsStationaryPointOfJD) {
  // 6.70-6.79: J_D = J - lambda_D h'P h / R; for small lambda_D the Hessian stays positive definite
  // and the controller is the minimizer. The probing matrix is sum_j W_Zjj P_j / sum_j W_Zjj
  // (= P for a shared P) -- beta = -1/(R sum_j W_Zjj).
  const int m = 6, n = 6;
  const Problem p = make_problem(m, n, 310);
  for (Model model : {Model::kLocal, Model::kGlobal}) {
    MinVarianceOptions o = opts(model, Caution::kDual, p.w, 1e-3);
    o.R = 0.05;
    const MinVarianceController ctl(o);
    const Estimate e = model == Model::kLocal ? local_of(p.e) : p.e;
    const ControlResult r = ctl.command(e, p.theta, p.Z);
    ASSERT_EQ(r.status, ControlStatus::kOk) << ctl.name();
    const double c = -o.lambda / (o.R * p.w.W_Z.diagonal().sum());
    EXPECT_DOUBLE_EQ(ctl.beta() * o.lambda, c);
    const auto J = [&](const Eigen::VectorXd& x) { return test_cost(p, model, c, x); };
    EXPECT_LT(num_gradient(J, r.theta).norm(), 1e-8) << ctl.name();
    // A minimum, not a saddle: every random direction increases J_D.
    std::mt19937_64 rng(9);
    for (int k = 0; k < 10; ++k) {
      const Eigen::VectorXd d = 0.1 * randn(n, 1, rng);
      EXPECT_GT(J(r.theta + d), J(r.theta));
    }
  }
}

TEST(controlControllers, PrintedEquationsTranscribedAgreeOrAreTypos) {
  const int m = 6, n = 6;
  const Problem p = make_problem(m, n, 320);
  const Estimate& e = p.e;
  const Eigen::MatrixXd& WZ = p.w.W_Z;
  const Eigen::MatrixXd& Wt = p.w.W_theta;
  const Eigen::MatrixXd& Wd = p.w.W_dtheta;
  const Eigen::MatrixXd& T = e.T;
  const Eigen::VectorXd& th = p.theta;
  const Eigen::MatrixXd TWT = T.transpose() * WZ * T;
  const double sumW = WZ.diagonal().sum();

  // ---- deterministic: 6.56-6.60
  {
    const Eigen::MatrixXd D = (TWT + Wt + Wd).inverse();  // 6.57
    const Eigen::VectorXd th556 = D * (-T.transpose() * WZ * p.Z + Wd * th + TWT * th);  // 6.56
    const Eigen::VectorXd d558 = D * (-T.transpose() * WZ * p.Z - Wt * th);             // 6.58
    const Eigen::VectorXd th559 = D * (-T.transpose() * WZ * e.Z0 + Wd * th);          // 6.59
    const Eigen::VectorXd d560_printed = D * (-T.transpose() * WZ * e.Z0 + Wt * th - TWT * th);
    const Eigen::VectorXd d560_fixed = D * (-T.transpose() * WZ * e.Z0 - Wt * th - TWT * th);
    const ControlResult loc =
        MinVarianceController(opts(Model::kLocal, Caution::kDeterministic, p.w)).command(local_of(e), th, p.Z);
    const ControlResult glo =
        MinVarianceController(opts(Model::kGlobal, Caution::kDeterministic, p.w)).command(e, th, p.Z);
    EXPECT_LT((loc.theta - th556).norm(), kSolveTol);
    EXPECT_LT((loc.delta_theta - d558).norm(), kSolveTol);
    EXPECT_LT((glo.theta - th559).norm(), kSolveTol);
    EXPECT_LT((glo.delta_theta - d560_fixed).norm(), kSolveTol);
    // 6.60 as printed (+W_theta theta) differs by 2 D W_theta theta: a typo.
    EXPECT_GT((glo.delta_theta - d560_printed).norm(), 1e-3);
    EXPECT_LT((d560_printed - d560_fixed - 2 * D * Wt * th).norm(), 1e-12);
  }
  // ---- cautious local: 6.63-6.66 (per-row P_j)
  {
    Eigen::MatrixXd S22 = Eigen::MatrixXd::Zero(n, n);
    for (int j = 0; j < m; ++j) S22 += WZ(j, j) * e.P22(j);
    const double lc = 0.7;
    const Eigen::MatrixXd D = (TWT + Wt + Wd + lc * S22).inverse();                          // 6.66
    const Eigen::VectorXd th564 = D * (-T.transpose() * WZ * p.Z + (Wd + TWT + lc * S22) * th);  // 6.64
    const Eigen::VectorXd d565 = D * (-T.transpose() * WZ * p.Z - Wt * th);                  // 6.65
    const ControlResult r = MinVarianceController(opts(Model::kLocal, Caution::kCautious, p.w, lc))
                                .command(local_of(e), th, p.Z);
    EXPECT_LT((r.theta - th564).norm(), kSolveTol);
    EXPECT_LT((r.delta_theta - d565).norm(), kSolveTol);
  }
  // ---- cautious global: 6.68-6.69
  {
    Eigen::MatrixXd S22 = Eigen::MatrixXd::Zero(n, n);
    Eigen::VectorXd S12 = Eigen::VectorXd::Zero(n);
    for (int j = 0; j < m; ++j) {
      S22 += WZ(j, j) * e.P22(j);
      S12 += WZ(j, j) * e.P12(j).transpose();
    }
    const double lc = 0.7;
    const Eigen::MatrixXd D = (TWT + Wt + Wd + lc * S22).inverse();                     // 6.69
    const Eigen::VectorXd th568 = D * (-T.transpose() * WZ * e.Z0 + Wd * th - lc * S12);  // 6.68
    const ControlResult r =
        MinVarianceController(opts(Model::kGlobal, Caution::kCautious, p.w, lc)).command(e, th, p.Z);
    EXPECT_LT((r.theta - th568).norm(), kSolveTol);
  }
  // ---- dual, shared P (P_j = P for all rows): 6.73-6.79
  {
    Problem q = p;
    for (auto& B : q.e.P) B = p.e.P[0];
    const Eigen::MatrixXd P = q.e.P[0];
    const double lD = 2e-3, R = 0.05;
    MinVarianceOptions ol = opts(Model::kLocal, Caution::kDual, p.w, lD);
    ol.R = R;
    MinVarianceOptions og = ol;
    og.model = Model::kGlobal;
    const Eigen::MatrixXd P22 = P.bottomRightCorner(n, n);
    const Eigen::VectorXd P12t = P.block(0, 1, 1, n).transpose();
    const Eigen::MatrixXd Dl = (TWT + Wt + Wd - lD * P22 / R).inverse();                        // 6.75
    const Eigen::VectorXd th574 = Dl * (-T.transpose() * WZ * p.Z + (Wd + TWT - lD * P22 / R) * th);  // 6.74
    const Eigen::VectorXd d576 = Dl * (-T.transpose() * WZ * p.Z - Wt * th);                    // 6.76
    const ControlResult rl = MinVarianceController(ol).command(local_of(q.e), th, p.Z);
    EXPECT_LT((rl.theta - th574).norm(), kSolveTol);
    EXPECT_LT((rl.delta_theta - d576).norm(), kSolveTol);
    const Eigen::MatrixXd Dg = Dl;                                                              // 6.79
    const Eigen::VectorXd th578_printed = Dg * (-T.transpose() * WZ * e.Z0 + Wd * th - lD * P12t / R);
    const Eigen::VectorXd th578_fixed = Dg * (-T.transpose() * WZ * e.Z0 + Wd * th + lD * P12t / R);
    const ControlResult rg = MinVarianceController(og).command(q.e, th, p.Z);
    EXPECT_LT((rg.theta - th578_fixed).norm(), kSolveTol);
    EXPECT_GT((rg.theta - th578_printed).norm(), 1e-4);  // 6.78 as printed: wrong sign of P12
    const double c = -lD / R;
    // test_cost sums c W_Zjj P_j = c sumW P for a shared P; J_D has -lambda_D P / R: pass c / sumW.
    const auto J = [&](const Eigen::VectorXd& x) { return test_cost(q, Model::kGlobal, c / sumW, x); };
    EXPECT_LT(num_gradient(J, th578_fixed).norm(), 1e-8);
    EXPECT_GT(num_gradient(J, th578_printed).norm(), 1e-4);
  }
}

TEST(controlControllers, GeneralBetaFormEqualsSpecificControllers) {
  // 6.80-6.83 with a shared P, and the beta table: 0 deterministic, 1 cautious,
  // -1/(R sum_j W_Zjj) dual.
  const int m = 6, n = 6;
  Problem p = make_problem(m, n, 330);
  for (auto& B : p.e.P) B = p.e.P[0];
  const Eigen::MatrixXd P = p.e.P[0];
  const Eigen::MatrixXd P22 = P.bottomRightCorner(n, n);
  const Eigen::VectorXd P12t = P.block(0, 1, 1, n).transpose();
  const Eigen::MatrixXd& WZ = p.w.W_Z;
  const Eigen::MatrixXd& T = p.e.T;
  const double sumW = WZ.diagonal().sum(), lambda = 0.4, R = 0.5;
  for (Caution cau : {Caution::kDeterministic, Caution::kCautious, Caution::kDual}) {
    MinVarianceOptions o = opts(Model::kLocal, cau, p.w, lambda);
    o.R = R;
    const double beta = cau == Caution::kDeterministic ? 0.0 : cau == Caution::kCautious ? 1.0 : -1.0 / (R * sumW);
    const Eigen::MatrixXd A = T.transpose() * WZ * T + p.w.W_theta;
    const Eigen::MatrixXd Dl = (A + p.w.W_dtheta + beta * lambda * P22 * sumW).inverse();  // 6.81
    const Eigen::VectorXd d680 = -Dl * (p.w.W_theta * p.theta + T.transpose() * WZ * p.Z);  // 6.80
    const Eigen::VectorXd d682 = -Dl * ((A + beta * lambda * P22 * sumW) * p.theta +         // 6.82
                                        T.transpose() * WZ * p.e.Z0 + beta * lambda * P12t * sumW);
    const MinVarianceController lc(o);
    EXPECT_DOUBLE_EQ(lc.beta(), beta);
    EXPECT_LT((lc.command(local_of(p.e), p.theta, p.Z).delta_theta - d680).norm(), kSolveTol);
    o.model = Model::kGlobal;
    EXPECT_LT((MinVarianceController(o).command(p.e, p.theta, p.Z).delta_theta - d682).norm(), kSolveTol);
    // The kGeneral caution with the same beta is the same controller.
    MinVarianceOptions og = o;
    og.caution = Caution::kGeneral;
    og.beta = beta;
    EXPECT_LT((MinVarianceController(og).command(p.e, p.theta, p.Z).theta -
               MinVarianceController(o).command(p.e, p.theta, p.Z).theta).norm(), 1e-14);
  }
}

TEST(controlControllers, DeterministicGlobalReachesLeastSquaresOptimumInOneStep) {
  // W_theta = W_dtheta = 0 (section 9.3), T and Z0 known: theta(1) is the least-squares solution of
  // min |Z0 + T theta|^2, so the next measured Z is the optimal residual (orthogonal to range T).
  for (int m : {6, 12}) {
    std::mt19937_64 rng(340 + std::uint64_t(m));
    const int n = 6;
    LinearPlant plant(randn(m, 1, rng), randn(m, n, rng));
    const Weights w = Weights::vibration_only(m, n);
    const MinVarianceController ctl(opts(Model::kGlobal, Caution::kDeterministic, w));
    const Eigen::VectorXd th0 = Eigen::VectorXd::Zero(n);
    const ControlResult r = ctl.command(Estimate::known(Model::kGlobal, plant.Z0(), plant.T()), th0,
                                        plant(th0));
    const Eigen::VectorXd th_ls = plant.T().colPivHouseholderQr().solve(-plant.Z0());
    EXPECT_LT((r.theta - th_ls).norm(), kSolveTol);
    const Eigen::VectorXd Z1 = plant(r.theta);
    EXPECT_LT((plant.T().transpose() * Z1).norm(), 1e-10);  // normal equations hold
    if (m == 6) {
      EXPECT_LT(Z1.norm(), 1e-10 * plant.Z0().norm());  // square: vibration eliminated
    }
  }
}

TEST(controlControllers, FixedGainIsCorrectedEqn91) {
  const int n = 6;
  std::mt19937_64 rng(350);
  LinearPlant plant(randn(n, 1, rng), randn(n, n, rng) + 3 * Eigen::MatrixXd::Identity(n, n));
  const FixedGainController fg(plant.T(), Weights::vibration_only(n, n));
  const Eigen::VectorXd th0 = 0.1 * randn(n, 1, rng);
  const Eigen::VectorXd Z0 = plant(th0);
  const ControlResult r = fg.command(Estimate{}, th0, Z0);
  // theta(i+1) = theta(i) - T^-1 Z(i)
  EXPECT_LT((r.theta - (th0 - plant.T().inverse() * Z0)).norm(), kSolveTol);
  EXPECT_LT(plant(r.theta).norm(), 1e-10 * Z0.norm());
  // 9.1 as printed, theta(i+1) = T^-1 Z(i), from theta = 0: Z(1) = Z0 + T T^-1 Z0 = 2 Z0.
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
  const Eigen::VectorXd printed = plant.T().inverse() * plant(zero);
  EXPECT_NEAR(plant(printed).norm(), 2 * plant(zero).norm(), 1e-10 * plant(zero).norm());
}

TEST(controlControllers, LmsInverseWithRelaxation) {
  const int n = 4;
  std::mt19937_64 rng(360);
  Estimate e;
  e.C = randn(n, n, rng);
  const Eigen::VectorXd th = randn(n, 1, rng), y = randn(n, 1, rng);
  const ControlResult r = LmsInverseController(0.3).command(e, th, y);
  EXPECT_LT((r.theta - (th - 0.3 * e.C * y)).norm(), 1e-15);  // 6.41, 6.84
  EXPECT_EQ(LmsInverseController().command(Estimate{}, th, y).status, ControlStatus::kInvalidInput);
}

TEST(controlControllers, CautiousExpectedCostMatchesMonteCarlo) {
  // Estimate and covariance from a Kalman filter (case 4 and case 1) after a few noisy samples; the
  // cautious cost at the cautious command equals the mean of the deterministic cost over
  // [Z0_j T_j] ~ N(estimate_j, P_j), rows independent. Tolerance: 4 Monte-Carlo standard errors.
  const int m = 6, n = 6, N = 20000;
  std::mt19937_64 rng(370);
  LinearPlant plant(randn(m, 1, rng), randn(m, n, rng), 0.05, 371);
  KalmanNoise noise;
  noise.V = 0.05 * 0.05;
  noise.W0 = noise.WT = 1e-3;
  noise.P0_Z0 = noise.P0_T = 0.1;
  Weights w;
  w.W_Z = random_diag(m, 0.5, 2.0, rng);
  w.W_theta = 0.05 * Eigen::MatrixXd::Identity(n, n);
  w.W_dtheta = 0.05 * Eigen::MatrixXd::Identity(n, n);
  for (KalmanCase kc : {KalmanCase::kGlobalZ0T, KalmanCase::kLocalT}) {
    KalmanIdentifier id(kc, CovarianceForm::kPerRow, noise, Eigen::VectorXd::Zero(m),
                        plant.T() + 0.3 * randn(m, n, rng));
    Eigen::VectorXd th = Eigen::VectorXd::Zero(n), y;
    for (int k = 0; k < 5; ++k) {
      th = 0.5 * randn(n, 1, rng);
      y = plant(th);
      id.update(th, y);
    }
    const Estimate e = id.estimate();
    const Model model = e.model;
    const MinVarianceController cautious(opts(model, Caution::kCautious, w));
    const MinVarianceController det(opts(model, Caution::kDeterministic, w));
    const ControlResult rc = cautious.command(e, th, y);
    const ControlResult rd = det.command(e, th, y);
    ASSERT_EQ(rc.status, ControlStatus::kOk);
    std::vector<Eigen::MatrixXd> L;
    for (int j = 0; j < m; ++j) L.push_back(sqrtm(e.P[std::size_t(j)]));
    std::normal_distribution<double> nd(0.0, 1.0);
    double sum_c = 0, sum2_c = 0, sum_diff = 0, sum2_diff = 0;
    for (int s = 0; s < N; ++s) {
      Eigen::VectorXd Zc(m), Zd(m);
      for (int j = 0; j < m; ++j) {
        Eigen::VectorXd xi(n + 1);
        for (int i = 0; i <= n; ++i) xi(i) = nd(rng);
        const Eigen::VectorXd row = (Eigen::VectorXd(n + 1) << e.Z0(j), e.T.row(j).transpose()).finished() + L[std::size_t(j)] * xi;
        if (model == Model::kGlobal) {  // Z = Z0 + T theta+
          Zc(j) = row(0) + row.tail(n).dot(rc.theta);
          Zd(j) = row(0) + row.tail(n).dot(rd.theta);
        } else {  // Z = Z(i) + T (theta+ - theta)
          Zc(j) = y(j) + row.tail(n).dot(rc.delta_theta);
          Zd(j) = y(j) + row.tail(n).dot(rd.delta_theta);
        }
      }
      const double Jc = Zc.dot(w.W_Z * Zc) + rc.theta.dot(w.W_theta * rc.theta) +
                        rc.delta_theta.dot(w.W_dtheta * rc.delta_theta);
      const double Jd = Zd.dot(w.W_Z * Zd) + rd.theta.dot(w.W_theta * rd.theta) +
                        rd.delta_theta.dot(w.W_dtheta * rd.delta_theta);
      sum_c += Jc;
      sum2_c += Jc * Jc;
      sum_diff += Jd - Jc;
      sum2_diff += (Jd - Jc) * (Jd - Jc);
    }
    const double mean = sum_c / N, se = std::sqrt((sum2_c / N - mean * mean) / N);
    const double dmean = sum_diff / N, dse = std::sqrt((sum2_diff / N - dmean * dmean) / N);
    std::printf("[measured] %s cautious cost: analytic %.6f, Monte-Carlo %.6f +- %.6f (SE); "
                "E[J_det - J_caut] = %.6f +- %.6f, analytic %.6f\n",
                model == Model::kGlobal ? "global" : "local", rc.predicted_cost, mean, se, dmean,
                dse, cautious.cost(e, th, y, rd.theta) - rc.predicted_cost);
    EXPECT_NEAR(mean, rc.predicted_cost, 4 * se);
    // The cautious command has the lower expected cost (it is the minimizer of the expectation).
    EXPECT_NEAR(dmean, cautious.cost(e, th, y, rd.theta) - rc.predicted_cost, 4 * dse);
    EXPECT_GT(dmean, 0.0);
  }
}

TEST(controlControllers, SingularAndIllConditionedGiveClearOutcomes) {
  const int m = 6, n = 6;
  std::mt19937_64 rng(380);
  // Rank-4 T.
  const Eigen::MatrixXd T = randn(m, 4, rng) * randn(4, n, rng);
  const Eigen::VectorXd Z0 = randn(m, 1, rng), th = Eigen::VectorXd::Zero(n);
  const Weights w = Weights::vibration_only(m, n);
  const Estimate e = Estimate::known(Model::kGlobal, Z0, T);
  MinVarianceOptions o = opts(Model::kGlobal, Caution::kDeterministic, w);
  const ControlResult r = MinVarianceController(o).command(e, th, Z0);
  EXPECT_EQ(r.status, ControlStatus::kRankDeficient);
  ASSERT_TRUE(r.theta.allFinite());
  // Minimum-norm least-squares solution (independently: complete orthogonal decomposition).
  const Eigen::VectorXd ref = T.completeOrthogonalDecomposition().solve(-Z0);
  EXPECT_LT((r.theta - ref).norm(), 1e-8 * ref.norm());  // rank-revealing solves, cond(T|range) ~ 1e2
  EXPECT_LT((T.transpose() * (Z0 + T * r.theta)).norm(), 1e-9);
  EXPECT_LT(r.rcond, 1e-12);
  o.singular_policy = SingularPolicy::kError;
  const ControlResult s = MinVarianceController(o).command(e, th, Z0);
  EXPECT_EQ(s.status, ControlStatus::kSingular);
  EXPECT_EQ(s.theta, th);  // held
  // Ill-conditioned (cond 1e14) T: treated as rank deficient, finite minimum-norm result.
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(randn(m, n, rng), Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::VectorXd sv(n);
  sv << 1, 0.5, 0.3, 0.1, 1e-3, 1e-14;
  const Eigen::MatrixXd Till = svd.matrixU() * sv.asDiagonal() * svd.matrixV().transpose();
  o.singular_policy = SingularPolicy::kMinimumNorm;
  const ControlResult ri = MinVarianceController(o).command(Estimate::known(Model::kGlobal, Z0, Till), th, Z0);
  EXPECT_EQ(ri.status, ControlStatus::kRankDeficient);
  EXPECT_TRUE(ri.theta.allFinite());
  EXPECT_LT(ri.theta.norm(), 1e4 * Z0.norm());  // the 1e-14 direction is dropped, not amplified
  // T = 0: no information, step zero.
  const ControlResult r0 = MinVarianceController(o).command(
      Estimate::known(Model::kGlobal, Z0, Eigen::MatrixXd::Zero(m, n)), th, Z0);
  EXPECT_TRUE(r0.theta.allFinite());
  EXPECT_EQ(r0.theta.norm(), 0.0);
  // Fixed gain on a singular T0 with the error policy: theta held.
  const FixedGainController fg(T, w, SingularPolicy::kError);
  EXPECT_EQ(fg.command(Estimate{}, th, Z0).status, ControlStatus::kSingular);
  // Too much dual probing: Hessian indefinite -> no minimum, theta held.
  Estimate ed = e;
  ed.T = randn(m, n, rng);
  for (auto& B : ed.P) B = Eigen::MatrixXd::Identity(n + 1, n + 1);
  MinVarianceOptions od = opts(Model::kGlobal, Caution::kDual, w, 1e3);
  od.R = 1e-3;
  const ControlResult rd = MinVarianceController(od).command(ed, th, Z0);
  EXPECT_EQ(rd.status, ControlStatus::kNotPositiveDefinite);
  EXPECT_EQ(rd.theta, th);
  // An invalid (negative) covariance in the cautious controller: same clear outcome.
  Estimate en = ed;
  for (auto& B : en.P) B = -10.0 * Eigen::MatrixXd::Identity(n + 1, n + 1);
  EXPECT_EQ(MinVarianceController(opts(Model::kGlobal, Caution::kCautious, w)).command(en, th, Z0).status,
            ControlStatus::kNotPositiveDefinite);
  // Non-finite measurement.
  Eigen::VectorXd bad = Z0;
  bad(0) = std::numeric_limits<double>::infinity();
  const ControlResult rb = MinVarianceController(opts(Model::kLocal, Caution::kDeterministic, w))
                               .command(Estimate::known(Model::kLocal, Z0, ed.T), th, bad);
  EXPECT_EQ(rb.status, ControlStatus::kInvalidInput);
  EXPECT_TRUE(rb.theta.allFinite());
  // A global controller given a local-model estimate (no Z0), or a dimension mismatch: programming
  // errors, thrown.
  EXPECT_THROW(MinVarianceController(o).command(Estimate::known(Model::kLocal, Z0, T), th, Z0),
               std::invalid_argument);
  EXPECT_THROW(MinVarianceController(o).command(e, Eigen::VectorXd::Zero(n + 1), Z0), std::invalid_argument);
}
