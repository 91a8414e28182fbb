// Where the layers below the analysis (trim, hhc) get their modes and blade models: an interface
// that hhc::analysis::RotorAnalysis implements (docs/architecture.md, "One analysis pipeline").
// A trim or an HHC plant asks for "the model of this rotor at collective theta_0 with these options"
// and never assembles modes or models itself, so the tuned blade is read in one place.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "hhc/case.hpp"
#include "hhc/response/model.hpp"
#include "hhc/structure/modes.hpp"

namespace hhc::response {

// The coupled modes at one collective and a blade model built on them, with the Floquet labels and
// weights of those modes (mode_labels, mode_weights). The model does not refer to the mode set; the
// mode set is kept for shapes (tip response, flap trim).
struct ModalModel {
  std::shared_ptr<const structure::ModeSet> modes;
  std::shared_ptr<const BladeModel> model;
  std::vector<std::string> labels;
  std::vector<double> weights;
};

class ModelSource {
 public:
  virtual ~ModelSource() = default;
  // The case with its tuned blade (structure::apply_frequency_targets): the one source of every
  // rotor and blade property (hub loads, trim equations, HHC frequency).
  virtual const Case& rotor_case() const = 0;
  // The coupled modes at `collective` on (elements, count) elements and modes.
  virtual std::shared_ptr<const structure::ModeSet> modes(double collective, int elements, int count) const = 0;
  // Modes at `collective` (elements, count) and a model with `options` on them.
  virtual ModalModel model(double collective, const ModelOptions& options, int elements, int count) const = 0;
  // The same on the case's discretization.
  ModalModel model(double collective, const ModelOptions& options) const {
    return model(collective, options, rotor_case().discretization.elements, rotor_case().discretization.modes);
  }
};

}  // namespace hhc::response
