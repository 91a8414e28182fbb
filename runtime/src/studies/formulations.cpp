// The formulations compared end to end (hhc/studies/formulations.hpp; docs/ordering.md section 6).
#include "hhc/studies/formulations.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "hhc/constants.hpp"
#include "hhc/control/controller.hpp"
#include "hhc/hhc/plant.hpp"

namespace hhc::studies {

namespace {

using json = nlohmann::ordered_json;
using hhc::kDeg;

response::ModelOptions formulation_model(const std::string& aero, const std::string& formulation) {
  response::ModelOptions mo;
  mo.aero = aero == "quasisteady" ? response::AeroModel::quasisteady : response::AeroModel::unsteady;
  response::apply_formulation(formulation, mo);
  return mo;
}

// The closed loop of one formulation (hhcloop::run_closed_loop on its nonlinear plant).
struct ClosedLoop {
  bool run = false;
  int iterations = 0;
  Eigen::MatrixXd T_initial;          // by 1/3-degree increments (section 8.4), per degree
  std::vector<Eigen::VectorXd> theta;  // per record, deg (record 0: baseline, theta = 0)
  std::vector<double> ratio;           // ||Z(i)|| / ||Z(0)|| per record
  std::vector<std::string> control_status;
  std::array<double, 6> pp_percent{};  // final peak-to-peak of the six hub loads, percent of baseline
  double power_change = 0.0, thrust_change = 0.0;  // percent
  double last_step_relative = 0.0;     // ||theta(N) - theta(N-1)|| / ||theta(N)||
  double Z0_norm = 0.0;                // ||Z(0)|| of the loop's baseline
  int responses = 0;
  // This formulation's final command applied to the implicit formulation's plant (same aero, mu;
  // the implicit trim): ||Z_implicit(theta(N))|| / ||Z_implicit(0)||. What the input designed with
  // this formulation does on the rotor the implicit equations describe. NaN: not computed.
  double on_implicit_ratio = std::numeric_limits<double>::quiet_NaN();
  bool on_implicit_failed = false;
};

// A loop has settled when its last command moved by less than this fraction of the command.
constexpr double kSettled = 1e-2;

struct Point {
  std::string aero, formulation;
  double mu = 0.0;
  bool converged = false;
  std::string stage, failure;
  trim::TrimVariables x;
  int trim_evaluations = 0;
  std::vector<response::FloquetExponent> floquet;
  std::array<hubloads::Harmonics, 6> hub;
  double CT = 0.0, CP = 0.0;
  bool have_T = false;
  Eigen::VectorXd Z0;
  Eigen::MatrixXd T;
  Eigen::VectorXd theta_opt;  // -T^+ Z0, deg (the deterministic global controller's fixed point, linear plant)
  double residual_opt = 0.0;  // ||Z0 + T theta_opt|| / ||Z0||
  ClosedLoop closed;
  double seconds = 0.0;
  response::Controls ctl;              // trimmed controls and the plant's options (converged points)
  hhcloop::PlantOptions po;
  bool started_from_previous = false;  // continuation: trim started from this formulation's trim at the previous mu
  std::vector<double> continuation;    // trim::FullTrimResult::continuation (the trim's own, from momentum theory)
};

std::vector<double> vec(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

// The product's closed loop (`hhcsim hhc --controller deterministic --mode global --iterations N`):
// a fresh plant at the trimmed controls (a cold baseline, as the command's), T by the six
// 1/3-degree increments, then N iterations of the deterministic global controller (Kalman case 4,
// the report's later-study variances carried into our units). False (and `failure`) when a response
// did not converge.
bool closed_loop(const analysis::RotorAnalysis& rotor, const response::Controls& ctl, const hhcloop::PlantOptions& po,
                 int iterations, ClosedLoop& cl, std::string& failure) {
  // The loop's exponents are not reported: no Floquet analysis (it does not change the responses).
  hhcloop::PlantOptions lpo = po;
  lpo.response.floquet = false;
  const auto plant = rotor.plant(ctl, lpo);
  hhcloop::ClosedLoopOptions lo;
  lo.controller = hhcloop::ControllerKind::deterministic;
  lo.mode = control::Model::kGlobal;
  lo.iterations = iterations;
  lo.noise = control::KalmanNoise::later_study();
  lo.noise_in_report_units = true;
  const auto res = hhcloop::run_closed_loop(*plant, lo);
  cl.responses = plant->responses();
  if (!res.converged) {
    failure = res.diagnostics.failure;
    return false;
  }
  cl.run = true;
  cl.iterations = iterations;
  cl.T_initial = res.T_initial;
  const double z0 = res.records.front().Z.norm();
  cl.Z0_norm = z0;
  for (const auto& r : res.records) {
    cl.theta.push_back(r.theta);
    cl.ratio.push_back(z0 > 0.0 ? r.Z.norm() / z0 : 0.0);
    cl.control_status.emplace_back(control::to_string(r.control_status));
  }
  const auto& b0 = res.evaluations.front().loads, &bl = res.evaluations.back().loads;
  for (std::size_t i = 0; i < 6; ++i) {
    const double base = b0.hub[i].peak_to_peak;
    cl.pp_percent[i] = base > 0 ? 100.0 * bl.hub[i].peak_to_peak / base : 0.0;
  }
  cl.power_change = 100.0 * (bl.CP - b0.CP) / b0.CP;
  cl.thrust_change = 100.0 * (bl.CT - b0.CT) / b0.CT;
  const std::size_t n = cl.theta.size();
  cl.last_step_relative = n >= 2 && cl.theta[n - 1].norm() > 0.0
                              ? (cl.theta[n - 1] - cl.theta[n - 2]).norm() / cl.theta[n - 1].norm()
                              : 0.0;
  return true;
}

// One formulation at one advance ratio, all through the analysis pipeline as `hhcsim response`,
// `hhcsim hhc-open` and `hhcsim hhc` run it: the full trim converging the reported model
// (docs/trim.md; from momentum theory, or from `start`), then the periodic response with Floquet
// exponents and the hub loads at the trimmed controls (the HHC plant's evaluation at theta = 0,
// N_b/rev shears objective), with `transfer` its exact T, with `closed` the closed loop.
Point run_point(const analysis::RotorAnalysis& rotor, const std::string& aero, const std::string& formulation,
                double mu, bool transfer, int closed, response::PeriodicSolver solver, const trim::TrimVariables* start) {
  const auto t0 = std::chrono::steady_clock::now();
  const Case& c = rotor.rotor_case();
  Point p;
  p.aero = aero, p.formulation = formulation, p.mu = mu;
  const auto done = [&] {
    p.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return p;
  };
  trim::FullTrimOptions fo;
  fo.model = formulation_model(aero, formulation);
  fo.response.harmonics = c.discretization.harmonics;
  fo.response.solver = solver;
  fo.harmonics = fo.response.harmonics;
  const auto tr = rotor.full_trim(mu, fo, start);
  p.started_from_previous = start != nullptr;
  p.trim_evaluations = tr.response_evaluations;
  if (!tr.converged) {
    p.stage = "trim";
    p.failure = tr.failure.empty() ? "full trim did not converge" : tr.failure;
    return done();
  }
  p.x = tr.x;
  p.continuation = tr.continuation;
  response::Controls ctl = trim::trimmed_controls(tr.x, mu, c.rotor.blades);
  hhcloop::PlantOptions po;
  po.model = fo.model;
  po.response.harmonics = c.discretization.harmonics;
  po.response.solver = solver;
  po.objective = hhcloop::Objective::shears;
  p.ctl = ctl, p.po = po;
  const auto plant = rotor.plant(ctl, po);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(6);
  const auto& e = plant->evaluate(zero);
  if (!e.converged) {
    p.stage = "response";
    p.failure = e.diagnostics.failure;
    return done();
  }
  p.floquet = e.floquet;
  p.hub = e.loads.hub;
  p.CT = e.loads.CT, p.CP = e.loads.CP;
  p.Z0 = e.Z;
  if (transfer) {
    const auto t = plant->transfer_exact(zero);
    if (!t.converged) {
      p.stage = "transfer";
      p.failure = t.diagnostics.failure;
      return done();
    }
    p.T = t.T;
    p.have_T = true;
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(p.T, Eigen::ComputeThinU | Eigen::ComputeThinV);
    p.theta_opt = -svd.solve(p.Z0);
    p.residual_opt = (p.Z0 + p.T * p.theta_opt).norm() / p.Z0.norm();
  }
  if (closed > 0 && !closed_loop(rotor, ctl, po, closed, p.closed, p.failure)) {
    p.stage = "closed loop";
    return done();
  }
  p.converged = true;
  return done();
}

// Relative difference (a - b) / |b|; NaN when b is zero.
double rel(double a, double b) {
  return b != 0.0 ? (a - b) / std::fabs(b) : std::numeric_limits<double>::quiet_NaN();
}

json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

// Track each reference exponent in `f`: same dominant coordinate, nearest in the complex plane.
const response::FloquetExponent* track(const response::FloquetExponent& ref, const std::vector<response::FloquetExponent>& f) {
  const response::FloquetExponent* best = nullptr;
  double bd = std::numeric_limits<double>::infinity();
  for (int pass = 0; pass < 2 && !best; ++pass)
    for (const auto& e : f) {
      if (pass == 0 && e.mode != ref.mode) continue;
      const double d = std::hypot(e.real - ref.real, e.imag - ref.imag);
      if (d < bd) bd = d, best = &e;
    }
  return best;
}

json closed_loop_json(const ClosedLoop& cl) {
  json th = json::array();
  for (const auto& t : cl.theta) th.push_back(vec(t));
  json pc;
  for (int i = 0; i < 6; ++i) pc[hubloads::hub_name(i)] = cl.pp_percent[static_cast<std::size_t>(i)];
  return {{"controller", "deterministic"},
          {"mode", "global"},
          {"transfer", "increments"},
          {"iterations", cl.iterations},
          {"final_ratio", cl.ratio.back()},
          {"Z_ratio", cl.ratio},
          {"theta_deg", th},
          {"theta_final_deg", vec(cl.theta.back())},
          {"theta_final_norm_deg", cl.theta.back().norm()},
          {"last_step_relative", cl.last_step_relative},
          {"settled", cl.last_step_relative < kSettled},
          {"control_status", cl.control_status},
          {"final_percent_of_baseline", pc},
          {"power_change_percent", cl.power_change},
          {"thrust_change_percent", cl.thrust_change},
          {"on_implicit_ratio", num(cl.on_implicit_ratio)},
          {"on_implicit_response_converged", !cl.on_implicit_failed},
          {"responses", cl.responses}};
}

json point_json(const Point& p, const Point* ref) {
  json j = {{"aero", p.aero}, {"mu", p.mu}, {"formulation", p.formulation}, {"converged", p.converged}};
  if (!p.converged) {
    j["diagnostics"] = {{"stage", p.stage}, {"failure", p.failure}, {"trim_evaluations", p.trim_evaluations},
                        {"trim_start", p.started_from_previous ? "previous mu" : "momentum theory"}};
    return j;
  }
  j["seconds"] = p.seconds;
  j["trim"] = {{"start", p.started_from_previous ? "previous mu" : "momentum theory"},
               {"theta0_deg", p.x.theta0 / kDeg}, {"theta1s_deg", p.x.theta1s / kDeg},
               {"theta1c_deg", p.x.theta1c / kDeg}, {"lambda", p.x.lambda}, {"alpha_deg", p.x.alpha / kDeg},
               {"evaluations", p.trim_evaluations}};
  if (!p.continuation.empty()) j["trim"]["continuation_mu"] = p.continuation;
  json fl = json::array();
  double mr = -std::numeric_limits<double>::infinity();
  for (const auto& e : p.floquet) {
    fl.push_back({{"real", e.real}, {"imag", e.imag}, {"mode", e.mode}, {"dominant", e.dominant}});
    mr = std::max(mr, e.real);
  }
  j["floquet"] = fl;
  j["floquet_max_real"] = mr;
  for (int i = 0; i < 6; ++i) {
    const auto& h = p.hub[static_cast<std::size_t>(i)];
    j["hub_loads"][hubloads::hub_name(i)] = {{"peak_to_peak", h.peak_to_peak}, {"nb_sin", h.nb_sin}, {"nb_cos", h.nb_cos}};
  }
  j["CT"] = p.CT;
  j["CP"] = p.CP;
  if (p.have_T) {
    json T = json::array();
    for (Eigen::Index r = 0; r < p.T.rows(); ++r) T.push_back(vec(p.T.row(r).transpose()));
    j["transfer"] = {{"Z0", vec(p.Z0)}, {"T", T}, {"theta_opt_deg", vec(p.theta_opt)}, {"residual_opt", p.residual_opt}};
  }
  if (p.closed.run) j["closed_loop"] = closed_loop_json(p.closed);
  if (!ref || !ref->converged) return j;
  // Differences to the implicit formulation.
  json d;
  d["trim_deg"] = {{"theta0", (p.x.theta0 - ref->x.theta0) / kDeg}, {"theta1s", (p.x.theta1s - ref->x.theta1s) / kDeg},
                   {"theta1c", (p.x.theta1c - ref->x.theta1c) / kDeg}, {"alpha", (p.x.alpha - ref->x.alpha) / kDeg}};
  d["lambda_relative"] = num(rel(p.x.lambda, ref->x.lambda));
  d["theta0_relative"] = num(rel(p.x.theta0, ref->x.theta0));
  double worst_pp = 0.0;
  for (int i = 0; i < 6; ++i) {
    const double r = rel(p.hub[static_cast<std::size_t>(i)].peak_to_peak, ref->hub[static_cast<std::size_t>(i)].peak_to_peak);
    d["hub_pp_relative"][hubloads::hub_name(i)] = num(r);
    if (std::isfinite(r)) worst_pp = std::max(worst_pp, std::fabs(r));
  }
  d["hub_pp_max_abs_relative"] = worst_pp;
  // The N_b/rev shear vector Z (sine, cosine of the three shears): relative vector difference.
  Eigen::VectorXd z(6), zr(6);
  for (int i = 0; i < 3; ++i) {
    z(2 * i) = p.hub[static_cast<std::size_t>(i)].nb_sin, z(2 * i + 1) = p.hub[static_cast<std::size_t>(i)].nb_cos;
    zr(2 * i) = ref->hub[static_cast<std::size_t>(i)].nb_sin, zr(2 * i + 1) = ref->hub[static_cast<std::size_t>(i)].nb_cos;
  }
  d["Z_relative"] = num((z - zr).norm() / zr.norm());
  d["CT_relative"] = num(rel(p.CT, ref->CT));
  d["CP_relative"] = num(rel(p.CP, ref->CP));
  json fd = json::array();
  double worst_re = 0.0;
  for (const auto& e : ref->floquet) {
    const auto* t = track(e, p.floquet);
    if (!t) continue;
    fd.push_back({{"mode", e.mode}, {"dominant", e.dominant}, {"imag_implicit", e.imag}, {"real_implicit", e.real},
                  {"real", t->real}, {"real_difference", t->real - e.real}, {"imag_difference", t->imag - e.imag}});
    worst_re = std::max(worst_re, std::fabs(t->real - e.real));
  }
  d["floquet"] = fd;
  d["floquet_real_max_abs_difference"] = worst_re;
  if (p.have_T && ref->have_T) {
    d["T_relative"] = num((p.T - ref->T).norm() / ref->T.norm());
    d["theta_opt_relative"] = num((p.theta_opt - ref->theta_opt).norm() / ref->theta_opt.norm());
  }
  if (p.closed.run && ref->closed.run) {
    // The closed loop against the implicit one: the final |Z|/|Z0| (difference of the ratios), the
    // final command (relative vector difference) and the initial T of the loop (relative, Frobenius).
    d["closed_loop"] = {
        {"final_ratio_difference", p.closed.ratio.back() - ref->closed.ratio.back()},
        {"theta_final_relative", num((p.closed.theta.back() - ref->closed.theta.back()).norm() / ref->closed.theta.back().norm())},
        {"T_initial_relative", num((p.closed.T_initial - ref->closed.T_initial).norm() / ref->closed.T_initial.norm())}};
  }
  j["relative_to_implicit"] = d;
  return j;
}

}  // namespace

bool FormulationsPlan::closed_loop_for(const std::string& formulation) const {
  if (closed_loop <= 0) return false;
  return closed_loop_formulations.empty() ||
         std::find(closed_loop_formulations.begin(), closed_loop_formulations.end(), formulation) !=
             closed_loop_formulations.end();
}

void check_plan(const FormulationsPlan& plan) {
  for (const auto& f : plan.formulations) {
    response::ModelOptions probe;
    response::apply_formulation(f, probe);  // std::invalid_argument
  }
  for (const auto& f : plan.closed_loop_formulations) {
    response::ModelOptions probe;
    response::apply_formulation(f, probe);
    if (std::find(plan.formulations.begin(), plan.formulations.end(), f) == plan.formulations.end())
      throw std::invalid_argument("closed-loop formulation '" + f + "' is not among the compared formulations");
  }
}

json compare_formulations(const analysis::RotorAnalysis& rotor, const std::string& case_file, const FormulationsPlan& plan,
                          const FormulationsProgress& progress) {
  check_plan(plan);
  json out;
  out["check"] = "formulations";
  out["case"] = case_file;
  out["mu"] = plan.mu;
  out["aero"] = plan.aero;
  out["formulations"] = plan.formulations;
  out["transfer"] = plan.transfer;
  out["continuation"] = plan.continuation;
  out["solver"] = response::to_string(plan.solver);
  if (plan.closed_loop > 0) {
    json cf = json::array();
    for (const auto& f : plan.formulations)
      if (plan.closed_loop_for(f)) cf.push_back(f);
    out["closed_loop"] = {{"iterations", plan.closed_loop},
                          {"controller", "deterministic"},
                          {"mode", "global"},
                          {"transfer", "increments"},
                          {"noise", "later study, in report units"},
                          {"formulations", cf}};
  }
  out["points"] = json::array();
  bool all_converged = true;
  for (const auto& aero : plan.aero) {
    // Continuation in mu: each formulation's trim starts from its own converged trim at the
    // previous advance ratio of the list (momentum theory otherwise).
    std::map<std::string, trim::TrimVariables> previous;
    for (double mu : plan.mu) {
      std::vector<Point> pts;
      for (const auto& f : plan.formulations) {
        progress.start(aero, mu, f);
        const auto prev = previous.find(f);
        pts.push_back(run_point(rotor, aero, f, mu, plan.transfer, plan.closed_loop_for(f) ? plan.closed_loop : 0, plan.solver,
                                plan.continuation && prev != previous.end() ? &prev->second : nullptr));
        if (pts.back().converged) previous[f] = pts.back().x;
        else previous.erase(f);
        progress.done(aero, mu, f, pts.back().converged, pts.back().stage, pts.back().seconds);
      }
      Point* ref = nullptr;
      for (auto& p : pts)
        if (p.formulation == "implicit") ref = &p;
      // Each formulation's final HHC command on the implicit plant (one response each).
      if (ref && ref->converged && ref->closed.run) {
        hhcloop::PlantOptions ipo = ref->po;
        ipo.response.floquet = false;  // only Z is read
        const auto plant = rotor.plant(ref->ctl, ipo);
        for (auto& p : pts) {
          if (!p.converged || !p.closed.run || &p == ref) continue;
          const auto& e = plant->evaluate(p.closed.theta.back());
          if (e.converged) p.closed.on_implicit_ratio = e.Z.norm() / ref->closed.Z0_norm;
          else p.closed.on_implicit_failed = true;
        }
        ref->closed.on_implicit_ratio = ref->closed.ratio.back();
      }
      for (const auto& p : pts) {
        out["points"].push_back(point_json(p, ref));
        all_converged = all_converged && p.converged;
      }
    }
  }
  out["converged"] = all_converged;
  return out;
}

std::map<std::string, double> formulation_summary_values(const json& pj) {
  std::map<std::string, double> m;
  if (!pj.value("converged", false) || !pj.contains("relative_to_implicit")) return m;
  const auto& d = pj["relative_to_implicit"];
  const std::string key = fmt::format("{}/mu{:g}/{}", pj["aero"].get<std::string>(), pj["mu"].get<double>(),
                                      pj["formulation"].get<std::string>());
  for (const auto& [k, v] : d["trim_deg"].items()) m[key + "/trim_deg/" + k] = v.get<double>();
  for (const auto& [k, v] : d["hub_pp_relative"].items())
    if (v.is_number()) m[key + "/hub_pp_relative/" + k] = v.get<double>();
  if (d["CT_relative"].is_number()) m[key + "/CT_relative"] = d["CT_relative"].get<double>();
  m[key + "/floquet_real_max_abs_difference"] = d["floquet_real_max_abs_difference"].get<double>();
  if (d.contains("T_relative") && d["T_relative"].is_number()) m[key + "/T_relative"] = d["T_relative"].get<double>();
  if (pj.contains("closed_loop")) {
    m[key + "/closed_loop/final_ratio"] = pj["closed_loop"]["final_ratio"].get<double>();
    if (pj["closed_loop"]["on_implicit_ratio"].is_number())
      m[key + "/closed_loop/on_implicit_ratio"] = pj["closed_loop"]["on_implicit_ratio"].get<double>();
  }
  if (d.contains("closed_loop")) {
    const auto& c = d["closed_loop"];
    m[key + "/closed_loop/final_ratio_difference"] = c["final_ratio_difference"].get<double>();
    for (const char* k : {"theta_final_relative", "T_initial_relative"})
      if (c[k].is_number()) m[key + "/closed_loop/" + k] = c[k].get<double>();
  }
  return m;
}

std::string formulations_table(const json& out) {
  const bool closed = out.contains("closed_loop");
  std::string s = fmt::format("{:<12} {:>4} {:<22} {:>8} {:>8} {:>8} {:>9} {:>10} {:>10} {:>10} {:>9} {:>9}", "aero",
                              "mu", "formulation", "theta0", "theta1s", "theta1c", "maxRe", "pp_vert", "pp_lat",
                              "pp_long", "d_vert%", "d_lat%");
  if (closed) s += fmt::format(" {:>9} {:>5} {:>9} {:>9}", "|Z|/|Z0|", "iter", "d_ratio", "on_impl");
  s += "\n";
  for (const auto& pj : out["points"]) {
    if (!pj["converged"].get<bool>()) {
      s += fmt::format("{:<12} {:>4g} {:<22} NOT CONVERGED ({})\n", pj["aero"].get<std::string>(), pj["mu"].get<double>(),
                       pj["formulation"].get<std::string>(), pj["diagnostics"]["stage"].get<std::string>());
      continue;
    }
    const auto& h = pj["hub_loads"];
    std::string dv, dl, dr;
    if (pj.contains("relative_to_implicit")) {
      const auto& d = pj["relative_to_implicit"];
      const auto& r = d["hub_pp_relative"];
      dv = r["vertical_shear"].is_number() ? fmt::format("{:+.1f}", 100 * r["vertical_shear"].get<double>()) : "-";
      dl = r["lateral_shear"].is_number() ? fmt::format("{:+.1f}", 100 * r["lateral_shear"].get<double>()) : "-";
      if (d.contains("closed_loop")) dr = fmt::format("{:+.2e}", d["closed_loop"]["final_ratio_difference"].get<double>());
    }
    s += fmt::format("{:<12} {:>4g} {:<22} {:8.4f} {:8.4f} {:8.4f} {:9.5f} {:10.3e} {:10.3e} {:10.3e} {:>9} {:>9}",
                     pj["aero"].get<std::string>(), pj["mu"].get<double>(), pj["formulation"].get<std::string>(),
                     pj["trim"]["theta0_deg"].get<double>(), pj["trim"]["theta1s_deg"].get<double>(),
                     pj["trim"]["theta1c_deg"].get<double>(), pj["floquet_max_real"].get<double>(),
                     h["vertical_shear"]["peak_to_peak"].get<double>(), h["lateral_shear"]["peak_to_peak"].get<double>(),
                     h["longitudinal_shear"]["peak_to_peak"].get<double>(), dv, dl);
    if (closed) {
      if (pj.contains("closed_loop")) {
        const auto& c = pj["closed_loop"];
        const std::string oi = c["on_implicit_ratio"].is_number() ? fmt::format("{:9.2e}", c["on_implicit_ratio"].get<double>()) : "-";
        s += fmt::format(" {:9.2e} {:>5} {:>9} {:>9}", c["final_ratio"].get<double>(), c["iterations"].get<int>(), dr, oi);
      } else {
        s += fmt::format(" {:>9} {:>5} {:>9} {:>9}", "-", "-", "-", "-");
      }
    }
    s += "\n";
  }
  return s;
}

}  // namespace hhc::studies
