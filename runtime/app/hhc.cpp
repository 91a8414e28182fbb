// `hhcsim hhc CASE --mu M --controller ...`: closed-loop HHC on the nonlinear model (chapters IX-XI)
// and `hhcsim hhc-open CASE --mu M --study transfer|phase|linearity`: open loop (chapter VIII).
// Conventions (theta in degrees, Eqn 6.92; Z of 6.93 / 10.2): hhc/hhc/plant.hpp, docs/hhc.md.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "hhc/analysis/rotor_analysis.hpp"
#include "hhc/case.hpp"
#include "hhc/cli.hpp"
#include "hhc/parallel.hpp"
#include "hhc/constants.hpp"
#include "hhc/hhc/plant.hpp"
#include "hhc/trim/full_trim.hpp"

namespace hhc::cli {

namespace {


struct HhcOptions {
  std::string case_file;
  double mu = 0.3;
  std::string controller = "fixed-gain", mode = "global", objective = "shears";
  std::string aero = "unsteady", apparent_mass = "on";
  std::string linearize = "full";      // Floquet linearization of the unsteady model (docs/stability.md)
  std::string solver = "quasilinearization";  // periodic solver of the trim and the plant (docs/response.md)
  std::string convention = "printed";  // sign convention of the HHC input harmonics (plant.hpp)
  std::string inputs = "hhc";          // control inputs: hhc | ibc:LIST | hhc+ibc:LIST
  bool retrim = false;                 // re-trim inside the loop with the commanded inputs
  int iterations = 5;
  double step_mu = -1.0;
  int step_iterations = 5;
  double lambda = 1.0, max_amplitude = 0.0;
  double relaxation = 1.0;                          // relaxed HHC, (0, 1]
  double t_hat_rotation_deg = 0.0, t_hat_gain = 1.0;  // deliberately wrong T_hat
  std::string noise = "later";
  std::string noise_scale = "1";  // multiplies every Kalman variance (units of Z^2), or "auto"
  std::string transfer = "increments";  // increments | central (the initial T)
  int threads = 0;                      // threads inside one analysis (0: the machine's)
  double central_step = 0.02;
  bool json = false, timing = false, verbose = false;
  std::string csv;
  double tolerance = 1e-6;
  int harmonics = 0;
  // open loop
  std::string study = "transfer";
  std::string channel;  // phase study: "" all, or 0 | c | s (parse_channel)
  double phase_step = 90.0;
  bool exact = false;
  double load_step = 1e-3;
};

response::ModelOptions model_options(const HhcOptions& o) {
  response::ModelOptions mo;
  mo.aero = o.aero == "quasisteady" ? response::AeroModel::quasisteady : response::AeroModel::unsteady;
  mo.apparent_mass = o.apparent_mass == "on";
  return mo;
}

// The full trim's options: the trim on the reported model, the plant's harmonics (0: the case's).
trim::FullTrimOptions full_trim_options(const HhcOptions& o) {
  trim::FullTrimOptions fo;
  fo.model = model_options(o);
  fo.harmonics = o.harmonics;
  fo.response.solver = response::parse_periodic_solver(o.solver);
  fo.response.threads = o.threads > 0 ? o.threads : hardware_threads();
  fo.verbose = o.verbose;
  return fo;
}

// Full propulsive trim (section 3.3.3) at mu; returns false (and prints the diagnostics) if it fails.
// x_out: the trimmed variables (the start of --retrim).
bool trim_at(const analysis::RotorAnalysis& rotor, double mu, const HhcOptions& o, response::Controls& ctl,
             nlohmann::ordered_json& trim_j, nlohmann::ordered_json& fail_j, trim::TrimVariables* x_out = nullptr) {
  const auto t = rotor.trim(analysis::TrimMethod::full, mu, full_trim_options(o));
  trim_j = {{"method", "full"}, {"mu", mu}, {"theta0_deg", t.x.theta0 / kDeg}, {"theta1s_deg", t.x.theta1s / kDeg},
            {"theta1c_deg", t.x.theta1c / kDeg}, {"lambda", t.x.lambda}, {"alpha_deg", t.x.alpha / kDeg},
            {"converged", t.converged}, {"residual_norm", t.residual_norm}};
  if (!t.converged) {
    fail_j = {{"stage", "trim"}, {"mu", mu}, {"failure", t.failure}, {"residual_history", t.residual_history},
              {"last_iterate", {{"label", "last trim iterate, NOT a trimmed state"}, {"theta0_deg", t.x.theta0 / kDeg},
                                {"theta1s_deg", t.x.theta1s / kDeg}, {"theta1c_deg", t.x.theta1c / kDeg},
                                {"lambda", t.x.lambda}, {"alpha_deg", t.x.alpha / kDeg}}}};
    return false;
  }
  ctl = rotor.controls(t);
  if (x_out) *x_out = t.x;
  return true;
}

control::ControlInputSet parse_inputs(const std::string& spec) {
  try {
    return control::ControlInputSet::parse(spec);
  } catch (const std::invalid_argument& e) {
    throw InputError("(command line)", "--inputs", e.what());
  }
}

hhcloop::PlantOptions plant_options(const HhcOptions& o, const Case& c) {
  hhcloop::PlantOptions po;
  po.model = model_options(o);
  po.linearization = o.linearize == "full" ? response::Linearization::full : response::Linearization::frozen_H;
  po.convention = hhcloop::parse_hhc_convention(o.convention);
  po.response.harmonics = o.harmonics > 0 ? o.harmonics : c.discretization.harmonics;
  po.response.tolerance = o.tolerance;
  po.response.solver = response::parse_periodic_solver(o.solver);
  po.response.threads = o.threads > 0 ? o.threads : hardware_threads();
  po.objective = hhcloop::parse_objective(o.objective);
  po.inputs = parse_inputs(o.inputs);
  return po;
}

// --retrim: the same full trim as the baseline's (on the reported model, RotorAnalysis::full_trim)
// with the commanded HHC / IBC pitch held fixed, started from the previous trim. The rotor outlives
// the plant (and so this callback).
void add_retrim(hhcloop::PlantOptions& po, const analysis::RotorAnalysis& rotor, double mu, const HhcOptions& o,
                const trim::TrimVariables& start) {
  auto last = std::make_shared<trim::TrimVariables>(start);
  po.retrim = [&rotor, mu, fo0 = full_trim_options(o), last](const response::Controls& with, response::Controls& out) {
    trim::FullTrimOptions fo = fo0;
    fo.hhc = with.hhc;
    fo.ibc = with.ibc;
    const auto t = rotor.full_trim(mu, fo, last.get());
    if (!t.converged) return false;
    *last = t.x;
    out = with;
    out.lambda = t.x.lambda, out.theta0 = t.x.theta0, out.theta1s = t.x.theta1s, out.theta1c = t.x.theta1c;
    return true;
  };
}

nlohmann::ordered_json trim_controls_json(const response::Controls& t) {
  return {{"theta0_deg", t.theta0 / kDeg}, {"theta1s_deg", t.theta1s / kDeg}, {"theta1c_deg", t.theta1c / kDeg},
          {"lambda", t.lambda}};
}

nlohmann::ordered_json harmonics_json(const hubloads::Harmonics& h) {
  return {{"mean", h.mean}, {"nb_cos", h.nb_cos}, {"nb_sin", h.nb_sin}, {"peak_to_peak", h.peak_to_peak},
          {"peak_to_peak_total", h.peak_to_peak_total}, {"max_abs", h.max_abs}};
}

std::vector<double> vec(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

nlohmann::ordered_json matrix_json(const Eigen::MatrixXd& M) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (Eigen::Index i = 0; i < M.rows(); ++i) a.push_back(vec(M.row(i).transpose()));
  return a;
}

nlohmann::ordered_json eval_json(const hhcloop::PlantEvaluation& e) {
  nlohmann::ordered_json j;
  j["mu"] = e.mu;
  j["theta_deg"] = vec(e.theta_deg);
  j["Z"] = vec(e.Z);
  for (int i = 0; i < 6; ++i) j["hub_loads"][hubloads::hub_name(i)] = harmonics_json(e.loads.hub[static_cast<std::size_t>(i)]);
  j["CT"] = e.loads.CT;
  j["CP"] = e.loads.CP;
  j["CH"] = e.loads.CH;
  nlohmann::ordered_json f = nlohmann::ordered_json::array();
  for (const auto& x : e.floquet) f.push_back({{"real", x.real}, {"imag", x.imag}, {"dominant", x.dominant}, {"mode", x.mode}, {"branch", x.branch}});
  j["floquet"] = f;
  for (int i = 0; i < 6; ++i) j["root_loads"][hubloads::root_name(i)] = harmonics_json(e.loads.root[static_cast<std::size_t>(i)]);
  j["response_iterations"] = e.response_iterations;
  return j;
}

std::string csv_header(const std::vector<std::string>& thnames, const std::vector<std::string>& znames, std::size_t nfloquet) {
  std::string h = "iteration,mu";
  for (const auto& t : thnames) h += "," + t;
  for (const auto& z : znames) h += "," + z;
  for (int i = 0; i < 6; ++i) h += std::string(",pp_") + hubloads::hub_name(i);
  h += ",CT,CP";
  for (int i = 0; i < 6; ++i) h += std::string(",root_pp_") + hubloads::root_name(i);
  for (std::size_t k = 0; k < nfloquet; ++k) h += fmt::format(",floquet_real_{}", k + 1);
  return h + "\n";
}

std::string csv_row(int it, const hhcloop::PlantEvaluation& e) {
  std::string r = fmt::format("{},{:.6g}", it, e.mu);
  for (Eigen::Index k = 0; k < e.theta_deg.size(); ++k) r += fmt::format(",{:.10g}", e.theta_deg(k));
  for (Eigen::Index k = 0; k < e.Z.size(); ++k) r += fmt::format(",{:.10g}", e.Z(k));
  for (const auto& h : e.loads.hub) r += fmt::format(",{:.10g}", h.peak_to_peak);
  r += fmt::format(",{:.10g},{:.10g}", e.loads.CT, e.loads.CP);
  // Rotating root loads: max - min of the history (section 10.4's "maximum peak-to-peak value").
  for (const auto& h : e.loads.root) r += fmt::format(",{:.10g}", h.peak_to_peak_total);
  for (const auto& f : e.floquet) r += fmt::format(",{:.10g}", f.real);
  return r + "\n";
}

int not_converged(const HhcOptions& o, const nlohmann::ordered_json& diag, const std::string& msg) {
  nlohmann::ordered_json j;
  j["case"] = o.case_file;
  j["mu"] = o.mu;
  j["converged"] = false;
  j["diagnostics"] = diag;
  std::cout << j.dump(2) << "\n";
  std::cerr << "hhcsim hhc: " << msg << "\n";
  return 3;
}

nlohmann::ordered_json response_failure(const hhcloop::PlantFailure& e) {
  return {{"stage", "response"}, {"failure", e.failure}, {"residual_history", e.residual_history},
          {"last_iterate", {{"label", "HHC command whose response did NOT converge"}, {"theta_deg", vec(e.theta_deg)}}}};
}

// --noise-scale: a finite number > 0, or "auto" (returned as 0: ClosedLoopOptions::noise_in_report_units).
double parse_noise_scale(const std::string& v) {
  if (v == "auto") return 0.0;
  double s = 0.0;
  std::size_t used = 0;
  try {
    s = std::stod(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != v.size() || !std::isfinite(s) || !(s > 0.0))
    throw InputError("(command line)", "--noise-scale", "a finite number > 0 or auto, got '" + v + "'");
  return s;
}

int run_hhc(const HhcOptions& o) {
  const auto t_start = std::chrono::steady_clock::now();
  const hhcloop::ControllerKind kind = hhcloop::parse_controller(o.controller);  // InputError -> exit 2
  const double noise_scale = parse_noise_scale(o.noise_scale);                   // 0: auto
  const control::ControlInputSet inputs = parse_inputs(o.inputs);
  if (!inputs.is_full_hhc() && o.max_amplitude > 0.0)
    throw InputError("(command line)", "--max-amplitude-deg", "the amplitude limit applies to --inputs hhc only");
  if (o.retrim && o.step_mu > 0.0)
    throw InputError("(command line)", "--retrim", "not with --step-mu (the re-trim is at --mu)");
  if (!inputs.is_full_hhc() && noise_scale == 0.0)
    throw InputError("(command line)", "--noise-scale", "auto needs --inputs hhc (Tables 8.1, 8.2 are 6 x 6)");
  if (!control::valid_relaxation(o.relaxation))
    throw InputError("(command line)", "--relaxation", fmt::format("a number in (0, 1], got {}", o.relaxation));
  if (!std::isfinite(o.t_hat_rotation_deg))
    throw InputError("(command line)", "--t-hat-rotation-deg", "a finite angle in degrees");
  if (!(o.t_hat_gain > 0.0) || !std::isfinite(o.t_hat_gain))
    throw InputError("(command line)", "--t-hat-gain", fmt::format("a finite number > 0, got {}", o.t_hat_gain));
  const analysis::RotorAnalysis rotor(load_case(o.case_file));
  const Case& c = rotor.rotor_case();
  response::Controls ctl;
  trim::TrimVariables x0;
  nlohmann::ordered_json trim_j, fail_j;
  if (o.verbose) std::cerr << fmt::format("hhcsim hhc: full trim at mu {}\n", o.mu);
  if (!trim_at(rotor, o.mu, o, ctl, trim_j, fail_j, &x0)) return not_converged(o, fail_j, "trim did not converge");
  hhcloop::PlantOptions popt = plant_options(o, c);
  if (o.retrim) add_retrim(popt, rotor, o.mu, o, x0);
  const auto plant_ptr = rotor.plant(ctl, popt);
  hhcloop::NonlinearPlant& plant = *plant_ptr;
  hhcloop::ClosedLoopOptions lo;
  lo.controller = kind;
  lo.mode = o.mode == "local" ? control::Model::kLocal : control::Model::kGlobal;
  lo.iterations = o.iterations;
  lo.noise = o.noise == "first" ? control::KalmanNoise::first_study() : control::KalmanNoise::later_study();
  if (noise_scale > 0.0)
    lo.noise = lo.noise.scaled(noise_scale);
  else
    lo.noise_in_report_units = true;
  lo.lambda = o.lambda;
  lo.max_amplitude_deg = o.max_amplitude;
  lo.relaxation = o.relaxation;
  lo.t_hat_rotation_deg = o.t_hat_rotation_deg;
  lo.t_hat_gain = o.t_hat_gain;
  const auto znames = hhcloop::measurement_names(plant.options().objective, c.rotor.blades);
  hhcloop::ClosedLoopResult res;
  std::vector<control::IterationRecord> step_records;
  std::vector<hhcloop::PlantEvaluation> step_evals;
  nlohmann::ordered_json step_trim_j;
  Eigen::MatrixXd T_central;
  if (o.transfer == "central") {
    if (o.verbose) std::cerr << "hhcsim hhc: initial T by central differences\n";
    const auto cen = hhcloop::transfer_matrix_central(plant, Eigen::VectorXd::Zero(inputs.size()), o.central_step);
    if (!cen.converged) return not_converged(o, response_failure(cen.diagnostics), cen.diagnostics.failure);
    T_central = cen.T;
    res = hhcloop::run_closed_loop(plant, lo, &T_central);
  } else {
    res = hhcloop::run_closed_loop(plant, lo);
  }
  if (!res.converged) return not_converged(o, response_failure(res.diagnostics), res.diagnostics.failure);
  if (o.step_mu > 0.0) {
    response::Controls ctl2;
    if (!trim_at(rotor, o.step_mu, o, ctl2, step_trim_j, fail_j))
      return not_converged(o, fail_j, "trim at the step advance ratio did not converge");
    plant.set_trim(ctl2);
    auto cont = hhcloop::continue_loop(plant, res.setup, res.records.back().theta, o.step_iterations, &step_evals);
    if (!cont.converged) return not_converged(o, response_failure(cont.diagnostics), cont.diagnostics.failure);
    step_records = std::move(cont.records);
  }
  if (o.verbose)
    for (std::size_t i = 0; i < res.evaluations.size(); ++i) {
      const auto& e = res.evaluations[i];
      std::cerr << fmt::format("hhcsim hhc: iteration {}: pp shears {:.4e} {:.4e} {:.4e}\n", i,
                               e.loads.hub[0].peak_to_peak, e.loads.hub[1].peak_to_peak, e.loads.hub[2].peak_to_peak);
    }
  // A controller that held theta (no minimum of its cost, a singular T without a policy, invalid
  // input) leaves the vibration as it was: said on stderr, not only in iterations[].control_status.
  {
    int held = 0;
    std::string why;
    for (std::size_t i = 1; i < res.records.size(); ++i) {
      const control::ControlStatus st = res.records[i].control_status;
      if (st == control::ControlStatus::kSingular || st == control::ControlStatus::kNotPositiveDefinite ||
          st == control::ControlStatus::kInvalidInput) {
        ++held;
        if (why.empty()) why = control::to_string(st);
      }
    }
    if (held > 0)
      std::cerr << fmt::format(
          "hhcsim hhc: warning: the {} controller held theta in {} of {} iterations (control_status {}{}; "
          "docs/hhc.md section 4)\n",
          hhcloop::to_string(kind), held, res.records.size() - 1, why,
          kind == hhcloop::ControllerKind::dual && why == "not-positive-definite"
              ? ": too much dual probing for this plant, try a smaller --lambda"
              : "");
  }
  nlohmann::ordered_json j;
  j["case"] = o.case_file;
  j["mu"] = o.mu;
  j["converged"] = true;
  j["controller"] = hhcloop::to_string(kind);
  j["mode"] = kind == hhcloop::ControllerKind::fixed_gain || kind == hhcloop::ControllerKind::lms ? "local" : o.mode;
  j["objective"] = o.objective;
  j["options"] = {{"aero", o.aero}, {"apparent_mass", o.apparent_mass}, {"linearize", o.linearize}, {"solver", o.solver}, {"convention", o.convention}, {"noise", o.noise}, {"noise_scale", o.noise_scale}, {"lambda", o.lambda},
                  {"transfer", o.transfer}};
  j["units"] = {{"theta", "deg, Eqn 6.92 order [0s, 0c, cs, cc, ss, sc]"},
                {"Z", "N_b/rev sine, cosine hub-load harmonics normalized by I_b (5.59), Eqn 6.93 / 10.2 order"},
                {"T", "Z per degree"}};
  j["trim"] = trim_j;
  j["measurement_names"] = znames;
  if (!inputs.is_full_hhc() || o.retrim) {
    // Individual blade control / re-trim (beyond the report): the input set and, with --retrim,
    // the trim of each iteration against the baseline trim.
    j["inputs"] = {{"spec", inputs.spec()}, {"names", inputs.names()}, {"retrim", o.retrim}};
    j["units"]["theta"] = "deg, in the order of inputs.names (HHC of Eqn 6.92, ibc_Ns/ibc_Nc: N/rev rotating-frame pitch)";
  }
  j["T_initial"] = matrix_json(res.T_initial);
  if (o.relaxation != 1.0 || o.t_hat_rotation_deg != 0.0 || o.t_hat_gain != 1.0) {
    // Relaxed HHC / wrong T_hat (beyond the report): the controllers' T_hat and, for the fixed-gain
    // controller, the predicted convergence of (I - alpha K T) with T = T_initial (docs/hhc.md 10).
    j["relaxation"] = {{"alpha", o.relaxation}, {"t_hat_rotation_deg", o.t_hat_rotation_deg}, {"t_hat_gain", o.t_hat_gain}};
    j["relaxation"]["T_hat"] = matrix_json(res.T_hat);
    if (kind == hhcloop::ControllerKind::fixed_gain) {
      const int m = static_cast<int>(res.T_hat.rows()), n = static_cast<int>(res.T_hat.cols());
      const auto pr = control::predict_relaxation(
          control::fixed_gain_iteration_matrix(res.T_hat, res.T_initial, control::Weights::vibration_only(m, n)));
      j["relaxation"]["prediction"] = {{"small_alpha_converges", pr.small_alpha_converges}, {"alpha_max", pr.alpha_max},
                                       {"spectral_radius", pr.spectral_radius(o.relaxation)},
                                       {"converges", pr.converges(o.relaxation)}, {"alpha_best", pr.alpha_best},
                                       {"rho_best", pr.rho_best}};
    }
    // |Z(i)| / |Z(0)| in percent and the first iteration at or below 5 %.
    nlohmann::ordered_json pc = nlohmann::ordered_json::array();
    int first5 = -1;
    const double z0 = res.evaluations.front().Z.norm();
    for (std::size_t i = 0; i < res.evaluations.size(); ++i) {
      const double r = z0 > 0 ? 100.0 * res.evaluations[i].Z.norm() / z0 : 0.0;
      pc.push_back(r);
      if (first5 < 0 && r <= 5.0) first5 = static_cast<int>(i);
    }
    j["relaxation"]["Z_norm_percent_of_baseline"] = pc;
    j["relaxation"]["first_iteration_at_5_percent"] = first5 < 0 ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(first5);
  }
  j["noise_scale_applied"] = res.noise_scale;
  nlohmann::ordered_json its = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < res.evaluations.size(); ++i) {
    nlohmann::ordered_json e = eval_json(res.evaluations[i]);
    e["index"] = i;
    e["control_status"] = control::to_string(res.records[i].control_status);
    e["update_status"] = control::to_string(res.records[i].update_status);
    e["cost"] = res.records[i].cost;
    if (o.retrim) e["trim"] = trim_controls_json(res.evaluations[i].trim);
    its.push_back(e);
  }
  j["iterations"] = its;
  // Peak-to-peak of each hub load at the last iteration relative to the baseline (percent).
  const auto& b0 = res.evaluations.front().loads, &bl = res.evaluations.back().loads;
  for (int i = 0; i < 6; ++i) {
    const double base = b0.hub[static_cast<std::size_t>(i)].peak_to_peak;
    j["final_percent_of_baseline"][hubloads::hub_name(i)] =
        base > 0 ? 100.0 * bl.hub[static_cast<std::size_t>(i)].peak_to_peak / base : 0.0;
  }
  j["power_change_percent"] = 100.0 * (bl.CP - b0.CP) / b0.CP;
  j["thrust_change_percent"] = 100.0 * (bl.CT - b0.CT) / b0.CT;
  if (o.step_mu > 0.0) {
    j["step"]["mu"] = o.step_mu;
    j["step"]["trim"] = step_trim_j;
    nlohmann::ordered_json s = nlohmann::ordered_json::array();
    for (std::size_t i = 0; i < step_evals.size(); ++i) {
      nlohmann::ordered_json e = eval_json(step_evals[i]);
      e["index"] = i;
      e["control_status"] = control::to_string(step_records[i].control_status);
      s.push_back(e);
    }
    j["step"]["iterations"] = s;
  }
  j["responses"] = plant.responses();
  if (o.timing) {
    double responses_s = 0.0;  // periodic responses + hub loads (everything but trim and control)
    for (const auto& e : plant.history()) responses_s += e.time_s;
    j["timing"] = {{"total_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count()},
                   {"responses_s", responses_s}};
  }
  if (!o.csv.empty()) {
    std::string csv = csv_header(inputs.names(), znames, res.evaluations.front().floquet.size());
    for (std::size_t i = 0; i < res.evaluations.size(); ++i) csv += csv_row(static_cast<int>(i), res.evaluations[i]);
    for (std::size_t i = 0; i < step_evals.size(); ++i)
      csv += csv_row(static_cast<int>(res.evaluations.size() + i), step_evals[i]);
    write_file_atomically(o.csv, csv);
  }
  if (o.json) {
    std::cout << j.dump(2) << "\n";
  } else {
    for (std::size_t i = 0; i < res.evaluations.size(); ++i) {
      const auto& e = res.evaluations[i];
      std::string th;
      for (Eigen::Index k = 0; k < e.theta_deg.size(); ++k) th += fmt::format("{}{:.3f}", k ? " " : "", e.theta_deg(k));
      std::cout << fmt::format("iteration {}: theta [{}] deg  pp shears {:.4e} {:.4e} {:.4e}\n", i, th,
                               e.loads.hub[0].peak_to_peak, e.loads.hub[1].peak_to_peak, e.loads.hub[2].peak_to_peak);
    }
  }
  return 0;
}

// Rotation and reflection parts of every 2x2 block of T (hhcloop::block_parts), rows = loads.
nlohmann::ordered_json block_form_json(const Eigen::MatrixXd& T) {
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (int i = 0; i < T.rows() / 2; ++i) {
    nlohmann::ordered_json row = nlohmann::ordered_json::array();
    for (int k = 0; k < 3; ++k) {
      const auto b = hhcloop::block_parts(T, i, k);
      row.push_back({{"rotation", b.rotation()}, {"reflection", b.reflection()},
                     {"form", b.reflection() > b.rotation() ? "reflection" : "rotation"}});
    }
    rows.push_back(row);
  }
  return rows;
}

// The HHC input channels by their harmonic (Eqn 6.88): 0 the collective theta_0, c the cos psi
// channel theta_c, s the sin psi channel theta_s. The report's words (notation list; chapter I;
// section 8.3) are only labels: sin psi = "lateral", cos psi = "longitudinal" -- the opposite of the
// usual helicopter usage (theta_1c lateral, theta_1s longitudinal cyclic), docs/hhc.md.
const char* const kChannelKey[3] = {"theta_0", "theta_c", "theta_s"};
const char* const kChannelCsv[3] = {"0", "c", "s"};
const char* const kChannelLabel[3] = {"collective", "cos psi (the report's longitudinal)", "sin psi (the report's lateral)"};

// -1: all channels. The old numbers 1, 2 and the words lateral/longitudinal are refused (exit 2):
// the old CLI called the cos psi channel 1 "lateral", the report calls it longitudinal.
int parse_channel(const std::string& v) {
  if (v.empty()) return -1;
  if (v == "0" || v == "theta_0") return 0;
  if (v == "c" || v == "theta_c") return 1;
  if (v == "s" || v == "theta_s") return 2;
  std::string why;
  if (v == "1") why = "0, c or s: the old --channel 1 ('lateral (C)') is the cos psi channel, now --channel c";
  else if (v == "2") why = "0, c or s: the old --channel 2 ('longitudinal (S)') is the sin psi channel, now --channel s";
  else if (v == "lateral" || v == "longitudinal" || v == "collective")
    why = "0 (collective), c (cos psi) or s (sin psi): '" + v + "' is ambiguous (the report calls sin psi lateral and "
          "cos psi longitudinal, the usual helicopter usage the opposite)";
  else why = "0 (collective theta_0), c (cos psi channel theta_c) or s (sin psi channel theta_s), got '" + v + "'";
  throw InputError("(command line)", "--channel", why);
}

int run_open(const HhcOptions& o) {
  const int channel = parse_channel(o.channel);  // before any work: a bad value exits 2 at once
  const analysis::RotorAnalysis rotor(load_case(o.case_file));
  response::Controls ctl;
  nlohmann::ordered_json trim_j, fail_j;
  const control::ControlInputSet inputs = parse_inputs(o.inputs);
  if (!inputs.is_full_hhc() && o.study != "transfer")
    throw InputError("(command line)", "--inputs", "the phase and linearity studies need --inputs hhc");
  const Case& c = rotor.rotor_case();
  if (!trim_at(rotor, o.mu, o, ctl, trim_j, fail_j)) return not_converged(o, fail_j, "trim did not converge");
  const auto plant_ptr = rotor.plant(ctl, plant_options(o, c));
  hhcloop::NonlinearPlant& plant = *plant_ptr;
  nlohmann::ordered_json j;
  j["case"] = o.case_file;
  j["mu"] = o.mu;
  j["converged"] = true;
  j["study"] = o.study;
  if (!inputs.is_full_hhc()) j["inputs"] = {{"spec", inputs.spec()}, {"names", inputs.names()}};
  j["options"] = {{"aero", o.aero}, {"apparent_mass", o.apparent_mass}, {"linearize", o.linearize}, {"solver", o.solver}, {"convention", o.convention}};
  j["trim"] = trim_j;
  j["measurement_names"] = hhcloop::measurement_names(plant.options().objective, c.rotor.blades);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(inputs.size());
  std::string csv;
  // The first response that does not converge ends the study (exit 3 with its diagnostics).
  const auto failed = [&](const hhcloop::PlantFailure& f) { return not_converged(o, response_failure(f), f.failure); };
  {
    if (o.study == "transfer") {
      using Clock = std::chrono::steady_clock;
      auto since = [](Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); };
      auto t0 = Clock::now();
      const auto inc = hhcloop::transfer_matrix_increments(plant, zero, 1.0 / 3.0);
      if (!inc.converged) return failed(inc.diagnostics);
      const double t_inc = since(t0);
      j["Z_baseline"] = vec(inc.Z_base);
      j["T_increments"] = matrix_json(inc.T);
      if (inputs.is_full_hhc() && inc.T.rows() % 2 == 0) j["block_form"] = block_form_json(inc.T);
      t0 = Clock::now();
      const auto cen = hhcloop::transfer_matrix_central(plant, zero, o.central_step);
      if (!cen.converged) return failed(cen.diagnostics);
      const double t_cen = since(t0);
      j["T_central"] = matrix_json(cen.T);
      j["central_step_deg"] = o.central_step;
      if (o.exact) {
        // Exact T from the sensitivity of the periodic solution (issue 7): one linear periodic solve
        // for the six inputs (unsteady: fixed point on dH), dZ by a directional derivative of the
        // hub-load integration. Starts cold (no warm start) like the baseline of the increments.
        const auto fresh = rotor.plant(ctl, plant_options(o, rotor.rotor_case()));
        hhcloop::ExactTransferInfo info;
        t0 = Clock::now();
        const auto ex = hhcloop::transfer_matrix_exact(*fresh, zero, o.load_step, &info);
        if (!ex.converged) return failed(ex.diagnostics);
        const double t_ex = since(t0);
        j["T_exact"] = matrix_json(ex.T);
        j["load_step_deg"] = o.load_step;
        const double scale = ex.T.cwiseAbs().maxCoeff();
        j["comparison"] = {
            {"max_abs_T_exact", scale},
            {"exact_vs_increments_rel", (ex.T - inc.T).cwiseAbs().maxCoeff() / scale},
            {"exact_vs_central_rel", (ex.T - cen.T).cwiseAbs().maxCoeff() / scale},
            {"central_vs_increments_rel", (cen.T - inc.T).cwiseAbs().maxCoeff() / scale},
            {"Z_baseline_exact_vs_increments_rel", (ex.Z_base - inc.Z_base).cwiseAbs().maxCoeff() /
                                                       std::max(1e-300, inc.Z_base.cwiseAbs().maxCoeff())}};
        j["timing"] = {{"increments_s", t_inc}, {"central_s", t_cen}, {"exact_s", t_ex},
                       {"exact_response_s", info.response_s}, {"exact_sensitivity_s", info.sensitivity_s},
                       {"exact_loads_s", info.loads_s}};
        j["sensitivity"] = {{"linear_periodic_solves", info.sensitivity_iterations},
                            {"history", info.sensitivity_history},
                            {"base_response_iterations", info.response_iterations}};
      }
    } else if (o.study == "phase") {
      csv = "channel,phase_deg";
      for (int i = 0; i < 6; ++i) csv += std::string(",pp_") + hubloads::hub_name(i);
      csv += "\n";
      const auto& base = plant.evaluate(zero);
      if (!base.converged) return failed(base.diagnostics);
      j["baseline"] = eval_json(base);
      std::vector<double> phases;
      for (double p = 0.0; p <= 360.0 + 1e-9; p += o.phase_step) phases.push_back(p);
      for (int ch = 0; ch < 3; ++ch) {
        if (channel >= 0 && ch != channel) continue;
        nlohmann::ordered_json pts = nlohmann::ordered_json::array();
        const auto sweep = hhcloop::phase_sweep(plant, ch, 1.0 / 3.0, phases);
        if (!sweep.converged) return failed(sweep.diagnostics);
        for (const auto& p : sweep.points) {
          nlohmann::ordered_json e = eval_json(p.eval);
          e["phase_deg"] = p.phase_deg;
          pts.push_back(e);
          csv += fmt::format("{},{}", kChannelCsv[ch], p.phase_deg);
          for (const auto& h : p.eval.loads.hub) csv += fmt::format(",{:.10g}", h.peak_to_peak);
          csv += "\n";
        }
        j["channels"][kChannelKey[ch]] = pts;
        j["channel_labels"][kChannelKey[ch]] = kChannelLabel[ch];
      }
    } else {
      std::vector<double> amps;
      for (int k = -1; k <= 9; k += 2) amps.push_back(k / 3.0);  // -1/3 .. 3 deg in 2/3 steps (8.3)
      nlohmann::ordered_json pts = nlohmann::ordered_json::array();
      csv = "theta_cc_deg,s_vt_s4,s_vt_c4,s_lt_s4,s_lt_c4,s_ln_s4,s_ln_c4,pp_vertical,pp_lateral,pp_longitudinal\n";
      const auto sweep = hhcloop::amplitude_sweep(plant, 3, amps);
      if (!sweep.converged) return failed(sweep.diagnostics);
      for (const auto& e : sweep.points) {
        pts.push_back(eval_json(e));
        csv += fmt::format("{:.6g}", e.theta_deg(3));
        for (Eigen::Index k = 0; k < 6; ++k) csv += fmt::format(",{:.10g}", e.Z(k));
        for (int k = 0; k < 3; ++k) csv += fmt::format(",{:.10g}", e.loads.hub[static_cast<std::size_t>(k)].peak_to_peak);
        csv += "\n";
      }
      j["theta_cc_sweep"] = pts;
    }
  }
  if (!o.csv.empty() && !csv.empty()) write_file_atomically(o.csv, csv);
  j["responses"] = plant.responses();
  std::cout << (o.json ? j.dump(2) : j.dump()) << "\n";
  return 0;
}

void add_common(CLI::App* s, HhcOptions& o) {
  s->add_option("case", o.case_file, "case file (TOML)")->required();
  s->add_option("--mu", o.mu, "advance ratio")->required()->check(CLI::Range(0.0, 1.0));
  s->add_option("--aero", o.aero, "quasisteady | unsteady")->check(CLI::IsMember({"quasisteady", "unsteady"}));
  s->add_option("--apparent-mass", o.apparent_mass, "on | off")->check(CLI::IsMember({"on", "off"}));
  s->add_option("--linearize", o.linearize,
                "full (default: the augmented states of every station in the Floquet state) | frozen-H (H held, our "
                "reading of the report's forward-flight method); unsteady model only")
      ->check(CLI::IsMember({"frozen-H", "full"}));
  s->add_option("--solver", o.solver,
                "periodic solver of the trim and every response: quasilinearization (the report's, section 3.4) | "
                "harmonic-balance (Newton on the harmonics; docs/response.md)")
      ->check(CLI::IsMember({"quasilinearization", "harmonic-balance"}));
  s->add_option("--convention", o.convention,
                "sign of the HHC cosine harmonics: printed (Eqn 6.88) | report (the form of Tables 8.1, 8.2)")
      ->check(CLI::IsMember({"printed", "report"}));
  s->add_option("--objective", o.objective,
                "shears (Eqn 6.93) | shears-moments (Eqn 10.2) | root-shears (rotating root shears at N_b-1, N_b, N_b+1 /rev)")
      ->check(CLI::IsMember({"shears", "shears-moments", "root-shears"}));
  s->add_option("--inputs", o.inputs,
                "control inputs (beyond the report for IBC): hhc (Eqn 6.92) | ibc:LIST | hhc+ibc:LIST, LIST of rotating-frame "
                "pitch harmonics like 2-6 or 2,3,5 (sine and cosine of each)");
  s->add_option("--tolerance", o.tolerance, "N_c of Eqn 3.38 for each response")->check(CLI::PositiveNumber);
  s->add_option("--harmonics", o.harmonics, "harmonics of the response (default: the case's)")->check(CLI::Range(1, 30));
  s->add_option("--central-step", o.central_step, "increment of the central-difference T, deg")->check(CLI::PositiveNumber);
  s->add_option("--csv", o.csv, "write the histories to this CSV (scripts/plot_hhc.py)");
  s->add_flag("--json", o.json, "print JSON to stdout");
  s->add_flag("--verbose", o.verbose, "progress on stderr");
  s->add_option("--threads", o.threads,
                "threads inside one analysis (default 0: the machine's hardware threads; 1: serial); the results are the same for every N")
      ->check(CLI::Range(0, 256));
}

}  // namespace

void register_hhc(CLI::App& app, Action& action) {
  auto ho = std::make_shared<HhcOptions>();
  CLI::App* h = app.add_subcommand("hhc", "closed-loop HHC on the nonlinear model (chapters IX-XI)");
  add_common(h, *ho);
  h->add_option("--controller", ho->controller, "fixed-gain | deterministic | cautious | dual | lms");
  h->add_option("--mode", ho->mode, "local (controller 1) | global (controller 4)")->check(CLI::IsMember({"local", "global"}));
  h->add_option("--iterations", ho->iterations, "closed-loop iterations after the baseline")->check(CLI::Range(0, 100));
  h->add_option("--step-mu", ho->step_mu, "then step to this advance ratio (section 9.4) and continue")->check(CLI::Range(0.0, 1.0));
  h->add_option("--step-iterations", ho->step_iterations, "iterations after the step")->check(CLI::Range(0, 100));
  h->add_option("--lambda", ho->lambda, "lambda_c / lambda_D of cautious / dual control")->check(CLI::PositiveNumber);
  h->add_option("--noise", ho->noise, "Kalman noise of section 9.3: later (default) | first")->check(CLI::IsMember({"later", "first"}));
  h->add_option("--noise-scale", ho->noise_scale,
                "multiply every Kalman variance by this number (the report's values in other units of Z, T); "
                "auto: by (||T|| / ||T of Table 8.1 or 8.2||)^2");
  h->add_option("--max-amplitude-deg", ho->max_amplitude, "limit each HHC channel amplitude (0: none)")->check(CLI::NonNegativeNumber);
  h->add_option("--relaxation", ho->relaxation,
                "relaxed HHC (beyond the report): theta += ALPHA (theta_opt - theta), ALPHA in (0, 1]; 1: the report's");
  h->add_option("--t-hat-rotation-deg", ho->t_hat_rotation_deg,
                "robustness study: rotate every input channel of the controllers' T_hat by this phase (deg)");
  h->add_option("--t-hat-gain", ho->t_hat_gain, "robustness study: multiply the controllers' T_hat by this factor (> 0)");
  h->add_option("--transfer", ho->transfer, "initial T: increments (1/3 deg, section 8.4) | central")
      ->check(CLI::IsMember({"increments", "central"}));
  h->add_flag("--timing", ho->timing, "add timing.{total_s, responses_s}");
  h->add_flag("--retrim", ho->retrim,
              "re-trim the rotor (full trim) with the commanded HHC / IBC pitch before every response (beyond the report)");
  h->callback([ho, &action]() { action = [ho]() { return run_hhc(*ho); }; });

  auto oo = std::make_shared<HhcOptions>();
  CLI::App* p = app.add_subcommand("hhc-open", "open-loop HHC studies (chapter VIII)");
  add_common(p, *oo);
  p->add_option("--study", oo->study, "transfer (8.4) | phase (8.2) | linearity (8.3)")
      ->check(CLI::IsMember({"transfer", "phase", "linearity"}));
  p->add_option("--channel", oo->channel,
                "phase study: 0 (collective), c (cos psi, theta_c) or s (sin psi, theta_s); default all. The report "
                "calls s lateral and c longitudinal (docs/hhc.md)");
  p->add_flag("--exact", oo->exact,
              "transfer study: also T from the sensitivity of the periodic solution (T_exact, comparison, timing)");
  p->add_option("--load-step", oo->load_step, "--exact: step of the hub-load directional derivative, deg")
      ->check(CLI::PositiveNumber);
  p->add_option("--phase-step", oo->phase_step, "phase study step, deg (report: 90)")->check(CLI::Range(1.0, 360.0));
  p->callback([oo, &action]() { action = [oo]() { return run_open(*oo); }; });
}

}  // namespace hhc::cli
