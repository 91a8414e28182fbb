// `hhcsim run CASE --out DIR [--quick]`: the studies the report made with one rotor, written to DIR
// (JSON, CSV, PNG figures) with a summary table on stdout and progress on stderr (issue 8, item 1):
//   1. modes.json (the keys of `hhcsim modes --json`), modes.csv (the shapes of `modes --csv`);
//   2. trim.csv: full trim (per aerodynamic model) and flap trim at each mu;
//   3. response.csv, floquet.csv: the trimmed periodic response at each mu and aerodynamic model
//      (trimmed with that model, as `hhcsim response --aero A` does): Floquet real parts and the
//      N_b/rev peak-to-peak of the six hub loads, C_T, C_P;
//   4. hhc.json at mu = 0.3: the transfer matrix by 1/3-degree increments (`hhc-open --study
//      transfer`) and a 5-iteration cautious global closed loop (`hhc --controller cautious --mode
//      global`; started from that transfer matrix instead of recomputing the same increments);
//   4b. for each aerodynamic model at the HHC advance ratio: phase.csv (8.2), linearity.csv (8.3),
//      loops.csv (fixed gain, 9.2; with the cautious loop of hhc.json), hhc_open_loop.json (T, loops);
//   5. trim.png, stability.png, hubloads.png, phase.png, linearity.png, loops.png by
//      scripts/plot_run.py (/usr/bin/python3 + matplotlib).
// summary.json records every study with `converged`; a study that does not converge is listed as not
// converged (no values) and the command exits 3 at the end. A bad case file exits 2 before anything
// is written. --quick: mu = 0.3 and quasisteady only.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "hhc/case.hpp"
#include "hhc/cli.hpp"
#include "hhc/hhc/plant.hpp"
#include "hhc/hubloads/hubloads.hpp"
#include "hhc/response/model.hpp"
#include "hhc/response/periodic.hpp"
#include "hhc/structure/modes.hpp"
#include "hhc/trim/flap_trim.hpp"
#include "hhc/trim/full_trim.hpp"
#include "hhc_common/fault.hpp"
#include "hhc_common/process.hpp"
#include "output_folder.hpp"

namespace hhc::cli {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

struct RunOptions {
  std::string case_file, out;
  bool quick = false, no_plots = false;
  std::vector<double> mu = {0.0, 0.1, 0.2, 0.3, 0.4};  // trim and response sweep (chapter VII)
  double hhc_mu = 0.3;                                 // the HHC study (chapters VIII-X; OH-6A: 0.253)
  std::vector<std::string> aero = {"quasisteady", "unsteady"};  // the aerodynamic models of the studies
};

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

class Progress {
 public:
  explicit Progress(int total) : total_(total) {}
  void start(const std::string& what) {
    ++step_;
    what_ = what;
    t_ = Clock::now();
    std::cerr << fmt::format("hhcsim run: [{}/{}] {} ...\n", step_, total_, what_);
  }
  void done(bool converged) const {
    std::cerr << fmt::format("hhcsim run: [{}/{}] {}: {} ({:.1f} s)\n", step_, total_, what_,
                             converged ? "done" : "NOT CONVERGED", seconds_since(t_));
  }

 private:
  int total_, step_ = 0;
  std::string what_;
  Clock::time_point t_;
};

response::ModelOptions model_options(const std::string& aero) {
  response::ModelOptions mo;
  mo.aero = aero == "quasisteady" ? response::AeroModel::quasisteady : response::AeroModel::unsteady;
  return mo;
}

std::vector<double> vec(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

json matrix_json(const Eigen::MatrixXd& M) {
  json a = json::array();
  for (Eigen::Index i = 0; i < M.rows(); ++i) a.push_back(vec(M.row(i).transpose()));
  return a;
}

json floquet_json(const std::vector<response::FloquetExponent>& v) {
  json a = json::array();
  for (const auto& e : v) a.push_back({{"real", e.real}, {"imag", e.imag}, {"dominant", e.dominant}, {"mode", e.mode}});
  return a;
}

std::string g(double v) { return fmt::format("{:.10g}", v); }

// ------------------------------------------------------------------------------------------------
// 1. Modes (the JSON of `hhcsim modes --json` and the CSV of `--csv`, at the case's collective).

json distribution_json(const Distribution& d) {
  if (d.is_uniform()) return d.value[0];
  return json{{"x", d.x}, {"value", d.value}};
}

json modes_study(const RunOptions& o, const Case& c, const Blade& blade, const std::vector<std::string>& notes,
                 const structure::ModeSet& modes, std::string* csv_out) {
  const int E = c.discretization.elements;
  const structure::UncoupledFundamentals unc = structure::uncoupled_fundamentals(blade, E);
  std::ostringstream csv;
  csv << "mode,frequency_per_rev,dominant,x,v,v_x,v_xx,w,w_x,w_xx,phi,phi_x\n";
  const int stations = 101;
  for (int i = 0; i < modes.size(); ++i) {
    for (int k = 0; k < stations; ++k) {
      const double x = static_cast<double>(k) / (stations - 1);
      const auto s = modes.eval(i, x);
      csv << fmt::format("{},{:.6f},{},{:.6f},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n", i + 1,
                         modes.mode(i).frequency_per_rev, structure::to_string(modes.mode(i).dominant), x, s.v, s.v_x,
                         s.v_xx, s.w, s.w_x, s.w_xx, s.phi, s.phi_x);
    }
  }
  *csv_out = csv.str();
  json j;
  j["case"] = o.case_file;
  j["title"] = c.title;
  j["elements"] = E;
  j["collective_deg"] = c.collective / kDeg;
  j["modes"] = json::array();
  for (const auto& m : modes.modes()) {
    j["modes"].push_back({{"index", m.index},
                          {"frequency_per_rev", m.frequency_per_rev},
                          {"dominant", structure::to_string(m.dominant)},
                          {"energy_fraction",
                           {{"lag", m.energy_fraction[0]}, {"flap", m.energy_fraction[1]}, {"torsion", m.energy_fraction[2]}}},
                          {"normalized_by", m.normalized_by},
                          {"generalized_mass", m.generalized_mass}});
  }
  j["uncoupled_fundamental_per_rev"] = {{"lag", unc.lag}, {"flap", unc.flap}, {"torsion", unc.torsion}};
  const BladeProperties& p = blade.properties;
  json bj = {{"root_type", blade.root.type == RootType::hingeless ? "hingeless" : "articulated"},
             {"root_offset", blade.root_offset},
             {"mass", distribution_json(p.mass)},
             {"lag_stiffness", distribution_json(p.lag_stiffness)},
             {"flap_stiffness", distribution_json(p.flap_stiffness)},
             {"torsion_stiffness", distribution_json(p.torsion_stiffness)},
             {"km2", distribution_json(p.km2)},
             {"km3", distribution_json(p.km3)},
             {"lag_hinge", {{"spring", blade.root.lag_hinge.spring}, {"damper", blade.root.lag_hinge.damper}}},
             {"flap_hinge", {{"spring", blade.root.flap_hinge.spring}, {"damper", blade.root.flap_hinge.damper}}},
             {"twist_deg", blade.twist / kDeg}};
  if (blade.root.pitch_spring) bj["pitch_spring"] = *blade.root.pitch_spring;
  j["blade_nondimensional"] = bj;
  j["notes"] = c.notes;
  for (const auto& n : notes) j["notes"].push_back(n);
  return j;
}

// ------------------------------------------------------------------------------------------------
// 2. Trim.

struct TrimRow {
  double mu = 0.0;
  std::string method, aero;
  bool converged = false;
  trim::TrimVariables x;
  double residual_norm = 0.0;
  int evaluations = 0;
  std::string failure;
};

TrimRow full_trim_row(const Case& c, const Blade& blade, double mu, const std::string& aero) {
  trim::FullTrimOptions fo;
  fo.model = model_options(aero);
  const auto r = trim::full_trim(c, blade, mu, fo);
  TrimRow t;
  t.mu = mu, t.method = "full", t.aero = aero, t.converged = r.converged, t.x = r.x;
  t.residual_norm = r.residual_norm, t.evaluations = r.response_evaluations, t.failure = r.failure;
  return t;
}

TrimRow flap_trim_row(const Case& c, const Blade& blade, const structure::ModeSet& modes, double mu) {
  const auto r = trim::flap_trim(c, blade, modes, mu);
  TrimRow t;
  t.mu = mu, t.method = "flap", t.aero = "quasisteady", t.converged = r.converged;
  t.x = {r.state.lambda, r.state.theta0, r.state.theta1s, r.state.theta1c, r.state.alpha};
  t.residual_norm = r.residual_norm / c.rotor.weight_coefficient;
  t.evaluations = r.iterations, t.failure = r.failure;
  return t;
}

json trim_row_json(const TrimRow& t) {
  json j = {{"mu", t.mu}, {"method", t.method}, {"aero", t.aero}, {"converged", t.converged}};
  if (!t.converged) {
    j["failure"] = t.failure.empty() ? "did not converge" : t.failure;
    return j;  // no values: the last iterate is not a trim
  }
  j["theta0_deg"] = t.x.theta0 / kDeg;
  j["theta1s_deg"] = t.x.theta1s / kDeg;
  j["theta1c_deg"] = t.x.theta1c / kDeg;
  j["lambda"] = t.x.lambda;
  j["alpha_deg"] = t.x.alpha / kDeg;
  j["residual_norm"] = t.residual_norm;
  j["evaluations"] = t.evaluations;
  return j;
}

std::string trim_csv(const std::vector<TrimRow>& rows) {
  std::string s = "mu,method,aero,converged,theta0_deg,theta1s_deg,theta1c_deg,lambda,alpha_deg,residual_norm\n";
  for (const auto& t : rows) {
    s += fmt::format("{:.3f},{},{},{}", t.mu, t.method, t.aero, t.converged ? "true" : "false");
    if (t.converged)
      s += fmt::format(",{},{},{},{},{},{:.3e}\n", g(t.x.theta0 / kDeg), g(t.x.theta1s / kDeg), g(t.x.theta1c / kDeg),
                       g(t.x.lambda), g(t.x.alpha / kDeg), t.residual_norm);
    else
      s += ",,,,,,\n";
  }
  return s;
}

// ------------------------------------------------------------------------------------------------
// 3. Trimmed response, Floquet, hub loads.

struct ResponseRow {
  double mu = 0.0;
  std::string aero;
  bool converged = false;
  std::string stage, failure;  // when not converged: "trim" | "response"
  int iterations = 0, modes = 0;
  std::vector<response::FloquetExponent> floquet;
  std::array<double, 6> pp{};
  double CT = 0.0, CP = 0.0;
};

ResponseRow response_row(const Case& c, const Blade& blade, const TrimRow& t) {
  ResponseRow row;
  row.mu = t.mu, row.aero = t.aero, row.modes = c.discretization.modes;
  if (!t.converged) {
    row.stage = "trim", row.failure = t.failure.empty() ? "trim did not converge" : t.failure;
    return row;
  }
  response::Controls ctl;
  ctl.mu = t.mu, ctl.lambda = t.x.lambda, ctl.theta0 = t.x.theta0, ctl.theta1s = t.x.theta1s, ctl.theta1c = t.x.theta1c;
  ctl.hhc_frequency = c.rotor.blades;
  const auto modes = structure::compute_modes(blade, c.discretization.elements, c.discretization.modes, ctl.theta0);
  const response::BladeModel model(c, blade, modes, model_options(t.aero));
  response::ResponseOptions ro;
  ro.harmonics = c.discretization.harmonics;
  const auto r = response::solve_periodic(model, ctl, ro, response::mode_labels(modes), nullptr,
                                          response::mode_weights(modes));
  if (!r.converged) {
    row.stage = "response", row.failure = r.failure.empty() ? "response did not converge" : r.failure;
    return row;
  }
  const auto hl = hubloads::compute_hub_loads(c, model, ctl, r);
  row.converged = true;
  row.iterations = r.iterations;
  row.floquet = r.floquet;
  for (std::size_t i = 0; i < 6; ++i) row.pp[i] = hl.hub[i].peak_to_peak;
  row.CT = hl.CT, row.CP = hl.CP;
  return row;
}

// Largest real part among the exponents whose dominant generalized coordinate is `mode` (1-based).
double max_real(const ResponseRow& r, int mode) {
  double m = -std::numeric_limits<double>::infinity();
  for (const auto& e : r.floquet)
    if (mode == 0 || e.mode == mode) m = std::max(m, e.real);
  return m;
}

json response_row_json(const ResponseRow& r) {
  json j = {{"mu", r.mu}, {"aero", r.aero}, {"converged", r.converged}};
  if (!r.converged) {
    j["stage"] = r.stage;
    j["failure"] = r.failure;
    return j;
  }
  j["iterations"] = r.iterations;
  j["floquet_max_real"] = max_real(r, 0);
  j["floquet"] = floquet_json(r.floquet);
  for (int i = 0; i < 6; ++i) j["peak_to_peak"][hubloads::hub_name(i)] = r.pp[static_cast<std::size_t>(i)];
  j["CT"] = r.CT;
  j["CP"] = r.CP;
  return j;
}

std::string response_csv(const std::vector<ResponseRow>& rows, int modes) {
  std::string s = "mu,aero,converged,iterations,floquet_max_real";
  for (int k = 1; k <= modes; ++k) s += fmt::format(",floquet_max_real_mode{}", k);
  for (int i = 0; i < 6; ++i) s += std::string(",pp_") + hubloads::hub_name(i);
  s += ",CT,CP\n";
  for (const auto& r : rows) {
    s += fmt::format("{:.3f},{},{}", r.mu, r.aero, r.converged ? "true" : "false");
    if (!r.converged) {
      s += std::string(static_cast<std::size_t>(2 + modes + 6 + 2), ',') + "\n";
      continue;
    }
    s += fmt::format(",{},{}", r.iterations, g(max_real(r, 0)));
    for (int k = 1; k <= modes; ++k) {
      const double m = max_real(r, k);
      s += std::isfinite(m) ? "," + g(m) : std::string(",");  // blank: no exponent dominated by mode k
    }
    for (double p : r.pp) s += "," + g(p);
    s += fmt::format(",{},{}\n", g(r.CT), g(r.CP));
  }
  return s;
}

std::string floquet_csv(const std::vector<ResponseRow>& rows) {
  std::string s = "mu,aero,index,real,imag,mode,dominant\n";
  for (const auto& r : rows) {
    if (!r.converged) continue;
    for (std::size_t i = 0; i < r.floquet.size(); ++i) {
      const auto& e = r.floquet[i];
      s += fmt::format("{:.3f},{},{},{},{},{},{}\n", r.mu, r.aero, i + 1, g(e.real), g(e.imag), e.mode, e.dominant);
    }
  }
  return s;
}

// ------------------------------------------------------------------------------------------------
// 4. HHC at mu = 0.3: transfer matrix (section 8.4) and cautious global closed loop (chapter IX).

struct HhcOutcome {
  bool converged = false;
  json j;
  std::vector<double> percent;  // final pp in percent of baseline, the six hub loads
  double T_max = 0.0, power_change = 0.0;
  int iterations = 0;
  Eigen::MatrixXd T;  // the transfer matrix by 1/3-degree increments (reused by the open-loop study)
};

// The controls of a converged trim row, and the options of the HHC plant on the shears (Eqn 6.93).
response::Controls trimmed_controls(const TrimRow& t) {
  response::Controls ctl;
  ctl.mu = t.mu, ctl.lambda = t.x.lambda, ctl.theta0 = t.x.theta0, ctl.theta1s = t.x.theta1s, ctl.theta1c = t.x.theta1c;
  return ctl;
}

hhcloop::PlantOptions shear_plant_options(const Case& c, const std::string& aero) {
  hhcloop::PlantOptions po;
  po.model = model_options(aero);
  po.response.harmonics = c.discretization.harmonics;
  po.objective = hhcloop::Objective::shears;
  return po;
}

HhcOutcome hhc_study(const RunOptions& o, const Case& c, const Blade& blade, const TrimRow& t, Progress& progress) {
  HhcOutcome h;
  h.j["case"] = o.case_file;
  h.j["mu"] = t.mu;
  h.j["aero"] = t.aero;
  h.j["trim"] = trim_row_json(t);
  progress.start(fmt::format("HHC transfer matrix + closed loop at mu {:.1f} ({})", t.mu, t.aero));
  if (!t.converged) {
    h.j["converged"] = false;
    h.j["diagnostics"] = {{"stage", "trim"}, {"failure", t.failure}};
    progress.done(false);
    return h;
  }
  hhcloop::NonlinearPlant plant(c, blade, trimmed_controls(t), shear_plant_options(c, t.aero));
  const double step = 1.0 / 3.0;
  try {
    const auto inc = hhcloop::transfer_matrix_increments(plant, Eigen::VectorXd::Zero(6), step);
    hhcloop::ClosedLoopOptions lo;
    lo.controller = hhcloop::ControllerKind::cautious;
    lo.mode = control::Model::kGlobal;
    lo.iterations = 5;
    lo.noise_in_report_units = true;  // the report's variances in our units (docs/validation-hhc.md 3)
    const auto res = hhcloop::run_closed_loop(plant, lo, &inc.T);
    h.converged = true;
    h.j["converged"] = true;
    h.j["measurement_names"] = hhcloop::measurement_names(plant.options().objective);
    h.j["units"] = {{"theta", "deg, Eqn 6.92 order [0s, 0c, cs, cc, ss, sc]"},
                    {"Z", "N_b/rev sine, cosine hub-shear harmonics normalized by I_b (5.59), Eqn 6.93 order"},
                    {"T", "Z per degree"}};
    h.j["transfer"] = {{"method", "increments"}, {"step_deg", step}, {"Z_baseline", vec(inc.Z_base)},
                       {"T", matrix_json(inc.T)}};
    h.T_max = inc.T.cwiseAbs().maxCoeff();
    h.T = inc.T;
    json its = json::array();
    for (std::size_t i = 0; i < res.evaluations.size(); ++i) {
      const auto& e = res.evaluations[i];
      json ej = {{"index", i}, {"theta_deg", vec(e.theta_deg)}, {"Z", vec(e.Z)}};
      for (int k = 0; k < 6; ++k) ej["peak_to_peak"][hubloads::hub_name(k)] = e.loads.hub[static_cast<std::size_t>(k)].peak_to_peak;
      ej["CT"] = e.loads.CT;
      ej["CP"] = e.loads.CP;
      ej["floquet"] = floquet_json(e.floquet);
      ej["control_status"] = control::to_string(res.records[i].control_status);
      ej["update_status"] = control::to_string(res.records[i].update_status);
      ej["cost"] = res.records[i].cost;
      its.push_back(ej);
    }
    const auto& b0 = res.evaluations.front().loads;
    const auto& bl = res.evaluations.back().loads;
    json pct;
    for (std::size_t k = 0; k < 6; ++k) {
      const double base = b0.hub[k].peak_to_peak;
      h.percent.push_back(base > 0 ? 100.0 * bl.hub[k].peak_to_peak / base : 0.0);
      pct[hubloads::hub_name(static_cast<int>(k))] = h.percent.back();
    }
    h.power_change = 100.0 * (bl.CP - b0.CP) / b0.CP;
    h.iterations = lo.iterations;
    h.j["closed_loop"] = {{"controller", hhcloop::to_string(lo.controller)},
                          {"mode", "global"},
                          {"objective", "shears"},
                          {"noise", "later"},
                          {"noise_scale_applied", res.noise_scale},
                          {"lambda", lo.lambda},
                          {"T_initial", "transfer.T"},
                          {"iterations", its},
                          {"final_percent_of_baseline", pct},
                          {"power_change_percent", h.power_change},
                          {"thrust_change_percent", 100.0 * (bl.CT - b0.CT) / b0.CT}};
    h.j["responses"] = plant.responses();
  } catch (const hhcloop::NotConverged& e) {
    h.converged = false;
    h.j = {{"case", o.case_file}, {"mu", t.mu}, {"aero", t.aero}, {"trim", trim_row_json(t)}, {"converged", false}};
    h.j["diagnostics"] = {{"stage", "response"}, {"failure", e.what()}, {"residual_history", e.residual_history()},
                          {"last_iterate", {{"label", "HHC command whose response did NOT converge"},
                                            {"theta_deg", vec(e.theta_deg())}}}};
  }
  progress.done(h.converged);
  return h;
}

// ------------------------------------------------------------------------------------------------
// 4b. Open loop (chapter VIII) and the fixed-gain loop (section 9.2) for one aerodynamic model at the
// HHC advance ratio: phase sweep (8.2, 1/3 deg sin(4 psi - phi), 90-degree steps as the report),
// linearity in theta_cc from -1/3 to 3 deg (8.3), T by 1/3-degree increments (8.4) and five
// fixed-gain iterations (Eqn 9.1 corrected, docs/hhc.md 4.3).

struct OpenLoopOutcome {
  bool converged = false;
  json j;
  std::string phase_csv, linearity_csv, loops_csv;  // rows without header
};

// T_known: the transfer matrix of the same plant when the HHC study already computed it (skips the
// six increments).
OpenLoopOutcome open_loop_study(const Case& c, const Blade& blade, const TrimRow& t, const Eigen::MatrixXd* T_known,
                                Progress& progress) {
  OpenLoopOutcome r;
  r.j = {{"mu", t.mu}, {"aero", t.aero}};
  progress.start(fmt::format("HHC open loop + fixed gain at mu {:g} ({})", t.mu, t.aero));
  if (!t.converged) {
    r.j["converged"] = false;
    r.j["diagnostics"] = {{"stage", "trim"}, {"failure", t.failure}};
    progress.done(false);
    return r;
  }
  hhcloop::NonlinearPlant plant(c, blade, trimmed_controls(t), shear_plant_options(c, t.aero));
  try {
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(6);
    const auto base = plant.evaluate(zero);
    const std::vector<double> phases = {0.0, 90.0, 180.0, 270.0, 360.0};
    for (int ch = 0; ch < 3; ++ch)
      for (const auto& p : hhcloop::phase_sweep(plant, ch, 1.0 / 3.0, phases)) {
        r.phase_csv += fmt::format("{},{},{}", t.aero, ch, p.phase_deg);
        for (std::size_t k = 0; k < 6; ++k)
          r.phase_csv += fmt::format(",{:.10g},{:.6g}", p.eval.loads.hub[k].peak_to_peak,
                                     100.0 * p.eval.loads.hub[k].peak_to_peak / base.loads.hub[k].peak_to_peak);
        r.phase_csv += "\n";
      }
    std::vector<double> amps;
    for (int k = -1; k <= 9; k += 2) amps.push_back(k / 3.0);
    for (const auto& e : hhcloop::amplitude_sweep(plant, 3, amps)) {
      r.linearity_csv += fmt::format("{},{:.6g}", t.aero, e.theta_deg(3));
      for (Eigen::Index k = 0; k < 6; ++k) r.linearity_csv += fmt::format(",{:.10g}", e.Z(k));
      for (std::size_t k = 0; k < 3; ++k) r.linearity_csv += fmt::format(",{:.10g}", e.loads.hub[k].peak_to_peak);
      r.linearity_csv += "\n";
    }
    hhcloop::ClosedLoopOptions lo;
    lo.controller = hhcloop::ControllerKind::fixed_gain;
    lo.iterations = 5;
    const auto res = hhcloop::run_closed_loop(plant, lo, T_known);
    const auto& b0 = res.evaluations.front().loads;
    json its = json::array();
    for (std::size_t i = 0; i < res.evaluations.size(); ++i) {
      const auto& e = res.evaluations[i];
      r.loops_csv += fmt::format("{},fixed-gain,{}", t.aero, i);
      for (std::size_t k = 0; k < 6; ++k) r.loops_csv += fmt::format(",{:.6g}", 100.0 * e.loads.hub[k].peak_to_peak / b0.hub[k].peak_to_peak);
      for (Eigen::Index k = 0; k < 6; ++k) r.loops_csv += fmt::format(",{:.6g}", e.theta_deg(k));
      r.loops_csv += "\n";
      its.push_back({{"index", i}, {"theta_deg", vec(e.theta_deg)}, {"Z", vec(e.Z)}});
    }
    r.j["T_increments"] = matrix_json(res.T_initial);
    r.j["fixed_gain"] = {{"iterations", its}};
    r.j["responses"] = plant.responses();
    r.j["converged"] = true;
    r.converged = true;
  } catch (const hhcloop::NotConverged& e) {
    r.j["converged"] = false;
    r.j["diagnostics"] = {{"stage", "response"}, {"failure", e.what()}, {"residual_history", e.residual_history()},
                          {"last_iterate", {{"label", "HHC command whose response did NOT converge"},
                                            {"theta_deg", vec(e.theta_deg())}}}};
    r.phase_csv.clear(), r.linearity_csv.clear(), r.loops_csv.clear();
  }
  progress.done(r.converged);
  return r;
}

// ------------------------------------------------------------------------------------------------
// 5. Figures.

// scripts/plot_run.py: next to the executable's tree (build/bin/hhcsim -> scripts/) or the source.
std::string find_plot_script() {
  std::vector<fs::path> candidates;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    candidates.push_back(exe.parent_path().parent_path().parent_path() / "scripts" / "plot_run.py");
    candidates.push_back(exe.parent_path().parent_path() / "scripts" / "plot_run.py");
  }
  candidates.push_back(fs::path(__FILE__).parent_path().parent_path().parent_path() / "scripts" / "plot_run.py");
  for (const auto& p : candidates)
    if (fs::exists(p, ec)) return p.string();
  return {};
}

// Runs /usr/bin/python3 SCRIPT DIR (no shell: an argument vector; common/process.hpp: own process
// group, terminated with us); returns its exit status, -1 if it could not run.
int run_python(const std::string& script, const std::string& dir) {
  hhc::process::Options po;
  po.stdout_to_stderr = true;  // stdout is the summary table
  po.fault_point = "plot";
  return hhc::process::run({"/usr/bin/python3", script, dir}, po);
}

json make_figures(const RunOptions& o, Progress& progress) {
  progress.start("figures (scripts/plot_run.py)");
  json f;
  if (o.no_plots) {
    f = {{"status", "skipped"}, {"reason", "--no-plots"}};
  } else if (!fs::exists("/usr/bin/python3")) {
    f = {{"status", "skipped"}, {"reason", "/usr/bin/python3 not found"}};
  } else {
    const std::string script = find_plot_script();
    if (script.empty()) {
      f = {{"status", "skipped"}, {"reason", "scripts/plot_run.py not found"}};
    } else {
      const int rc = run_python(script, o.out);
      if (rc == 0) {
        f = {{"status", "written"},
             {"files", {"trim.png", "stability.png", "hubloads.png", "phase.png", "linearity.png", "loops.png"}}};
      } else if (rc == 4) {
        f = {{"status", "skipped"}, {"reason", "matplotlib is not installed for /usr/bin/python3"}};
      } else {
        f = {{"status", "failed"}, {"reason", fmt::format("scripts/plot_run.py exited with {}", rc)}};
      }
    }
  }
  if (f["status"] != "written") std::cerr << "hhcsim run: warning: no figures: " << f["reason"].get<std::string>() << "\n";
  progress.done(true);
  return f;
}

// ------------------------------------------------------------------------------------------------

std::string cell(bool converged, const std::string& s) { return converged ? s : "NOT CONVERGED"; }

int run_studies(const RunOptions& o) {
  const auto t_start = Clock::now();
  // Bad input first (exit 2, nothing written): the case and its frequency targets.
  Case c = load_case(o.case_file);
  std::vector<std::string> notes;
  const Blade blade = structure::apply_frequency_targets(c, &notes);
  // A new or empty folder, or one a previous `hhcsim run` wrote (its files removed first; manifest.json).
  OutputFolder folder(o.out, "hhcsim run", "--out");
  const auto file = [&](const std::string& name) { return folder.file(name); };

  const double hhc_mu = o.hhc_mu;
  const std::vector<double> mus = o.quick ? std::vector<double>{hhc_mu} : o.mu;
  const std::vector<std::string> aeros = o.quick ? std::vector<std::string>{"quasisteady"} : o.aero;
  // The HHC closed loop with the unsteady model when it is among them (chapters IX-XI), else the first.
  const std::string hhc_aero =
      std::find(aeros.begin(), aeros.end(), "unsteady") != aeros.end() ? "unsteady" : aeros.front();
  const int n_mu = static_cast<int>(mus.size()), n_aero = static_cast<int>(aeros.size());
  Progress progress(1 + n_mu * (n_aero + 1) + n_mu * n_aero + 1 + n_aero + 1);
  json summary;
  summary["case"] = o.case_file;
  summary["quick"] = o.quick;
  summary["mu"] = mus;
  summary["aero"] = aeros;
  bool all_converged = true;

  // 1. Modes.
  progress.start("modes");
  const structure::ModeSet modes =
      structure::compute_modes(blade, c.discretization.elements, c.discretization.modes, c.collective);
  std::string modes_csv;
  const json modes_j = modes_study(o, c, blade, notes, modes, &modes_csv);
  write_file_atomically(file("modes.json"), modes_j.dump(2) + "\n");
  write_file_atomically(file("modes.csv"), modes_csv);
  summary["studies"]["modes"] = {{"converged", true}, {"files", {"modes.json", "modes.csv"}}};
  progress.done(true);
  hhc::fault::point("study");  // tests: a signal after the first result files are written

  // 2. Trim: full trim per aerodynamic model, flap trim.
  std::vector<TrimRow> trims;
  for (double mu : mus) {
    for (const auto& aero : aeros) {
      progress.start(fmt::format("full trim mu {:.1f} ({})", mu, aero));
      trims.push_back(full_trim_row(c, blade, mu, aero));
      progress.done(trims.back().converged);
    }
    progress.start(fmt::format("flap trim mu {:.1f}", mu));
    trims.push_back(flap_trim_row(c, blade, modes, mu));
    progress.done(trims.back().converged);
  }
  write_file_atomically(file("trim.csv"), trim_csv(trims));
  json tj = json::array();
  bool trim_ok = true;
  for (const auto& t : trims) {
    tj.push_back(trim_row_json(t));
    trim_ok = trim_ok && t.converged;
  }
  summary["studies"]["trim"] = {{"converged", trim_ok}, {"files", {"trim.csv"}}, {"points", tj}};
  all_converged = all_converged && trim_ok;

  // 3. Trimmed response (each trimmed with its own aerodynamic model).
  const auto full_trim_of = [&](double mu, const std::string& aero) -> const TrimRow& {
    for (const auto& t : trims)
      if (t.method == "full" && t.mu == mu && t.aero == aero) return t;
    throw std::logic_error("no full trim for mu " + std::to_string(mu));
  };
  std::vector<ResponseRow> responses;
  for (double mu : mus)
    for (const auto& aero : aeros) {
      progress.start(fmt::format("trimmed response mu {:.1f} ({})", mu, aero));
      responses.push_back(response_row(c, blade, full_trim_of(mu, aero)));
      progress.done(responses.back().converged);
    }
  write_file_atomically(file("response.csv"), response_csv(responses, c.discretization.modes));
  write_file_atomically(file("floquet.csv"), floquet_csv(responses));
  json rj = json::array();
  bool resp_ok = true;
  for (const auto& r : responses) {
    rj.push_back(response_row_json(r));
    resp_ok = resp_ok && r.converged;
  }
  summary["studies"]["response"] = {{"converged", resp_ok}, {"files", {"response.csv", "floquet.csv"}}, {"points", rj}};
  all_converged = all_converged && resp_ok;

  // 4. HHC at mu = 0.3 (its trim: the full trim of study 2 with the HHC's aerodynamic model).
  const bool hhc_trim_done = std::find(aeros.begin(), aeros.end(), hhc_aero) != aeros.end() &&
                             std::find(mus.begin(), mus.end(), hhc_mu) != mus.end();
  const TrimRow hhc_trim = hhc_trim_done ? full_trim_of(hhc_mu, hhc_aero)
                               : full_trim_row(c, blade, hhc_mu, hhc_aero);
  const HhcOutcome hhc = hhc_study(o, c, blade, hhc_trim, progress);
  write_file_atomically(file("hhc.json"), hhc.j.dump(2) + "\n");
  json hs = {{"converged", hhc.converged}, {"files", {"hhc.json"}}, {"mu", hhc_mu}, {"aero", hhc_aero}};
  if (hhc.converged) {
    hs["T_max_abs"] = hhc.T_max;
    json pct;
    for (std::size_t k = 0; k < 6; ++k) pct[hubloads::hub_name(static_cast<int>(k))] = hhc.percent[k];
    hs["final_percent_of_baseline"] = pct;
    hs["power_change_percent"] = hhc.power_change;
  } else {
    hs["diagnostics"] = hhc.j["diagnostics"];
  }
  summary["studies"]["hhc"] = hs;
  all_converged = all_converged && hhc.converged;

  // 4b. Open loop and fixed gain for each aerodynamic model at the HHC advance ratio.
  {
    std::string phase = "aero,channel,phase_deg";
    for (int k = 0; k < 6; ++k) phase += fmt::format(",pp_{0},pct_{0}", hubloads::hub_name(k));
    phase += "\n";
    std::string lin = "aero,theta_cc_deg,s_vt_s4,s_vt_c4,s_lt_s4,s_lt_c4,s_ln_s4,s_ln_c4,pp_vertical,pp_lateral,pp_longitudinal\n";
    std::string loops = "aero,controller,iteration";
    for (int k = 0; k < 6; ++k) loops += fmt::format(",pct_{}", hubloads::hub_name(k));
    loops += ",theta_0s,theta_0c,theta_cs,theta_cc,theta_ss,theta_sc\n";
    json oj = json::array();
    bool ok = true;
    for (const auto& aero : aeros) {
      // The HHC study's trim and transfer matrix for its aerodynamic model; the others trimmed here.
      const bool same = aero == hhc_aero;
      const bool done = std::find(mus.begin(), mus.end(), hhc_mu) != mus.end();
      const TrimRow tr = same ? hhc_trim : done ? full_trim_of(hhc_mu, aero) : full_trim_row(c, blade, hhc_mu, aero);
      const OpenLoopOutcome ol =
          open_loop_study(c, blade, tr, same && hhc.converged ? &hhc.T : nullptr, progress);
      phase += ol.phase_csv, lin += ol.linearity_csv, loops += ol.loops_csv;
      oj.push_back(ol.j);
      ok = ok && ol.converged;
    }
    write_file_atomically(file("hhc_open_loop.json"), oj.dump(2) + "\n");
    write_file_atomically(file("phase.csv"), phase);
    write_file_atomically(file("linearity.csv"), lin);
    write_file_atomically(file("loops.csv"), loops);
    summary["studies"]["hhc_open_loop"] = {
        {"converged", ok}, {"mu", hhc_mu}, {"aero", aeros},
        {"files", {"hhc_open_loop.json", "phase.csv", "linearity.csv", "loops.csv"}}};
    all_converged = all_converged && ok;
  }

  // 5. Figures.
  folder.record({"trim.png", "stability.png", "hubloads.png", "phase.png", "linearity.png", "loops.png"});
  summary["figures"] = make_figures(o, progress);
  summary["converged"] = all_converged;
  summary["wall_s"] = seconds_since(t_start);
  write_file_atomically(file("summary.json"), summary.dump(2) + "\n");
  folder.finish();

  // Summary table.
  std::cout << fmt::format("hhcsim run {} -> {}{}\n", o.case_file, o.out, o.quick ? " (quick: mu 0.3, quasisteady)" : "");
  std::cout << "\nmodes at collective " << fmt::format("{:.3f}", c.collective / kDeg) << " deg (/rev):";
  for (const auto& m : modes.modes())
    std::cout << fmt::format("  {}:{:.4f} {}", m.index, m.frequency_per_rev, structure::to_string(m.dominant));
  std::cout << "\n\ntrim                          theta0   theta1s  theta1c   lambda    alpha (deg)\n";
  for (const auto& t : trims)
    std::cout << fmt::format("  mu {:.1f} {:<4} {:<11}  {}\n", t.mu, t.method, t.aero,
                             cell(t.converged, fmt::format("{:8.4f} {:8.4f} {:8.4f} {:8.5f} {:8.4f}", t.x.theta0 / kDeg,
                                                           t.x.theta1s / kDeg, t.x.theta1c / kDeg, t.x.lambda,
                                                           t.x.alpha / kDeg)));
  std::cout << "\nresponse              max Re(Floquet)  N_b/rev peak-to-peak / I_b:\n"
               "                      (per rev)     vertical  lateral  longit.  pitch    roll     yaw      C_T        C_P\n";
  for (const auto& r : responses) {
    std::string v;
    if (r.converged) {
      v = fmt::format("{:9.5f}    ", max_real(r, 0));
      for (double p : r.pp) v += fmt::format(" {:8.2e}", p);
      v += fmt::format(" {:10.4e} {:10.4e}", r.CT, r.CP);
    }
    std::cout << fmt::format("  mu {:.1f} {:<11}  {}\n", r.mu, r.aero, cell(r.converged, v));
  }
  std::cout << fmt::format("\nHHC at mu {:g} ({}): ", hhc_mu, hhc_aero);
  if (hhc.converged) {
    std::cout << fmt::format("max |T| {:.3e} per deg; cautious global, {} iterations: pp in % of baseline", hhc.T_max,
                             hhc.iterations);
    for (std::size_t k = 0; k < 6; ++k) std::cout << fmt::format(" {} {:.1f}", hubloads::hub_name(static_cast<int>(k)), hhc.percent[k]);
    std::cout << fmt::format("; C_P {:+.2f} %\n", hhc.power_change);
  } else {
    std::cout << "NOT CONVERGED\n";
  }
  std::cout << fmt::format("\nfigures: {}\nconverged: {}   ({:.1f} s; summary.json)\n",
                           summary["figures"]["status"].get<std::string>(), all_converged ? "true" : "false",
                           seconds_since(t_start));
  if (!all_converged) {
    std::cerr << "hhcsim run: some studies did not converge (summary.json: converged false)\n";
    return 3;
  }
  return 0;
}

}  // namespace

void register_run(CLI::App& app, Action& action) {
  auto o = std::make_shared<RunOptions>();
  CLI::App* s = app.add_subcommand("run", "the report's studies of one rotor: modes, trim, response, hub loads, HHC");
  s->add_option("case", o->case_file, "case file (TOML)")->required();
  s->add_option("--out", o->out, "output folder (created)")->required();
  s->add_flag("--quick", o->quick, "only mu = --hhc-mu and quasisteady aerodynamics");
  s->add_option("--mu", o->mu, "advance ratios of the trim and response sweep (default 0 0.1 0.2 0.3 0.4)")
      ->expected(1, 20)
      ->check(CLI::Range(0.0, 0.99));
  s->add_option("--aero", o->aero, "aerodynamic models of the studies (default quasisteady unsteady; OH-6A, chapter XI: unsteady)")
      ->expected(1, 2)
      ->check(CLI::IsMember({"quasisteady", "unsteady"}));
  s->add_option("--hhc-mu", o->hhc_mu, "advance ratio of the HHC study (report: 0.3; OH-6A, chapter XI: 0.253)")
      ->check(CLI::Range(0.0, 0.99));
  s->add_flag("--no-plots", o->no_plots, "do not run scripts/plot_run.py");
  s->callback([o, &action]() { action = [o]() { return run_studies(*o); }; });
}

}  // namespace hhc::cli
