// Rotating coupled modes (section 3.1) and the modal transformation (Eqn 3.2).
#pragma once

#include <Eigen/Dense>

#include <array>
#include <string>
#include <vector>

#include "hhc/case.hpp"
#include "hhc/structure/model.hpp"

namespace hhc::structure {

// Mode shape and spanwise derivatives at one station (nondimensional by l; phi in rad).
struct ModalShape {
  double v = 0.0, v_x = 0.0, v_xx = 0.0;
  double w = 0.0, w_x = 0.0, w_xx = 0.0;
  double phi = 0.0, phi_x = 0.0;
};

struct Mode {
  int index = 0;                   // 1-based, ascending frequency
  double frequency_per_rev = 0.0;  // sqrt(eigenvalue); negative eigenvalue -> reported as -sqrt(-lambda)
  double eigenvalue = 0.0;         // omega^2 / Omega^2
  Motion dominant = Motion::flap;  // largest share of kinetic energy
  std::array<double, 3> energy_fraction{};  // lag, flap, torsion shares of q^T M q
  Eigen::VectorXd dofs;            // all global dofs (restrained ones zero), normalized (section 3.1)
  double generalized_mass = 0.0;   // q^T M q after normalization
  double generalized_stiffness = 0.0;
  std::string normalized_by;       // "lag_tip" | "flap_tip" | "torsion_tip"
};

class ModeSet {
 public:
  ModeSet(int elements, std::vector<Mode> modes, Eigen::MatrixXd mass, Eigen::MatrixXd stiffness,
          Eigen::MatrixXd damping);
  int size() const { return static_cast<int>(modes_.size()); }
  int elements() const { return elements_; }
  const std::vector<Mode>& modes() const { return modes_; }
  const Mode& mode(int i) const { return modes_.at(static_cast<std::size_t>(i)); }
  // Shape of mode i (0-based) and its derivatives at x0/l in [0, 1].
  ModalShape eval(int i, double x0) const;
  // [Q^e] of Eqn 3.2: 11 x m, element dofs (local order) of every mode.
  Eigen::MatrixXd element_transformation(int e) const;
  // Modal (generalized) matrices Phi^T A Phi of the linear system, m x m.
  const Eigen::MatrixXd& modal_mass() const { return Mm_; }
  const Eigen::MatrixXd& modal_stiffness() const { return Km_; }
  const Eigen::MatrixXd& modal_damping() const { return Cm_; }
  // Adds 2 zeta_i omega_i M_ii to the modal damping of mode i (0-based), for each ratio given.
  void add_modal_damping_ratios(const std::vector<double>& zeta);

 private:
  int elements_;
  std::vector<Mode> modes_;
  Eigen::MatrixXd Mm_, Km_, Cm_;
};

// Coupled rotating modes at the case's collective pitch, lowest `count` of them.
ModeSet compute_modes(const Blade& blade, int elements, int count, double collective);

// Uncoupled rotating fundamentals (theta_G = 0, x_I = 0; each motion alone), /rev.
struct UncoupledFundamentals {
  double lag = 0.0, flap = 0.0, torsion = 0.0;
};
UncoupledFundamentals uncoupled_fundamentals(const Blade& blade, int elements);
double uncoupled_fundamental(const Blade& blade, int elements, Motion motion);

// Solve the case's frequency targets for the stiffness or spring each one adjusts
// (uncoupled fundamentals at the case's element count). Throws InputError if a target
// cannot be reached. Returns the tuned blade; writes what was solved into `notes`.
// (The tuned blade is then checked with check_accepted_range.)
Blade apply_frequency_targets(const Case& c, std::vector<std::string>* notes = nullptr);

// The accepted range of the structure (docs/cases.md, "Limits"): every uncoupled rotating
// fundamental at most kMaxUncoupledFundamental /rev. Throws InputError naming the target or the
// stiffness of the first motion above it.
constexpr double kMaxUncoupledFundamental = 1000.0;
void check_accepted_range(const Case& c, const Blade& blade);

}  // namespace hhc::structure
