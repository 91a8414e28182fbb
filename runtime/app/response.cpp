// `hhcsim hover CASE` and `hhcsim response CASE --mu M`: hover equilibrium and eigenvalues
// (section 3.2), forward-flight periodic response by quasilinearization and Floquet stability
// (section 3.4). Options and JSON keys: docs/contracts.md, docs/cli.md.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "hhc/analysis/rotor_analysis.hpp"
#include "hhc/case.hpp"
#include "hhc/cli.hpp"
#include "hhc/parallel.hpp"
#include "hhc/constants.hpp"
#include "hhc/hubloads/hubloads.hpp"
#include "hhc/response/augmented.hpp"
#include "hhc/response/hover.hpp"
#include "hhc/response/model.hpp"
#include "hhc/response/periodic.hpp"
#include "hhc/trim/flap_trim.hpp"
#include "hhc/trim/full_trim.hpp"
#include "hhc/structure/modes.hpp"

namespace hhc::cli {

namespace {

constexpr double kUnset = 1e300;

struct SimOptions {
  std::string case_file;
  bool json = false, timing = false;
  std::string aero = "unsteady", apparent_mass = "on", loads = "implicit", jacobian = "analytic";
  std::string linearize = "full", convergence = "norm", reverse_flow = "4.31", axial = "on";
  double mu = kUnset, theta0_deg = kUnset, theta1s_deg = kUnset, theta1c_deg = kUnset, lambda = kUnset;
  int harmonics = 0, max_iterations = 40, tabulate = 65;
  double tolerance = 1e-6;
  std::string csv, hub_history;
  int hub_harmonics = 5;
  bool verbose = false;
  std::string trim = "full";  // flap | full: used when no controls are given
  std::string trim_model = "reported";  // reported | reduced (the full trim's model, docs/trim.md)
  std::string hub_quadrature = "eom";  // eom (the stations of the equations of motion) | report16
  std::string solver = "quasilinearization";  // | harmonic-balance (docs/response.md)
  std::string trim_accelerator = "harmonic-balance";  // | reduced (the quasi-Newton trim's, docs/trim.md)
  int threads = 0;  // threads inside one analysis (0: the machine's; docs/performance.md)
};

void add_common(CLI::App* s, SimOptions& o, bool forward_flight) {
  s->add_option("case", o.case_file, "case file (TOML)")->required();
  s->add_flag("--json", o.json, "print JSON to stdout");
  s->add_option("--aero", o.aero, "quasisteady | unsteady | typical-section")
      ->check(CLI::IsMember({"quasisteady", "unsteady", "typical-section"}));
  s->add_option("--apparent-mass", o.apparent_mass, "on | off (noncirculatory loads)")->check(CLI::IsMember({"on", "off"}));
  std::vector<std::string> loads = {"implicit", "ordered", "ordered-report"};
  for (const auto& f : response::formulation_names())
    if (f.rfind("ordered+", 0) == 0) loads.push_back(f);  // the restore kernels (docs/ordering.md 6.5)
  s->add_option("--loads", o.loads,
                "implicit | ordered | ordered-report | ordered+GROUP (ordered with one group of dropped terms "
                "restored, docs/ordering.md 6.5; quasisteady and unsteady only)")
      ->check(CLI::IsMember(loads));
  s->add_option("--jacobian", o.jacobian, "analytic | fd")->check(CLI::IsMember({"analytic", "fd"}));
  s->add_option("--linearize", o.linearize,
                "full (default: the augmented states of every station in the perturbation state) | frozen-H (H "
                "held, our reading of the report's forward-flight method); unsteady model only")
      ->check(CLI::IsMember({"frozen-H", "full"}));
  s->add_option("--reverse-flow", o.reverse_flow, "4.31 (default) | 4.29")->check(CLI::IsMember({"4.31", "4.29"}));
  s->add_option("--axial-displacement", o.axial, "on | off: u, u*, u** in the loads (the report neglects them)")
      ->check(CLI::IsMember({"on", "off"}));
  s->add_option("--theta0-deg", o.theta0_deg, "collective pitch, deg (default: trimmed)");
  s->add_option("--trim", o.trim, "flap | full: the trim used when no controls are given")
      ->check(CLI::IsMember({"flap", "full"}));
  s->add_option("--trim-model", o.trim_model,
                "reported (default: the full trim converges the reported model) | reduced (the report's "
                "2-element, 4-mode, 2-harmonic trim model of section 3.3.3.3)")
      ->check(CLI::IsMember({"reported", "reduced"}));
  s->add_option("--trim-accelerator", o.trim_accelerator,
                "harmonic-balance (default: the Newton trim with the harmonic-balance sensitivity on the reported "
                "model starts the quasi-Newton full trim, docs/trim.md) | reduced (the reduced model's Powell "
                "trim starts it: 2-3x slower)")
      ->check(CLI::IsMember({"reduced", "harmonic-balance"}));
  s->add_option("--lambda", o.lambda, "inflow ratio, with --theta0-deg (default: momentum theory sqrt(C_W/2) in hover)");
  s->add_flag("--verbose", o.verbose, "progress on stderr");
  s->add_option("--threads", o.threads,
                "threads inside one analysis (default 0: the machine's hardware threads; 1: serial); the results are the same for every N")
      ->check(CLI::Range(0, 256));
  if (forward_flight) {
    s->add_option("--mu", o.mu, "advance ratio")->required()->check(CLI::Range(0.0, 1.0));
    s->add_option("--theta1s-deg", o.theta1s_deg, "sine cyclic pitch, deg (with --theta0-deg; default 0)");
    s->add_option("--theta1c-deg", o.theta1c_deg, "cosine cyclic pitch, deg (with --theta0-deg; default 0)");
    s->add_option("--convergence", o.convergence, "norm (Eqn 3.38) | sum (Eqns 3.35-3.37)")
        ->check(CLI::IsMember({"norm", "sum"}));
    s->add_option("--tolerance", o.tolerance, "N_c of Eqn 3.38 (norm) or DELTA in percent (sum)")
        ->check(CLI::PositiveNumber);
    s->add_option("--harmonics", o.harmonics, "harmonics of the response (default: the case's)")->check(CLI::Range(1, 30));
    s->add_option("--max-iterations", o.max_iterations, "quasilinearization or Newton iterations")->check(CLI::Range(1, 1000));
    s->add_option("--solver", o.solver,
                  "periodic solver: quasilinearization (the report's, section 3.4) | harmonic-balance (Newton on the harmonics; "
                  "the full trim then by Newton with the exact harmonic-balance sensitivity, docs/trim.md)")
        ->check(CLI::IsMember({"quasilinearization", "harmonic-balance"}));
    s->add_option("--tabulate", o.tabulate, "azimuths per period at which B(psi), f(psi) are tabulated (0: none)")
        ->check(CLI::Range(0, 4001));
    s->add_flag("--timing", o.timing, "add timing.{total_s, jacobian_s} to the JSON");
    s->add_option("--csv", o.csv, "write the tip response (flap w, lag v, torsion phi vs psi) to this CSV");
    s->add_option("--hub-history", o.hub_history,
                  "write the hub-load time history to this CSV: psi, the six fixed-frame hub loads and the reference "
                  "blade's six rotating root loads (over I_b, Eqn 5.59)");
    s->add_option("--hub-harmonics", o.hub_harmonics,
                  "harmonics of the hub and root loads reported in the JSON (cos, sin: 1..K; default 5)")
        ->check(CLI::Range(1, 60));
    s->add_option("--hub-quadrature", o.hub_quadrature,
                  "eom (default: the stations and acceleration of the equations of motion) | report16 (Eqn 5.45)")
        ->check(CLI::IsMember({"eom", "report16"}));
  }
}

struct Built {
  std::unique_ptr<analysis::RotorAnalysis> rotor;
  response::Controls controls;
};

response::ModelOptions model_options(const SimOptions& o) {
  response::ModelOptions mo;
  mo.aero = o.aero == "quasisteady" ? response::AeroModel::quasisteady
            : o.aero == "unsteady"  ? response::AeroModel::unsteady
                                    : response::AeroModel::typical_section;
  mo.apparent_mass = o.apparent_mass == "on";
  mo.loads = o.loads == "implicit" ? response::LoadsVariant::implicit
             : o.loads == "ordered" ? response::LoadsVariant::ordered
                                    : response::LoadsVariant::ordered_report;
  if (o.loads.rfind("ordered+", 0) == 0) {
    response::apply_formulation(o.loads, mo);
    if (mo.aero_restore != response::AeroRestore::none && mo.aero == response::AeroModel::typical_section)
      throw InputError("(command line)", "--loads",
                       "the aerodynamic restore kernels exist for --aero quasisteady and unsteady only");
  }
  mo.reverse_flow = o.reverse_flow == "4.29" ? response::ReverseFlow::eqn_4_29 : response::ReverseFlow::eqn_4_31;
  mo.axial_displacement = o.axial == "on";
  return mo;
}

// The trim of the given flight condition (flap: section 3.3.2; full: 3.3.3; hover: 3.10-3.14).
// An empty `method` (no trim run: the controls were given) is an absent optional.
struct TrimOutcome {
  std::string method;
  analysis::TrimSolution t;
};

// The response options of the reported forward-flight response (and of the full trim's reported model).
response::ResponseOptions response_options(const SimOptions& o, const Case& c) {
  response::ResponseOptions ro;
  ro.harmonics = o.harmonics > 0 ? o.harmonics : c.discretization.harmonics;
  ro.tolerance = o.convergence == "norm" ? o.tolerance : 1e300;
  ro.convergence = o.convergence == "norm" ? response::Convergence::norm : response::Convergence::sum;
  if (o.convergence == "sum") ro.delta = o.tolerance == 1e-6 ? 0.5 : o.tolerance;  // the report's DELTA = 0.5 %
  ro.max_iterations = o.max_iterations;
  ro.jacobian = o.jacobian == "fd" ? response::JacobianMode::fd : response::JacobianMode::analytic;
  ro.tabulate = o.tabulate;
  ro.verbose = o.verbose;
  // The same solver for the trim's responses and the reported one: the trim converges the model the
  // response reports (docs/trim.md).
  ro.solver = response::parse_periodic_solver(o.solver);
  ro.threads = o.threads > 0 ? o.threads : hardware_threads();
  return ro;
}

TrimOutcome run_trim(const analysis::RotorAnalysis& rotor, double mu, const SimOptions& o, bool hover) {
  trim::FullTrimOptions fo;
  fo.model = model_options(o);
  fo.trim_model = o.trim_model == "reduced" ? trim::TrimModel::reduced : trim::TrimModel::reported;
  fo.accelerator = o.trim_accelerator == "reduced" ? trim::TrimAccelerator::reduced
                                                    : trim::TrimAccelerator::harmonic_balance;
  // The typical-section model needs a time history; the trim uses the unsteady model (labelled, and
  // its residuals are not checked against the reported typical-section response).
  const bool typical = fo.model.aero == response::AeroModel::typical_section;
  if (typical) fo.model.aero = response::AeroModel::unsteady;
  fo.response = response_options(o, rotor.rotor_case());
  fo.harmonics = fo.response.harmonics;
  fo.hub_span_gauss_points = o.hub_quadrature == "report16" ? 16 : 0;
  fo.verbose = o.verbose;
  const analysis::TrimMethod m =
      hover ? analysis::TrimMethod::hover : o.trim == "full" ? analysis::TrimMethod::full : analysis::TrimMethod::flap;
  TrimOutcome t{analysis::to_string(m), rotor.trim(m, mu, fo)};
  if (hover && fo.trim_model == trim::TrimModel::reduced) t.method = "hover (full trim at mu = 0)";
  if (typical) {
    t.t.trims_reported = false;
    t.t.model += " (unsteady aerodynamics: the typical-section model is not trimmed)";
  }
  return t;
}

nlohmann::ordered_json trim_json(const TrimOutcome& o, double mu) {
  const analysis::TrimSolution& t = o.t;
  nlohmann::ordered_json j = {
      {"method", o.method}, {"model", t.model}, {"mu", mu}, {"theta0_deg", t.x.theta0 / kDeg},
      {"theta1s_deg", t.x.theta1s / kDeg}, {"theta1c_deg", t.x.theta1c / kDeg}, {"lambda", t.x.lambda},
      {"alpha_deg", t.x.alpha / kDeg}, {"converged", t.converged}, {"residual_norm", t.residual_norm},
      {"response_evaluations", t.evaluations}, {"accelerator_evaluations", t.accelerator_evaluations},
      {"algorithm", t.algorithm}};
  if (t.algorithm == "newton-hb") j["newton_iterations"] = t.newton_iterations;
  if (!t.accelerator.empty()) j["accelerator"] = t.accelerator;  // the full quasi-Newton trim's
  // Only when the trim from momentum theory failed and continuation in mu reached it (docs/trim.md).
  if (!t.continuation.empty()) j["continuation_mu"] = t.continuation;
  return j;
}

// The trim equations 3.18-3.22 / C_W evaluated with the reported response's own loads. When the
// trim converged the reported model, every one must be below the trim tolerance (1e-6): a larger
// one is a failed sanity check (exit 3), never printed as a trimmed result.
constexpr double kTrimTolerance = 1e-6;
nlohmann::ordered_json reported_residuals_json(const Case& c, double mu, const TrimOutcome& to,
                                               const hubloads::HubLoads& h, bool* ok) {
  const analysis::TrimSolution& t = to.t;
  const auto f = trim::trim_residuals(c, mu, t.x, h);
  double mx = 0;
  for (double v : f) mx = std::max(mx, std::fabs(v));
  *ok = !t.trims_reported || mx < kTrimTolerance;
  return {{"label", t.trims_reported ? "FT1..FT5 / C_W of the reported loads (trimmed model)"
                                     : "FT1..FT5 / C_W of the reported loads (NOT the trim model: not trimmed)"},
          {"values", f}, {"max_abs", mx}};
}

int report_residual_failure(const SimOptions& o, double mu, const nlohmann::ordered_json& res) {
  nlohmann::ordered_json j;
  j["case"] = o.case_file;
  j["mu"] = mu;
  j["converged"] = false;
  j["diagnostics"] = {{"stage", "trim check"},
                      {"failure", "the trim residuals of the reported response exceed 1e-6 (scaled by C_W)"},
                      {"reported_residuals", res}};
  std::cout << j.dump(2) << "\n";
  std::cerr << "hhcsim: the reported response does not satisfy the trim equations (max |FT|/C_W "
            << res["max_abs"].get<double>() << ")\n";
  return 3;
}

Built build(const SimOptions& o, bool hover, TrimOutcome* trimmed) {
  Built b;
  b.rotor = std::make_unique<analysis::RotorAnalysis>(load_case(o.case_file));
  const Case& c = b.rotor->rotor_case();
  for (const auto& n : b.rotor->tuning_notes())
    if (o.verbose) std::cerr << "hhcsim: " << n << "\n";
  // Given controls replace the trim as a set (docs/contracts.md): a cyclic or an inflow without the
  // collective would otherwise be silently ignored by the trim.
  if (o.theta0_deg >= kUnset) {
    const std::pair<const char*, double> partial[] = {
        {"--theta1s-deg", o.theta1s_deg}, {"--theta1c-deg", o.theta1c_deg}, {"--lambda", o.lambda}};
    for (const auto& [name, v] : partial)
      if (v < kUnset)
        throw InputError("(command line)", name,
                         "--theta0-deg as well (given controls replace the trim; without any of them the rotor is trimmed)");
  }
  b.controls.mu = hover ? 0.0 : o.mu;
  b.controls.hhc_frequency = c.rotor.blades;
  if (o.theta0_deg >= kUnset) {
    // No controls given: trim (the full trim by default).
    *trimmed = run_trim(*b.rotor, b.controls.mu, o, hover);
    if (!trimmed->t.converged) return b;
    b.controls = b.rotor->controls(trimmed->t);
    b.controls.mu = hover ? 0.0 : o.mu;
  } else {
    b.controls.theta0 = o.theta0_deg * kDeg;
    b.controls.theta1s = hover || o.theta1s_deg >= kUnset ? 0.0 : o.theta1s_deg * kDeg;
    b.controls.theta1c = hover || o.theta1c_deg >= kUnset ? 0.0 : o.theta1c_deg * kDeg;
    // Momentum theory in hover, T = W: lambda = sqrt(C_W / 2) (when not given).
    b.controls.lambda = o.lambda < kUnset ? o.lambda : std::sqrt(c.rotor.weight_coefficient / 2.0);
  }
  return b;
}

nlohmann::ordered_json exponents_json(const std::vector<response::FloquetExponent>& v) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (const auto& e : v)
    a.push_back({{"real", e.real}, {"imag", e.imag}, {"dominant", e.dominant}, {"mode", e.mode}, {"branch", e.branch}});
  return a;
}

// The full linearization (docs/stability.md): structural exponents labelled by participation, and
// the aerodynamic-state exponents with their station (1-based, root to tip) and x0.
nlohmann::ordered_json structural_json(const std::vector<response::AugmentedExponent>& v) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (const auto& e : v)
    a.push_back({{"real", e.real}, {"imag", e.imag}, {"dominant", e.dominant}, {"mode", e.mode}, {"branch", e.branch},
                 {"participation", e.participation}});
  return a;
}
nlohmann::ordered_json aero_exponents_json(const std::vector<response::AugmentedExponent>& v, bool floquet) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (const auto& e : v) {
    nlohmann::ordered_json j = {{"real", e.real}, {"imag", e.imag}, {"station", e.station}, {"x0", e.station_x},
                                {"participation", e.participation}};
    if (floquet) {
      j["resolved"] = e.resolved;
      j["multiplier_abs"] = e.multiplier_abs;
      j["multiplier_arg"] = e.multiplier_arg;
    }
    a.push_back(j);
  }
  return a;
}

// Text output: the aerodynamic exponents in one line (the least damped one and its station).
void print_aero_summary(const std::vector<response::AugmentedExponent>& v) {
  if (v.empty()) return;
  const auto it = std::max_element(v.begin(), v.end(), [](const auto& a, const auto& b) { return a.real < b.real; });
  std::cout << fmt::format("  aerodynamic states: {} exponents (JSON), least damped {:.5f}/rev at station {} (x0 {:.4f})\n",
                           v.size(), it->real, it->station, it->station_x);
}

// The requested linearization; the library applies it where the model has aerodynamic states and
// records what it applied (HoverSolution / ResponseSolution::linearization).
response::Linearization linearization(const SimOptions& o) {
  return o.linearize == "full" ? response::Linearization::full : response::Linearization::frozen_H;
}

// Stability of a converged solution: the largest real part (per rev) of the Floquet exponents or
// hover eigenvalues. A positive one is a converged but UNSTABLE solution (|Floquet multiplier| =
// exp(2 pi real) > 1): reported in the JSON (`stable`) and on stderr, exit code still 0.
double max_real_part(const std::vector<response::FloquetExponent>& v) {
  double m = -std::numeric_limits<double>::infinity();
  for (const auto& e : v) m = std::max(m, e.real);
  return m;
}

void warn_if_unstable(const char* what, double max_real) {
  if (max_real > 0.0)
    std::cerr << fmt::format("hhcsim: the {} is converged but UNSTABLE: largest real part {:+.5f}/rev "
                             "(growth per rev exp(2 pi x) = {:.4f} > 1)\n",
                             what, max_real, std::exp(2.0 * kPi * max_real));
}

nlohmann::ordered_json harmonics_json(const hubloads::Harmonics& h) {
  return {{"mean", h.mean}, {"nb_cos", h.nb_cos}, {"nb_sin", h.nb_sin}, {"peak_to_peak", h.peak_to_peak},
          {"peak_to_peak_total", h.peak_to_peak_total}, {"max_abs", h.max_abs}, {"cos", h.cos}, {"sin", h.sin}};
}

nlohmann::ordered_json options_json(const SimOptions& o) {
  return {{"aero", o.aero}, {"apparent_mass", o.apparent_mass}, {"loads", o.loads}, {"jacobian", o.jacobian},
          {"linearize", o.linearize}, {"reverse_flow", o.reverse_flow}, {"axial_displacement", o.axial},
          {"solver", o.solver}};
}

// A trim that did not converge: exit 3 with diagnostics only (the last iterate labelled as such).
int report_trim_failure(const SimOptions& o, const TrimOutcome& to, double mu) {
  const analysis::TrimSolution& t = to.t;
  nlohmann::ordered_json j;
  j["case"] = o.case_file;
  j["mu"] = mu >= kUnset ? 0.0 : mu;
  j["converged"] = false;
  j["diagnostics"] = {{"stage", "trim"}, {"method", to.method}, {"failure", t.failure},
                      {"residual_history", t.residual_history},
                      {"last_iterate", {{"label", "last trim iterate, NOT a trimmed state"},
                                        {"theta0_deg", t.x.theta0 / kDeg}, {"theta1s_deg", t.x.theta1s / kDeg},
                                        {"theta1c_deg", t.x.theta1c / kDeg}, {"lambda", t.x.lambda},
                                        {"alpha_deg", t.x.alpha / kDeg}}}};
  std::cout << j.dump(2) << "\n";
  std::cerr << "hhcsim: trim did not converge: " << t.failure << "\n";
  return 3;
}

int run_hover(const SimOptions& o) {
  TrimOutcome trimmed;
  Built b = build(o, true, &trimmed);
  if (!trimmed.method.empty() && !trimmed.t.converged) return report_trim_failure(o, trimmed, o.mu);
  response::HoverOptions ho;
  ho.jacobian = o.jacobian == "fd" ? response::JacobianMode::fd : response::JacobianMode::analytic;
  const auto hs = b.rotor->hover(b.controls, model_options(o), ho, linearization(o));
  const bool full = hs.linearization == response::Linearization::full;
  const auto& r = hs.result;
  nlohmann::ordered_json j;
  j["case"] = o.case_file;
  j["options"] = options_json(o);
  if (!r.converged) {
    j["converged"] = false;
    j["diagnostics"] = {{"residual_history", r.residual_history}, {"failure", r.failure},
                        {"last_iterate", {{"label", "last Newton iterate, NOT a solution"},
                                          {"y", std::vector<double>(r.y0.data(), r.y0.data() + r.y0.size())}}}};
    std::cout << j.dump(2) << "\n";
    std::cerr << "hhcsim hover: did not converge: " << r.failure << "\n";
    return 3;
  }
  j["theta0_deg"] = b.controls.theta0 / kDeg;
  j["lambda"] = b.controls.lambda;
  if (!trimmed.method.empty()) j["trim"] = trim_json(trimmed, 0.0);
  j["converged"] = true;
  j["iterations"] = r.iterations;
  j["residual_history"] = r.residual_history;
  j["y0"] = std::vector<double>(r.y0.data(), r.y0.data() + r.y0.size());
  // Rotor coefficients of this equilibrium (the force integration of chapter V): C_P = C_Q in these
  // coefficients; figure of merit FM = C_T^(3/2) / (sqrt(2) C_P) (ideal induced power over power).
  const auto hl = b.rotor->hub_loads(hs);
  const double fm = hl.CP > 0.0 && hl.CT > 0.0 ? std::pow(hl.CT, 1.5) / (std::sqrt(2.0) * hl.CP) : 0.0;
  j["CT"] = hl.CT;
  j["CP"] = hl.CP;
  j["CQ"] = hl.CP;
  j["figure_of_merit"] = fm;
  if (!trimmed.method.empty()) {
    bool ok = true;
    j["trim"]["reported_residuals"] = reported_residuals_json(b.rotor->rotor_case(), 0.0, trimmed, hl, &ok);
    if (!ok) return report_residual_failure(o, 0.0, j["trim"]["reported_residuals"]);
  }
  if (full) {
    j["eigenvalues"] = structural_json(hs.structural);
    j["aerodynamic_eigenvalues"] = aero_exponents_json(hs.aerodynamic, false);
  } else {
    j["eigenvalues"] = exponents_json(r.eigenvalues);
  }
  const double hover_max_real = max_real_part(r.eigenvalues);
  j["stable"] = !(hover_max_real > 0.0);
  j["max_real"] = hover_max_real;
  warn_if_unstable("hover equilibrium", hover_max_real);
  if (o.json) {
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << fmt::format("hover: theta0 {:.3f} deg, lambda {:.5f}, Newton iterations {}\n", b.controls.theta0 / kDeg,
                             b.controls.lambda, r.iterations);
    std::cout << fmt::format("  C_T {:.6f}  C_P {:.4e}  figure of merit {:.4f}\n", hl.CT, hl.CP, fm);
    for (const auto& e : r.eigenvalues)
      std::cout << fmt::format("  {:>8.5f} {:+9.5f}i  {} (mode {})\n", e.real, e.imag, e.branch, e.mode);
    print_aero_summary(hs.aerodynamic);
  }
  return 0;
}

int run_response(const SimOptions& o) {
  TrimOutcome trimmed;
  Built b = build(o, false, &trimmed);
  if (!trimmed.method.empty() && !trimmed.t.converged) return report_trim_failure(o, trimmed, o.mu);
  const Case& rc = b.rotor->rotor_case();
  response::ResponseOptions ro = response_options(o, rc);
  // A response trimmed on the reported model is converged to the trim's inner tolerance, from the
  // trim's last response, so that its loads satisfy the trim equations (checked below).
  const bool warm = trimmed.t.trims_reported && trimmed.t.y.rows() == rc.discretization.modes &&
                    trimmed.t.y.harmonics() == ro.harmonics;
  if (warm && o.convergence == "norm") ro.tolerance = std::min(ro.tolerance, trim::FullTrimOptions{}.inner_tolerance);
  const auto rs = b.rotor->response(b.controls, model_options(o), ro, warm ? &trimmed.t.y : nullptr, linearization(o));
  const bool full = rs.linearization == response::Linearization::full;
  const auto& r = rs.result;
  const auto& aug = rs.augmented;
  nlohmann::ordered_json j;
  j["case"] = o.case_file;
  j["mu"] = o.mu;
  j["controls"] = {{"theta0_deg", b.controls.theta0 / kDeg}, {"theta1s_deg", b.controls.theta1s / kDeg},
                   {"theta1c_deg", b.controls.theta1c / kDeg}, {"lambda", b.controls.lambda}};
  if (!trimmed.method.empty()) j["trim"] = trim_json(trimmed, o.mu);
  j["options"] = options_json(o);
  std::vector<double> norms;
  for (const auto& h : r.history) norms.push_back(o.convergence == "norm" ? h.norm : h.sum_change_percent);
  if (!r.converged) {
    j["converged"] = false;
    j["diagnostics"] = {{"residual_history", norms}, {"failure", r.failure}, {"iterations", r.iterations},
                        {"last_iterate", {{"label", "last " + std::string(o.solver == "harmonic-balance" ? "Newton" : "quasilinearization") +
                                                     " iterate, NOT a converged solution"},
                                          {"harmonics_rows_modes", r.y.c.rows()}}}};
    std::cout << j.dump(2) << "\n";
    std::cerr << "hhcsim response: did not converge: " << r.failure << "\n";
    return 3;
  }
  j["converged"] = true;
  j["iterations"] = r.iterations;
  j["residual_history"] = norms;
  j["convergence"] = o.convergence;
  if (full) {
    j["floquet"] = structural_json(aug.structural);
    j["floquet_aerodynamic"] = aero_exponents_json(aug.aerodynamic, true);
  } else {
    j["floquet"] = exponents_json(r.floquet);
  }
  const double floquet_max_real = max_real_part(r.floquet);
  j["stable"] = !(floquet_max_real > 0.0);
  j["floquet_max_real"] = floquet_max_real;
  warn_if_unstable("periodic response", floquet_max_real);
  // Generalized coordinates: constant and harmonics [a0, a_c1, a_s1, ...] per mode.
  nlohmann::ordered_json harm = nlohmann::ordered_json::array();
  for (int k = 0; k < r.y.rows(); ++k) {
    std::vector<double> row(r.y.c.row(k).data(), r.y.c.row(k).data() + 0);
    for (int c = 0; c < r.y.c.cols(); ++c) row.push_back(r.y.c(k, c));
    harm.push_back({{"mode", k + 1}, {"dominant", rs.modal.labels[static_cast<std::size_t>(k)]}, {"coefficients", row}});
  }
  j["generalized_coordinates"] = harm;
  // Tip response: harmonics of tip flap w, lag v and torsion phi (nondimensional by l; phi rad).
  const auto tip = [&](double psi) {
    Eigen::VectorXd y;
    r.y.eval(psi, &y, nullptr, nullptr);
    double w = 0, v = 0, phi = 0;
    for (int k = 0; k < r.y.rows(); ++k) {
      const auto s = rs.modal.modes->eval(k, 1.0);
      w += y(k) * s.w, v += y(k) * s.v, phi += y(k) * s.phi;
    }
    return std::array<double, 3>{w, v, phi};
  };
  const int NS = 72;
  Eigen::MatrixXd tipS(3, NS);
  for (int s = 0; s < NS; ++s) {
    const auto t = tip(2 * kPi * s / NS);
    tipS.col(s) << t[0], t[1], t[2];
  }
  const auto tipF = response::fourier_fit(tipS, ro.harmonics);
  const char* names[3] = {"flap_w", "lag_v", "torsion_phi"};
  for (int i = 0; i < 3; ++i) {
    std::vector<double> row;
    for (int c = 0; c < tipF.c.cols(); ++c) row.push_back(tipF.c(i, c));
    j["tip_response"][names[i]] = row;
  }
  // Hub loads by force integration (Chapter V), normalized by I_b (5.59).
  hubloads::HubLoadOptions hopt;
  hopt.harmonics = o.hub_harmonics;
  // Enough azimuths for K harmonics (more than 2 K + 1 samples; the default 36 per blade otherwise).
  hopt.azimuth_points = std::max(36 * rc.rotor.blades, 4 * o.hub_harmonics + 4);
  const auto hl = b.rotor->hub_loads(
      rs, o.hub_quadrature == "report16" ? analysis::HubQuadrature::report16 : analysis::HubQuadrature::eom, hopt);
  for (int i = 0; i < 6; ++i) j["hub_loads"][hubloads::hub_name(i)] = harmonics_json(hl.hub[static_cast<std::size_t>(i)]);
  j["CT"] = hl.CT;
  j["CP"] = hl.CP;
  j["CH"] = hl.CH;
  if (!trimmed.method.empty()) {
    bool ok = true;
    j["trim"]["reported_residuals"] = reported_residuals_json(rc, o.mu, trimmed, hl, &ok);
    if (!ok && o.convergence == "norm") return report_residual_failure(o, o.mu, j["trim"]["reported_residuals"]);
  }
  for (int i = 0; i < 6; ++i) j["root_loads"][hubloads::root_name(i)] = harmonics_json(hl.root[static_cast<std::size_t>(i)]);
  if (o.timing) {
    j["timing"] = {{"total_s", r.time_total_s}, {"jacobian_s", r.time_jacobian_s}};
    if (full) {
      j["timing"]["floquet_full_s"] = aug.time_s;
      j["timing"]["floquet_full_rhs"] = aug.rhs_evaluations;
    }
  }
  if (!o.csv.empty()) {
    std::ostringstream csv;
    csv << "psi_deg,flap_w,lag_v,torsion_phi\n";
    for (int s = 0; s <= 360; ++s) {
      const auto t = tip(s * kDeg);
      csv << fmt::format("{},{:.10g},{:.10g},{:.10g}\n", s, t[0], t[1], t[2]);
    }
    write_file_atomically(o.csv, csv.str());
  }
  if (!o.hub_history.empty()) {
    std::ostringstream csv;
    csv << "psi_deg";
    for (int i = 0; i < 6; ++i) csv << ",hub_" << hubloads::hub_name(i);
    for (int i = 0; i < 6; ++i) csv << ",root_" << hubloads::root_name(i);
    csv << "\n";
    for (std::size_t k = 0; k < hl.psi.size(); ++k) {
      csv << fmt::format("{:.6g}", hl.psi[k] / kDeg);
      for (int i = 0; i < 6; ++i) csv << fmt::format(",{:.10g}", hl.hub_history[static_cast<std::size_t>(i)][k]);
      for (int i = 0; i < 6; ++i) csv << fmt::format(",{:.10g}", hl.root_history[static_cast<std::size_t>(i)][k]);
      csv << "\n";
    }
    write_file_atomically(o.hub_history, csv.str());
  }
  if (o.json) {
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << fmt::format("response: mu {:.3f}, {} iterations, converged ({} {:.2e})\n", o.mu, r.iterations,
                             o.convergence, norms.empty() ? 0.0 : norms.back());
    for (const auto& e : r.floquet)
      std::cout << fmt::format("  {:>9.5f} {:+9.5f}i  {} (mode {})\n", e.real, e.imag, e.branch, e.mode);
    print_aero_summary(aug.aerodynamic);
    std::cout << (floquet_max_real > 0.0 ? fmt::format("UNSTABLE: largest Floquet real part {:+.5f}/rev\n", floquet_max_real)
                                         : std::string("stable\n"));
  }
  return 0;
}

int run_trim_command(const SimOptions& o) {
  const analysis::RotorAnalysis rotor(load_case(o.case_file));
  const TrimOutcome to = run_trim(rotor, o.mu, o, o.mu == 0.0 && o.trim == "full");
  const analysis::TrimSolution& t = to.t;
  nlohmann::ordered_json j = trim_json(to, o.mu);
  j["case"] = o.case_file;
  if (!t.converged) return report_trim_failure(o, to, o.mu);
  j["residual_history"] = t.residual_history;
  if (o.json) {
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << fmt::format("{} trim at mu {:.3f}: theta0 {:.4f}  theta1s {:.4f}  theta1c {:.4f} deg  lambda {:.5f}  alpha {:.4f} deg  ({} evaluations, residual {:.1e})\n",
                             to.method, o.mu, t.x.theta0 / kDeg, t.x.theta1s / kDeg, t.x.theta1c / kDeg, t.x.lambda,
                             t.x.alpha / kDeg, t.evaluations, t.residual_norm);
  }
  return 0;
}

}  // namespace

void register_response(CLI::App& app, Action& action) {
  auto ho = std::make_shared<SimOptions>();
  CLI::App* h = app.add_subcommand("hover", "hover equilibrium at a given collective and its eigenvalues (section 3.2)");
  add_common(h, *ho, false);
  h->callback([ho, &action]() { action = [ho]() { return run_hover(*ho); }; });
  auto ro = std::make_shared<SimOptions>();
  CLI::App* r = app.add_subcommand("response", "forward-flight periodic response and Floquet stability (section 3.4)");
  add_common(r, *ro, true);
  r->callback([ro, &action]() { action = [ro]() { return run_response(*ro); }; });
  auto to = std::make_shared<SimOptions>();
  CLI::App* t = app.add_subcommand("trim", "flap trim (section 3.3.2) or full propulsive trim (3.3.3)");
  t->add_option("case", to->case_file, "case file (TOML)")->required();
  t->add_option("--mu", to->mu, "advance ratio")->required()->check(CLI::Range(0.0, 1.0));
  t->add_option("--method", to->trim, "flap | full")->check(CLI::IsMember({"flap", "full"}));
  t->add_option("--aero", to->aero, "quasisteady | unsteady (full trim)")->check(CLI::IsMember({"quasisteady", "unsteady"}));
  t->add_option("--trim-model", to->trim_model,
                "reported (default: the case's discretization, the model hhcsim response reports) | reduced "
                "(the report's trim model of section 3.3.3.3)")
      ->check(CLI::IsMember({"reported", "reduced"}));
  t->add_option("--trim-accelerator", to->trim_accelerator,
                "harmonic-balance (default: the Newton trim with the harmonic-balance sensitivity on the reported "
                "model starts the quasi-Newton full trim, docs/trim.md) | reduced (the reduced model's Powell "
                "trim starts it: 2-3x slower)")
      ->check(CLI::IsMember({"reduced", "harmonic-balance"}));
  t->add_option("--solver", to->solver,
                 "periodic solver of the full trim's responses: quasilinearization (default; accelerator + Broyden trim) | "
                 "harmonic-balance (Newton trim with the exact harmonic-balance sensitivity, docs/trim.md)")
      ->check(CLI::IsMember({"quasilinearization", "harmonic-balance"}));
  t->add_flag("--json", to->json, "print JSON to stdout");
  t->add_flag("--verbose", to->verbose, "progress on stderr");
  t->add_option("--threads", to->threads,
                "threads inside one analysis (default 0: the machine's hardware threads; 1: serial); the results are the same for every N")
      ->check(CLI::Range(0, 256));
  t->callback([to, &action]() { action = [to]() { return run_trim_command(*to); }; });
}

}  // namespace hhc::cli
