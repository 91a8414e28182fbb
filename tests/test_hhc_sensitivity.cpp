// Exact HHC transfer matrix from the sensitivity of the periodic solution (issue 7):
// parameter Jacobians of BladeModel::evaluate against finite differences, and the exact T of the
// quasisteady soft-in-plane blade at mu = 0.3 against central differences of the converged
// nonlinear response.
#include <gtest/gtest.h>

#include <cmath>

#include "hhc/analysis/rotor_analysis.hpp"
#include "hhc/case.hpp"
#include "hhc/hhc/plant.hpp"
#include "hhc/response/sensitivity.hpp"

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

struct BladeSetup {
  std::shared_ptr<const hhc::analysis::RotorAnalysis> rotor;
  hhc::Case c;  // the tuned case
  hhc::response::Controls ctl;
};

// Given controls (no trim): theta0 8 deg, theta1s -5, theta1c 1.5, lambda 0.02, mu 0.3.
BladeSetup setup() {
  BladeSetup s;
  s.rotor = std::make_shared<const hhc::analysis::RotorAnalysis>(
      hhc::load_case(std::string(HHC_SOURCE_DIR) + "/cases/soft_inplane.toml"));
  s.c = s.rotor->rotor_case();
  s.ctl.mu = 0.3;
  s.ctl.lambda = 0.02;
  s.ctl.theta0 = 8.0 * kDeg;
  s.ctl.theta1s = -5.0 * kDeg;
  s.ctl.theta1c = 1.5 * kDeg;
  s.ctl.hhc_frequency = 4.0;
  return s;
}

// R_theta [s; s*; s**] against central differences of R in each HHC component, and (unsteady)
// R_H and Q_y, Q_theta against central differences in H and y.
void check_parameter_jacobians(hhc::response::AeroModel aero) {
  const BladeSetup s = setup();
  hhc::response::ModelOptions mo;
  mo.aero = aero;
  const auto mm = s.rotor->model(s.ctl.theta0, mo);
  const hhc::response::BladeModel& model = *mm.model;
  const int m = model.modes(), ns = static_cast<int>(model.stations().size());
  Eigen::VectorXd y = Eigen::VectorXd::LinSpaced(m, 0.01, -0.02), yd = Eigen::VectorXd::LinSpaced(m, -0.005, 0.01),
                  ydd = Eigen::VectorXd::LinSpaced(m, 0.002, -0.003);
  const double psi = 0.7;
  std::vector<double> H;
  if (aero == hhc::response::AeroModel::unsteady)
    for (int n = 0; n < ns; ++n) H.push_back(0.01 * std::sin(0.3 * n));
  hhc::response::Evaluation ev, ep, em;
  hhc::response::ParameterJacobians pj;
  model.evaluate(y, yd, ydd, psi, s.ctl, H, true, ev, 0.0, &pj);
  // The new overload leaves R and its Jacobians unchanged.
  hhc::response::Evaluation e0;
  model.evaluate(y, yd, ydd, psi, s.ctl, H, true, e0);
  EXPECT_EQ((ev.R - e0.R).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((ev.R_y - e0.R_y).cwiseAbs().maxCoeff(), 0.0);
  const auto inputs = hhc::response::hhc_input_derivatives(4.0, 1.0);
  // Central-difference step 1e-5 rad: truncation ~ h^2 R''' ~ 1e-10 relative, roundoff
  // ~ 1e-16 |R| / h ~ 1e-11; a 1e-7 relative bound (of the column scale) leaves a wide margin.
  const double h = 1e-5;
  for (int k = 0; k < 6; ++k) {
    const auto p = inputs[static_cast<std::size_t>(k)](psi);
    const Eigen::VectorXd an = pj.R_theta * Eigen::Vector3d(p.theta, p.dtheta, p.ddtheta);
    hhc::response::Controls cp = s.ctl, cm = s.ctl;
    double* comp_p[6] = {&cp.hhc.theta_0s, &cp.hhc.theta_0c, &cp.hhc.theta_cs, &cp.hhc.theta_cc, &cp.hhc.theta_ss, &cp.hhc.theta_sc};
    double* comp_m[6] = {&cm.hhc.theta_0s, &cm.hhc.theta_0c, &cm.hhc.theta_cs, &cm.hhc.theta_cc, &cm.hhc.theta_ss, &cm.hhc.theta_sc};
    *comp_p[k] += h;
    *comp_m[k] -= h;
    model.evaluate(y, yd, ydd, psi, cp, H, false, ep);
    model.evaluate(y, yd, ydd, psi, cm, H, false, em);
    const Eigen::VectorXd fd = (ep.R - em.R) / (2 * h);
    EXPECT_LT((an - fd).cwiseAbs().maxCoeff(), 1e-7 * std::max(1.0, fd.cwiseAbs().maxCoeff())) << "input " << k;
    if (aero == hhc::response::AeroModel::unsteady) {
      Eigen::VectorXd qfd(ns);
      for (int n = 0; n < ns; ++n)
        qfd(n) = (ep.stations[static_cast<std::size_t>(n)].Q - em.stations[static_cast<std::size_t>(n)].Q) / (2 * h);
      const Eigen::VectorXd qan = pj.Q_theta * Eigen::Vector3d(p.theta, p.dtheta, p.ddtheta);
      EXPECT_LT((qan - qfd).cwiseAbs().maxCoeff(), 1e-7 * std::max(1.0, qfd.cwiseAbs().maxCoeff())) << "Q, input " << k;
    }
  }
  if (aero != hhc::response::AeroModel::unsteady) return;
  for (int n = 0; n < ns; n += 7) {  // R_H: the loads are affine in H, so the difference is exact up to roundoff
    std::vector<double> Hp = H, Hm = H;
    Hp[static_cast<std::size_t>(n)] += h;
    Hm[static_cast<std::size_t>(n)] -= h;
    model.evaluate(y, yd, ydd, psi, s.ctl, Hp, false, ep);
    model.evaluate(y, yd, ydd, psi, s.ctl, Hm, false, em);
    const Eigen::VectorXd fd = (ep.R - em.R) / (2 * h);
    EXPECT_LT((pj.R_H.col(n) - fd).cwiseAbs().maxCoeff(), 1e-7 * std::max(1.0, fd.cwiseAbs().maxCoeff())) << "station " << n;
  }
  for (int j = 0; j < m; ++j) {  // Q_y, Q_y*, Q_y**
    Eigen::VectorXd* args[3] = {&y, &yd, &ydd};
    const Eigen::MatrixXd* an[3] = {&pj.Q_y, &pj.Q_yd, &pj.Q_ydd};
    for (int a = 0; a < 3; ++a) {
      Eigen::VectorXd& x = *args[a];
      const double x0 = x(j);
      x(j) = x0 + h;
      model.evaluate(y, yd, ydd, psi, s.ctl, H, false, ep);
      x(j) = x0 - h;
      model.evaluate(y, yd, ydd, psi, s.ctl, H, false, em);
      x(j) = x0;
      Eigen::VectorXd fd(ns);
      for (int n = 0; n < ns; ++n)
        fd(n) = (ep.stations[static_cast<std::size_t>(n)].Q - em.stations[static_cast<std::size_t>(n)].Q) / (2 * h);
      EXPECT_LT((an[a]->col(j) - fd).cwiseAbs().maxCoeff(), 1e-7 * std::max(1.0, fd.cwiseAbs().maxCoeff()))
          << "mode " << j << " arg " << a;
    }
  }
}

TEST(HhcSensitivity, ParameterJacobiansQuasisteady) { check_parameter_jacobians(hhc::response::AeroModel::quasisteady); }
TEST(HhcSensitivity, ParameterJacobiansUnsteady) { check_parameter_jacobians(hhc::response::AeroModel::unsteady); }

struct Comparison {
  double exact_vs_cd1 = 0, exact_vs_cd2 = 0, cd2_vs_cd1 = 0, z_base_rel = 0;
  int solves = 0;
};

// Exact T against central differences with h = 0.01 and 0.02 deg of the converged nonlinear response.
Comparison compare(int harmonics, int tabulate, int samples) {
  const BladeSetup s = setup();
  hhc::hhcloop::PlantOptions po;
  po.model.aero = hhc::response::AeroModel::quasisteady;
  po.response.harmonics = harmonics;
  po.response.tabulate = tabulate;
  po.response.azimuth_samples = samples;
  // Tight response tolerance so that the central differences resolve the derivative: N_c = 1e-10
  // (Eqn 3.38, on y entries of O(1e-2)) over 2h = 0.02 deg is ~1e-8 per degree, 5e-7 of max|T|.
  po.response.tolerance = 1e-10;
  po.response.floquet = false;
  hhc::hhcloop::NonlinearPlant plant(*s.rotor, s.ctl, po);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(6);
  hhc::hhcloop::ExactTransferInfo info;
  const auto ex = hhc::hhcloop::transfer_matrix_exact(plant, zero, 1e-3, &info);
  const auto cd1 = hhc::hhcloop::transfer_matrix_central(plant, zero, 0.01);
  const auto cd2 = hhc::hhcloop::transfer_matrix_central(plant, zero, 0.02);
  const double scale = ex.T.cwiseAbs().maxCoeff();
  EXPECT_GT(scale, 0.0);
  Comparison c;
  c.exact_vs_cd1 = (ex.T - cd1.T).cwiseAbs().maxCoeff() / scale;
  c.exact_vs_cd2 = (ex.T - cd2.T).cwiseAbs().maxCoeff() / scale;
  c.cd2_vs_cd1 = (cd2.T - cd1.T).cwiseAbs().maxCoeff() / scale;
  c.z_base_rel = (ex.Z_base - cd1.Z_base).cwiseAbs().maxCoeff() / cd1.Z_base.cwiseAbs().maxCoeff();
  c.solves = info.sensitivity_iterations;
  std::cout << "NH " << harmonics << ": max|T| " << scale << ", exact vs CD(0.01) " << c.exact_vs_cd1
            << ", exact vs CD(0.02) " << c.exact_vs_cd2 << ", CD(0.02) vs CD(0.01) " << c.cd2_vs_cd1
            << ", Z_base " << c.z_base_rel << ", sensitivity " << info.sensitivity_s << " s\n";
  return c;
}

// Resolved discretization (12 harmonics, B tabulated at 129 azimuths, 96 samples): the only
// difference left is the O(h^2) error of the central differences. Measured: exact vs CD(0.01)
// 1.24e-7 of max|T|; the Richardson estimate of the CD(0.01) error, |CD(0.02) - CD(0.01)| / 3, is
// 1.2e-7. Tolerance 5e-7: the CD(0.01) error estimate (1.2e-7) plus the response-tolerance term
// (5e-7 for h = 0.02 deg, half that for 0.01) -- the exact T must agree to the accuracy the
// central differences can certify.
TEST(HhcSensitivity, ExactTransferMatchesCentralDifferencesResolved) {
  const Comparison c = compare(12, 129, 96);
  EXPECT_EQ(c.solves, 1);  // quasisteady: one linear periodic solve for all six inputs
  EXPECT_LT(c.exact_vs_cd1, 5e-7);
  // CD(0.02) differs from the exact T by its own O(h^2) error, ~4x that of CD(0.01).
  EXPECT_LT(c.exact_vs_cd2, c.cd2_vs_cd1 + 5e-7);
  // Both base responses converged to N_c = 1e-10 from different starts (measured 6e-11 .. 1e-7 over NH = 5 .. 12).
  EXPECT_LT(c.z_base_rel, 1e-6);
}

// The case's own discretization (5 harmonics, as the CLI): the exact T is the derivative of the
// periodic solution of the linearized equations, whereas the nonlinear response is a fixed point of
// the 5-harmonic truncated quasilinearization, whose derivative differs by the (small) Fourier
// truncation error. Measured: exact vs CD(0.01) 1.77e-5 of max|T| at NH = 5, 2.1e-6 at NH = 8,
// 1.2e-7 at NH = 12 (the CD error floor): the difference is the truncation, not the
// sensitivity. Tolerance 3e-5 = the measured NH = 5 truncation effect with a margin of 1.7; it is
// still 100x below the 1/3-degree increments' nonlinearity (0.34% of max|T|, docs/validation-hhc.md).
TEST(HhcSensitivity, ExactTransferMatchesCentralDifferencesCaseHarmonics) {
  const BladeSetup s = setup();
  const Comparison c = compare(s.c.discretization.harmonics, 65, 48);
  EXPECT_LT(c.exact_vs_cd1, 3e-5);
  EXPECT_GT(c.exact_vs_cd1, c.cd2_vs_cd1);  // the truncation term dominates the CD error here
}

}  // namespace
