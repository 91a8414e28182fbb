// One analysis pipeline (docs/architecture.md): the chain case -> tuned blade -> modes -> model ->
// trim -> response -> hub loads -> HHC built once, in one object.
//
// RotorAnalysis is built from a case: it solves the case's frequency targets once
// (structure::apply_frequency_targets) and keeps the tuned blade inside its case (rotor_case().blade),
// the one source of every rotor and blade property: the models, the hub loads, the trims and the HHC
// plant all read that case. Mode sets are cached by (collective, elements, count); models are built
// on them for any response::ModelOptions. Every method is const and safe to call from several
// threads at once (the mode cache is guarded by a mutex). The methods return plain result types; non-convergence is
// a result (`converged` false, with the solver's diagnostics), bad input an hhc::InputError.
//
// Nothing else in runtime/, tests/ or bench/ calls structure::compute_modes or constructs a
// response::BladeModel (ctest `pipeline_guard`, tests/scripts/check_pipeline.py).
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <tuple>
#include <vector>

#include "hhc/case.hpp"
#include "hhc/hhc/plant.hpp"
#include "hhc/hubloads/hubloads.hpp"
#include "hhc/response/augmented.hpp"
#include "hhc/response/hover.hpp"
#include "hhc/response/model.hpp"
#include "hhc/response/model_source.hpp"
#include "hhc/response/periodic.hpp"
#include "hhc/structure/modes.hpp"
#include "hhc/trim/flap_trim.hpp"
#include "hhc/trim/full_trim.hpp"

namespace hhc::analysis {

enum class TrimMethod { full, flap, hover };
const char* to_string(TrimMethod m);  // "full" | "flap" | "hover"

// Any of the three trims in one record (the variables of the full trim; the flap trim's state is
// converted, its residual scaled by C_W like the full trim's).
struct TrimSolution {
  TrimMethod method = TrimMethod::full;
  double mu = 0.0;
  bool converged = false;
  trim::TrimVariables x;              // radians; when not converged: the last iterate
  double residual_norm = 0.0;         // of the residuals scaled by C_W
  int evaluations = 0;                // responses (full, hover) or Newton iterations (flap)
  std::vector<double> residual_history;
  std::string failure;                // why it did not converge
  double CT = 0.0, CH = 0.0, CP = 0.0;  // at the trimmed state (CP: full and hover only)
  // What the trim converged (docs/trim.md, "Trim model"): e.g. "reported model: 5 elements, 6 modes,
  // 5 harmonics", or the reduced or flap-trim model, labelled as not trimming the reported model.
  std::string model;
  bool trims_reported = false;        // the trim equations were converged on the reported model
  int accelerator_evaluations = 0;    // responses of the accelerator (full quasi-Newton trim)
  std::string accelerator;            // full quasi-Newton trim: "newton-hb", "reduced" or "none"
  response::FourierSeries y;          // the trim model's response at x (full trim; a warm start)
  std::vector<double> continuation;   // full trim reached by continuation in mu (trim::FullTrimResult)
  // The algorithm that ran (docs/trim.md): "newton-fd" (flap trim), "secant" (hover trim),
  // "powell" (the reduced trim), "quasi-newton" (accelerator + Broyden) or "newton-hb" (Newton with
  // the harmonic-balance sensitivity) for the full trim on the reported model.
  std::string algorithm;
  int newton_iterations = 0;          // newton-hb: trim Jacobians computed
};

// A periodic response and the model it was solved on (for hub loads and shapes).
struct ResponseSolution {
  response::Controls controls;
  response::ModalModel modal;
  response::ResponseResult result;  // result.converged false: result.failure, result.history
  // The linearization of the Floquet analysis (docs/stability.md). full (unsteady aerodynamics
  // only): result.floquet holds the structural exponents of the augmented analysis, and augmented
  // its transition matrix, the structural and the aerodynamic-state exponents.
  response::Linearization linearization = response::Linearization::frozen_H;
  response::AugmentedFloquet augmented;
  int threads = 1;  // the response's ResponseOptions::threads (hub_loads' default thread count)
};

struct HoverSolution {
  response::Controls controls;
  response::ModalModel modal;
  response::HoverResult result;  // result.converged false: result.failure, result.residual_history
  // full (unsteady aerodynamics only): result.S is the augmented matrix; the structural and the
  // aerodynamic-state eigenvalues of the augmented system (docs/stability.md).
  response::Linearization linearization = response::Linearization::frozen_H;
  std::vector<response::AugmentedExponent> structural, aerodynamic;
};

// The Floquet analysis of a converged response with one linearization (RotorAnalysis::stability).
struct StabilitySolution {
  bool converged = false;
  std::string failure;
  response::Linearization linearization = response::Linearization::frozen_H;
  std::vector<response::FloquetExponent> structural;     // identified (branch, mode, shape)
  std::vector<response::AugmentedExponent> aerodynamic;  // full linearization only
};

// Stations of the hub-load integration: those of the equations of motion (default, in exact
// equilibrium with them) or the report's 16-point span rule of Eqn 5.45 (docs/hubloads.md).
enum class HubQuadrature { eom, report16 };

class RotorAnalysis final : public response::ModelSource {
 public:
  // Tunes the case's blade to its frequency targets. Throws InputError (bad input) if a target
  // cannot be reached.
  explicit RotorAnalysis(Case c);

  // The case with the tuned blade (rotor_case().blade): the one source of every property.
  const Case& rotor_case() const override { return case_; }
  const Blade& blade() const { return case_.blade; }
  // What the tuning solved (structure::apply_frequency_targets), for the log and modes.json.
  const std::vector<std::string>& tuning_notes() const { return notes_; }

  // Coupled modes at `collective` (cached), on the case's discretization or another one (the full
  // trim's accelerator and the report's reduced trim: 2 elements, 4 or more modes, section 3.3.3.3).
  std::shared_ptr<const structure::ModeSet> modes(double collective) const;
  std::shared_ptr<const structure::ModeSet> modes(double collective, int elements, int count) const override;

  // A blade model on the cached modes (ModelSource).
  using response::ModelSource::model;
  response::ModalModel model(double collective, const response::ModelOptions& options, int elements,
                             int count) const override;

  // Trims (sections 3.3.2, 3.3.3, 3.10-3.14). flap: the first flap mode at the case's collective
  // (reverse flow as options.model.reverse_flow: the 4.29 forms without it). full / hover:
  // FullTrimOptions (its `model` is the trim model's aerodynamics; trim_model reduced: the report's
  // reduced model of section 3.3.3.3, in hover the full trim at mu = 0 on it).
  TrimSolution trim(TrimMethod method, double mu, const trim::FullTrimOptions& options = {}) const;
  trim::FullTrimResult full_trim(double mu, const trim::FullTrimOptions& options,
                                 const trim::TrimVariables* start = nullptr) const;
  trim::FlapTrimResult flap_trim(double mu, const trim::FlapTrimOptions& options = {}) const;
  // The controls of a trim (hover: the cyclic is zero by symmetry and set exactly).
  response::Controls controls(const TrimSolution& t) const;

  // Hover equilibrium and eigenvalues (section 3.2) at the given controls.
  HoverSolution hover(const response::Controls& controls, const response::ModelOptions& model,
                      const response::HoverOptions& options = {},
                      response::Linearization linearization = response::Linearization::full) const;
  // Forward-flight periodic response with Floquet exponents (section 3.4; options.floquet).
  ResponseSolution response(const response::Controls& controls, const response::ModelOptions& model,
                            const response::ResponseOptions& options,
                            const response::FourierSeries* initial = nullptr,
                            response::Linearization linearization = response::Linearization::full) const;
  // The Floquet exponents of a converged response with the given linearization, without solving the
  // response again (docs/stability.md section 5): the solution's own when it was solved with that
  // linearization or with quasisteady aerodynamics (both are the same analysis there), else the
  // other linearization about the same response: full by response::augmented_floquet, frozen H by
  // response::frozen_floquet. converged false (with `failure`) when s is not converged or the
  // Floquet integration fails.
  StabilitySolution stability(const ResponseSolution& s, const response::ResponseOptions& options,
                              response::Linearization linearization) const;
  // Hub and root loads of a converged response (Chapter V); options.threads 0 (the default): s.threads.
  hubloads::HubLoads hub_loads(const ResponseSolution& s, HubQuadrature q = HubQuadrature::eom,
                               const hubloads::HubLoadOptions& options = {}) const;
  // Hub loads of a converged hover equilibrium (the constant response; trim::hover_hub_loads).
  hubloads::HubLoads hub_loads(const HoverSolution& s) const;

  // The HHC plant theta -> Z at trimmed controls (chapters VIII-XI); it keeps a reference to this
  // analysis, which must outlive it.
  std::unique_ptr<hhcloop::NonlinearPlant> plant(const response::Controls& trimmed,
                                                 const hhcloop::PlantOptions& options) const;

 private:
  Case case_;
  std::vector<std::string> notes_;
  using Key = std::tuple<double, int, int>;  // collective, elements, count
  // The cache is the one thing a const RotorAnalysis changes: guarded, so that the studies of hhcsim
  // run --jobs may share one analysis across threads (a mode set is computed outside the lock; two
  // threads asking for the same key compute the same bits, the first one stored is kept).
  mutable std::mutex modes_mutex_;
  mutable std::map<Key, std::shared_ptr<const structure::ModeSet>> modes_;
  mutable std::vector<Key> order_;  // insertion order, for the bound on the cache
};

}  // namespace hhc::analysis
