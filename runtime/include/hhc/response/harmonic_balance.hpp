// Forward flight: the periodic response by harmonic balance (an alternative to the report's
// quasilinearization of periodic.hpp, same equations, same truncation to NH harmonics).
//
// Unknowns: the Fourier coefficients Y (m x (2 NH + 1)) of the generalized coordinates. At Nc uniform
// collocation azimuths psi_j the residual R(y, y*, y**; psi_j) of BladeModel::evaluate is sampled and
// projected on the constant and the NH harmonics (discrete Fourier transform: the Galerkin equations
// with Nc-point quadrature). The unsteady quantity H of each station is a function of Y through the
// downwash Q: its Nc samples are fitted with NH harmonics and filtered by the augmented-state transfer
// H/Q of Eqns 4.56-4.66 (h_over_q; the typical section uses the same at its station, and Q_TS the fit
// of the downwash). Newton with the analytic Jacobian: dR/dY from R_y, R_y*, R_y** at each azimuth,
// plus dR/dH dH/dY through the parameter Jacobians (R_H, R_TS and Q_y, Q_y*, Q_y**), so that the
// convergence is quadratic. Floquet exponents from the frozen-H linearization about the converged
// response (as the quasilinearization's), its monodromy by the Magnus integrator of
// floquet_integrator.hpp on the tabulated B(psi). docs/response.md describes both solvers.
#pragma once

#include <memory>

#include "hhc/response/periodic.hpp"

namespace hhc::response {

namespace detail {
struct Collocation;  // src/response/harmonic_balance.cpp
}

// Called by solve_periodic when options.solver == PeriodicSolver::harmonic_balance.
ResponseResult solve_harmonic_balance(const BladeModel& model, const Controls& controls, const ResponseOptions& options,
                                      const std::vector<std::string>& labels, const FourierSeries* initial = nullptr,
                                      const std::vector<double>& weights = {});

// Collocation azimuths used for NH harmonics when options.collocation is 0.
int default_collocation_points(int harmonics);

// The harmonic-balance equations of one model as a function of the harmonics Y (m x (2 NH + 1)) and
// the controls, for sensitivities (the trim's Newton, docs/trim.md): Rc(Y; controls), the Nc-point
// projection of the residual of BladeModel::evaluate on the constant and NH harmonics, with the H
// implied by Y (unsteady: the downwash samples of Y -- Q does not depend on H -- fitted and filtered
// by Eqns 4.56-4.66, then the residual with that H: exact, no predictor), and on request the
// Jacobian dRc/dY (the analytic Newton matrix of solve_harmonic_balance, m (2 NH + 1) square,
// Y vectorized column-major). Rc vanishes at a converged solve_harmonic_balance solution (to its
// tolerance). Quasisteady and unsteady models; the typical section's H_TS, Q_TS are not a closed
// function of Y here (std::invalid_argument).
class HarmonicBalanceEquations {
 public:
  // threads: the collocation azimuths' evaluations on that many threads (hhc/parallel.hpp; the
  // same bits for every count).
  HarmonicBalanceEquations(const BladeModel& model, int harmonics, int collocation = 0, int threads = 1);
  ~HarmonicBalanceEquations();
  HarmonicBalanceEquations(const HarmonicBalanceEquations&) = delete;
  HarmonicBalanceEquations& operator=(const HarmonicBalanceEquations&) = delete;
  // Rc (m x (2 NH + 1)); jacobian: dRc/dY.
  Eigen::MatrixXd residual(const Eigen::MatrixXd& Y, const Controls& controls, Eigen::MatrixXd* jacobian = nullptr);
  long model_evaluations() const;  // BladeModel::evaluate calls so far

 private:
  std::unique_ptr<detail::Collocation> col_;
};

}  // namespace hhc::response
