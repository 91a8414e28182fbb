// Writers of the studies of `hhcsim run`: hhc/studies/io.hpp.
#include "hhc/studies/io.hpp"

#include <fmt/format.h>

#include <cmath>
#include <sstream>

#include "hhc/constants.hpp"
#include "hhc/hubloads/hubloads.hpp"

namespace hhc::studies::io {

namespace {

std::vector<double> vec(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

json matrix_json(const Eigen::MatrixXd& M) {
  json a = json::array();
  for (Eigen::Index i = 0; i < M.rows(); ++i) a.push_back(vec(M.row(i).transpose()));
  return a;
}

json floquet_json(const std::vector<response::FloquetExponent>& v) {
  json a = json::array();
  for (const auto& e : v) a.push_back({{"real", e.real}, {"imag", e.imag}, {"dominant", e.dominant}, {"mode", e.mode}, {"branch", e.branch}});
  return a;
}

std::string g(double v) { return fmt::format("{:.10g}", v); }

json distribution_json(const Distribution& d) {
  if (d.is_uniform()) return d.value[0];
  return json{{"x", d.x}, {"value", d.value}};
}

json diagnostics_json(const HhcFailure& f) {
  if (f.stage == "trim") return {{"stage", "trim"}, {"failure", f.failure}};
  return {{"stage", "response"}, {"failure", f.failure}, {"residual_history", f.residual_history},
          {"last_iterate", {{"label", "HHC command whose response did NOT converge"}, {"theta_deg", vec(f.theta_deg)}}}};
}

std::string cell(bool converged, const std::string& s) { return converged ? s : "NOT CONVERGED"; }

}  // namespace

// ------------------------------------------------------------------------------------------------
// 1. Modes.

std::string modes_csv(const structure::ModeSet& modes, int stations) {
  std::ostringstream csv;
  csv << "mode,frequency_per_rev,dominant,x,v,v_x,v_xx,w,w_x,w_xx,phi,phi_x\n";
  for (int i = 0; i < modes.size(); ++i) {
    for (int k = 0; k < stations; ++k) {
      const double x = static_cast<double>(k) / (stations - 1);
      const auto s = modes.eval(i, x);
      csv << fmt::format("{},{:.6f},{},{:.6f},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n", i + 1,
                         modes.mode(i).frequency_per_rev, structure::to_string(modes.mode(i).dominant), x, s.v, s.v_x,
                         s.v_xx, s.w, s.w_x, s.w_xx, s.phi, s.phi_x);
    }
  }
  return csv.str();
}

json modes_json(const std::string& case_file, const analysis::RotorAnalysis& rotor, const structure::ModeSet& modes) {
  const Case& c = rotor.rotor_case();
  const Blade& blade = rotor.blade();
  const int E = c.discretization.elements;
  const structure::UncoupledFundamentals unc = structure::uncoupled_fundamentals(blade, E);
  json j;
  j["case"] = case_file;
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
  for (const auto& n : rotor.tuning_notes()) j["notes"].push_back(n);
  return j;
}

// ------------------------------------------------------------------------------------------------
// 2. Trim.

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
  j["trim_residual_max"] = r.trim_residual_max;
  return j;
}

std::string response_csv(const std::vector<ResponseRow>& rows, int modes) {
  std::string s = "mu,aero,converged,iterations,floquet_max_real";
  for (int k = 1; k <= modes; ++k) s += fmt::format(",floquet_max_real_mode{}", k);
  for (int i = 0; i < 6; ++i) s += std::string(",pp_") + hubloads::hub_name(i);
  s += ",CT,CP,trim_residual_max\n";
  for (const auto& r : rows) {
    s += fmt::format("{:.3f},{},{}", r.mu, r.aero, r.converged ? "true" : "false");
    if (!r.converged) {
      s += std::string(static_cast<std::size_t>(2 + modes + 6 + 3), ',') + "\n";
      continue;
    }
    s += fmt::format(",{},{}", r.iterations, g(max_real(r, 0)));
    for (int k = 1; k <= modes; ++k) {
      const double m = max_real(r, k);
      s += std::isfinite(m) ? "," + g(m) : std::string(",");  // blank: no exponent dominated by mode k
    }
    for (double p : r.pp) s += "," + g(p);
    s += fmt::format(",{},{},{:.3e}\n", g(r.CT), g(r.CP), r.trim_residual_max);
  }
  return s;
}

std::string floquet_csv(const std::vector<ResponseRow>& rows) {
  std::string s = "mu,aero,index,real,imag,mode,dominant,branch\n";
  for (const auto& r : rows) {
    if (!r.converged) continue;
    for (std::size_t i = 0; i < r.floquet.size(); ++i) {
      const auto& e = r.floquet[i];
      s += fmt::format("{:.3f},{},{},{},{},{},{},{}\n", r.mu, r.aero, i + 1, g(e.real), g(e.imag), e.mode, e.dominant,
                       e.branch);
    }
  }
  return s;
}

std::string stability_map_csv(const std::vector<StabilityMapRow>& rows) {
  std::string s = "aero,linearization,mu,branch,real,imag,frequency,damping_ratio,mode,dominant,identified,mac\n";
  for (const auto& r : rows) {
    const auto& e = r.exponent;
    const double f = std::hypot(e.real, e.imag);
    s += fmt::format("{},{},{:.3f},{},{},{},{},{},{},{},{},{:.6f}\n", r.aero, r.linearization, r.mu, r.branch, g(e.real),
                     g(e.imag), g(f), g(f > 0.0 ? -e.real / f : 0.0), e.mode, e.dominant, r.identified, r.mac);
  }
  return s;
}

// ------------------------------------------------------------------------------------------------
// 4. HHC: transfer matrix (section 8.4) and cautious global closed loop (chapter IX).

json hhc_json(const std::string& case_file, const HhcStudy& h) {
  json j;
  j["case"] = case_file;
  j["mu"] = h.mu;
  j["aero"] = h.aero;
  j["trim"] = trim_row_json(h.trim);
  if (!h.converged) {
    j["converged"] = false;
    j["diagnostics"] = diagnostics_json(h.diagnostics);
    return j;
  }
  j["converged"] = true;
  j["measurement_names"] = h.measurement_names;
  j["units"] = {{"theta", "deg, Eqn 6.92 order [0s, 0c, cs, cc, ss, sc]"},
                {"Z", "N_b/rev sine, cosine hub-shear harmonics normalized by I_b (5.59), Eqn 6.93 order"},
                {"T", "Z per degree"}};
  j["transfer"] = {{"method", "increments"}, {"step_deg", h.step_deg}, {"Z_baseline", vec(h.transfer.Z_base)},
                   {"T", matrix_json(h.transfer.T)}};
  const auto& res = h.closed;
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
  json pct;
  for (std::size_t k = 0; k < 6; ++k) pct[hubloads::hub_name(static_cast<int>(k))] = h.percent[k];
  j["closed_loop"] = {{"controller", hhcloop::to_string(h.loop.controller)},
                      {"mode", "global"},
                      {"objective", "shears"},
                      {"noise", "later"},
                      {"noise_scale_applied", res.noise_scale},
                      {"lambda", h.loop.lambda},
                      {"T_initial", "transfer.T"},
                      {"iterations", its},
                      {"final_percent_of_baseline", pct},
                      {"power_change_percent", h.power_change},
                      {"thrust_change_percent", h.thrust_change}};
  j["responses"] = h.responses;
  return j;
}

// ------------------------------------------------------------------------------------------------
// 4b. Open loop (chapter VIII) and the fixed-gain loop (section 9.2).

json open_loop_json(const OpenLoopStudy& s) {
  json j = {{"mu", s.mu}, {"aero", s.aero}};
  if (!s.converged) {
    j["converged"] = false;
    j["diagnostics"] = diagnostics_json(s.diagnostics);
    return j;
  }
  json its = json::array();
  for (std::size_t i = 0; i < s.fixed_gain.evaluations.size(); ++i) {
    const auto& e = s.fixed_gain.evaluations[i];
    its.push_back({{"index", i}, {"theta_deg", vec(e.theta_deg)}, {"Z", vec(e.Z)}});
  }
  j["T_increments"] = matrix_json(s.fixed_gain.T_initial);
  j["fixed_gain"] = {{"iterations", its}};
  j["responses"] = s.responses;
  j["converged"] = true;
  return j;
}

std::string hub_history_csv(const std::vector<ResponseRow>& rows, double mu) {
  std::string s = "aero,psi_deg";
  for (int i = 0; i < 6; ++i) s += std::string(",hub_") + hubloads::hub_name(i);
  for (int i = 0; i < 6; ++i) s += std::string(",root_") + hubloads::root_name(i);
  s += "\n";
  for (const auto& r : rows) {
    if (!r.converged || std::fabs(r.mu - mu) > 1e-9) continue;
    for (std::size_t k = 0; k < r.psi.size(); ++k) {
      s += fmt::format("{},{:.6g}", r.aero, r.psi[k] / kDeg);
      for (std::size_t i = 0; i < 6; ++i) s += "," + g(r.hub_history[i][k]);
      for (std::size_t i = 0; i < 6; ++i) s += "," + g(r.root_history[i][k]);
      s += "\n";
    }
  }
  return s;
}

std::string phase_csv(const std::vector<OpenLoopStudy>& v) {
  std::string s = "aero,channel,phase_deg";
  for (int k = 0; k < 6; ++k) s += fmt::format(",pp_{0},pct_{0}", hubloads::hub_name(k));
  s += "\n";
  for (const auto& r : v) {
    if (!r.converged) continue;
    const auto& base = r.baseline;
    for (const auto& ph : r.phases) {
      const auto& p = ph.point;
      // Channels by harmonic: 0 collective, c cos psi, s sin psi (docs/hhc.md, "Channel names").
      s += fmt::format("{},{},{}", r.aero, "0cs"[ph.channel], p.phase_deg);
      for (std::size_t k = 0; k < 6; ++k)
        s += fmt::format(",{:.10g},{:.6g}", p.eval.loads.hub[k].peak_to_peak,
                         100.0 * p.eval.loads.hub[k].peak_to_peak / base.loads.hub[k].peak_to_peak);
      s += "\n";
    }
  }
  return s;
}

std::string linearity_csv(const std::vector<OpenLoopStudy>& v) {
  std::string s = "aero,theta_cc_deg,s_vt_s4,s_vt_c4,s_lt_s4,s_lt_c4,s_ln_s4,s_ln_c4,pp_vertical,pp_lateral,pp_longitudinal\n";
  for (const auto& r : v) {
    if (!r.converged) continue;
    for (const auto& e : r.linearity) {
      s += fmt::format("{},{:.6g}", r.aero, e.theta_deg(3));
      for (Eigen::Index k = 0; k < 6; ++k) s += fmt::format(",{:.10g}", e.Z(k));
      for (std::size_t k = 0; k < 3; ++k) s += fmt::format(",{:.10g}", e.loads.hub[k].peak_to_peak);
      s += "\n";
    }
  }
  return s;
}

std::string loops_csv(const std::vector<OpenLoopStudy>& v) {
  std::string s = "aero,controller,iteration";
  for (int k = 0; k < 6; ++k) s += fmt::format(",pct_{}", hubloads::hub_name(k));
  s += ",theta_0s,theta_0c,theta_cs,theta_cc,theta_ss,theta_sc\n";
  for (const auto& r : v) {
    if (!r.converged) continue;
    const auto& ev = r.fixed_gain.evaluations;
    const auto& b0 = ev.front().loads;
    for (std::size_t i = 0; i < ev.size(); ++i) {
      const auto& e = ev[i];
      s += fmt::format("{},fixed-gain,{}", r.aero, i);
      for (std::size_t k = 0; k < 6; ++k) s += fmt::format(",{:.6g}", 100.0 * e.loads.hub[k].peak_to_peak / b0.hub[k].peak_to_peak);
      for (Eigen::Index k = 0; k < 6; ++k) s += fmt::format(",{:.6g}", e.theta_deg(k));
      s += "\n";
    }
  }
  return s;
}

// ------------------------------------------------------------------------------------------------
// Summary.

json summary_json(const std::string& case_file, const RunResult& r) {
  const auto mus = r.plan.mus();
  const auto aeros = r.plan.aeros();
  json summary;
  summary["case"] = case_file;
  summary["quick"] = r.plan.quick;
  summary["mu"] = mus;
  summary["aero"] = aeros;
  summary["solver"] = response::to_string(r.plan.solver);
  summary["studies"]["modes"] = {{"converged", true}, {"files", {"modes.json", "modes.csv"}}};
  json tj = json::array();
  for (const auto& t : r.trims) tj.push_back(trim_row_json(t));
  summary["studies"]["trim"] = {{"converged", r.trims_converged()}, {"files", {"trim.csv"}}, {"points", tj}};
  json rj = json::array();
  for (const auto& x : r.responses) rj.push_back(response_row_json(x));
  summary["studies"]["response"] = {
      {"converged", r.responses_converged()}, {"files", {"response.csv", "floquet.csv", "hub_history.csv"}}, {"points", rj}};
  json stab = json::array();
  for (const auto& x : r.responses)
    for (const auto& st : x.stability)
      if (!st.converged) stab.push_back({{"mu", x.mu}, {"aero", x.aero}, {"linearization", st.linearization}, {"failure", st.failure}});
  summary["studies"]["stability_map"] = {{"converged", stability_converged(r.responses)}, {"files", {"stability_map.csv"}}};
  if (!stab.empty()) summary["studies"]["stability_map"]["failures"] = stab;
  const HhcStudy& hhc = r.hhc;
  json hs = {{"converged", hhc.converged}, {"files", {"hhc.json"}}, {"mu", r.plan.hhc_mu}, {"aero", r.plan.hhc_aero()}};
  if (hhc.converged) {
    hs["T_max_abs"] = hhc.T_max();
    json pct;
    for (std::size_t k = 0; k < 6; ++k) pct[hubloads::hub_name(static_cast<int>(k))] = hhc.percent[k];
    hs["final_percent_of_baseline"] = pct;
    hs["power_change_percent"] = hhc.power_change;
  } else {
    hs["diagnostics"] = diagnostics_json(hhc.diagnostics);
  }
  summary["studies"]["hhc"] = hs;
  summary["studies"]["hhc_open_loop"] = {
      {"converged", r.open_loop_converged()}, {"mu", r.plan.hhc_mu}, {"aero", aeros},
      {"files", {"hhc_open_loop.json", "phase.csv", "linearity.csv", "loops.csv"}}};
  return summary;
}

std::string summary_table(const std::string& case_file, const std::string& out, const analysis::RotorAnalysis& rotor,
                          const RunResult& r) {
  const Case& c = rotor.rotor_case();
  std::string s = fmt::format("hhcsim run {} -> {}{}{}\n", case_file, out, r.plan.quick ? " (quick: mu 0.3, quasisteady)" : "",
                              r.plan.solver == response::PeriodicSolver::harmonic_balance ? " (harmonic balance)" : "");
  s += "\nmodes at collective " + fmt::format("{:.3f}", c.collective / kDeg) + " deg (/rev):";
  for (const auto& m : r.modes->modes())
    s += fmt::format("  {}:{:.4f} {}", m.index, m.frequency_per_rev, structure::to_string(m.dominant));
  s += "\n\ntrim                          theta0   theta1s  theta1c   lambda    alpha (deg)\n";
  for (const auto& t : r.trims)
    s += fmt::format("  mu {:.1f} {:<4} {:<11}  {}\n", t.mu, t.method, t.aero,
                     cell(t.converged, fmt::format("{:8.4f} {:8.4f} {:8.4f} {:8.5f} {:8.4f}", t.x.theta0 / kDeg,
                                                   t.x.theta1s / kDeg, t.x.theta1c / kDeg, t.x.lambda, t.x.alpha / kDeg)));
  s += "\nresponse              max Re(Floquet)  N_b/rev peak-to-peak / I_b:\n"
       "                      (per rev)     vertical  lateral  longit.  pitch    roll     yaw      C_T        C_P\n";
  for (const auto& x : r.responses) {
    std::string v;
    if (x.converged) {
      v = fmt::format("{:9.5f}    ", max_real(x, 0));
      for (double p : x.pp) v += fmt::format(" {:8.2e}", p);
      v += fmt::format(" {:10.4e} {:10.4e}", x.CT, x.CP);
    }
    s += fmt::format("  mu {:.1f} {:<11}  {}\n", x.mu, x.aero, cell(x.converged, v));
  }
  const HhcStudy& hhc = r.hhc;
  s += fmt::format("\nHHC at mu {:g} ({}): ", r.plan.hhc_mu, r.plan.hhc_aero());
  if (hhc.converged) {
    s += fmt::format("max |T| {:.3e} per deg; cautious global, {} iterations: pp in % of baseline", hhc.T_max(),
                     hhc.loop.iterations);
    for (std::size_t k = 0; k < 6; ++k) s += fmt::format(" {} {:.1f}", hubloads::hub_name(static_cast<int>(k)), hhc.percent[k]);
    s += fmt::format("; C_P {:+.2f} %\n", hhc.power_change);
  } else {
    s += "NOT CONVERGED\n";
  }
  return s;
}

}  // namespace hhc::studies::io
