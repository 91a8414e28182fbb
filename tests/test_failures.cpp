// Solver failures at the library level (docs/robustness.md, section "Solver failures"): a failed
// solve is a reported outcome (converged = false and a message, or a control status), never an
// exception escaping as an internal error and never a NaN. The command-line side (exit code 3,
// `converged: false`, diagnostics only) is tests/scripts/failures_cli.cmake.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <string>

#include "hhc/analysis/rotor_analysis.hpp"
#include "hhc/case.hpp"
#include "hhc/control/control.hpp"
#include "hhc/hhc/plant.hpp"
#include "hhc/structure/modes.hpp"
#include "hhc/trim/flap_trim.hpp"
#include "control_test_util.hpp"

using namespace hhc;
using namespace hhc::control;

namespace {

using hhc::test_util::randn;

}  // namespace

// Regression: an impossible weight coefficient (C_W = 5, a thousand times the report's 0.005) makes
// the flap response's fixed point on the velocity U diverge inside FlapTrimModel::evaluate, which
// throws. flap_trim used to let that escape, so `hhcsim trim --method flap` and `hhcsim run` ended
// with exit 1 ("error: flap trim: ...") instead of a trim that did not converge (exit 3).
TEST(SolverFailures, FlapTrimWithImpossibleWeightIsNotConvergedInsteadOfThrowing) {
  Case c = load_case(std::string(HHC_SOURCE_DIR) + "/cases/soft_inplane.toml");
  c.rotor.weight_coefficient = 5.0;
  trim::FlapTrimResult r;
  ASSERT_NO_THROW(r = analysis::RotorAnalysis(c).flap_trim(0.3));
  EXPECT_FALSE(r.converged);
  EXPECT_NE(r.failure.find("fixed point"), std::string::npos) << r.failure;
  // The same rotor at the report's weight trims (the failure is the weight, not the set-up).
  c.rotor.weight_coefficient = 0.005;
  const auto ok = analysis::RotorAnalysis(c).flap_trim(0.3);
  EXPECT_TRUE(ok.converged) << ok.failure;
  EXPECT_TRUE(ok.failure.empty());
}

// The failure model (docs/architecture.md): a periodic response of the HHC plant that does not
// converge is a result with converged = false and diagnostics, never an exception, in every function
// that runs responses. One quasilinearization iteration with N_c = 1e-14 (Eqn 3.38) cannot converge
// from the cold start (the first change is the whole response, O(1e-2)).
TEST(SolverFailures, HhcPlantNonConvergenceIsAResultWithDiagnostics) {
  const analysis::RotorAnalysis rotor(load_case(std::string(HHC_SOURCE_DIR) + "/cases/soft_inplane.toml"));
  response::Controls ctl;
  ctl.mu = 0.3, ctl.lambda = 0.02, ctl.theta0 = 0.14, ctl.theta1s = -0.09, ctl.theta1c = 0.026;
  hhcloop::PlantOptions po;
  po.model.aero = response::AeroModel::quasisteady;
  po.response.max_iterations = 1;
  po.response.tolerance = 1e-14;
  po.response.floquet = false;
  const auto plant = rotor.plant(ctl, po);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(6);
  hhcloop::PlantEvaluation e;
  ASSERT_NO_THROW(e = plant->evaluate(zero));
  EXPECT_FALSE(e.converged);
  EXPECT_NE(e.diagnostics.failure.find("periodic response did not converge"), std::string::npos) << e.diagnostics.failure;
  EXPECT_EQ(e.diagnostics.residual_history.size(), 1u);
  EXPECT_EQ(e.diagnostics.theta_deg, zero);
  EXPECT_TRUE(plant->history().empty());  // only converged evaluations are recorded
  hhcloop::TransferResult t;
  ASSERT_NO_THROW(t = hhcloop::transfer_matrix_increments(*plant, zero));
  EXPECT_FALSE(t.converged);
  EXPECT_FALSE(t.diagnostics.failure.empty());
  hhcloop::ClosedLoopResult loop;
  ASSERT_NO_THROW(loop = hhcloop::run_closed_loop(*plant, hhcloop::ClosedLoopOptions{}));
  EXPECT_FALSE(loop.converged);
  EXPECT_FALSE(loop.diagnostics.failure.empty());
  hhcloop::AmplitudeSweep sweep;
  ASSERT_NO_THROW(sweep = hhcloop::amplitude_sweep(*plant, 3, {0.0, 1.0}));
  EXPECT_FALSE(sweep.converged);
  EXPECT_TRUE(sweep.points.empty());
}

// A closed HHC loop on a plant whose transfer matrix is singular (rank 4 of 6): every controller
// must keep theta and Z finite and say so in its status; the ones that know T exactly reach the
// least-squares optimum Z_opt = (I - T T^+) Z0 in one step and stay there. (Single commands on
// singular T are tested in test_control_controllers.cpp; here the whole loop with identification.)
TEST(SolverFailures, HhcLoopOnRankDeficientPlantStaysFiniteAndReportsIt) {
  const int m = 6, n = 6;
  std::mt19937_64 rng(2026);
  const Eigen::MatrixXd T = randn(m, 4, rng) * randn(4, n, rng);
  const Eigen::VectorXd Z0 = randn(m, 1, rng);
  const Eigen::VectorXd Z_opt = Z0 - T * T.completeOrthogonalDecomposition().solve(Z0);
  ASSERT_GT(Z_opt.norm(), 0.1 * Z0.norm());  // the singular direction holds part of the vibration
  const Weights w = Weights::vibration_only(m, n);
  const int iterations = 5;

  struct Run {
    std::string name;
    std::unique_ptr<Identifier> id;
    std::unique_ptr<Controller> ctl;
    bool reaches_optimum;  // exact T (and Z0) on a noise-free plant: Z_opt after one step, kept
    bool rank_deficient;   // solves with the singular T'T itself: status kRankDeficient
  };
  std::vector<Run> runs;
  runs.push_back({"fixed-gain", std::make_unique<NoIdentification>(Estimate::known(Model::kLocal, Eigen::VectorXd(), T)),
                  std::make_unique<FixedGainController>(T, w), true, true});
  MinVarianceOptions det;
  det.model = Model::kGlobal;
  det.weights = w;
  KalmanNoise quiet;  // noise-free plant: tiny V, no random walk; P0 as section 9.3's later study
  quiet.V = 1e-14;
  quiet.W0 = quiet.WT = 0.0;
  quiet.P0_Z0 = quiet.P0_T = 0.3e-5;
  runs.push_back({"kalman case 4 + deterministic global",
                  std::make_unique<KalmanIdentifier>(KalmanCase::kGlobalZ0T, CovarianceForm::kPerRow, quiet, Z0, T),
                  std::make_unique<MinVarianceController>(det), true, true});
  MinVarianceOptions caut = det;
  caut.caution = Caution::kCautious;
  runs.push_back({"kalman case 4 + cautious global",
                  std::make_unique<KalmanIdentifier>(KalmanCase::kGlobalZ0T, CovarianceForm::kPerRow,
                                                     KalmanNoise::later_study(), Eigen::VectorXd::Zero(m), T),
                  std::make_unique<MinVarianceController>(caut), false, false});
  MinVarianceOptions loc;
  loc.model = Model::kLocal;
  loc.weights = w;
  runs.push_back({"kalman case 1 + deterministic local",
                  std::make_unique<KalmanIdentifier>(KalmanCase::kLocalT, CovarianceForm::kShared,
                                                     KalmanNoise::first_study(), Eigen::VectorXd(), T),
                  std::make_unique<MinVarianceController>(loc), true, true});
  LmsOptions lo;
  lo.Ks = 0.1 / Z0.squaredNorm();
  runs.push_back({"lms inverse", std::make_unique<LmsIdentifier>(pseudo_inverse(T), lo),
                  std::make_unique<LmsInverseController>(1.0), true, false});

  for (auto& run : runs) {
    SCOPED_TRACE(run.name);
    LinearPlant plant(Z0, T);  // noise-free
    LoopOptions opt;
    opt.cost_weights = w;
    HhcLoop loop(*run.id, *run.ctl, opt);
    std::vector<IterationRecord> hist;
    ASSERT_NO_THROW(hist = loop.run([&](const Eigen::VectorXd& th) { return plant(th); }, Eigen::VectorXd::Zero(n),
                                    iterations));
    ASSERT_EQ(hist.size(), std::size_t(iterations + 1));
    for (const auto& r : hist) {
      EXPECT_TRUE(r.theta.allFinite() && r.Z.allFinite()) << "iteration " << r.index;
      EXPECT_TRUE(std::isfinite(r.cost)) << "iteration " << r.index;
      EXPECT_TRUE(r.estimate.T.allFinite()) << "iteration " << r.index;
      // The vibration never exceeds the baseline (no step amplifies the singular direction).
      EXPECT_LE(r.Z.norm(), Z0.norm() * (1.0 + 1e-9)) << "iteration " << r.index;
    }
    // The first command is computed from the singular T itself: rank deficiency reported. (The
    // cautious Hessian T'T + S22 is regular; the LMS inverse C = T^+ needs no solve.)
    if (run.rank_deficient) {
      EXPECT_EQ(hist[1].control_status, ControlStatus::kRankDeficient) << control::to_string(hist[1].control_status);
    }
    std::printf("[measured] %-38s |Z_1 - Z_opt| / |Z0| = %.2e, |Z_%d - Z_opt| / |Z0| = %.2e, |Z_opt| / |Z0| = %.3f\n",
                run.name.c_str(), (hist[1].Z - Z_opt).norm() / Z0.norm(), iterations,
                (hist.back().Z - Z_opt).norm() / Z0.norm(), Z_opt.norm() / Z0.norm());
    if (run.reaches_optimum) {
      // Minimum-norm least squares on exact data: Z_opt to round-off (cond of T on its range ~1e2;
      // the identifiers' innovations are zero, so the estimate stays exact).
      for (std::size_t i = 1; i < hist.size(); ++i)
        EXPECT_LT((hist[i].Z - Z_opt).norm(), 1e-10 * Z0.norm()) << "iteration " << i;
    }
  }
}

// T = 0 (the HHC inputs do nothing, e.g. a mis-wired objective): no information to act on. Every
// controller holds theta at zero with a clear status; nothing is NaN.
TEST(SolverFailures, HhcControllersOnZeroTransferMatrixHoldTheta) {
  const int m = 6, n = 6;
  std::mt19937_64 rng(7);
  const Eigen::VectorXd Z0 = randn(m, 1, rng), th = Eigen::VectorXd::Zero(n);
  const Eigen::MatrixXd T0 = Eigen::MatrixXd::Zero(m, n);
  const Weights w = Weights::vibration_only(m, n);
  const FixedGainController fg(T0, w);
  const ControlResult a = fg.command(Estimate{}, th, Z0);
  EXPECT_TRUE(a.theta.allFinite());
  EXPECT_EQ(a.theta.norm(), 0.0);
  EXPECT_EQ(a.status, ControlStatus::kRankDeficient) << control::to_string(a.status);
  const FixedGainController fe(T0, w, SingularPolicy::kError);
  const ControlResult b = fe.command(Estimate{}, th, Z0);
  EXPECT_EQ(b.status, ControlStatus::kSingular) << control::to_string(b.status);
  EXPECT_EQ(b.theta, th);
  // LMS with the pseudo-inverse of T = 0: C = 0, a zero step.
  LmsIdentifier lms(pseudo_inverse(T0), LmsOptions{});
  EXPECT_TRUE(pseudo_inverse(T0).allFinite());
  const ControlResult c = LmsInverseController(1.0).command(lms.estimate(), th, Z0);
  EXPECT_TRUE(c.theta.allFinite());
  EXPECT_EQ(c.theta.norm(), 0.0);
}
