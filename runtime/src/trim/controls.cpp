// Trim variables -> controls: the one place (runtime/include/hhc/trim/full_trim.hpp).
#include "hhc/control/hhc_input.hpp"
#include "hhc/trim/full_trim.hpp"

namespace hhc::trim {

response::Controls trimmed_controls(const TrimVariables& x, double mu, int blades) {
  response::Controls ctl;
  ctl.mu = mu;
  ctl.lambda = x.lambda;
  ctl.theta0 = x.theta0;
  ctl.theta1s = x.theta1s;
  ctl.theta1c = x.theta1c;
  ctl.hhc = {};
  ctl.hhc_frequency = control::default_hhc_frequency(blades);
  return ctl;
}

}  // namespace hhc::trim
