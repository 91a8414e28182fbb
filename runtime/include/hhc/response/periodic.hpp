// Forward flight: periodic response by quasilinearization and Floquet stability (section 3.4).
//
// Each iteration linearizes q* = F(q; psi) (Eqn 3.24, q = [y; y*]) about the current iterate
// (3.26-3.31): q* = B(psi) q + f(psi). The transition matrix of the homogeneous system (3.32) and the
// particular solution from q(0) = 0 are integrated together over one period with SUNDIALS CVODE;
// the periodicity condition (3.33) gives q(0); the new iterate is sampled and stored as a Fourier
// series (constant and NH harmonics). Convergence by the norm of Eqn 3.38 (or the report's older
// sum criterion 3.35-3.37). Floquet exponents (3.34) come from the transition matrix of the last
// linearization, with the frequency branch resolved against the psi-averaged system.
#pragma once

#include <string>
#include <vector>

#include "hhc/response/fourier.hpp"
#include "hhc/response/model.hpp"

namespace hhc::response {

enum class JacobianMode { analytic, fd };
enum class Convergence { norm, sum };
// quasilinearization: the report's iteration (section 3.4, this file); harmonic_balance: Newton on
// the Fourier coefficients (harmonic_balance.hpp).
enum class PeriodicSolver { quasilinearization, harmonic_balance };
const char* to_string(PeriodicSolver s);
// The inverse of to_string ("quasilinearization" | "harmonic-balance"); std::invalid_argument otherwise.
PeriodicSolver parse_periodic_solver(const std::string& name);

struct ResponseOptions {
  int harmonics = 5;           // NH (section 3.4.1)
  int azimuth_samples = 48;    // samples per period for the Fourier fit of each iterate
  double tolerance = 1e-6;     // N_c of Eqn 3.38
  Convergence convergence = Convergence::norm;
  double delta = 0.5;          // DELTA of Eqn 3.36 (percent), for Convergence::sum
  int max_iterations = 40;
  JacobianMode jacobian = JacobianMode::analytic;
  double fd_step = 1e-6;       // relative step of the central differences (JacobianMode::fd)
  // Integration tolerance of each iteration's period, tightened with the norm (section 3.4.2): CVODE's
  // relative tolerance, or the bound on DOP853's estimated error (period_integrator).
  double rtol_start = 1e-6, rtol_min = 1e-11;
  bool floquet = true;
  // B(psi), f(psi) tabulated at this many uniform azimuths per iteration and taken from their
  // trigonometric interpolant inside the integrator (odd; 0: evaluate the model at every CVODE step).
  int tabulate = 65;
  // The period of each quasilinearization iteration (the transition matrix and the particular
  // solution together, 3.29-3.33) with a table: dop853 (the default) = DOP853 in uniform steps on the
  // locally interpolated table (LocalTrigGrid), the step count from step doubling so that the
  // estimated error at the period end is below the iteration's rtol (affine_period_dop853,
  // floquet_integrator.hpp); cvode = CVODE Adams at relative tolerance rtol (absolute 1e-3 rtol) on
  // the series, the integrator of sessions 1-11, kept as the reference. Without a table (tabulate = 0)
  // always CVODE, which then evaluates the model at its own steps.
  enum class PeriodIntegrator { dop853, cvode } period_integrator = PeriodIntegrator::dop853;
  // Within an iteration the unsteady loads use H_f + h_predictor (Q - Q_f) (the same fixed point
  // as frozen H, faster convergence); Floquet always uses the frozen-H linearization.
  double h_predictor = 0.5;
  PeriodicSolver solver = PeriodicSolver::quasilinearization;
  // Harmonic balance: collocation azimuths per period (> 2 NH; 0: default_collocation_points(NH)),
  // and the bound on the Richardson error estimate of the Magnus monodromy (floquet_integrator.hpp),
  // relative to its largest entry, for the Floquet exponents.
  int collocation = 0;
  double floquet_tolerance = 1e-8;
  // Transition matrix of the full linearization (augmented.hpp): structured = Lawson RK4 with the
  // constant part exact (the aerodynamic states' 2 x 2 blocks of 4.21 and the psi-averaged
  // structural block; floquet_integrator.hpp), accepted when the Richardson estimate of its
  // extrapolated monodromy is below augmented_tolerance (relative to the largest entry); cvode =
  // CVODE Adams on the same right-hand side at the quasilinearization's last tolerance, kept as the
  // reference (docs/response.md); lawson8 (the default) = Lawson-DOP853 (order 8) on the same split,
  // accepted when the step-doubling estimate of its monodromy's error is below augmented_tolerance
  // (floquet_integrator.hpp): fewer products N X than Lawson RK4 on the six cases at mu 0.1-0.4. The
  // structured integrators integrate the tabulated blocks locally interpolated (LocalTrigGrid).
  enum class AugmentedIntegrator { structured, cvode, lawson8 } augmented_integrator = AugmentedIntegrator::lawson8;
  double augmented_tolerance = 1e-7;
  // lawson8: the coarse pass of each step-doubling pair on this many random-sign columns
  // (MonodromyOptions::sketch_columns; the fine pass is returned), or 0: the whole coarse pass and the
  // extrapolated pair (the integrator of sessions 9-10).
  int augmented_sketch = 8;
  // Threads inside one analysis (hhc/parallel.hpp): the independent model evaluations and column
  // blocks of the solvers, the Floquet analyses and the hub loads. The results are bitwise those of
  // one thread for every count (tests/test_parallel.cpp); 1 = serial (the library's default, and the
  // setting inside the jobs of `hhcsim run --jobs N > 1`; the CLI's default is the machine's cores).
  int threads = 1;
  bool verbose = false;
};

struct FloquetExponent {
  double real = 0.0, imag = 0.0;  // per rev
  double multiplier_abs = 0.0, multiplier_arg = 0.0;
  // Identification (branches.hpp, docs/stability.md section 5): the vacuum mode (1-based) this
  // exponent is assigned to by participation (each mode receives one conjugate pair), its dominant
  // motion, and the branch name unique within the analysis ("flap 2": the second flap mode).
  int mode = 0;
  std::string dominant;           // flap | lag | torsion
  std::string branch;
  // Displacement part of the eigenvector (dy, one per mode; unit norm), for tracking by MAC.
  Eigen::VectorXcd shape;
};

struct IterationRecord {
  double norm = 0.0;  // Eqn 3.38: change of the harmonic magnitudes from the previous iterate
  double sum_change_percent = 0.0;  // Eqn 3.36
  double rtol = 0.0;  // quasilinearization: the integration tolerance of the iteration
  long period_steps = 0;  // quasilinearization with the DOP853 period: its steps, all passes
  double residual = 0.0;  // harmonic balance: max |harmonic of R| before the Newton step
};

struct ResponseResult {
  bool converged = false;
  int iterations = 0;
  std::vector<IterationRecord> history;
  FourierSeries y;                 // generalized coordinates, m x (2 NH + 1)
  FourierSeries H;                 // unsteady quantity per station (unsteady model)
  FourierSeries Q;                 // 3/4-chord downwash per station of the previous iterate
  FourierSeries H_TS;              // [H_TS; Q_TS] (typical-section model)
  Eigen::MatrixXd transition;      // Phi(2 pi) of the last linearization
  std::vector<FloquetExponent> floquet;
  double time_total_s = 0.0, time_jacobian_s = 0.0;
  long rhs_evaluations = 0;
  long model_evaluations = 0;      // BladeModel::evaluate calls (harmonic balance)
  int floquet_steps = 0;           // Magnus steps of the accepted monodromy (harmonic balance)
  double floquet_error_estimate = 0.0;
  std::string failure;             // why it did not converge
};

// The CVODE relative tolerance the next quasilinearization iteration uses: 0.01 x the last iterate's
// change norm, never looser than now nor tighter than options.rtol_min (section 3.4.2); rtol_min
// before the first iteration and after harmonic balance (which records no integration tolerance). The Floquet pass about a converged iterate uses it too.
double next_rtol(const ResponseResult& result, const ResponseOptions& options);

// Mode labels (dominant motion of each mode of the modal basis) and generalized stiffnesses (the
// weights that make eigenvector components comparable), for the Floquet table.
std::vector<std::string> mode_labels(const structure::ModeSet& modes);
std::vector<double> mode_weights(const structure::ModeSet& modes);
// Index (0-based) of the generalized coordinate with the largest weighted displacement amplitude in
// a first-order-state eigenvector [y; y*] (m = number of modes).
int dominant_coordinate(const Eigen::VectorXcd& eigenvector, int m, const std::vector<double>& weights);

ResponseResult solve_periodic(const BladeModel& model, const Controls& controls, const ResponseOptions& options,
                              const std::vector<std::string>& labels, const FourierSeries* initial = nullptr,
                              const std::vector<double>& weights = {});

// Floquet exponents of a transition matrix with branches resolved against the eigenvalues of the
// averaged system Bbar (psi-mean of B: the imaginary part, ambiguous by integers, is put on the
// branch of the averaged-system eigenvalue whose multiplier is closest) and identified by
// participation (label_exponents with no aerodynamic states: one conjugate pair per vacuum mode).
// weights: unused since the identification by participation (scale-free); kept for the callers.
std::vector<FloquetExponent> floquet_exponents(const Eigen::MatrixXd& Phi, const Eigen::MatrixXd& Bbar,
                                               const std::vector<std::string>& labels,
                                               const std::vector<double>& weights = {});

// The frozen-H Floquet analysis about a converged response (y; H per station for the unsteady
// model, H_TS for the typical section; nullptr or empty otherwise), without solving the response
// again: B(psi) tabulated at max(opt.tabulate, 4 NH + 1) azimuths, the monodromy by Magnus 4 to
// opt.floquet_tolerance (floquet_integrator.hpp; as the harmonic-balance solver's Floquet pass),
// floquet_exponents. Returns false with `failure` set when the Magnus estimate stays above the
// tolerance.
struct FrozenFloquet {
  Eigen::MatrixXd transition;
  std::vector<FloquetExponent> floquet;
  int steps = 0;
  double error_estimate = 0.0;
  int linearizations = 0;        // B(psi) evaluations of the table
  double time_linearize_s = 0.0;  // their time
  std::string failure;
};
bool frozen_floquet(const BladeModel& model, const Controls& c, const FourierSeries& y, const FourierSeries* H,
                    const FourierSeries* H_TS, const ResponseOptions& opt, const std::vector<std::string>& labels,
                    FrozenFloquet& out);

// Evaluate B(psi) and f(psi) of the linearization about the iterate y (for tests and hover).
// H: per-station H (frozen-H linearization) or [H; Q_f] stacked (2 x stations rows) to apply the
// H predictor with gain h_predictor.
void linearize(const BladeModel& model, const Controls& c, const FourierSeries& y, const FourierSeries* H,
               const FourierSeries* H_TS, double psi, JacobianMode mode, double fd_step, Eigen::MatrixXd& B,
               Eigen::VectorXd& f, double h_predictor = 0.0);

}  // namespace hhc::response
