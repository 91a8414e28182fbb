// One analysis pipeline: hhc/analysis/rotor_analysis.hpp.
#include "hhc/analysis/rotor_analysis.hpp"

#include "hhc/response/branches.hpp"

#include <algorithm>

#include <utility>

namespace hhc::analysis {

namespace {
// Mode sets kept at most (the full trim asks for one per theta_0 it tries, ~60 per trim; a returned
// shared_ptr stays valid after eviction).
constexpr std::size_t kModeCacheSize = 128;
}  // namespace

const char* to_string(TrimMethod m) {
  switch (m) {
    case TrimMethod::full: return "full";
    case TrimMethod::flap: return "flap";
    case TrimMethod::hover: return "hover";
  }
  return "?";
}

RotorAnalysis::RotorAnalysis(Case c) : case_(std::move(c)) {
  case_.blade = structure::apply_frequency_targets(case_, &notes_);
}

std::shared_ptr<const structure::ModeSet> RotorAnalysis::modes(double collective) const {
  return modes(collective, case_.discretization.elements, case_.discretization.modes);
}

std::shared_ptr<const structure::ModeSet> RotorAnalysis::modes(double collective, int elements, int count) const {
  const Key key{collective, elements, count};
  {
    const std::lock_guard<std::mutex> lock(modes_mutex_);
    const auto it = modes_.find(key);
    if (it != modes_.end()) return it->second;
  }
  // Computed without the lock (other threads' lookups go on); compute_modes is a pure function of
  // its arguments, so a set another thread stored meanwhile for this key has the same bits.
  auto ms = std::make_shared<const structure::ModeSet>(structure::compute_modes(case_.blade, elements, count, collective));
  const std::lock_guard<std::mutex> lock(modes_mutex_);
  const auto it = modes_.find(key);
  if (it != modes_.end()) return it->second;
  if (order_.size() >= kModeCacheSize) {
    modes_.erase(order_.front());
    order_.erase(order_.begin());
  }
  modes_.emplace(key, ms);
  order_.push_back(key);
  return ms;
}

response::ModalModel RotorAnalysis::model(double collective, const response::ModelOptions& options, int elements,
                                          int count) const {
  response::ModalModel m;
  m.modes = modes(collective, elements, count);
  m.model = std::make_shared<const response::BladeModel>(case_, case_.blade, *m.modes, options);
  m.labels = response::mode_labels(*m.modes);
  m.weights = response::mode_weights(*m.modes);
  return m;
}

trim::FullTrimResult RotorAnalysis::full_trim(double mu, const trim::FullTrimOptions& options,
                                              const trim::TrimVariables* start) const {
  return trim::full_trim(*this, mu, options, start);
}

trim::FlapTrimResult RotorAnalysis::flap_trim(double mu, const trim::FlapTrimOptions& options) const {
  return trim::flap_trim(case_, case_.blade, *modes(case_.collective), mu, options);
}

TrimSolution RotorAnalysis::trim(TrimMethod method, double mu, const trim::FullTrimOptions& options) const {
  TrimSolution t;
  t.method = method;
  t.mu = method == TrimMethod::hover ? 0.0 : mu;
  if (method == TrimMethod::flap) {
    trim::FlapTrimOptions fo;
    fo.reverse_flow = options.model.reverse_flow != response::ReverseFlow::eqn_4_29;
    const auto r = flap_trim(mu, fo);
    t.converged = r.converged;
    t.x = {r.state.lambda, r.state.theta0, r.state.theta1s, r.state.theta1c, r.state.alpha};
    t.residual_norm = r.residual_norm / case_.rotor.weight_coefficient;
    t.evaluations = r.iterations;
    t.residual_history = r.residual_history;
    t.failure = r.failure;
    t.CT = r.CT, t.CH = r.CH;
    t.model = "flap-trim model of section 3.3.2 (first flap mode, quasisteady): does not trim the reported model";
    t.algorithm = "newton-fd";
    return t;
  }
  const bool reduced = options.trim_model == trim::TrimModel::reduced;
  const auto r = method == TrimMethod::hover && !reduced ? trim::hover_trim(*this, options) : full_trim(t.mu, options);
  t.converged = r.converged;
  t.x = r.x;
  t.residual_norm = r.residual_norm;
  t.evaluations = r.response_evaluations;
  t.residual_history = r.residual_history;
  t.failure = r.failure;
  t.CT = r.CT, t.CH = r.CH, t.CP = r.CP;
  t.model = r.model_label;
  t.trims_reported = r.trim_model == trim::TrimModel::reported;
  t.accelerator_evaluations = r.accelerator_evaluations;
  if (!reduced && method != TrimMethod::hover) t.accelerator = r.accelerator;
  t.y = r.y;
  t.continuation = r.continuation;
  t.algorithm = method == TrimMethod::hover && !reduced ? "secant" : reduced ? "powell" : trim::to_string(r.algorithm);
  t.newton_iterations = r.newton_iterations;
  return t;
}

response::Controls RotorAnalysis::controls(const TrimSolution& t) const {
  response::Controls c = trim::trimmed_controls(t.x, t.mu, case_.rotor.blades);
  if (t.method == TrimMethod::hover) c.theta1s = c.theta1c = 0.0;  // zero by symmetry, to round-off
  return c;
}

HoverSolution RotorAnalysis::hover(const response::Controls& controls, const response::ModelOptions& model,
                                   const response::HoverOptions& options, response::Linearization linearization) const {
  HoverSolution s;
  s.controls = controls;
  s.modal = this->model(controls.theta0, model);
  // Quasisteady aerodynamics has no aerodynamic states: both linearizations are the same analysis.
  if (linearization == response::Linearization::full && model.aero == response::AeroModel::unsteady) {
    s.linearization = linearization;
    auto aug = response::solve_hover_full(*s.modal.model, controls, options, s.modal.labels);
    s.result = std::move(aug.hover);
    s.structural = std::move(aug.structural);
    s.aerodynamic = std::move(aug.aerodynamic);
  } else {
    s.result = response::solve_hover(*s.modal.model, controls, options, s.modal.labels, s.modal.weights);
  }
  return s;
}

ResponseSolution RotorAnalysis::response(const response::Controls& controls, const response::ModelOptions& model,
                                         const response::ResponseOptions& options,
                                         const response::FourierSeries* initial,
                                         response::Linearization linearization) const {
  ResponseSolution s;
  s.controls = controls;
  s.threads = options.threads;
  s.modal = this->model(controls.theta0, model);
  const bool full = linearization == response::Linearization::full && response::has_aerodynamic_states(model.aero);
  response::ResponseOptions ro = options;
  if (full) ro.floquet = false;  // replaced by the full linearization's below
  s.result = response::solve_periodic(*s.modal.model, controls, ro, s.modal.labels, initial, s.modal.weights);
  if (full && options.floquet) {
    s.linearization = linearization;
    response::full_floquet(*s.modal.model, controls, ro, s.modal.labels, s.result, s.augmented);
  }
  return s;
}

StabilitySolution RotorAnalysis::stability(const ResponseSolution& s, const response::ResponseOptions& options,
                                           response::Linearization linearization) const {
  StabilitySolution out;
  out.linearization = linearization;
  const auto& r = s.result;
  if (!r.converged) {
    out.failure = r.failure.empty() ? "the response did not converge" : r.failure;
    return out;
  }
  const auto aero = s.modal.model->options().aero;
  if (!response::has_aerodynamic_states(aero) || linearization == s.linearization) {
    // The solution's own analysis (quasisteady: the one analysis; ResponseSolution::linearization
    // is frozen_H unless the full linearization replaced its Floquet exponents).
    out.converged = true;
    out.structural = r.floquet;
    if (s.linearization == response::Linearization::full) out.aerodynamic = s.augmented.aerodynamic;
    return out;
  }
  if (linearization == response::Linearization::full) {
    // The same pass as RotorAnalysis::response, on a copy of the frozen-H solution.
    response::ResponseResult rf = r;
    response::AugmentedFloquet aug;
    if (!response::full_floquet(*s.modal.model, s.controls, options, s.modal.labels, rf, aug)) {
      out.failure = aug.failure;
      return out;
    }
    out.converged = true;
    out.structural = std::move(rf.floquet);
    out.aerodynamic = std::move(aug.aerodynamic);
    return out;
  }
  response::FrozenFloquet fz;
  if (!response::frozen_floquet(*s.modal.model, s.controls, r.y, &r.H, &r.H_TS, options, s.modal.labels, fz)) {
    out.failure = fz.failure;
    return out;
  }
  out.converged = true;
  out.structural = std::move(fz.floquet);
  return out;
}

hubloads::HubLoads RotorAnalysis::hub_loads(const ResponseSolution& s, HubQuadrature q,
                                            const hubloads::HubLoadOptions& given) const {
  hubloads::HubLoadOptions options = given;
  if (options.threads <= 0) options.threads = s.threads;  // as the response
  if (q == HubQuadrature::eom) return hubloads::compute_hub_loads(case_, *s.modal.model, s.controls, s.result, options);
  response::ModelOptions mh = s.modal.model->options();
  mh.span_gauss_points = 16;  // Eqn 5.45 as printed
  const auto hub = model(s.controls.theta0, mh, s.modal.modes->elements(), s.modal.modes->size());
  return hubloads::compute_hub_loads(case_, *hub.model, s.controls, s.result, options);
}

hubloads::HubLoads RotorAnalysis::hub_loads(const HoverSolution& s) const {
  return trim::hover_hub_loads(case_, *s.modal.model, s.controls, s.result.y0);
}

std::unique_ptr<hhcloop::NonlinearPlant> RotorAnalysis::plant(const response::Controls& trimmed,
                                                              const hhcloop::PlantOptions& options) const {
  return std::make_unique<hhcloop::NonlinearPlant>(*this, trimmed, options);
}

}  // namespace hhc::analysis
