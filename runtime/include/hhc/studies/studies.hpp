// The studies of `hhcsim run` as library code (docs/architecture.md, "Studies"): the report's
// studies of one rotor on a RotorAnalysis, returning plain structs. Writers (JSON, CSV) are in
// hhc/studies/io.hpp; hhcsim run adds the files, the figures and the progress on stderr.
//   1. modes at the case's collective;
//   2. full trim per aerodynamic model and flap trim at each mu;
//   3. the trimmed periodic response at each mu and aerodynamic model (trimmed with that model):
//      Floquet exponents, N_b/rev peak-to-peak of the six hub loads, C_T, C_P, the trim residuals of
//      its own loads (a full trim converges this model: each below 1e-6 of C_W, else the row is a
//      failed "trim check") and the hub-load time history;
//   4. HHC at the HHC advance ratio: T by 1/3-degree increments (section 8.4) and a 5-iteration
//      cautious global closed loop with the report's Kalman variances in our units (chapter IX);
//   4b. per aerodynamic model at the HHC advance ratio: phase sweep (8.2), linearity (8.3) and a
//      5-iteration fixed-gain loop (9.2).
// A study that does not converge is a result with converged = false and its diagnostics.
#pragma once

#include <Eigen/Dense>

#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "hhc/analysis/rotor_analysis.hpp"
#include "hhc/control/hhc_loop.hpp"
#include "hhc/hhc/plant.hpp"

namespace hhc::studies {

struct StudyPlan {
  std::vector<double> mu = {0.0, 0.1, 0.2, 0.3, 0.4};          // trim and response sweep (chapter VII)
  double hhc_mu = 0.3;                                         // the HHC study (chapters VIII-X; OH-6A: 0.253)
  std::vector<std::string> aero = {"quasisteady", "unsteady"};  // aerodynamic models of the studies
  bool quick = false;                                          // only mu = hhc_mu and quasisteady
  // The periodic solver of every trim, response and HHC plant of the studies (docs/response.md):
  // quasilinearization (the report's, the default) or harmonic balance.
  response::PeriodicSolver solver = response::PeriodicSolver::quasilinearization;
  // The sweeps actually run (quick applied).
  std::vector<double> mus() const { return quick ? std::vector<double>{hhc_mu} : mu; }
  std::vector<std::string> aeros() const { return quick ? std::vector<std::string>{"quasisteady"} : aero; }
  // The HHC closed loop uses the unsteady model when it is among them (chapters IX-XI), else the first.
  std::string hhc_aero() const;
  // Progress steps the studies report (start/done pairs), for a "[k/N]" display.
  int steps() const;
};

// "quasisteady" | "unsteady" -> the model options of the studies.
response::ModelOptions model_options(const std::string& aero);

// Progress of a long run: start(what) then done(converged) for each step.
struct Progress {
  std::function<void(const std::string&)> start = [](const std::string&) {};
  std::function<void(bool)> done = [](bool) {};
};

// Progress of run_studies: start(step, what) and done(step, converged) of each step, `step` its
// number (1 .. StudyPlan::steps()) in the plan's serial order. With jobs > 1 the calls come from
// several threads at once (the callee serializes them), steps overlap and may start out of that
// order; each step still has exactly one start and, unless an exception ends the run, one done.
struct StepProgress {
  std::function<void(int, const std::string&)> start = [](int, const std::string&) {};
  std::function<void(int, bool)> done = [](int, bool) {};
};

struct TrimRow {
  double mu = 0.0;
  std::string method, aero;  // "full" | "flap"; the trim model's aerodynamics
  bool converged = false;
  trim::TrimVariables x;
  double residual_norm = 0.0;
  int evaluations = 0;
  std::string failure;
  std::string model;          // what the trim converged (analysis::TrimSolution::model)
  response::PeriodicSolver solver = response::PeriodicSolver::quasilinearization;  // of the trim and its response
  response::FourierSeries y;  // full trim: the reported model's response at the trim (warm start)
};

// One stability analysis of a converged response for the stability map (docs/stability.md section
// 5): linearization "none" (quasisteady: one analysis), "frozen-H" or "full" (unsteady: both about
// the same converged response, analysis::RotorAnalysis::stability).
struct StabilityAnalysis {
  std::string linearization;
  bool converged = false;
  std::string failure;
  std::vector<response::FloquetExponent> structural;  // identified: branch, mode, shape
};

struct ResponseRow {
  double mu = 0.0;
  std::string aero;
  bool converged = false;
  std::string stage, failure;  // when not converged: "trim" | "response"
  int iterations = 0, modes = 0;
  std::vector<response::FloquetExponent> floquet;
  std::array<double, 6> pp{};  // N_b/rev peak-to-peak of the six hub loads (hubloads::hub_name order)
  double CT = 0.0, CP = 0.0;
  double trim_residual_max = 0.0;  // max |FT1..FT5| / C_W of this response's loads (Eqns 3.18-3.22)
  // The sampled hub-load history (hubloads::HubLoads::psi, hub_history, root_history; over I_b).
  std::vector<double> psi;
  std::array<std::vector<double>, 6> hub_history, root_history;
  std::vector<StabilityAnalysis> stability;  // converged rows: quasisteady one, unsteady two
};
// Largest real part among the exponents dominated by generalized coordinate `mode` (1-based; 0: all).
double max_real(const ResponseRow& r, int mode);

// The stability map (a post-pass over the response rows): per (aero, linearization), the
// structural branches tracked over mu by continuation (response::track_branches), one row per
// (aero, linearization, mu, branch). Rows of responses that did not converge are absent.
struct StabilityMapRow {
  std::string aero, linearization;
  double mu = 0.0;
  std::string branch;                 // tracked name (the identification's at the first mu)
  std::string identified;             // the identification's name at this mu
  response::FloquetExponent exponent; // the branch's representative (imag >= 0)
  double mac = 1.0;                   // MAC with the branch's point at the previous mu
};
std::vector<StabilityMapRow> stability_map(const std::vector<ResponseRow>& rows);
// Every stability analysis of the converged response rows converged.
bool stability_converged(const std::vector<ResponseRow>& rows);

// A response that did not converge inside an HHC study: the command and the residual history.
struct HhcFailure {
  std::string stage;  // "trim" | "response"
  std::string failure;
  std::vector<double> residual_history;
  Eigen::VectorXd theta_deg;
};

struct HhcStudy {
  double mu = 0.0;
  std::string aero;
  TrimRow trim;
  bool converged = false;
  HhcFailure diagnostics;  // when not converged
  double step_deg = 1.0 / 3.0;
  hhcloop::TransferResult transfer;      // T by increments and Z_baseline
  std::vector<std::string> measurement_names;
  hhcloop::ClosedLoopOptions loop;       // the cautious global loop's options
  hhcloop::ClosedLoopResult closed;      // evaluations, records, noise scale
  std::vector<double> percent;           // final pp in percent of baseline, the six hub loads
  double power_change = 0.0, thrust_change = 0.0;  // percent
  int responses = 0;
  double T_max() const { return transfer.T.size() ? transfer.T.cwiseAbs().maxCoeff() : 0.0; }
};

struct OpenLoopStudy {
  double mu = 0.0;
  std::string aero;
  bool converged = false;
  HhcFailure diagnostics;
  hhcloop::PlantEvaluation baseline;
  struct Phase {
    int channel = 0;
    hhcloop::PhasePoint point;
  };
  std::vector<Phase> phases;                      // 1/3 deg sin(4 psi - phi), 90-degree steps, 3 channels
  std::vector<hhcloop::PlantEvaluation> linearity;  // theta_cc from -1/3 to 3 deg in 2/3 steps
  hhcloop::ClosedLoopResult fixed_gain;            // 5 fixed-gain iterations
  int responses = 0;
};

struct RunResult {
  StudyPlan plan;
  std::shared_ptr<const structure::ModeSet> modes;  // at the case's collective
  std::vector<TrimRow> trims;                       // per mu: full per aero, then flap
  std::vector<ResponseRow> responses;               // per mu and aero
  HhcStudy hhc;
  std::vector<OpenLoopStudy> open_loop;             // per aero
  bool trims_converged() const;
  bool responses_converged() const;
  bool open_loop_converged() const;
  bool converged() const;
};

// The single studies (each also used by run_studies).
TrimRow trim_row(const analysis::RotorAnalysis& rotor, analysis::TrimMethod method, double mu, const std::string& aero,
                 response::PeriodicSolver solver = response::PeriodicSolver::quasilinearization);
ResponseRow response_row(const analysis::RotorAnalysis& rotor, const TrimRow& trim);
HhcStudy hhc_study(const analysis::RotorAnalysis& rotor, const TrimRow& trim, const Progress& progress = {});
// T_known: the transfer matrix of the same plant when the HHC study already computed it (skips the
// six increments).
OpenLoopStudy open_loop_study(const analysis::RotorAnalysis& rotor, const TrimRow& trim,
                              const Eigen::MatrixXd* T_known, const Progress& progress = {});
// The same, asking for T_known only when the fixed-gain loop needs it (after the baseline, phase
// and linearity responses), so that those can run while the HHC study computes it.
OpenLoopStudy open_loop_study(const analysis::RotorAnalysis& rotor, const TrimRow& trim,
                              const std::function<const Eigen::MatrixXd*()>& T_known, const Progress& progress = {});

// Every study of the plan, its results in the order above. jobs > 1: the independent studies (modes,
// each trim, each trimmed response once its trim is there, the HHC study and each open-loop study
// once their trim is there; the HHC model's open-loop study waits for the HHC study's T only before
// its fixed-gain loop) run on that many threads (TaskGraph); the results are identical to jobs = 1
// (the serial run), bit for bit. The responses inside one HHC or open-loop study stay serial: each
// starts from the previous one (PlantOptions::warm_start).
RunResult run_studies(const analysis::RotorAnalysis& rotor, const StudyPlan& plan, const StepProgress& progress = {},
                      int jobs = 1);

}  // namespace hhc::studies
