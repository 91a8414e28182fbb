// Closed HHC loops (report chapter IX procedure) on synthetic linear plants.
#include "hhc/control/control.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <string>
#include "control_test_util.hpp"

using namespace hhc::control;

namespace {

using hhc::test_util::randn;

// 6 x 6 plant (6.93: three N_b/rev shears, sine and cosine) with well-conditioned T, and an
// initial estimate of T 10 % off element-wise -- the role of the baseline transfer matrices of
// chapter VIII. Measurement noise sigma = 1e-6 |Z0|.
struct PlantSetup {
  LinearPlant plant;
  Eigen::MatrixXd T_init;
};

PlantSetup make_setup(std::uint64_t seed, int m = 6, int n = 6, double sigma = 1e-6) {
  std::mt19937_64 rng(seed);
  Eigen::MatrixXd T = randn(m, n, rng);
  T.topRows(n) += 3.0 * Eigen::MatrixXd::Identity(n, n);
  const Eigen::VectorXd Z0 = randn(m, 1, rng);
  const Eigen::MatrixXd T_init = T.cwiseProduct(Eigen::MatrixXd::Ones(m, n) + 0.1 * randn(m, n, rng));
  return {LinearPlant(Z0, T, sigma * Z0.norm(), seed + 1), T_init};
}

// Kalman noise for the synthetic plant: V matches the measurement noise, P0 matches the 10 %
// initial error of T (|T_ij| <~ 4 -> variance ~ 0.1), Z0 prior wide, a small random walk.
KalmanNoise synthetic_noise(double sigma) {
  KalmanNoise k;
  k.V = sigma * sigma;
  k.W0 = k.WT = 1e-12;
  k.P0_T = 0.1;
  k.P0_Z0 = 1.0;
  return k;
}

// Distance of the vibration from the optimum, relative to the baseline: |Z - Z_opt| / |Z0 - Z_opt|.
double relative_distance(const Eigen::VectorXd& Z, const Eigen::VectorXd& Z_opt, const Eigen::VectorXd& Z0) {
  return (Z - Z_opt).norm() / (Z0 - Z_opt).norm();
}

struct LoopCase {
  const char* name;
  std::function<std::unique_ptr<Identifier>(const PlantSetup&)> identifier;
  std::function<std::unique_ptr<Controller>(const PlantSetup&)> controller;
};

MinVarianceOptions mv(Model model, Caution c, int m, int n) {
  MinVarianceOptions o;
  o.model = model;
  o.caution = c;
  o.weights = Weights::vibration_only(m, n);  // section 9.3 weighting
  return o;
}

}  // namespace

TEST(controlLoop, EveryControllerDrivesSquarePlantToOptimum) {
  const int m = 6, n = 6;
  const double sigma_rel = 1e-6;
  std::vector<LoopCase> cases;
  auto kalman = [&](KalmanCase kc) {
    return [kc, sigma_rel](const PlantSetup& s) {
      const Eigen::VectorXd Z0_guess =
          kc == KalmanCase::kGlobalT ? s.plant.Z0() : Eigen::VectorXd::Zero(s.plant.Z0().size());
      const Eigen::MatrixXd T_guess = kc == KalmanCase::kGlobalZ0 ? s.plant.T() : s.T_init;
      return std::unique_ptr<Identifier>(std::make_unique<KalmanIdentifier>(
          kc, CovarianceForm::kPerRow, synthetic_noise(sigma_rel * s.plant.Z0().norm()), Z0_guess,
          T_guess));
    };
  };
  auto ctl = [m, n](Model model, Caution c) {
    return [=](const PlantSetup&) {
      return std::unique_ptr<Controller>(std::make_unique<MinVarianceController>(mv(model, c, m, n)));
    };
  };
  cases.push_back({"fixed-gain",
                   [](const PlantSetup& s) {
                     return std::unique_ptr<Identifier>(std::make_unique<NoIdentification>(
                         Estimate::known(Model::kLocal, Eigen::VectorXd(), s.T_init)));
                   },
                   [m, n](const PlantSetup& s) {
                     return std::unique_ptr<Controller>(
                         std::make_unique<FixedGainController>(s.T_init, Weights::vibration_only(m, n)));
                   }});
  cases.push_back({"case1 local deterministic", kalman(KalmanCase::kLocalT), ctl(Model::kLocal, Caution::kDeterministic)});
  cases.push_back({"case1 local cautious", kalman(KalmanCase::kLocalT), ctl(Model::kLocal, Caution::kCautious)});
  cases.push_back({"case2 global deterministic", kalman(KalmanCase::kGlobalT), ctl(Model::kGlobal, Caution::kDeterministic)});
  cases.push_back({"case3 global deterministic", kalman(KalmanCase::kGlobalZ0), ctl(Model::kGlobal, Caution::kDeterministic)});
  cases.push_back({"case4 global deterministic", kalman(KalmanCase::kGlobalZ0T), ctl(Model::kGlobal, Caution::kDeterministic)});
  cases.push_back({"case4 global cautious", kalman(KalmanCase::kGlobalZ0T), ctl(Model::kGlobal, Caution::kCautious)});
  // LMS with the gain tuned to the plant's scale ("the values of k_j needed to be tuned", after
  // 6.49): 2 K_s |dZ|^2 = 0.2 for the first step (dZ ~ -Z0), well inside the stability bound 2.
  cases.push_back({"lms inverse tuned K_cr=1",
                   [](const PlantSetup& s) {
                     LmsOptions o;
                     o.Ks = 0.1 / s.plant.Z0().squaredNorm();
                     return std::unique_ptr<Identifier>(
                         std::make_unique<LmsIdentifier>(pseudo_inverse(s.T_init), o));
                   },
                   [](const PlantSetup&) { return std::unique_ptr<Controller>(std::make_unique<LmsInverseController>(1.0)); }});

  const int iterations = 10;
  Eigen::VectorXd theta1_fixed_gain;
  for (const LoopCase& c : cases) {
    PlantSetup s = make_setup(400);
    auto id = c.identifier(s);
    auto controller = c.controller(s);
    LoopOptions lo;
    lo.cost_weights = Weights::vibration_only(m, n);
    HhcLoop loop(*id, *controller, lo);
    const auto hist = loop.run([&](const Eigen::VectorXd& th) { return s.plant(th); },
                               Eigen::VectorXd::Zero(n), iterations);
    ASSERT_EQ(hist.size(), std::size_t(iterations + 1));
    // Square, invertible T: the optimum is Z = 0.
    const Eigen::VectorXd Z_opt = Eigen::VectorXd::Zero(m);
    int first_below = -1;
    for (const auto& r : hist) {
      EXPECT_TRUE(r.theta.allFinite() && r.Z.allFinite()) << c.name;
      EXPECT_TRUE(r.control_status == ControlStatus::kOk) << c.name << " it " << r.index;
      if (first_below < 0 && relative_distance(r.Z, Z_opt, hist[0].Z) < 1e-4) first_below = r.index;
    }
    // Section 9.3: "In each case the first step is identical for deterministic control" -- all
    // controllers that start from T_init take the fixed-gain first step. They differ only by the
    // measurement noise in Z0 (relative 1e-6) amplified by cond(T_init) ~ 10: tolerance 1e-4.
    if (theta1_fixed_gain.size() == 0) theta1_fixed_gain = hist[1].theta;
    const std::string name = c.name;
    if (name.find("cautious") == std::string::npos && name.find("case3") == std::string::npos) {
      EXPECT_LT((hist[1].theta - theta1_fixed_gain).norm(), 1e-4 * theta1_fixed_gain.norm()) << name;
    }
    const double final_rel = relative_distance(hist.back().Z, Z_opt, hist[0].Z);
    std::printf("[measured] %-28s |Z_1|/|Z_0| = %.2e, |Z_10|/|Z_0| = %.2e, iterations to 1e-4: %d\n",
                c.name, relative_distance(hist[1].Z, Z_opt, hist[0].Z), final_rel, first_below);
    // With a 10 % error in T each step contracts Z by about |I - T T_est^-1| ~ 0.1-0.3, so 10
    // iterations reach 1e-4 with a wide margin; the floor set by the 1e-6 relative measurement
    // noise is ~1e-5. 1e-4 therefore separates "converges to the optimum" from "stalls".
    EXPECT_LT(final_rel, 1e-4) << c.name;
    EXPECT_LT(hist.back().cost, 1e-8 * hist[0].cost) << c.name;
  }
}

TEST(controlLoop, FixedGainLoopFollowsLinearRecursionExactly) {
  // Noise-free: Z(i+1) = (I - T T_est^-1) Z(i) -- the loop adds nothing to the controller.
  PlantSetup s = make_setup(410, 6, 6, 0.0);
  NoIdentification none(Estimate::known(Model::kLocal, Eigen::VectorXd(), s.T_init));
  FixedGainController fg(s.T_init, Weights::vibration_only(6, 6));
  HhcLoop loop(none, fg, LoopOptions{Weights::vibration_only(6, 6), std::nullopt, HhcInputLayout()});
  const auto hist = loop.run([&](const Eigen::VectorXd& th) { return s.plant(th); }, Eigen::VectorXd::Zero(6), 5);
  const Eigen::MatrixXd M = Eigen::MatrixXd::Identity(6, 6) - s.plant.T() * s.T_init.inverse();
  Eigen::VectorXd Z = hist[0].Z;
  for (int i = 1; i <= 5; ++i) {
    Z = M * Z;
    EXPECT_LT((hist[std::size_t(i)].Z - Z).norm(), 1e-12 * hist[0].Z.norm());  // rounding only
  }
}

TEST(controlLoop, TwelveBySixGlobalCautiousReachesLeastSquaresOptimum) {
  // Section 10.3: 12 harmonics (shears and moments) and 6 inputs; the optimum is the weighted
  // least-squares theta, Z_opt its residual (not zero). Initial T by one-sided perturbation of each
  // input (chapter VIII procedure) on the noisy plant, then the global cautious controller with
  // case-4 identification.
  const int m = 12, n = 6;
  const double sigma_rel = 1e-6;
  PlantSetup s = make_setup(420, m, n, sigma_rel);
  auto plant = [&](const Eigen::VectorXd& th) { return s.plant(th); };
  const PerturbationResult pr = identify_by_perturbation(plant, Eigen::VectorXd::Zero(n), 0.1);
  const double sigma = sigma_rel * s.plant.Z0().norm();
  // The filter starts from the perturbation estimate with that estimate's own covariance:
  // var(Z_base) = sigma^2, var(T_ij) = 2 sigma^2 / step^2. (A much wider P0 lets the filter
  // re-learn T from the nearly collinear closed-loop samples, i.e. from noise; see docs/hhc.md.)
  KalmanNoise noise = synthetic_noise(sigma);
  noise.P0_Z0 = sigma * sigma;
  noise.P0_T = 2 * sigma * sigma / (0.1 * 0.1);
  KalmanIdentifier id(KalmanCase::kGlobalZ0T, CovarianceForm::kShared, noise, pr.Z_base, pr.T);
  MinVarianceController ctl(mv(Model::kGlobal, Caution::kCautious, m, n));
  HhcLoop loop(id, ctl, LoopOptions{Weights::vibration_only(m, n), std::nullopt, HhcInputLayout()});
  const auto hist = loop.run(plant, Eigen::VectorXd::Zero(n), 5);
  const Eigen::VectorXd th_opt = s.plant.T().colPivHouseholderQr().solve(-s.plant.Z0());
  const double J_opt = s.plant.exact(th_opt).squaredNorm();
  const double J0 = s.plant.exact(Eigen::VectorXd::Zero(n)).squaredNorm();
  for (const auto& r : hist) {
    const double excess = (s.plant.exact(r.theta).squaredNorm() - J_opt) / (J0 - J_opt);
    std::printf("[measured] 12x6 iteration %d: (J - J_opt)/(J_0 - J_opt) = %.3e\n", r.index, excess);
  }
  // T from perturbation has error ~ sqrt(2) sigma / 0.1 ~ 1e-5 |Z0|; the resulting error in theta
  // is of that relative order, so the excess cost (quadratic in the theta error) is ~1e-10. Require
  // 1e-6 after one step and thereafter (the measured values are printed).
  for (std::size_t i = 1; i < hist.size(); ++i) {
    const double excess = (s.plant.exact(hist[i].theta).squaredNorm() - J_opt) / (J0 - J_opt);
    EXPECT_LT(excess, 1e-6) << "iteration " << i;
    EXPECT_GT(excess, -1e-12);  // nothing beats the least-squares optimum
  }
}

TEST(controlLoop, LmsWithReportGainOnReportScalePlantBehavesLikeFixedGain) {
  // Section 9.3: with K_s = 0.3 "the results ... were essentially identical to those ... for fixed
  // gain HHC" because C changed too slowly. Hub-shear harmonics of the report are O(1e-2) or less;
  // scaling the plant by 1e-2 makes 2 K_s |dZ|^2 ~ 4e-4, so C moves by < 1e-3 relative in 5 steps.
  PlantSetup base = make_setup(450, 6, 6, 0.0);
  LinearPlant plant(1e-2 * base.plant.Z0(), 1e-2 * base.plant.T());
  const Eigen::MatrixXd T_init = 1e-2 * base.T_init;
  LmsOptions o;
  o.Ks = 0.3;
  LmsIdentifier lms(pseudo_inverse(T_init), o);
  LmsInverseController inv(1.0);
  NoIdentification none(Estimate::known(Model::kLocal, Eigen::VectorXd(), T_init));
  FixedGainController fg(T_init, Weights::vibration_only(6, 6));
  const LoopOptions lo{Weights::vibration_only(6, 6), std::nullopt, HhcInputLayout()};
  auto f = [&](const Eigen::VectorXd& th) { return plant(th); };
  const auto a = HhcLoop(lms, inv, lo).run(f, Eigen::VectorXd::Zero(6), 5);
  const auto b = HhcLoop(none, fg, lo).run(f, Eigen::VectorXd::Zero(6), 5);
  double max_rel = 0.0;
  for (std::size_t i = 1; i < a.size(); ++i) {
    max_rel = std::max(max_rel, (a[i].theta - b[i].theta).norm() / b[i].theta.norm());
  }
  std::printf("[measured] LMS K_s=0.3 vs fixed gain, report scale: max relative theta difference %.2e\n",
              max_rel);
  EXPECT_LT(max_rel, 1e-3);
  EXPECT_GT(max_rel, 0.0);  // C did change (the update is active), just slowly
  EXPECT_LT(a.back().Z.norm(), 1e-3 * a[0].Z.norm());
}

TEST(controlLoop, AmplitudeLimitHoldsEveryIteration) {
  PlantSetup s = make_setup(430, 6, 6, 0.0);
  NoIdentification none(Estimate::known(Model::kGlobal, s.plant.Z0(), s.plant.T()));
  MinVarianceController ctl(mv(Model::kGlobal, Caution::kDeterministic, 6, 6));
  const Eigen::VectorXd th_opt = -s.plant.T().inverse() * s.plant.Z0();
  const HhcInputLayout layout;
  const auto a = layout.channel_amplitudes(th_opt);
  const double limit = 0.5 * std::max({a[0], a[1], a[2]});  // the optimum is out of reach
  LoopOptions lo{Weights::vibration_only(6, 6), AmplitudeLimit{limit, AmplitudeLimit::Mode::kScaleVector}, layout};
  HhcLoop loop(none, ctl, lo);
  const auto hist = loop.run([&](const Eigen::VectorXd& th) { return s.plant(th); }, Eigen::VectorXd::Zero(6), 3);
  for (std::size_t i = 1; i < hist.size(); ++i) {
    EXPECT_TRUE(hist[i].amplitude_limited);
    const auto amp = layout.channel_amplitudes(hist[i].theta);
    EXPECT_LE(std::max({amp[0], amp[1], amp[2]}), limit * (1 + 1e-15));
    // Direction kept: the limited command is the optimum scaled by 1/2.
    EXPECT_LT((hist[i].theta - 0.5 * th_opt).norm(), 1e-10 * th_opt.norm());
  }
}

TEST(controlLoop, PerturbationIdentificationIsExactOnNoiseFreeLinearPlant) {
  PlantSetup s = make_setup(440, 12, 6, 0.0);
  const PerturbationResult pr = identify_by_perturbation(
      [&](const Eigen::VectorXd& th) { return s.plant(th); }, Eigen::VectorXd::Zero(6), 1.0 / 3.0);
  // Difference of O(10) numbers divided by 1/3: rounding ~1e-15 * 10 * 3.
  EXPECT_LT((pr.T - s.plant.T()).cwiseAbs().maxCoeff(), 1e-13);
  EXPECT_LT((pr.Z_base - s.plant.Z0()).norm(), 1e-15);
  EXPECT_THROW(HhcLoop(*std::make_unique<NoIdentification>(Estimate{}),
                       LmsInverseController(), LoopOptions{})
                   .run([](const Eigen::VectorXd&) { return Eigen::VectorXd(); }, Eigen::VectorXd::Zero(1), -1),
               std::invalid_argument);
}

namespace {
// Report Table 8.2, "Unsteady HHC Transfer Matrix" (section 8.4): baseline 6x6 T of the
// soft-in-plane rotor at mu = 0.3, rows Z of 6.93 (4/rev vertical, lateral, longitudinal shears,
// sine and cosine), columns theta of 6.92, from 1/3 deg increments.
Eigen::MatrixXd report_table_8_2() {
  Eigen::MatrixXd T(6, 6);
  T << 0.3975075, -0.0000851, -0.0326116, 0.0052673, 0.0276221, -0.2291952,
       0.0018428, -0.3944278, 0.0092679, 0.0358874, -0.2285797, -0.0251755,
       -0.0298565, -0.0405612, -0.0071383, 0.0244647, -0.0822938, 0.0075192,
       -0.0408923, 0.0294869, 0.0244328, 0.0068263, 0.0067259, 0.0820623,
       -0.0094324, 0.0419992, -0.0516340, 0.0210999, 0.0071792, -0.0322288,
       0.0422244, 0.0102764, 0.0220154, 0.0528939, -0.0321438, -0.0064157;
  return T;
}
}  // namespace

TEST(controlLoop, ReportScalePlantWithSection93LaterStudyPresets) {
  // Plant T = Table 8.2; baseline Z0 = -T theta* with an optimum theta* of about 1 deg per input
  // (the report: "control amplitudes of less than one degree", section 6.1 / ch. IX), no noise
  // (section 9.3: "does not have to deal with any artificially introduced noise"). The filters use
  // the later-study preset; the initial T is Table 8.2 with a 10 % element-wise error.
  const Eigen::MatrixXd T = report_table_8_2();
  Eigen::VectorXd th_star(6);
  th_star << 0.8, -0.6, 0.5, -0.9, 0.4, 0.7;
  LinearPlant plant(-T * th_star, T);
  std::mt19937_64 rng(460);
  const Eigen::MatrixXd T_init = T.cwiseProduct(Eigen::MatrixXd::Ones(6, 6) + 0.1 * randn(6, 6, rng));
  const KalmanNoise preset = KalmanNoise::later_study();
  struct Run {
    const char* name;
    KalmanCase kc;
    Model model;
    Caution caution;
  };
  const Run runs[] = {{"controller 1 deterministic", KalmanCase::kLocalT, Model::kLocal, Caution::kDeterministic},
                      {"controller 1 cautious", KalmanCase::kLocalT, Model::kLocal, Caution::kCautious},
                      {"controller 4 deterministic", KalmanCase::kGlobalZ0T, Model::kGlobal, Caution::kDeterministic},
                      {"controller 4 cautious", KalmanCase::kGlobalZ0T, Model::kGlobal, Caution::kCautious}};
  std::vector<Eigen::VectorXd> theta1;
  // Z0 starts at the measured baseline (the report had it: iteration 0 is the response without HHC).
  // Starting at 0 instead, P0 = 0.3e-5 against V = 0.3e-7 gives Z0^ = 0.99 Z(0) after the baseline
  // update, and the first global step would be 1 % short.
  const Eigen::VectorXd Z_baseline = plant(Eigen::VectorXd::Zero(6));
  for (const Run& r : runs) {
    KalmanIdentifier id(r.kc, CovarianceForm::kShared, preset, Z_baseline, T_init);
    MinVarianceController ctl(mv(r.model, r.caution, 6, 6));
    HhcLoop loop(id, ctl, LoopOptions{Weights::vibration_only(6, 6), std::nullopt, HhcInputLayout()});
    const auto hist = loop.run([&](const Eigen::VectorXd& th) { return plant(th); }, Eigen::VectorXd::Zero(6), 5);
    theta1.push_back(hist[1].theta);
    std::printf("[measured] Table 8.2 plant, %s: |Z_i|/|Z_0| =", r.name);
    for (const auto& rec : hist) std::printf(" %.1e", rec.Z.norm() / hist[0].Z.norm());
    std::printf("\n");
    // Five iterations (the report's horizon): the 10 % T error contracts Z by ~0.2 per iteration,
    // 0.2^5 = 3e-4; require 1e-2 (the report's "less than 2 %" for fixed gain, section 9.2).
    EXPECT_LT(hist.back().Z.norm(), 1e-2 * hist[0].Z.norm()) << r.name;
    EXPECT_LT((hist.back().theta - th_star).norm(), 1e-2 * th_star.norm()) << r.name;
  }
  // Caution adds E = sum_j W_Zjj P22_j = 6 (P0 + W) I (at most; P22 is not yet reduced at the
  // first step) to the Hessian H = T_init'T_init, and E >= 0 gives the exact bound
  //   |dtheta_caut - dtheta_det| = |(H+E)^-1 E H^-1 g| <= |E| / lambda_min(H) |dtheta_det|.
  // Section 9.3: "the difference in control sequence between the deterministic and cautious
  // controllers was relatively small".
  const double lmin = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(T_init.transpose() * T_init).eigenvalues()(0);
  const double bound = 6.0 * (preset.P0_T + preset.WT) / lmin;
  const double d_local = (theta1[1] - theta1[0]).norm() / theta1[0].norm();
  const double d_global = (theta1[3] - theta1[2]).norm() / theta1[2].norm();
  std::printf("[measured] first-step cautious vs deterministic: local %.2e, global %.2e (bound %.2e)\n",
              d_local, d_global, bound);
  EXPECT_GT(d_local, 0.0);
  EXPECT_LE(d_local, bound);
  EXPECT_GT(d_global, 0.0);
  EXPECT_LE(d_global, bound);
  // Deterministic local and global take the same first step (section 9.3): both are -T_init^-1 Z(0)
  // (same arithmetic up to the order of operations; rounding only).
  EXPECT_LT((theta1[0] - theta1[2]).norm(), 1e-12 * theta1[0].norm());
}

TEST(controlLoop, DualControllersConvergeWithModerateProbing) {
  // Dual = deterministic + probing (6.70). lambda_D is chosen so that the probing matrix removes at
  // most 10 % of the smallest curvature of T'W_Z T at the initial covariance (H stays positive
  // definite as P shrinks).
  const int m = 6, n = 6;
  const double sigma_rel = 1e-6;
  for (auto [kc, model] : {std::pair{KalmanCase::kLocalT, Model::kLocal},
                           std::pair{KalmanCase::kGlobalZ0T, Model::kGlobal}}) {
    PlantSetup s = make_setup(470, m, n, sigma_rel);
    const double sigma = sigma_rel * s.plant.Z0().norm();
    const KalmanNoise noise = synthetic_noise(sigma);
    KalmanIdentifier id(kc, CovarianceForm::kPerRow, noise, Eigen::VectorXd::Zero(m), s.T_init);
    MinVarianceOptions o = mv(model, Caution::kDual, m, n);
    o.R = noise.V;
    const double curv = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(s.T_init.transpose() * s.T_init)
                            .eigenvalues()(0);
    const double p_max = std::max(noise.P0_T, model == Model::kGlobal ? noise.P0_Z0 : 0.0);
    o.lambda = 0.1 * curv * o.R / p_max;
    MinVarianceController ctl(o);
    HhcLoop loop(id, ctl, LoopOptions{Weights::vibration_only(m, n), std::nullopt, HhcInputLayout()});
    const auto hist = loop.run([&](const Eigen::VectorXd& th) { return s.plant(th); }, Eigen::VectorXd::Zero(n), 10);
    for (const auto& r : hist) EXPECT_EQ(r.control_status, ControlStatus::kOk) << ctl.name() << " " << r.index;
    const double rel = hist.back().Z.norm() / hist[0].Z.norm();
    std::printf("[measured] %s: |Z_10|/|Z_0| = %.2e\n", ctl.name().c_str(), rel);
    EXPECT_LT(rel, 1e-4) << ctl.name();  // same criterion as the other controllers above
  }
}

TEST(controlLoop, KalmanNoiseScaledWithUnitsGivesTheSameCommands) {
  // The report's Kalman variances (section 9.3) are numbers in the units of its Z and T. Measuring
  // Z in units k times smaller (Z' = k Z, T' = k T) and scaling every variance by k^2
  // (KalmanNoise::scaled) must give the same commands: the cautious global loop (controller 4) is
  // invariant. Without the scaling it is not (the caution term P22 sum W_zjj competes with T'T).
  const int m = 6, n = 6;
  const double k = 0.05;  // about our T / the report's (docs/validation-hhc.md section 1)
  PlantSetup s = make_setup(77);
  const auto run = [&](double unit, const KalmanNoise& noise) {
    KalmanIdentifier id(KalmanCase::kGlobalZ0T, CovarianceForm::kShared, noise, Eigen::VectorXd::Zero(m),
                        unit * s.T_init);
    MinVarianceController ctl(mv(Model::kGlobal, Caution::kCautious, m, n));
    LoopOptions lo;
    lo.cost_weights = Weights::vibration_only(m, n);
    HhcLoop loop(id, ctl, lo);
    LinearPlant p(unit * s.plant.Z0(), unit * s.plant.T(), 0.0, 5);
    return loop.run([&](const Eigen::VectorXd& th) { return p(th); }, Eigen::VectorXd::Zero(n), 4);
  };
  const KalmanNoise report = KalmanNoise::later_study();
  const auto a = run(1.0, report);
  const auto b = run(k, report.scaled(k * k));
  const auto c = run(k, report);
  double diff_scaled = 0.0, diff_unscaled = 0.0;
  for (std::size_t i = 1; i < a.size(); ++i) {
    diff_scaled = std::max(diff_scaled, (a[i].theta - b[i].theta).cwiseAbs().maxCoeff());
    diff_unscaled = std::max(diff_unscaled, (a[i].theta - c[i].theta).cwiseAbs().maxCoeff());
  }
  const double scale = a.back().theta.cwiseAbs().maxCoeff();
  EXPECT_LT(diff_scaled, 1e-9 * scale);
  EXPECT_GT(diff_unscaled, 1e-3 * scale);  // the unscaled tuning is a different controller
  EXPECT_THROW(report.scaled(0.0), std::invalid_argument);
  EXPECT_THROW(report.scaled(std::nan("")), std::invalid_argument);
}
