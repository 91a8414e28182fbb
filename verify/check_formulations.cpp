// hhc-verify formulations CASE: the end-to-end effect of the ordered kernels (docs/ordering.md,
// "End to end"). For each aerodynamic model, advance ratio and formulation (the `--loads` variants
// of hhcsim: implicit, ordered, ordered-report, and the attribution variants of docs/ordering.md)
// the rotor is trimmed with that formulation (full propulsive trim, section 3.3.3), its periodic
// response solved (section 3.4) with Floquet exponents, the six N_b/rev hub loads integrated
// (chapter V) and, with --transfer, the exact HHC transfer matrix T (section 8.4) and the
// linear-optimal HHC input -T^+ Z_0 computed. Everything is reported side by side with its
// difference to the implicit formulation of the same model and advance ratio.
#include "check_formulations.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <iostream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>

#include "hhc/analysis/rotor_analysis.hpp"
#include "hhc/constants.hpp"
#include "hhc_common/io.hpp"
#include "hhc_common/read.hpp"

namespace hhc::verify {

namespace {

using json = nlohmann::ordered_json;
using hhc::kDeg;

response::ModelOptions model_options(const std::string& aero, const std::string& formulation) {
  response::ModelOptions mo;
  mo.aero = aero == "quasisteady" ? response::AeroModel::quasisteady : response::AeroModel::unsteady;
  response::apply_formulation(formulation, mo);
  return mo;
}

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
  double seconds = 0.0;
  bool started_from_previous = false;  // --continuation: trim started from this formulation's trim at the previous mu
  std::vector<double> continuation;    // trim::FullTrimResult::continuation (the trim's own, from momentum theory)
};

std::vector<double> vec(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

// One formulation at one advance ratio, all through the analysis pipeline as `hhcsim response`
// and `hhcsim hhc-open` run it: the full trim converging the reported model (docs/trim.md; from
// momentum theory, or from `start`), then the periodic response with Floquet exponents and the hub
// loads at the trimmed controls (the HHC plant's evaluation at theta = 0, N_b/rev shears
// objective), and with `transfer` its exact T.
Point run_point(const analysis::RotorAnalysis& rotor, const std::string& aero, const std::string& formulation,
                double mu, bool transfer, const trim::TrimVariables* start) {
  const auto t0 = std::chrono::steady_clock::now();
  const Case& c = rotor.rotor_case();
  Point p;
  p.aero = aero, p.formulation = formulation, p.mu = mu;
  const auto done = [&] {
    p.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return p;
  };
  trim::FullTrimOptions fo;
  fo.model = model_options(aero, formulation);
  fo.response.harmonics = c.discretization.harmonics;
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
  po.objective = hhcloop::Objective::shears;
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
  j["relative_to_implicit"] = d;
  return j;
}

// The scalar summary an expectation file records, per point: name -> value.
std::map<std::string, double> summary_values(const json& pj) {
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
  return m;
}

}  // namespace

int run_formulations(const FormulationsOptions& o) {
  Case c;
  try {
    c = load_case(o.case_file);
  } catch (const InputError& e) {
    std::cerr << "hhc-verify: error: " << e.what() << "\n";
    return 2;
  }
  for (const auto& f : o.formulations) {
    response::ModelOptions probe;
    try {
      response::apply_formulation(f, probe);
    } catch (const std::invalid_argument& e) {
      std::cerr << "hhc-verify: error: --formulations: " << e.what() << "\n";
      return 2;
    }
  }
  json expect;
  if (!o.expect.empty()) {
    std::string text;
    if (const auto expected = io::read_regular_file(o.expect, io::kInputLimitBytes, &text)) {
      std::cerr << "hhc-verify: error: cannot read --expect file " << o.expect << ": expected " << *expected << "\n";
      return 2;
    }
    try {
      expect = json::parse(text);
    } catch (const json::parse_error& e) {
      std::cerr << "hhc-verify: error: " << o.expect << ": malformed JSON: " << e.what() << "\n";
      return 2;
    }
    if (!expect.contains("values") || !expect["values"].is_object()) {
      std::cerr << "hhc-verify: error: " << o.expect << ": key 'values': expected an object of recorded values\n";
      return 2;
    }
  }
  std::unique_ptr<analysis::RotorAnalysis> rotor;
  try {
    rotor = std::make_unique<analysis::RotorAnalysis>(c);
  } catch (const InputError& e) {
    std::cerr << "hhc-verify: error: " << e.what() << "\n";
    return 2;
  }
  json out;
  out["check"] = "formulations";
  out["case"] = o.case_file;
  out["mu"] = o.mu;
  out["aero"] = o.aero;
  out["formulations"] = o.formulations;
  out["transfer"] = o.transfer;
  out["continuation"] = o.continuation;
  out["points"] = json::array();
  bool all_converged = true;
  for (const auto& aero : o.aero) {
    // Continuation in mu (--continuation): each formulation's trim starts from its own converged
    // trim at the previous advance ratio of the list (momentum theory otherwise).
    std::map<std::string, trim::TrimVariables> previous;
    for (double mu : o.mu) {
      std::vector<Point> pts;
      for (const auto& f : o.formulations) {
        std::cerr << fmt::format("hhc-verify formulations: {} mu {:g} {} ...\n", aero, mu, f);
        const auto prev = previous.find(f);
        pts.push_back(run_point(*rotor, aero, f, mu, o.transfer,
                                o.continuation && prev != previous.end() ? &prev->second : nullptr));
        if (pts.back().converged) previous[f] = pts.back().x;
        else previous.erase(f);
        std::cerr << fmt::format("hhc-verify formulations: {} mu {:g} {}: {} ({:.1f} s)\n", aero, mu, f,
                                 pts.back().converged ? "converged" : "NOT CONVERGED (" + pts.back().stage + ")",
                                 pts.back().seconds);
      }
      const Point* ref = nullptr;
      for (const auto& p : pts)
        if (p.formulation == "implicit") ref = &p;
      for (const auto& p : pts) {
        out["points"].push_back(point_json(p, ref));
        all_converged = all_converged && p.converged;
      }
    }
  }
  std::map<std::string, double> values;
  for (const auto& pj : out["points"])
    for (const auto& [k, v] : summary_values(pj)) values[k] = v;
  bool passed = true;
  if (!o.expect.empty()) {
    // Compare with the recorded values: |now - recorded| <= tolerance (absolute, in the value's
    // units: relative differences, degrees, per rev).
    const double tol = expect.value("tolerance", o.expect_tolerance);
    json cmp = json::array();
    int compared = 0;
    for (const auto& [k, v] : expect["values"].items()) {
      auto it = values.find(k);
      if (it == values.end()) {
        cmp.push_back({{"key", k}, {"recorded", v}, {"now", nullptr}, {"passed", false}});
        passed = false;
        continue;
      }
      ++compared;
      const bool ok = std::fabs(it->second - v.get<double>()) <= tol;
      if (!ok) {
        cmp.push_back({{"key", k}, {"recorded", v}, {"now", it->second}, {"passed", false}});
        std::cerr << fmt::format("hhc-verify formulations: FAIL {}: recorded {:.6g}, now {:.6g} (tolerance {:g})\n", k,
                                 v.get<double>(), it->second, tol);
      }
      passed = passed && ok;
    }
    out["expectation"] = {{"file", o.expect}, {"tolerance", tol}, {"compared", compared}, {"failures", cmp}};
  }
  if (!o.record.empty() && all_converged) {
    // Written to a temporary name and renamed when complete (nothing half-written); not written at
    // all when a point did not converge (a recorded expectation is always of converged solutions).
    json rec = {{"case", o.case_file}, {"mu", o.mu}, {"aero", o.aero}, {"formulations", o.formulations},
                {"tolerance", o.expect_tolerance}, {"values", values}};
    io::write_file_atomically(o.record, rec.dump(2) + "\n");  // WriteError: exit 2 (path) or 1 (device)
  } else if (!o.record.empty()) {
    std::cerr << "hhc-verify formulations: --record file not written: some points did not converge\n";
  }
  out["converged"] = all_converged;
  out["passed"] = passed && all_converged;
  if (o.json) {
    std::cout << out.dump(2) << "\n";
  } else {
    // Side-by-side table.
    std::cout << fmt::format("{:<12} {:>4} {:<22} {:>8} {:>8} {:>8} {:>9} {:>10} {:>10} {:>10} {:>9} {:>9}\n", "aero",
                             "mu", "formulation", "theta0", "theta1s", "theta1c", "maxRe", "pp_vert", "pp_lat",
                             "pp_long", "d_vert%", "d_lat%");
    for (const auto& pj : out["points"]) {
      if (!pj["converged"].get<bool>()) {
        std::cout << fmt::format("{:<12} {:>4g} {:<22} NOT CONVERGED ({})\n", pj["aero"].get<std::string>(),
                                 pj["mu"].get<double>(), pj["formulation"].get<std::string>(),
                                 pj["diagnostics"]["stage"].get<std::string>());
        continue;
      }
      const auto& h = pj["hub_loads"];
      std::string dv = "", dl = "";
      if (pj.contains("relative_to_implicit")) {
        const auto& r = pj["relative_to_implicit"]["hub_pp_relative"];
        dv = fmt::format("{:+.1f}", 100 * r["vertical_shear"].get<double>());
        dl = fmt::format("{:+.1f}", 100 * r["lateral_shear"].get<double>());
      }
      std::cout << fmt::format("{:<12} {:>4g} {:<22} {:8.4f} {:8.4f} {:8.4f} {:9.5f} {:10.3e} {:10.3e} {:10.3e} {:>9} {:>9}\n",
                               pj["aero"].get<std::string>(), pj["mu"].get<double>(), pj["formulation"].get<std::string>(),
                               pj["trim"]["theta0_deg"].get<double>(), pj["trim"]["theta1s_deg"].get<double>(),
                               pj["trim"]["theta1c_deg"].get<double>(), pj["floquet_max_real"].get<double>(),
                               h["vertical_shear"]["peak_to_peak"].get<double>(),
                               h["lateral_shear"]["peak_to_peak"].get<double>(),
                               h["longitudinal_shear"]["peak_to_peak"].get<double>(), dv, dl);
    }
  }
  std::cerr << "hhc-verify formulations: " << (all_converged ? "all converged" : "some points did NOT converge")
            << (o.expect.empty() ? "" : passed ? "; recorded expectation matched" : "; recorded expectation NOT matched")
            << "\n";
  if (!all_converged) return 3;
  return passed ? 0 : 1;
}

}  // namespace hhc::verify
