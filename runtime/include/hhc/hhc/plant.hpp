// HHC on the nonlinear aeroelastic model (report chapters VIII-XI): the plant theta -> Z that
// runs a converged periodic response (quasilinearization, section 3.4) with the commanded HHC pitch
// and measures the N_b/rev hub-load harmonics (Chapter V), the open-loop studies of chapter VIII
// (transfer matrix, phase sweeps, linearity) and the closed loop of chapters IX-XI on top of
// hhc::control (HhcLoop, identifiers, controllers). docs/hhc.md "Closed loop on the nonlinear
// model" and docs/validation-hhc.md describe conventions and results.
//
// Conventions (fixed here, used by the CLI and the tests):
//  - theta: the 6-vector of Eqn 6.92 [theta_0s, theta_0c, theta_cs, theta_cc, theta_ss, theta_sc]
//    of the sine/cosine input 6.88, in DEGREES (the report quotes HHC angles and increments in
//    degrees; T is therefore per degree).
//  - Z (Objective::shears): Eqn 6.93 [s_vt_s4, s_vt_c4, s_lt_s4, s_lt_c4, s_ln_s4, s_ln_c4]: the
//    sine and cosine N_b/rev harmonics (5.55-5.56) of the vertical, lateral and longitudinal hub
//    shears normalized by I_b (5.59), i.e. hubloads::Harmonics::nb_sin, nb_cos.
//  - Z (Objective::shears_moments, Eqn 10.2): the six above followed by pitching, rolling, yawing
//    moment [m_pt_s4, m_pt_c4, m_rl_s4, m_rl_c4, m_yw_s4, m_yw_c4] (5.60).
//  - Z (Objective::root_shears, beyond the report): the rotating blade-root shears (axial,
//    chordwise, vertical: HubLoads::root 0..2) at N_b-1, N_b, N_b+1 per rev, sine and cosine
//    [r_ax_s3, r_ax_c3, r_ax_s4, ..., r_vt_c5] (18; the harmonics that make the N_b/rev hub shears).
//  - theta may be any control-input set (PlantOptions::inputs, control::ControlInputSet): HHC
//    components of 6.92 and/or individual-blade-control harmonics (degrees); the default is 6.92.
#pragma once

#include <Eigen/Dense>

#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "hhc/case.hpp"
#include "hhc/control/control.hpp"
#include "hhc/hubloads/hubloads.hpp"
#include "hhc/response/augmented.hpp"
#include "hhc/response/model.hpp"
#include "hhc/response/model_source.hpp"
#include "hhc/response/periodic.hpp"
#include "hhc/response/sensitivity.hpp"

namespace hhc::hhcloop {

enum class Objective { shears, shears_moments, root_shears };
int measurement_size(Objective o);  // 6, 12 or 18
// Names of the entries of Z ("s_vt_s4", ...; root shears "r_ax_s3" ... for n_blades = 4).
std::vector<std::string> measurement_names(Objective o, int n_blades = 4);
// "shears" | "shears-moments" | "root-shears"; throws InputError otherwise.
Objective parse_objective(const std::string& s);

// A periodic response (or sensitivity) of the plant that did not converge. Non-convergence is a
// result, never an exception (docs/architecture.md, "Failure model"): every function below that runs
// responses returns `converged` false with these diagnostics and stops at the first failure.
struct PlantFailure {
  std::string failure;                   // "periodic response did not converge: <the solver's reason>"
  std::vector<double> residual_history;  // norms of Eqn 3.38 per iteration (sensitivity: its changes)
  Eigen::VectorXd theta_deg;             // the command whose response did not converge
};

// Sign convention of the HHC input harmonics (docs/validation-hhc.md section 1, "Convention").
//  - printed: theta_HH of Eqn 6.88 exactly, theta_X = theta_XS sin(w psi) + theta_XC cos(w psi).
//  - report:  theta_X = theta_XS sin(w psi) - theta_XC cos(w psi), the input the report's transfer
//    matrices (Tables 8.1, 8.2) and phase statements (8.2, 11.x) correspond to: every 2x2 block then
//    has the report's form [[a, b], [b, -a]], and a 1/3-deg input sin(4 psi - phi) (Eqn 8.1) maps by
//    the coefficients of 6.91, which are written for sin(w psi + phi). The user-facing theta (commands,
//    T, histories) is in the chosen convention; the model always receives the physical pitch.
enum class HhcConvention { printed, report };
HhcConvention parse_hhc_convention(const std::string& s);  // "printed" | "report"
// The physical theta of Eqn 6.88 for a user theta in convention c (an involution: its own inverse).
Eigen::VectorXd to_printed(const Eigen::VectorXd& theta, HhcConvention c);

// A 2x2 block of T (one load's sine/cosine vs one channel's sine/cosine), split uniquely into a
// rotation part [[p, q], [-q, p]] (a complex gain: what an N_b/rev input gives at N_b/rev when both
// sides use the same sin/cos convention) and a reflection part [[r, s], [s, -r]] (the report's form).
struct BlockParts {
  double p = 0, q = 0, r = 0, s = 0;
  double rotation() const;    // |(p, q)|
  double reflection() const;  // |(r, s)|
};
BlockParts block_parts(const Eigen::MatrixXd& T, int load, int channel);

struct PlantOptions {
  HhcConvention convention = HhcConvention::printed;
  response::ModelOptions model;        // aerodynamics etc. of the response and hub-load models
  response::ResponseOptions response;  // harmonics, tolerance, Floquet ...
  // The Floquet analysis's linearization when response.floquet is set (unsteady aerodynamics;
  // docs/stability.md): full (the default) or frozen H.
  response::Linearization linearization = response::Linearization::full;
  Objective objective = Objective::shears;
  bool warm_start = true;              // start each response from the previous converged one
  // With response.threads > 1: the full linearization's Floquet analyses beside the next responses
  // (NonlinearPlant::begin_concurrent_floquet, docs/hhc.md "Threads"); false: each analysis in its
  // turn, on all the threads. The same results either way.
  bool concurrent_floquet = true;
  // The control vector theta (degrees): the six HHC inputs of 6.92 by default, or any set of HHC
  // components and IBC harmonics. The convention above flips only the HHC cosine components.
  control::ControlInputSet inputs = control::ControlInputSet::hhc();
  // Re-trim inside the loop (beyond the report): when set, every evaluation first calls
  // retrim(controls with the commanded pitch inputs, trimmed) and uses the new trim (modes at the
  // new collective, cold start when it moved); false: the evaluation has converged = false ("re-trim
  // with the commanded pitch inputs did not converge").
  std::function<bool(const response::Controls& with_inputs, response::Controls& trimmed)> retrim;
};

// Everything measured for one command theta.
struct PlantEvaluation {
  Eigen::VectorXd theta_deg;  // PlantOptions::inputs (default 6, Eqn 6.92 order), degrees, in PlantOptions::convention
  Eigen::VectorXd Z;          // measurement_size(objective)
  hubloads::HubLoads loads;   // hub loads (harmonics, peak-to-peak), root loads, CT, CP, CH
  std::vector<response::FloquetExponent> floquet;
  int response_iterations = 0;
  double time_s = 0.0;        // wall time of the response + hub loads
  double mu = 0.0;
  response::Controls trim;    // the trim used (re-trimmed when PlantOptions::retrim is set)
  bool converged = true;      // false: no loads, see diagnostics
  PlantFailure diagnostics;
};

// A transfer matrix T = dZ/dtheta (per degree) and Z at the base command.
struct TransferResult {
  bool converged = true;  // false: T and Z_base are not valid, see diagnostics
  PlantFailure diagnostics;
  Eigen::MatrixXd T;
  Eigen::VectorXd Z_base;
};

// Z of a HubLoads for the objective (see the conventions above).
Eigen::VectorXd measure_harmonics(const hubloads::HubLoads& loads, Objective o);

// Diagnostics of the exact transfer matrix (NonlinearPlant::transfer_exact).
struct ExactTransferInfo {
  double response_s = 0.0;     // converged base response + base hub loads
  double sensitivity_s = 0.0;  // linear periodic solve(s) of response::periodic_sensitivity
  double loads_s = 0.0;        // directional derivatives of the hub loads
  int sensitivity_iterations = 0;       // linear periodic solves (1 quasisteady; fixed point on dH unsteady)
  std::vector<double> sensitivity_history;  // unsteady: relative change of dy per iteration
  int response_iterations = 0;
};

// A Floquet analysis run concurrently (NonlinearPlant::end_concurrent_floquet) that failed: the
// evaluation history()[history_index] as it was when the analysis was queued, and its failure.
struct ConcurrentFailure {
  std::size_t history_index = 0;
  PlantFailure failure;
};

class NonlinearPlant {
 public:
  // rotor: the modes and models of the tuned rotor (hhc::analysis::RotorAnalysis; it must outlive
  // the plant). trimmed: mu, lambda, theta0, theta1s, theta1c (radians; its hhc part is ignored).
  // The model is the rotor's at trimmed.theta0 on the case's discretization.
  NonlinearPlant(const response::ModelSource& rotor, const response::Controls& trimmed, PlantOptions options);
  ~NonlinearPlant();
  NonlinearPlant(const NonlinearPlant&) = delete;
  NonlinearPlant& operator=(const NonlinearPlant&) = delete;

  // The response for the command theta (degrees): converged, it is appended to history(); not
  // converged, the result has converged = false and the diagnostics (and is not in history()).
  // Inside begin/end_concurrent_floquet with threads, `floquet` is filled in later (see there).
  const PlantEvaluation& evaluate(const Eigen::VectorXd& theta_deg);

  // Exact T = dZ/dtheta (per degree) at theta_base from the sensitivity of the periodic solution
  // (response::periodic_sensitivity: one linear periodic solve for all six inputs; unsteady: iterated
  // to the fixed point on dH), then dZ_k = d/deps Z(y + eps dy_k, theta + eps e_k) of the hub-load
  // integration by a central difference with step load_step_deg (a finite difference of the smooth
  // load integration only, not of the nonlinear solve; the hub stations' H is recomputed from the
  // perturbed y and theta as compute_hub_loads always does). Runs one converged response at
  // theta_base (counted in responses(), not added to history()); converged = false if the response
  // or the sensitivity does not converge. Any input set (PlantOptions::inputs). Not with re-trim
  // (the trim is held at the current one).
  TransferResult transfer_exact(const Eigen::VectorXd& theta_base_deg, double load_step_deg = 1e-3,
                                             ExactTransferInfo* info = nullptr,
                                             const response::SensitivityOptions& so = {});

  // Step change in flight condition (section 9.4): new trimmed controls (modes recomputed at the new
  // collective; the next response starts cold because the modal basis changes).
  void set_trim(const response::Controls& trimmed);

  // Whether the following evaluations run the Floquet analysis (PlantOptions::response.floquet): off
  // for evaluations whose exponents nobody reads (a transfer-matrix identification). It does not
  // change the responses (the analysis follows the converged response) nor the warm-start chain.
  void set_floquet(bool on) { opt_.response.floquet = on; }

  // Concurrent Floquet analyses (docs/hhc.md "Threads"). Between begin_concurrent_floquet() and
  // end_concurrent_floquet(), when options().response.threads > 1, the evaluations' Floquet analysis
  // is the full linearization's (unsteady aerodynamics, Linearization::full) and no re-trim is set,
  // evaluate() returns after the response and the hub loads with `floquet` still empty and queues
  // the analysis (one thread, the response it follows copied; the last one left at the end on all
  // threads when nothing else runs) for threads - 1 worker threads; the
  // next response, which starts from the previous one's y and never from its exponents, runs
  // meanwhile (with one thread while analyses are pending, else with options().response.threads).
  // Nothing else differs: the analysis is a function of the converged response alone, so every
  // number is that of the serial evaluate(). end_concurrent_floquet() runs the queued analyses on
  // the calling thread too, waits for all, writes the exponents into history() (and adds their
  // wall time to time_s) and returns the failure of the first evaluation whose analysis failed,
  // if any: the serial evaluate() would have returned that evaluation as not converged and the
  // caller would have stopped there, so history() is cut before it and the warm start and
  // responses() are put back to what they were after it (copies of evaluations taken meanwhile
  // must be patched by the caller: the open-loop and closed-loop functions below do). The pair
  // nests (only the outermost end tears the threads down; every end waits and reports). With one
  // thread both are no-ops (end returns nullopt).
  void begin_concurrent_floquet();
  std::optional<ConcurrentFailure> end_concurrent_floquet();

  const response::Controls& trim() const { return trim_; }
  const std::vector<PlantEvaluation>& history() const { return history_; }
  void clear_history();
  const PlantOptions& options() const { return opt_; }
  int responses() const { return responses_; }

  struct FloquetJob;    // plant.cpp
  class FloquetQueue;   // plant.cpp

 private:
  void build_models();
  Eigen::VectorXd physical_theta_deg(const Eigen::VectorXd& theta_deg) const;  // printed convention
  response::Controls controls_at(const Eigen::VectorXd& physical_theta_deg) const;
  // A warm-started response; false (and `failure`) when it does not converge.
  // deferred: the full linearization's Floquet analysis is left to this job (its options set).
  bool solve(const response::Controls& controls, const Eigen::VectorXd& theta_deg, response::ResponseResult& r,
             PlantFailure& failure, FloquetJob* deferred = nullptr);
  bool full_floquet_due() const;  // the response's Floquet analysis is the full linearization's
  const response::ModelSource* rotor_;
  const Case& case_;
  response::Controls trim_;
  PlantOptions opt_;
  response::ModalModel modal_;
  bool have_previous_ = false;
  response::FourierSeries previous_;
  std::vector<PlantEvaluation> history_;
  PlantEvaluation failed_;  // the last evaluation that did not converge
  int responses_ = 0;
  // Concurrent Floquet analyses (begin_concurrent_floquet): the scope depth, the worker threads
  // (null outside a scope or with one thread) and the analyses queued since the last end, in order.
  int concurrent_depth_ = 0;
  std::unique_ptr<FloquetQueue> queue_;
  std::vector<std::shared_ptr<FloquetJob>> jobs_;
};

// ---------------------------------------------------------------------------------------------
// Open loop (chapter VIII).

// Section 8.4, Eqn 8.2: T(:,k) = (Z(theta_base + step e_k) - Z(theta_base)) / step, step in degrees
// (the report: 1/3 deg). Returns Z_base too. increments_floquet = false: the six perturbed responses
// skip the Floquet analysis (their exponents are not read; the baseline keeps it as configured).
TransferResult transfer_matrix_increments(NonlinearPlant& plant, const Eigen::VectorXd& theta_base_deg,
                                          double step_deg = 1.0 / 3.0, bool increments_floquet = true);
// Central differences of the converged nonlinear response, (Z(+h e_k) - Z(-h e_k)) / 2h: the
// derivative dZ/dtheta at theta_base to O(h^2) (the "exact" transfer matrix up to the response
// tolerance; see docs/hhc.md for the choice of h).
TransferResult transfer_matrix_central(NonlinearPlant& plant, const Eigen::VectorXd& theta_base_deg,
                                                    double h_deg = 0.02);

// NonlinearPlant::transfer_exact (the exact derivative; see there).
TransferResult transfer_matrix_exact(NonlinearPlant& plant, const Eigen::VectorXd& theta_base_deg,
                                                  double load_step_deg = 1e-3, ExactTransferInfo* info = nullptr);

// theta of Eqn 6.92 for theta_HH = amp sin(w psi - phi) on one channel (0 collective theta_0, 1 the
// cos psi channel theta_c, 2 the sin psi channel theta_s; the channels of Eqn 6.88; the report calls
// sin psi "lateral" and cos psi "longitudinal", docs/hhc.md): by 6.91
// amp sin(w psi - phi) = amp cos(phi) sin(w psi) - amp sin(phi) cos(w psi).
Eigen::VectorXd channel_input(int channel, double amp_deg, double phase_deg);

// Section 8.2: hub loads for theta_HH = amp sin(w psi - phi) on `channel` at each phase.
struct PhasePoint {
  double phase_deg = 0.0;
  PlantEvaluation eval;
};
struct PhaseSweep {
  bool converged = true;  // false: `points` holds the converged ones before the failure
  PlantFailure diagnostics;
  std::vector<PhasePoint> points;
};
PhaseSweep phase_sweep(NonlinearPlant& plant, int channel, double amp_deg, const std::vector<double>& phases_deg);

// Section 8.3: Z for the single component `component` (index in 6.92) set to each amplitude.
struct AmplitudeSweep {
  bool converged = true;  // false: `points` holds the converged ones before the failure
  PlantFailure diagnostics;
  std::vector<PlantEvaluation> points;
};
AmplitudeSweep amplitude_sweep(NonlinearPlant& plant, int component, const std::vector<double>& amplitudes_deg);

// ---------------------------------------------------------------------------------------------
// Closed loop (chapters IX-XI).

enum class ControllerKind { fixed_gain, deterministic, cautious, dual, lms };
// "fixed-gain" | "deterministic" | "cautious" | "dual" | "lms"; throws InputError otherwise.
ControllerKind parse_controller(const std::string& s);
const char* to_string(ControllerKind k);

struct ClosedLoopOptions {
  ControllerKind controller = ControllerKind::fixed_gain;
  control::Model mode = control::Model::kGlobal;  // local: controller 1 (Kalman case 1); global: 4
  int iterations = 5;
  // Section 9.3, later study (controllers 1 and 4): V = W = W0 = 0.3e-7, P0 = 0.3e-5.
  control::KalmanNoise noise = control::KalmanNoise::later_study();
  double lambda = 1.0;   // lambda_c / lambda_D of the cautious / dual controllers
  double lms_Ks = 0.3;   // section 9.3
  double max_amplitude_deg = 0.0;  // > 0: amplitude limit per channel (scale channel)
  // Carry `noise` (the report's numbers) into the units of this plant: every variance times
  // report_noise_scale(T_initial, aero) (docs/validation-hhc.md section 3).
  bool noise_in_report_units = false;
  // Relaxed HHC (beyond the report, control/relaxation.hpp): theta(i+1) = theta(i) + relaxation
  // (theta_opt(i) - theta(i)), in (0, 1]; 1 is the report's controllers.
  double relaxation = 1.0;
  // A deliberately wrong T_hat for the controllers (robustness studies, beyond the report):
  // T_hat = t_hat_gain T_initial R(t_hat_rotation_deg) (control::rotate_transfer_inputs: every input
  // channel's phase misjudged by the rotation, its gain by the factor).
  double t_hat_rotation_deg = 0.0;
  double t_hat_gain = 1.0;
};

// k^2 with k = ||T_shears||_F / ||T_report||_F, T_shears the six shear rows of T (per degree, our
// normalization) and T_report Table 8.1 (quasisteady, ||.||_F = 0.7131246) or Table 8.2 (unsteady
// and typical section, 0.6741730): the factor that carries the report's Kalman variances (section
// 9.3, numbers in the units of its Z and T) into ours, as KalmanNoise::scaled(k^2).
double report_noise_scale(const Eigen::MatrixXd& T, response::AeroModel aero);

// The identifier + controller pair of a closed loop, built from the initial T and Z0.
struct ControlSetup {
  std::unique_ptr<control::Identifier> identifier;
  std::unique_ptr<control::Controller> controller;
};
ControlSetup make_control(const ClosedLoopOptions& o, const Eigen::VectorXd& Z0, const Eigen::MatrixXd& T0);

struct ClosedLoopResult {
  bool converged = true;  // false: a response did not converge (diagnostics); the rest is partial
  PlantFailure diagnostics;
  Eigen::MatrixXd T_initial;                      // m x 6, per degree
  Eigen::MatrixXd T_hat;                          // the controllers' initial T (T_initial unless perturbed)
  Eigen::VectorXd Z_baseline;
  std::vector<control::IterationRecord> records;  // records[0] = baseline (theta = 0)
  std::vector<PlantEvaluation> evaluations;       // one per record (same order)
  std::vector<PlantEvaluation> increments;        // the 6 responses of the initial T (no Floquet exponents)
  ControlSetup setup;                             // identifier + controller, for continue_loop (converged only)
  double noise_scale = 1.0;                       // factor applied to the Kalman variances
};

// Baseline response, T by 1/3-degree increments (section 8.4) and `iterations` closed-loop steps.
// The plant's history is cleared first. `T_initial` may be given (skips the increments).
ClosedLoopResult run_closed_loop(NonlinearPlant& plant, const ClosedLoopOptions& o,
                                 const Eigen::MatrixXd* T_initial = nullptr);

// Continue an existing loop after a step change in flight condition (section 9.4): the identifier
// and controller keep their state; the first record is the new condition at the previous theta.
struct ContinuedLoop {
  bool converged = true;  // false: a response did not converge (diagnostics)
  PlantFailure diagnostics;
  std::vector<control::IterationRecord> records;
};
ContinuedLoop continue_loop(NonlinearPlant& plant, ControlSetup& setup, const Eigen::VectorXd& theta_deg,
                            int iterations, std::vector<PlantEvaluation>* evaluations);

}  // namespace hhc::hhcloop
