// The formulations compared end to end (docs/ordering.md section 6): for each aerodynamic model,
// advance ratio and formulation (the `--loads` variants: implicit, ordered, ordered-report, the
// attribution variants aero-/inertia-ordered[-report] and the restore kernels ordered+GROUP) the
// rotor is trimmed with that formulation (full propulsive trim on the reported model, section
// 3.3.3), its periodic response solved (section 3.4) with Floquet exponents, the six N_b/rev hub
// loads integrated (chapter V); optionally the exact HHC transfer matrix T (section 8.4) with the
// linear-optimal input -T^+ Z_0, and the closed loop of the product's HHC controller on that
// formulation's nonlinear plant (hhcloop::run_closed_loop: T by 1/3-degree increments, then the
// deterministic global controller, as `hhcsim hhc --controller deterministic --mode global` runs
// it). Everything is reported side by side with its difference to the implicit formulation of the
// same model and advance ratio.
//
// Library code shared by `hhc-verify formulations` (the guard for model changes, with its recorded
// expectations) and `hhcsim run --formulations` (the comparison in a run's output folder).
#pragma once

#include <nlohmann/json.hpp>

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "hhc/analysis/rotor_analysis.hpp"

namespace hhc::studies {

struct FormulationsPlan {
  std::vector<double> mu = {0.3};
  std::vector<std::string> aero = {"quasisteady", "unsteady"};
  std::vector<std::string> formulations = {"implicit", "ordered", "ordered-report"};
  bool transfer = false;      // exact HHC transfer matrix and the linear-optimal input per formulation
  // > 0: the HHC closed loop per formulation with this many iterations (the deterministic global
  // controller after T by 1/3-degree increments, the report's Kalman variances in our units).
  int closed_loop = 0;
  // The formulations that run the closed loop (empty: every formulation of the plan).
  std::vector<std::string> closed_loop_formulations;
  bool continuation = false;  // start each trim from the same formulation's trim at the previous mu
  // The periodic solver of every trim, response and HHC plant (hhcsim run --solver).
  response::PeriodicSolver solver = response::PeriodicSolver::quasilinearization;
  bool closed_loop_for(const std::string& formulation) const;
};

// Throws std::invalid_argument naming the first unknown formulation (of formulations or
// closed_loop_formulations; the message lists the known ones) or a closed-loop formulation that is
// not among the plan's.
void check_plan(const FormulationsPlan& plan);

// Progress: called before (done = false) and after (done = true; converged, seconds) each point.
struct FormulationsProgress {
  std::function<void(const std::string& aero, double mu, const std::string& formulation)> start =
      [](const std::string&, double, const std::string&) {};
  std::function<void(const std::string& aero, double mu, const std::string& formulation, bool converged,
                     const std::string& stage, double seconds)>
      done = [](const std::string&, double, const std::string&, bool, const std::string&, double) {};
};

// The comparison as JSON (the document of `hhc-verify formulations --json` without its
// expectation keys): case, mu, aero, formulations, transfer, continuation, closed_loop, points[]
// (per point: trim, Floquet exponents, hub loads, C_T, C_P, transfer {Z0, T, theta_opt_deg,
// residual_opt}, closed_loop {...}, relative_to_implicit {...}; not converged: diagnostics),
// converged.
nlohmann::ordered_json compare_formulations(const analysis::RotorAnalysis& rotor, const std::string& case_file,
                                            const FormulationsPlan& plan, const FormulationsProgress& progress = {});

// The scalar summary an expectation file records, per converged point with differences: name ->
// value ("AERO/muMU/FORMULATION/KEY").
std::map<std::string, double> formulation_summary_values(const nlohmann::ordered_json& point);

// The side-by-side table of a comparison (plain text, fixed columns; the stdout of `hhc-verify
// formulations` and formulations.txt of `hhcsim run --formulations`).
std::string formulations_table(const nlohmann::ordered_json& comparison);

}  // namespace hhc::studies
