// HHC on the nonlinear model (report chapters VIII-IX): plant conventions, transfer-matrix
// structure (section 8.4, Tables 8.1/8.2), linearity (8.3) and the fixed-gain closed loop (9.2).
// Report numbers are transcribed here with their table/section (tests read nothing outside the repository).
#include <gtest/gtest.h>

#include <cmath>

#include "hhc/analysis/rotor_analysis.hpp"
#include "hhc/case.hpp"
#include "hhc/hhc/plant.hpp"
#include "hhc/trim/full_trim.hpp"

namespace {

using hhc::hhcloop::NonlinearPlant;

constexpr double kPi = 3.14159265358979323846;

// Report Table 8.1 (quasisteady HHC transfer matrix, rows Z of 6.93, columns theta of 6.92).
const double kTable81[6][6] = {
    {0.3145325, -0.2224358, -0.0447006, 0.0600985, -0.1066384, -0.2511157},
    {-0.2216286, -0.3188984, 0.0572526, 0.0441021, -0.2526287, 0.1064007},
    {-0.0680207, -0.0575412, 0.0156767, 0.0122215, -0.0879807, 0.0091254},
    {-0.0569284, 0.0649546, 0.0097563, -0.0127674, 0.0093927, 0.0814574},
    {0.0041394, 0.0806664, -0.0532560, 0.0065953, -0.0125365, -0.0249821},
    {0.0734329, -0.0100913, 0.0120377, 0.0480450, -0.0136280, 0.0000364}};
// Report Table 8.2 (unsteady HHC transfer matrix).
const double kTable82[6][6] = {
    {0.3975075, -0.0000851, -0.0326116, 0.0052673, 0.0276221, -0.2291952},
    {0.0018428, -0.3944278, 0.0092679, 0.0358874, -0.2285797, -0.0251755},
    {-0.0298565, -0.0405612, -0.0071383, 0.0244647, -0.0822938, 0.0075192},
    {-0.0408923, 0.0294869, 0.0244328, 0.0068263, 0.0067259, 0.0820623},
    {-0.0094324, 0.0419992, -0.0516340, 0.0210999, 0.0071792, -0.0322288},
    {0.0422244, 0.0102764, 0.0220154, 0.0528939, -0.0321438, -0.0064157}};

Eigen::MatrixXd table(const double t[6][6]) {
  Eigen::MatrixXd M(6, 6);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) M(i, j) = t[i][j];
  return M;
}

// Rotation / reflection magnitudes of a 2x2 block (hhcloop::block_parts).
struct BlockMagnitudes {
  double rotation, reflection;
};
BlockMagnitudes parts(const Eigen::MatrixXd& T, int i, int j) {
  const auto b = hhc::hhcloop::block_parts(T, i, j);
  return {b.rotation(), b.reflection()};
}

struct Fixture {
  std::shared_ptr<const hhc::analysis::RotorAnalysis> rotor;
  hhc::Case c;  // rotor->rotor_case(): the tuned case
  hhc::response::Controls trimmed;
};

Fixture trimmed_soft_inplane(hhc::response::AeroModel aero, double mu) {
  Fixture f;
  f.rotor = std::make_shared<const hhc::analysis::RotorAnalysis>(
      hhc::load_case(std::string(HHC_SOURCE_DIR) + "/cases/soft_inplane.toml"));
  f.c = f.rotor->rotor_case();
  hhc::trim::FullTrimOptions fo;
  fo.model.aero = aero;
  const auto t = f.rotor->trim(hhc::analysis::TrimMethod::full, mu, fo);
  EXPECT_TRUE(t.converged) << t.failure;
  f.trimmed = f.rotor->controls(t);
  return f;
}

hhc::hhcloop::PlantOptions options(hhc::response::AeroModel aero, const hhc::Case& c) {
  hhc::hhcloop::PlantOptions po;
  po.model.aero = aero;
  po.response.harmonics = c.discretization.harmonics;
  return po;
}

}  // namespace

TEST(hhcPlantConventions, ChannelInputIsSinOmegaPsiMinusPhase) {
  // Section 8.2 input amp sin(w psi - phi) on one channel, through 6.91 into the 6.92 layout.
  const double amp = 1.0 / 3.0, phase = 37.0, w = 4.0;
  for (int ch = 0; ch < 3; ++ch) {
    const Eigen::VectorXd th = hhc::hhcloop::channel_input(ch, amp, phase);
    for (int k = 0; k < 6; ++k)
      if (k / 2 != ch) {
        EXPECT_EQ(th(k), 0.0);
      }
    for (double psi : {0.1, 1.3, 2.9}) {
      const double expect = amp * std::sin(w * psi - phase * kPi / 180.0);
      const double got = th(2 * ch) * std::sin(w * psi) + th(2 * ch + 1) * std::cos(w * psi);
      EXPECT_NEAR(got, expect, 1e-14);  // an identity: rounding only
    }
  }
  EXPECT_THROW(hhc::hhcloop::channel_input(3, 1.0, 0.0), std::invalid_argument);
}

TEST(hhcPlantConventions, MeasurementOrderIsSineThenCosine) {
  hhc::hubloads::HubLoads hl;
  for (int i = 0; i < 6; ++i) {
    hl.hub[static_cast<std::size_t>(i)].nb_sin = 10.0 * i + 1.0;
    hl.hub[static_cast<std::size_t>(i)].nb_cos = 10.0 * i + 2.0;
  }
  const Eigen::VectorXd Z6 = hhc::hhcloop::measure_harmonics(hl, hhc::hhcloop::Objective::shears);
  const Eigen::VectorXd Z12 = hhc::hhcloop::measure_harmonics(hl, hhc::hhcloop::Objective::shears_moments);
  ASSERT_EQ(Z6.size(), 6);
  ASSERT_EQ(Z12.size(), 12);
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(Z12(2 * i), 10.0 * i + 1.0);  // sine first (6.93, 5.60)
    EXPECT_EQ(Z12(2 * i + 1), 10.0 * i + 2.0);
  }
  EXPECT_EQ(hhc::hhcloop::measurement_names(hhc::hhcloop::Objective::shears_moments)[6], "m_pt_s4");
}

TEST(hhcPlantConventions, ControllerNames) {
  EXPECT_EQ(hhc::hhcloop::parse_controller("cautious"), hhc::hhcloop::ControllerKind::cautious);
  EXPECT_EQ(hhc::hhcloop::parse_controller("fixed-gain"), hhc::hhcloop::ControllerKind::fixed_gain);
  EXPECT_THROW(hhc::hhcloop::parse_controller("pid"), hhc::InputError);
}

TEST(hhcReportTables, BlocksHaveReflectionForm) {
  // Transcription check of Tables 8.1/8.2: every 2x2 block is (nearly) [[a, b], [b, -a]]. The
  // largest rotation part in either table is 0.0084 (Table 8.1 block (3,3)); the tables carry 7
  // digits, so this is a property of the report's numbers, asserted at 1/20 of each table's
  // largest block (every block's rotation part is below it).
  for (const auto* t : {&kTable81, &kTable82}) {
    const Eigen::MatrixXd R = table(*t);
    double largest = 0.0;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) largest = std::max(largest, parts(R, i, j).reflection);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) EXPECT_LT(parts(R, i, j).rotation, largest / 20.0) << i << "," << j;
  }
}

TEST(hhcOpenLoop, TransferMatrixStructureQuasisteady) {
  // Section 8.4 on our model: T by 1/3-degree increments (Eqn 8.2), soft-in-plane, mu = 0.3, QS.
  const auto f = trimmed_soft_inplane(hhc::response::AeroModel::quasisteady, 0.3);
  NonlinearPlant plant(*f.rotor, f.trimmed, options(hhc::response::AeroModel::quasisteady, f.c));
  const auto inc = hhc::hhcloop::transfer_matrix_increments(plant, Eigen::VectorXd::Zero(6), 1.0 / 3.0);
  ASSERT_TRUE(inc.converged) << inc.diagnostics.failure;
  ASSERT_EQ(inc.T.rows(), 6);
  ASSERT_EQ(inc.T.cols(), 6);
  // With theta of 6.88 and Z of 5.56/6.93 (both ordered sine, cosine) every block of OUR matrix is
  // of ROTATION form [[a, b], [-b, a]]: the response at N_b/rev to an N_b/rev input acts like a
  // complex gain. The reflection part comes only from the N_b-periodic coupling of +4 and -4/rev
  // in forward flight; measured below 1% of the rotation part for every block; asserted at 5% (the
  // 1/3-degree increment adds a nonlinear part of about 1%, see the central-difference test).
  double largest = 0.0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const auto b = parts(inc.T, i, j);
      EXPECT_LT(b.reflection, 0.05 * b.rotation) << "block " << i << "," << j;
      largest = std::max(largest, b.rotation);
    }
  // The report's blocks are of reflection form [[a, b], [b, -a]]: the two agree after reversing
  // the sign of one side's sine harmonic (theta_s -> -theta_s, or Z_s -> -Z_s). Then structure
  // agrees exactly; and in both the vertical shear / collective block is the largest of the nine.
  Eigen::MatrixXd flip = Eigen::MatrixXd::Identity(6, 6);
  for (int k = 0; k < 6; k += 2) flip(k, k) = -1.0;
  const Eigen::MatrixXd Tr = inc.T * flip;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const auto b = parts(Tr, i, j);
      EXPECT_LT(b.rotation, 0.05 * b.reflection);
    }
  EXPECT_EQ(parts(inc.T, 0, 0).rotation, largest);
  const Eigen::MatrixXd R = table(kTable81);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_LE(parts(R, i, j).reflection, parts(R, 0, 0).reflection);
  // Increments vs the derivative (central differences, h = 0.02 deg): the 1/3-degree matrix is the
  // derivative to within the nonlinearity over 1/3 degree; measured max |dT| / max |T| = 0.34%;
  // asserted at 3%.
  const auto cen = hhc::hhcloop::transfer_matrix_central(plant, Eigen::VectorXd::Zero(6), 0.02);
  EXPECT_LT((inc.T - cen.T).cwiseAbs().maxCoeff(), 0.03 * inc.T.cwiseAbs().maxCoeff());

  // The report convention (PlantOptions::convention, plant.hpp): the user's cosine harmonics enter
  // with reversed sign, so T_report = T_printed diag(1, -1, 1, -1, 1, -1) (central differences are
  // odd in the step, so the two runs evaluate the same physical inputs in a different order; they
  // agree to the response tolerance) and every block has the report's reflection form.
  auto ro = options(hhc::response::AeroModel::quasisteady, f.c);
  ro.convention = hhc::hhcloop::HhcConvention::report;
  NonlinearPlant rplant(*f.rotor, f.trimmed, ro);
  const auto rcen = hhc::hhcloop::transfer_matrix_central(rplant, Eigen::VectorXd::Zero(6), 0.02);
  Eigen::VectorXd d = Eigen::VectorXd::Ones(6);
  for (int k = 1; k < 6; k += 2) d(k) = -1.0;
  EXPECT_LT((rcen.T - cen.T * d.asDiagonal()).cwiseAbs().maxCoeff(), 1e-3 * cen.T.cwiseAbs().maxCoeff());
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const auto b = parts(rcen.T, i, j);
      EXPECT_LT(b.rotation, 0.05 * b.reflection) << "report convention, block " << i << "," << j;
    }
}

TEST(hhcConvention, ReportConventionNegatesTheCosineHarmonics) {
  using hhc::hhcloop::HhcConvention;
  Eigen::VectorXd th(6);
  th << 1, 2, 3, 4, 5, 6;
  Eigen::VectorXd expect(6);
  expect << 1, -2, 3, -4, 5, -6;
  EXPECT_EQ(hhc::hhcloop::to_printed(th, HhcConvention::report), expect);
  EXPECT_EQ(hhc::hhcloop::to_printed(th, HhcConvention::printed), th);
  EXPECT_EQ(hhc::hhcloop::to_printed(hhc::hhcloop::to_printed(th, HhcConvention::report), HhcConvention::report), th);
  EXPECT_EQ(hhc::hhcloop::parse_hhc_convention("report"), HhcConvention::report);
  EXPECT_THROW(hhc::hhcloop::parse_hhc_convention("mirror"), hhc::InputError);
}

TEST(hhcOpenLoop, LinearInThetaCcToThreeDegrees) {
  // Section 8.3: theta_cc from -1/3 to 3 deg in 2/3-degree steps; the 4/rev shear harmonics are
  // "quite linear over this range". Straight-line fit of each harmonic against theta_cc.
  const auto f = trimmed_soft_inplane(hhc::response::AeroModel::quasisteady, 0.3);
  NonlinearPlant plant(*f.rotor, f.trimmed, options(hhc::response::AeroModel::quasisteady, f.c));
  std::vector<double> amps;
  for (int k = -1; k <= 9; k += 2) amps.push_back(k / 3.0);
  const auto sweep = hhc::hhcloop::amplitude_sweep(plant, 3, amps);
  ASSERT_TRUE(sweep.converged) << sweep.diagnostics.failure;
  const auto& ev = sweep.points;
  ASSERT_EQ(ev.size(), amps.size());
  const int n = static_cast<int>(amps.size());
  // Deviation of each harmonic from its straight-line fit, relative to the largest change of any
  // shear harmonic over the sweep (the scale of the response). Measured 0.7% (QS); the largest
  // relative curvature is in s_lt_c4, the harmonic that changes least (4.9% of its own range).
  // Asserted at 2% of the response scale: "quite linear" (section 8.3) with margin.
  double scale = 0.0, worst = 0.0;
  std::vector<double> dev(6);
  for (int r = 0; r < 6; ++r) {
    Eigen::MatrixXd A(n, 2);
    Eigen::VectorXd y(n);
    for (int k = 0; k < n; ++k) {
      A(k, 0) = 1.0, A(k, 1) = amps[static_cast<std::size_t>(k)];
      y(k) = ev[static_cast<std::size_t>(k)].Z(r);
    }
    const Eigen::Vector2d c = A.colPivHouseholderQr().solve(y);
    scale = std::max(scale, y.maxCoeff() - y.minCoeff());
    dev[static_cast<std::size_t>(r)] = (A * c - y).cwiseAbs().maxCoeff();
  }
  ASSERT_GT(scale, 0.0);
  for (int r = 0; r < 6; ++r) {
    EXPECT_LT(dev[static_cast<std::size_t>(r)], 0.02 * scale) << "Z(" << r << ")";
    worst = std::max(worst, dev[static_cast<std::size_t>(r)] / scale);
  }
  RecordProperty("worst_deviation_over_range", std::to_string(worst));
}

TEST(hhcClosedLoop, CautiousGlobalWithTheReportsNoiseInOurUnits) {
  // Section 9.3: "With quasisteady aerodynamics the difference in control sequence between the
  // deterministic and cautious controllers was relatively small". The report's Kalman variances are
  // numbers in its units of Z and T; in ours (T ~ 0.057x the report's, k^2 = 3.20e-3 from
  // ||T||_F of Table 8.1 vs ours, docs/validation-hhc.md section 3) the cautious global loop
  // converges like the deterministic one (measured 0.01 / 0.09 / 0.05% of baseline at iteration
  // 2; asserted < 0.5%). Taken as raw numbers the caution term dominates and the loop is slow
  // (measured lateral 8% at iteration 2; asserted > 2%).
  const auto f = trimmed_soft_inplane(hhc::response::AeroModel::quasisteady, 0.3);
  const auto run = [&](const hhc::control::KalmanNoise& noise) {
    NonlinearPlant plant(*f.rotor, f.trimmed, options(hhc::response::AeroModel::quasisteady, f.c));
    hhc::hhcloop::ClosedLoopOptions o;
    o.controller = hhc::hhcloop::ControllerKind::cautious;
    o.mode = hhc::control::Model::kGlobal;
    o.iterations = 2;
    o.noise = noise;
    const auto res = hhc::hhcloop::run_closed_loop(plant, o);
    std::vector<double> pct;
    for (std::size_t s = 0; s < 3; ++s)
      pct.push_back(100.0 * res.evaluations[2].loads.hub[s].peak_to_peak / res.evaluations[0].loads.hub[s].peak_to_peak);
    return pct;
  };
  const auto scaled = run(hhc::control::KalmanNoise::later_study().scaled(3.20e-3));
  const auto raw = run(hhc::control::KalmanNoise::later_study());
  for (int s = 0; s < 3; ++s) EXPECT_LT(scaled[static_cast<std::size_t>(s)], 0.5) << "shear " << s;
  EXPECT_GT(raw[1], 2.0);
}

TEST(hhcClosedLoop, FixedGainQuasisteadyReducesShears) {
  // Section 9.2: fixed gain (T frozen at the 1/3-degree baseline matrix, Eqn 9.1 with the sign of
  // docs/hhc.md 4.3), soft-in-plane, mu = 0.3, quasisteady aerodynamics: "the peak-to-peak values
  // of the three shears were reduced smoothly to less than 2% of their baseline values within five
  // iterations". We obtain below 1% after ONE iteration and below 0.1% from the second; asserted:
  // the report's 2% at iteration 5, and our faster convergence (1% at iteration 1).
  const auto f = trimmed_soft_inplane(hhc::response::AeroModel::quasisteady, 0.3);
  NonlinearPlant plant(*f.rotor, f.trimmed, options(hhc::response::AeroModel::quasisteady, f.c));
  hhc::hhcloop::ClosedLoopOptions o;
  o.controller = hhc::hhcloop::ControllerKind::fixed_gain;
  o.iterations = 5;
  const auto res = hhc::hhcloop::run_closed_loop(plant, o);
  ASSERT_TRUE(res.converged) << res.diagnostics.failure;
  ASSERT_EQ(res.evaluations.size(), 6u);
  ASSERT_EQ(res.records.size(), 6u);
  EXPECT_EQ(res.evaluations[0].theta_deg.norm(), 0.0);  // iterations[0] is the baseline
  EXPECT_EQ(res.increments.size(), 6u);
  EXPECT_EQ(plant.responses(), 12);  // baseline + 6 increments + 5 iterations (baseline reused)
  for (int s = 0; s < 3; ++s) {
    const double base = res.evaluations[0].loads.hub[static_cast<std::size_t>(s)].peak_to_peak;
    ASSERT_GT(base, 0.0);
    EXPECT_LT(res.evaluations[1].loads.hub[static_cast<std::size_t>(s)].peak_to_peak, 0.01 * base) << s;
    EXPECT_LT(res.evaluations[5].loads.hub[static_cast<std::size_t>(s)].peak_to_peak, 0.02 * base) << s;
  }
}

// The plant's Floquet tracking (chapters X-XI) uses the linearization of PlantOptions, by default
// the full one (docs/stability.md), and gives the exponents RotorAnalysis::response gives for the
// same controls with the same linearization (one shared path, response::full_floquet).
TEST(hhcPlantStability, FloquetTrackingUsesTheChosenLinearization) {
  using hhc::response::AeroModel;
  using hhc::response::Linearization;
  const auto f = trimmed_soft_inplane(AeroModel::unsteady, 0.3);
  const Eigen::VectorXd theta = Eigen::VectorXd::Zero(6);
  EXPECT_EQ(hhc::hhcloop::PlantOptions{}.linearization, Linearization::full);
  for (const auto lin : {Linearization::full, Linearization::frozen_H}) {
    auto po = options(AeroModel::unsteady, f.c);
    po.linearization = lin;
    NonlinearPlant plant(*f.rotor, f.trimmed, po);
    const auto& e = plant.evaluate(theta);
    ASSERT_TRUE(e.converged);
    hhc::response::Controls ctl = f.trimmed;
    ctl.hhc = {};
    ctl.ibc.clear();
    ctl.hhc_frequency = e.trim.hhc_frequency;
    const auto rs = f.rotor->response(ctl, po.model, po.response, nullptr, lin);
    ASSERT_TRUE(rs.result.converged) << rs.result.failure;
    ASSERT_EQ(e.floquet.size(), rs.result.floquet.size());
    ASSERT_FALSE(e.floquet.empty());
    for (std::size_t i = 0; i < e.floquet.size(); ++i) {
      // Same model, controls and options from the same (cold) start: the same numbers.
      EXPECT_NEAR(e.floquet[i].real, rs.result.floquet[i].real, 1e-9) << i;
      EXPECT_NEAR(e.floquet[i].imag, rs.result.floquet[i].imag, 1e-9) << i;
      EXPECT_EQ(e.floquet[i].branch, rs.result.floquet[i].branch) << i;
    }
    if (lin == Linearization::full) {
      EXPECT_EQ(rs.linearization, Linearization::full);
    }
  }
}
