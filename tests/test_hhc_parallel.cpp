// The HHC plant on several threads (NonlinearPlant::begin_concurrent_floquet, docs/hhc.md
// "Threads"): with ResponseOptions::threads = 2 the full-linearization Floquet analysis of each
// evaluation runs beside the next responses, and every result -- transfer matrix, closed-loop
// commands and measurements, hub loads, Floquet exponents, response counts, failures -- is bitwise
// that of one thread. Soft-in-plane rotor, mu = 0.3, unsteady aerodynamics (the case with the full
// linearization), harmonic balance (fast) and once the quasilinearization.
#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <string>

#include "hhc/analysis/rotor_analysis.hpp"
#include "hhc/case.hpp"
#include "hhc/hhc/plant.hpp"
#include "hhc/trim/full_trim.hpp"

namespace {

using hhc::hhcloop::NonlinearPlant;
using hhc::hhcloop::PlantEvaluation;
using hhc::response::PeriodicSolver;

// Bitwise equality of two doubles (EXPECT_EQ would call -0 == 0 and fail on NaN == NaN).
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

::testing::AssertionResult same_matrix(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols())
    return ::testing::AssertionFailure() << "sizes " << a.rows() << "x" << a.cols() << " vs " << b.rows() << "x" << b.cols();
  for (Eigen::Index i = 0; i < a.size(); ++i)
    if (!same_bits(a.data()[i], b.data()[i]))
      return ::testing::AssertionFailure() << "entry " << i << ": " << a.data()[i] << " vs " << b.data()[i];
  return ::testing::AssertionSuccess();
}

void expect_same_harmonics(const hhc::hubloads::Harmonics& a, const hhc::hubloads::Harmonics& b) {
  EXPECT_TRUE(same_bits(a.mean, b.mean));
  EXPECT_TRUE(same_bits(a.nb_cos, b.nb_cos));
  EXPECT_TRUE(same_bits(a.nb_sin, b.nb_sin));
  EXPECT_TRUE(same_bits(a.peak_to_peak, b.peak_to_peak));
  EXPECT_TRUE(same_bits(a.peak_to_peak_total, b.peak_to_peak_total));
  ASSERT_EQ(a.cos.size(), b.cos.size());
  for (std::size_t k = 0; k < a.cos.size(); ++k) {
    EXPECT_TRUE(same_bits(a.cos[k], b.cos[k]));
    EXPECT_TRUE(same_bits(a.sin[k], b.sin[k]));
  }
}

// Everything an evaluation reports except its wall time.
void expect_same_evaluation(const PlantEvaluation& a, const PlantEvaluation& b, const std::string& where) {
  SCOPED_TRACE(where);
  EXPECT_EQ(a.converged, b.converged);
  EXPECT_TRUE(same_matrix(a.theta_deg, b.theta_deg));
  EXPECT_TRUE(same_matrix(a.Z, b.Z));
  EXPECT_EQ(a.response_iterations, b.response_iterations);
  for (std::size_t i = 0; i < 6; ++i) {
    expect_same_harmonics(a.loads.hub[i], b.loads.hub[i]);
    expect_same_harmonics(a.loads.root[i], b.loads.root[i]);
  }
  EXPECT_TRUE(same_bits(a.loads.CT, b.loads.CT));
  EXPECT_TRUE(same_bits(a.loads.CP, b.loads.CP));
  EXPECT_TRUE(same_bits(a.loads.CH, b.loads.CH));
  ASSERT_EQ(a.floquet.size(), b.floquet.size());
  for (std::size_t k = 0; k < a.floquet.size(); ++k) {
    EXPECT_TRUE(same_bits(a.floquet[k].real, b.floquet[k].real)) << "exponent " << k;
    EXPECT_TRUE(same_bits(a.floquet[k].imag, b.floquet[k].imag)) << "exponent " << k;
    EXPECT_EQ(a.floquet[k].branch, b.floquet[k].branch);
    EXPECT_EQ(a.floquet[k].mode, b.floquet[k].mode);
    EXPECT_TRUE(same_matrix(a.floquet[k].shape.real(), b.floquet[k].shape.real()));
    EXPECT_TRUE(same_matrix(a.floquet[k].shape.imag(), b.floquet[k].shape.imag()));
  }
  EXPECT_EQ(a.diagnostics.failure, b.diagnostics.failure);
}

struct TrimmedRotor {
  std::shared_ptr<const hhc::analysis::RotorAnalysis> rotor;
  hhc::response::Controls trimmed;
};

// The full trim at mu 0.3 with the unsteady model, by the given solver (once per solver).
const TrimmedRotor& trimmed(PeriodicSolver solver) {
  static std::shared_ptr<const hhc::analysis::RotorAnalysis> rotor = std::make_shared<const hhc::analysis::RotorAnalysis>(
      hhc::load_case(std::string(HHC_SOURCE_DIR) + "/cases/soft_inplane.toml"));
  static TrimmedRotor s[2];
  TrimmedRotor& out = s[solver == PeriodicSolver::harmonic_balance ? 1 : 0];
  if (!out.rotor) {
    hhc::trim::FullTrimOptions fo;
    fo.model.aero = hhc::response::AeroModel::unsteady;
    fo.response.solver = solver;
    const auto t = rotor->trim(hhc::analysis::TrimMethod::full, 0.3, fo);
    EXPECT_TRUE(t.converged) << t.failure;
    out.rotor = rotor;
    out.trimmed = rotor->controls(t);
  }
  return out;
}

hhc::hhcloop::PlantOptions options(PeriodicSolver solver, int threads) {
  hhc::hhcloop::PlantOptions po;
  po.model.aero = hhc::response::AeroModel::unsteady;
  po.response.harmonics = trimmed(solver).rotor->rotor_case().discretization.harmonics;
  po.response.solver = solver;
  po.response.threads = threads;
  return po;
}

void expect_same_history(const NonlinearPlant& a, const NonlinearPlant& b) {
  EXPECT_EQ(a.responses(), b.responses());
  ASSERT_EQ(a.history().size(), b.history().size());
  for (std::size_t i = 0; i < a.history().size(); ++i)
    expect_same_evaluation(a.history()[i], b.history()[i], "history " + std::to_string(i));
}

void expect_same_loop(const hhc::hhcloop::ClosedLoopResult& a, const hhc::hhcloop::ClosedLoopResult& b) {
  EXPECT_EQ(a.converged, b.converged);
  EXPECT_TRUE(same_matrix(a.T_initial, b.T_initial));
  EXPECT_TRUE(same_matrix(a.Z_baseline, b.Z_baseline));
  ASSERT_EQ(a.records.size(), b.records.size());
  for (std::size_t i = 0; i < a.records.size(); ++i) {
    SCOPED_TRACE("record " + std::to_string(i));
    EXPECT_TRUE(same_matrix(a.records[i].theta, b.records[i].theta));
    EXPECT_TRUE(same_matrix(a.records[i].Z, b.records[i].Z));
    EXPECT_TRUE(same_bits(a.records[i].cost, b.records[i].cost));
  }
  ASSERT_EQ(a.evaluations.size(), b.evaluations.size());
  for (std::size_t i = 0; i < a.evaluations.size(); ++i)
    expect_same_evaluation(a.evaluations[i], b.evaluations[i], "evaluation " + std::to_string(i));
  ASSERT_EQ(a.increments.size(), b.increments.size());
  for (std::size_t i = 0; i < a.increments.size(); ++i)
    expect_same_evaluation(a.increments[i], b.increments[i], "increment " + std::to_string(i));
}

// The hub-load percentages the benchmark and `hhcsim hhc` report: the last iterate's N_b/rev
// peak-to-peak of the three shears in percent of the baseline.
Eigen::VectorXd percentages(const hhc::hhcloop::ClosedLoopResult& r) {
  Eigen::VectorXd p(3);
  for (int k = 0; k < 3; ++k)
    p(k) = 100.0 * r.evaluations.back().loads.hub[static_cast<std::size_t>(k)].peak_to_peak /
           r.evaluations.front().loads.hub[static_cast<std::size_t>(k)].peak_to_peak;
  return p;
}

}  // namespace

TEST(hhcParallel, TransferMatrixIncrementsAndClosedLoopHarmonicBalance) {
  const TrimmedRotor& s = trimmed(PeriodicSolver::harmonic_balance);
  NonlinearPlant p1(*s.rotor, s.trimmed, options(PeriodicSolver::harmonic_balance, 1));
  NonlinearPlant p2(*s.rotor, s.trimmed, options(PeriodicSolver::harmonic_balance, 2));
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(6);
  // T by increments, the increments without their Floquet analysis (as run_closed_loop and the bench).
  const auto t1 = hhc::hhcloop::transfer_matrix_increments(p1, zero, 1.0 / 3.0, false);
  const auto t2 = hhc::hhcloop::transfer_matrix_increments(p2, zero, 1.0 / 3.0, false);
  ASSERT_TRUE(t1.converged) << t1.diagnostics.failure;
  ASSERT_TRUE(t2.converged) << t2.diagnostics.failure;
  EXPECT_GT(t1.T.cwiseAbs().maxCoeff(), 0.01);  // a real T (per degree), not zeros
  EXPECT_TRUE(same_matrix(t1.T, t2.T));
  EXPECT_TRUE(same_matrix(t1.Z_base, t2.Z_base));
  ASSERT_EQ(p1.history().size(), 7u);
  EXPECT_FALSE(p2.history()[0].floquet.empty());  // the baseline's concurrent analysis was written back
  EXPECT_TRUE(p2.history()[1].floquet.empty());   // the increments have none
  expect_same_history(p1, p2);

  // The closed loop given that T, on the same plants (warm-started from the last increment), as the
  // benchmark: baseline + 5 fixed-gain iterations, each with its Floquet analysis.
  hhc::hhcloop::ClosedLoopOptions lo;
  auto l1 = hhc::hhcloop::run_closed_loop(p1, lo, &t1.T);
  auto l2 = hhc::hhcloop::run_closed_loop(p2, lo, &t2.T);
  ASSERT_TRUE(l1.converged) << l1.diagnostics.failure;
  ASSERT_TRUE(l2.converged) << l2.diagnostics.failure;
  ASSERT_EQ(l1.evaluations.size(), 6u);
  for (const auto& e : l2.evaluations) EXPECT_FALSE(e.floquet.empty());
  expect_same_loop(l1, l2);
  expect_same_history(p1, p2);
  const Eigen::VectorXd pct1 = percentages(l1), pct2 = percentages(l2);
  EXPECT_LT(pct1.maxCoeff(), 1.0);  // the fixed-gain loop removes the 4/rev shears
  EXPECT_TRUE(same_matrix(pct1, pct2));

  // A step to another trim (cold start) and two more iterations (continue_loop, section 9.4).
  p1.set_trim(s.trimmed);
  p2.set_trim(s.trimmed);
  std::vector<PlantEvaluation> e1, e2;
  const auto c1 = hhc::hhcloop::continue_loop(p1, l1.setup, l1.records.back().theta, 2, &e1);
  const auto c2 = hhc::hhcloop::continue_loop(p2, l2.setup, l2.records.back().theta, 2, &e2);
  ASSERT_TRUE(c1.converged) << c1.diagnostics.failure;
  ASSERT_TRUE(c2.converged) << c2.diagnostics.failure;
  ASSERT_EQ(e1.size(), e2.size());
  ASSERT_EQ(e1.size(), 3u);
  for (std::size_t i = 0; i < e1.size(); ++i) {
    EXPECT_FALSE(e2[i].floquet.empty());
    expect_same_evaluation(e1[i], e2[i], "continued " + std::to_string(i));
  }
  expect_same_history(p1, p2);
}

TEST(hhcParallel, ClosedLoopWithIncrementsAndSweepsHarmonicBalance) {
  // run_closed_loop with its own increments (hhcsim hhc --transfer increments): the baseline's
  // analysis beside the increments, then the iterates'.
  const TrimmedRotor& s = trimmed(PeriodicSolver::harmonic_balance);
  NonlinearPlant p1(*s.rotor, s.trimmed, options(PeriodicSolver::harmonic_balance, 1));
  NonlinearPlant p2(*s.rotor, s.trimmed, options(PeriodicSolver::harmonic_balance, 2));
  hhc::hhcloop::ClosedLoopOptions lo;
  lo.controller = hhc::hhcloop::ControllerKind::deterministic;
  lo.iterations = 3;
  lo.noise_in_report_units = true;
  const auto l1 = hhc::hhcloop::run_closed_loop(p1, lo);
  const auto l2 = hhc::hhcloop::run_closed_loop(p2, lo);
  ASSERT_TRUE(l1.converged) << l1.diagnostics.failure;
  ASSERT_TRUE(l2.converged) << l2.diagnostics.failure;
  ASSERT_EQ(l1.increments.size(), 6u);
  EXPECT_FALSE(l2.evaluations.front().floquet.empty());
  expect_same_loop(l1, l2);
  expect_same_history(p1, p2);
  EXPECT_TRUE(same_bits(l1.noise_scale, l2.noise_scale));

  // The open-loop studies of chapter VIII on the same plants: central differences and a phase sweep.
  const auto c1 = hhc::hhcloop::transfer_matrix_central(p1, Eigen::VectorXd::Zero(6), 0.02);
  const auto c2 = hhc::hhcloop::transfer_matrix_central(p2, Eigen::VectorXd::Zero(6), 0.02);
  ASSERT_TRUE(c1.converged) << c1.diagnostics.failure;
  ASSERT_TRUE(c2.converged) << c2.diagnostics.failure;
  EXPECT_TRUE(same_matrix(c1.T, c2.T));
  const auto s1 = hhc::hhcloop::phase_sweep(p1, 2, 1.0 / 3.0, {0.0, 90.0, 180.0});
  const auto s2 = hhc::hhcloop::phase_sweep(p2, 2, 1.0 / 3.0, {0.0, 90.0, 180.0});
  ASSERT_TRUE(s1.converged && s2.converged);
  ASSERT_EQ(s1.points.size(), s2.points.size());
  for (std::size_t i = 0; i < s1.points.size(); ++i) {
    EXPECT_FALSE(s2.points[i].eval.floquet.empty());
    expect_same_evaluation(s1.points[i].eval, s2.points[i].eval, "phase " + std::to_string(i));
  }
  expect_same_history(p1, p2);
}

TEST(hhcParallel, FailedConcurrentAnalysisEndsTheLoopAsSerially) {
  // A Floquet analysis that fails (CVODE with zero tolerances: the harmonic-balance response's
  // next_rtol is rtol_min) makes its evaluation not converged in the serial run, which then stops;
  // run concurrently, the failure is found after later responses ran and is rolled back to the
  // same result: the same diagnostics, responses() and history().
  const TrimmedRotor& s = trimmed(PeriodicSolver::harmonic_balance);
  auto failing = [](int threads) {
    auto po = options(PeriodicSolver::harmonic_balance, threads);
    po.response.augmented_integrator = hhc::response::ResponseOptions::AugmentedIntegrator::cvode;
    po.response.rtol_min = 0.0;
    return po;
  };
  NonlinearPlant p1(*s.rotor, s.trimmed, failing(1));
  NonlinearPlant p2(*s.rotor, s.trimmed, failing(2));
  // The increments' baseline: its analysis fails while the increments run.
  const auto t1 = hhc::hhcloop::transfer_matrix_increments(p1, Eigen::VectorXd::Zero(6), 1.0 / 3.0, false);
  const auto t2 = hhc::hhcloop::transfer_matrix_increments(p2, Eigen::VectorXd::Zero(6), 1.0 / 3.0, false);
  EXPECT_FALSE(t1.converged);
  EXPECT_FALSE(t2.converged);
  EXPECT_NE(t1.diagnostics.failure.find("CVODE"), std::string::npos) << t1.diagnostics.failure;
  EXPECT_EQ(t1.diagnostics.failure, t2.diagnostics.failure);
  EXPECT_TRUE(same_matrix(t1.diagnostics.theta_deg, t2.diagnostics.theta_deg));
  EXPECT_EQ(p1.responses(), 1);
  expect_same_history(p1, p2);
  // The closed loop given a T: the baseline fails.
  const Eigen::MatrixXd T = Eigen::MatrixXd::Identity(6, 6);
  const auto l1 = hhc::hhcloop::run_closed_loop(p1, hhc::hhcloop::ClosedLoopOptions{}, &T);
  const auto l2 = hhc::hhcloop::run_closed_loop(p2, hhc::hhcloop::ClosedLoopOptions{}, &T);
  EXPECT_FALSE(l1.converged);
  EXPECT_EQ(l1.diagnostics.failure, l2.diagnostics.failure);
  expect_same_loop(l1, l2);
  expect_same_history(p1, p2);
  // After a failure the threaded plant goes on as the serial one: the same next response.
  p1.set_floquet(false);
  p2.set_floquet(false);
  expect_same_evaluation(p1.evaluate(Eigen::VectorXd::Zero(6)), p2.evaluate(Eigen::VectorXd::Zero(6)), "after");
}

TEST(hhcParallel, TransferMatrixIncrementsQuasilinearization) {
  // The report's solver once: T by increments (the baseline's full-linearization analysis beside the
  // increments) and two closed-loop iterations.
  const TrimmedRotor& s = trimmed(PeriodicSolver::quasilinearization);
  NonlinearPlant p1(*s.rotor, s.trimmed, options(PeriodicSolver::quasilinearization, 1));
  NonlinearPlant p2(*s.rotor, s.trimmed, options(PeriodicSolver::quasilinearization, 2));
  hhc::hhcloop::ClosedLoopOptions lo;
  lo.iterations = 2;
  const auto l1 = hhc::hhcloop::run_closed_loop(p1, lo);
  const auto l2 = hhc::hhcloop::run_closed_loop(p2, lo);
  ASSERT_TRUE(l1.converged) << l1.diagnostics.failure;
  ASSERT_TRUE(l2.converged) << l2.diagnostics.failure;
  expect_same_loop(l1, l2);
  expect_same_history(p1, p2);
  EXPECT_TRUE(same_matrix(percentages(l1), percentages(l2)));
}
