// The studies of `hhcsim run`: hhc/studies/studies.hpp.
#include "hhc/studies/studies.hpp"

#include "hhc/studies/task_graph.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <stdexcept>
#include <utility>

#include "hhc/response/branches.hpp"

namespace hhc::studies {

std::string StudyPlan::hhc_aero() const {
  const auto a = aeros();
  return std::find(a.begin(), a.end(), "unsteady") != a.end() ? "unsteady" : a.front();
}

int StudyPlan::steps() const {
  const int n_mu = static_cast<int>(mus().size()), n_aero = static_cast<int>(aeros().size());
  // modes, trims (full per aero + flap per mu), responses, HHC, open loop per aero.
  return 1 + n_mu * (n_aero + 1) + n_mu * n_aero + 1 + n_aero;
}

response::ModelOptions model_options(const std::string& aero) {
  response::ModelOptions mo;
  mo.aero = aero == "quasisteady" ? response::AeroModel::quasisteady : response::AeroModel::unsteady;
  return mo;
}

double max_real(const ResponseRow& r, int mode) {
  double m = -std::numeric_limits<double>::infinity();
  for (const auto& e : r.floquet)
    if (mode == 0 || e.mode == mode) m = std::max(m, e.real);
  return m;
}

bool RunResult::trims_converged() const {
  return std::all_of(trims.begin(), trims.end(), [](const TrimRow& t) { return t.converged; });
}
bool RunResult::responses_converged() const {
  return std::all_of(responses.begin(), responses.end(), [](const ResponseRow& r) { return r.converged; });
}
bool RunResult::open_loop_converged() const {
  return std::all_of(open_loop.begin(), open_loop.end(), [](const OpenLoopStudy& s) { return s.converged; });
}
bool RunResult::converged() const {
  return trims_converged() && responses_converged() && stability_converged(responses) && hhc.converged &&
         open_loop_converged();
}

TrimRow trim_row(const analysis::RotorAnalysis& rotor, analysis::TrimMethod method, double mu, const std::string& aero,
                 response::PeriodicSolver solver) {
  trim::FullTrimOptions fo;
  fo.model = model_options(aero);
  fo.response.solver = solver;
  const auto r = rotor.trim(method, mu, fo);
  TrimRow t;
  t.mu = mu, t.method = analysis::to_string(method), t.aero = aero, t.converged = r.converged, t.x = r.x;
  t.residual_norm = r.residual_norm, t.evaluations = r.evaluations, t.failure = r.failure;
  t.model = r.model, t.y = r.y, t.solver = solver;
  return t;
}

namespace {

response::Controls controls_of(const analysis::RotorAnalysis& rotor, const TrimRow& t) {
  return trim::trimmed_controls(t.x, t.mu, rotor.rotor_case().rotor.blades);
}

// The options of the HHC plant on the shears (Eqn 6.93).
hhcloop::PlantOptions shear_plant_options(const Case& c, const TrimRow& t) {
  hhcloop::PlantOptions po;
  po.model = model_options(t.aero);
  po.response.harmonics = c.discretization.harmonics;
  po.response.solver = t.solver;
  po.objective = hhcloop::Objective::shears;
  return po;
}

HhcFailure trim_failure(const TrimRow& t) { return {"trim", t.failure, {}, {}}; }
HhcFailure response_failure(const hhcloop::PlantFailure& f) { return {"response", f.failure, f.residual_history, f.theta_deg}; }

}  // namespace

ResponseRow response_row(const analysis::RotorAnalysis& rotor, const TrimRow& t) {
  const Case& c = rotor.rotor_case();
  ResponseRow row;
  row.mu = t.mu, row.aero = t.aero, row.modes = c.discretization.modes;
  if (!t.converged) {
    row.stage = "trim", row.failure = t.failure.empty() ? "trim did not converge" : t.failure;
    return row;
  }
  response::ResponseOptions ro;
  ro.harmonics = c.discretization.harmonics;
  ro.solver = t.solver;
  // Converged to the trim's inner tolerance from the trim's own response (the full trim converged
  // this model), so that its loads satisfy the trim equations (docs/trim.md).
  ro.tolerance = trim::FullTrimOptions{}.inner_tolerance;
  const bool warm = t.y.rows() == c.discretization.modes && t.y.harmonics() == ro.harmonics;
  const auto rs = rotor.response(controls_of(rotor, t), model_options(t.aero), ro, warm ? &t.y : nullptr);
  const auto& r = rs.result;
  if (!r.converged) {
    row.stage = "response", row.failure = r.failure.empty() ? "response did not converge" : r.failure;
    return row;
  }
  const auto hl = rotor.hub_loads(rs);
  row.converged = true;
  row.iterations = r.iterations;
  row.floquet = r.floquet;
  for (std::size_t i = 0; i < 6; ++i) row.pp[i] = hl.hub[i].peak_to_peak;
  row.CT = hl.CT, row.CP = hl.CP;
  row.psi = hl.psi, row.hub_history = hl.hub_history, row.root_history = hl.root_history;
  for (double v : trim::trim_residuals(c, t.mu, t.x, hl)) row.trim_residual_max = std::max(row.trim_residual_max, std::fabs(v));
  if (t.method == "full" && !(row.trim_residual_max < 1e-6)) {
    // A failed sanity check, never a result: the full trim converged this model to 1e-6.
    row.converged = false;
    row.stage = "trim check";
    row.failure = fmt::format("the response's loads miss the trim equations by {:.3e} C_W (> 1e-6)", row.trim_residual_max);
    return row;
  }
  // The stability map's analyses: quasisteady one; unsteady both linearizations about this converged
  // response (the response is not solved again).
  if (rs.modal.model->options().aero == response::AeroModel::unsteady) {
    for (const auto lin : {response::Linearization::frozen_H, response::Linearization::full}) {
      const auto st = rotor.stability(rs, ro, lin);
      row.stability.push_back({response::to_string(lin), st.converged, st.failure, st.structural});
    }
  } else {
    row.stability.push_back({"none", true, "", row.floquet});
  }
  return row;
}

bool stability_converged(const std::vector<ResponseRow>& rows) {
  for (const auto& r : rows)
    for (const auto& s : r.stability)
      if (!s.converged) return false;
  return true;
}

std::vector<StabilityMapRow> stability_map(const std::vector<ResponseRow>& rows) {
  // Series per (aero, linearization) in order of first appearance, each sorted by mu.
  std::vector<std::pair<std::string, std::string>> keys;
  for (const auto& r : rows)
    for (const auto& s : r.stability)
      if (std::find(keys.begin(), keys.end(), std::make_pair(r.aero, s.linearization)) == keys.end())
        keys.emplace_back(r.aero, s.linearization);
  std::vector<StabilityMapRow> out;
  for (const auto& [aero, lin] : keys) {
    std::vector<response::SweepStep> steps;
    for (const auto& r : rows) {
      if (r.aero != aero) continue;
      for (const auto& s : r.stability)
        if (s.linearization == lin) steps.push_back({r.mu, s.converged ? s.structural : std::vector<response::FloquetExponent>{}});
    }
    std::stable_sort(steps.begin(), steps.end(), [](const auto& a, const auto& b) { return a.parameter < b.parameter; });
    const auto tracked = response::track_branches(steps);
    for (const auto& step : tracked)
      for (const auto& p : step) out.push_back({aero, lin, p.parameter, p.branch, p.identified, p.exponent, p.mac});
  }
  return out;
}

HhcStudy hhc_study(const analysis::RotorAnalysis& rotor, const TrimRow& t, const Progress& progress) {
  const Case& c = rotor.rotor_case();
  HhcStudy h;
  h.mu = t.mu, h.aero = t.aero, h.trim = t;
  progress.start(fmt::format("HHC transfer matrix + closed loop at mu {:.1f} ({})", t.mu, t.aero));
  if (!t.converged) {
    h.diagnostics = trim_failure(t);
    progress.done(false);
    return h;
  }
  const auto plant = rotor.plant(controls_of(rotor, t), shear_plant_options(c, t));
  h.loop.controller = hhcloop::ControllerKind::cautious;
  h.loop.mode = control::Model::kGlobal;
  h.loop.iterations = 5;
  h.loop.noise_in_report_units = true;  // the report's variances in our units (docs/validation-hhc.md 3)
  // The identification's responses are not reported (only T): no Floquet analysis; the closed loop's
  // evaluations keep it (hhc.json).
  const bool floquet = plant->options().response.floquet;
  plant->set_floquet(false);
  const auto inc = hhcloop::transfer_matrix_increments(*plant, Eigen::VectorXd::Zero(6), h.step_deg);
  plant->set_floquet(floquet);
  if (inc.converged) {
    h.transfer.T = inc.T;
    h.transfer.Z_base = inc.Z_base;
    h.closed = hhcloop::run_closed_loop(*plant, h.loop, &h.transfer.T);
  }
  if (!inc.converged || !h.closed.converged) {
    h.diagnostics = response_failure(inc.converged ? h.closed.diagnostics : inc.diagnostics);
  } else {
    h.converged = true;
    h.measurement_names = hhcloop::measurement_names(plant->options().objective);
    const auto& b0 = h.closed.evaluations.front().loads;
    const auto& bl = h.closed.evaluations.back().loads;
    for (std::size_t k = 0; k < 6; ++k) {
      const double base = b0.hub[k].peak_to_peak;
      h.percent.push_back(base > 0 ? 100.0 * bl.hub[k].peak_to_peak / base : 0.0);
    }
    h.power_change = 100.0 * (bl.CP - b0.CP) / b0.CP;
    h.thrust_change = 100.0 * (bl.CT - b0.CT) / b0.CT;
    h.responses = plant->responses();
  }
  progress.done(h.converged);
  return h;
}

OpenLoopStudy open_loop_study(const analysis::RotorAnalysis& rotor, const TrimRow& t, const Eigen::MatrixXd* T_known,
                              const Progress& progress) {
  return open_loop_study(rotor, t, [T_known] { return T_known; }, progress);
}

OpenLoopStudy open_loop_study(const analysis::RotorAnalysis& rotor, const TrimRow& t,
                              const std::function<const Eigen::MatrixXd*()>& T_known, const Progress& progress) {
  const Case& c = rotor.rotor_case();
  OpenLoopStudy r;
  r.mu = t.mu, r.aero = t.aero;
  progress.start(fmt::format("HHC open loop + fixed gain at mu {:g} ({})", t.mu, t.aero));
  if (!t.converged) {
    r.diagnostics = trim_failure(t);
    progress.done(false);
    return r;
  }
  // Its outputs (phases, linearity, the fixed-gain loop; hhc_open_loop.json) carry no Floquet
  // exponents: its responses skip the stability analysis (hhc_study's closed loop keeps it, hhc.json).
  hhcloop::PlantOptions po = shear_plant_options(c, t);
  po.response.floquet = false;
  const auto plant = rotor.plant(controls_of(rotor, t), po);
  // Stops at the first response that does not converge (its diagnostics; no partial values).
  const auto failed = [&](const hhcloop::PlantFailure& f) {
    r.converged = false;
    r.diagnostics = response_failure(f);
    r.phases.clear(), r.linearity.clear();
    r.fixed_gain = {};
    progress.done(false);
    return std::move(r);
  };
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(6);
  r.baseline = plant->evaluate(zero);
  if (!r.baseline.converged) return failed(r.baseline.diagnostics);
  const std::vector<double> phases = {0.0, 90.0, 180.0, 270.0, 360.0};
  for (int ch = 0; ch < 3; ++ch) {
    auto sweep = hhcloop::phase_sweep(*plant, ch, 1.0 / 3.0, phases);
    if (!sweep.converged) return failed(sweep.diagnostics);
    for (auto& p : sweep.points) r.phases.push_back({ch, std::move(p)});
  }
  std::vector<double> amps;
  for (int k = -1; k <= 9; k += 2) amps.push_back(k / 3.0);
  auto lin = hhcloop::amplitude_sweep(*plant, 3, amps);
  if (!lin.converged) return failed(lin.diagnostics);
  r.linearity = std::move(lin.points);
  hhcloop::ClosedLoopOptions lo;
  lo.controller = hhcloop::ControllerKind::fixed_gain;
  lo.iterations = 5;
  r.fixed_gain = hhcloop::run_closed_loop(*plant, lo, T_known());
  if (!r.fixed_gain.converged) {
    const auto f = r.fixed_gain.diagnostics;
    return failed(f);
  }
  r.responses = plant->responses();
  r.converged = true;
  progress.done(r.converged);
  return r;
}

RunResult run_studies(const analysis::RotorAnalysis& rotor, const StudyPlan& plan, const StepProgress& progress,
                      int jobs) {
  const Case& c = rotor.rotor_case();
  RunResult res;
  res.plan = plan;
  const std::vector<double> mus = plan.mus();
  const std::vector<std::string> aeros = plan.aeros();
  const double hhc_mu = plan.hhc_mu;
  const std::string hhc_aero = plan.hhc_aero();

  // The studies as tasks, added in the serial order (the order of their progress steps); each writes
  // only its own slot of `res` (sized first) and reads the slots of the tasks it depends on.
  TaskGraph g;
  int steps = 0;
  // The progress of step `k` for a study that reports its own start and done (hhc_study, open_loop_study).
  const auto step_progress = [&progress](int k) {
    return Progress{[&progress, k](const std::string& w) { progress.start(k, w); },
                    [&progress, k](bool ok) { progress.done(k, ok); }};
  };
  // Priority 1: the trims at the HHC advance ratio and the HHC and open-loop studies, the longest
  // chain of the plan (trim -> HHC study -> fixed-gain loop); the rest fills in around it.
  constexpr int kChain = 1;

  // 1. Modes.
  g.add([&, k = ++steps] {
    progress.start(k, "modes");
    res.modes = rotor.modes(c.collective);
    progress.done(k, true);
  });

  // 2. Trim: full trim per aerodynamic model, flap trim.
  struct TrimTask {
    double mu;
    std::string method, aero;
    TaskGraph::Id task;
  };
  std::vector<TrimTask> trim_tasks;
  res.trims.resize(mus.size() * (aeros.size() + 1));
  for (double mu : mus) {
    const int priority = mu == hhc_mu ? kChain : 0;
    for (const auto& aero : aeros) {
      const std::size_t slot = trim_tasks.size();
      trim_tasks.push_back({mu, "full", aero,
                            g.add([&, mu, aero, slot, k = ++steps] {
                              progress.start(k, fmt::format("full trim mu {:.1f} ({})", mu, aero));
                              res.trims[slot] = trim_row(rotor, analysis::TrimMethod::full, mu, aero, plan.solver);
                              progress.done(k, res.trims[slot].converged);
                            }, {}, priority)});
    }
    const std::size_t slot = trim_tasks.size();
    trim_tasks.push_back({mu, "flap", "quasisteady",
                          g.add([&, mu, slot, k = ++steps] {
                            progress.start(k, fmt::format("flap trim mu {:.1f}", mu));
                            res.trims[slot] = trim_row(rotor, analysis::TrimMethod::flap, mu, "quasisteady");
                            progress.done(k, res.trims[slot].converged);
                          })});
  }

  // 3. Trimmed response (each trimmed with its own aerodynamic model).
  const auto full_trim_of = [&](double mu, const std::string& aero) -> std::size_t {
    for (std::size_t i = 0; i < trim_tasks.size(); ++i)
      if (trim_tasks[i].method == "full" && trim_tasks[i].mu == mu && trim_tasks[i].aero == aero) return i;
    throw std::logic_error("no full trim for mu " + std::to_string(mu));
  };
  res.responses.resize(mus.size() * aeros.size());
  std::size_t response_slot = 0;
  for (double mu : mus)
    for (const auto& aero : aeros) {
      const std::size_t t = full_trim_of(mu, aero);
      g.add([&, mu, aero, t, slot = response_slot++, k = ++steps] {
        progress.start(k, fmt::format("trimmed response mu {:.1f} ({})", mu, aero));
        res.responses[slot] = response_row(rotor, res.trims[t]);
        progress.done(k, res.responses[slot].converged);
      }, {trim_tasks[t].task});
    }

  // A trim at the HHC advance ratio: the full trim of study 2 when it ran one, else a task of its own
  // (no progress step) writing `extra`.
  std::deque<TrimRow> extra;  // stable addresses
  const bool mu_done = std::find(mus.begin(), mus.end(), hhc_mu) != mus.end();
  struct TrimRef {
    const TrimRow* row;
    TaskGraph::Id task;
  };
  const auto hhc_mu_trim = [&](const std::string& aero) -> TrimRef {
    if (mu_done) {
      const std::size_t t = full_trim_of(hhc_mu, aero);
      return {&res.trims[t], trim_tasks[t].task};
    }
    TrimRow* row = &extra.emplace_back();
    return {row, g.add([&rotor, &plan, row, hhc_mu, aero] { *row = trim_row(rotor, analysis::TrimMethod::full, hhc_mu, aero, plan.solver); },
                       {}, kChain)};
  };

  // 4. HHC at the HHC advance ratio (its trim: the full trim of study 2 with the HHC's model).
  const TrimRef hhc_trim = hhc_mu_trim(hhc_aero);
  const TaskGraph::Id hhc_task = g.add([&, hhc_trim, k = ++steps] { res.hhc = hhc_study(rotor, *hhc_trim.row, step_progress(k)); },
                                       {hhc_trim.task}, kChain);

  // 4b. Open loop and fixed gain for each aerodynamic model at the HHC advance ratio: the HHC study's
  // trim and transfer matrix for its aerodynamic model (waited for before the fixed-gain loop: the
  // HHC study's trim is this study's, so it can always start); the others trimmed here unless study
  // 2 did.
  res.open_loop.resize(aeros.size());
  for (std::size_t a = 0; a < aeros.size(); ++a) {
    const bool same = aeros[a] == hhc_aero;
    const TrimRef tr = same ? hhc_trim : hhc_mu_trim(aeros[a]);
    g.add([&, a, same, tr, hhc_task, k = ++steps] {
      const auto T_known = [&]() -> const Eigen::MatrixXd* {
        if (!same) return nullptr;
        g.wait(hhc_task);
        return res.hhc.converged ? &res.hhc.transfer.T : nullptr;
      };
      res.open_loop[a] = open_loop_study(rotor, *tr.row, T_known, step_progress(k));
    }, {tr.task}, kChain);
  }
  if (steps != plan.steps()) throw std::logic_error("run_studies: the plan's steps() does not count its studies");
  g.run(jobs);
  return res;
}

}  // namespace hhc::studies
