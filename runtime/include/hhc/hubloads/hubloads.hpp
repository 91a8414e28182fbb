// Hub loads by force integration (Chapter V) and rotating blade-root loads (section 10.4).
//
// For each azimuth, the local aerodynamic and inertia loads of the generated kernels (the same
// ones the equations of motion use, combined with Gamma, Eqns 5.35-5.36) are transformed to the
// unconed frame (5.37-5.38), their moments about the center of rotation formed (5.39-5.44) and
// integrated spanwise with 16-point Gauss-Legendre (5.45); then transformed to the nonrotating hub
// frame (5.46-5.53), summed over the blades (5.54), harmonically analyzed (5.55-5.56), normalized by
// I_b (5.59); C_T, C_P, C_H (5.57-5.58, written for a general lift-curve slope a).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "hhc/response/model.hpp"
#include "hhc/response/periodic.hpp"

namespace hhc::hubloads {

struct Harmonics {
  double mean = 0.0;
  std::vector<double> cos, sin;  // harmonics 1..NHR
  double nb_cos = 0.0, nb_sin = 0.0;  // the N_b/rev harmonic (5.60)
  double peak_to_peak = 0.0;          // twice the amplitude of the N_b/rev harmonic (docs/contracts.md)
  double peak_to_peak_total = 0.0;    // max - min of the reconstructed history
  double max_abs = 0.0;               // of the reconstructed history
};

struct HubLoads {
  // Fixed frame, normalized by I_b (5.59): vertical, lateral, longitudinal shears; pitching,
  // rolling, yawing moments.
  std::array<Harmonics, 6> hub;
  // Rotating blade-root loads at the root offset (section 10.4), one blade, normalized by I_b:
  // axial, chordwise, vertical shears; feathering, flapping, lagging moments.
  std::array<Harmonics, 6> root;
  double CT = 0.0, CP = 0.0, CH = 0.0;
  double CM_pitch = 0.0, CM_roll = 0.0;  // mean hub moments in coefficient form (for trim, Eqn 3.20)
  int blades = 0;
  // The sampled histories the harmonics are analyzed from (normalized by I_b): azimuth psi (rad) of
  // the reference blade, the six fixed-frame hub loads (order of `hub`) and the reference blade's
  // six rotating root loads (order of `root`).
  std::vector<double> psi;
  std::array<std::vector<double>, 6> hub_history, root_history;
};

inline const char* hub_name(int i) {
  static const char* n[6] = {"vertical_shear", "lateral_shear", "longitudinal_shear",
                             "pitching_moment", "rolling_moment", "yawing_moment"};
  return n[i];
}
inline const char* root_name(int i) {
  static const char* n[6] = {"axial_shear", "chordwise_shear", "vertical_shear",
                             "feathering_moment", "flapping_moment", "lagging_moment"};
  return n[i];
}

struct HubLoadOptions {
  int azimuth_points = 0;  // 0: 36 per blade; rounded up to a multiple of N_b (exact blade sum)
  int harmonics = 5;       // NHR (section 5.5)
  // The azimuths' model evaluations on this many threads (hhc/parallel.hpp; the same bits for every
  // count). 0: compute_hub_loads runs serially; RotorAnalysis::hub_loads takes the thread count of
  // the response it is given (ResponseOptions::threads).
  int threads = 0;
};

// hub_model: the response's BladeModel (default: the loads are then integrated with the stations
// of the equations of motion and the acceleration they imply, in exact equilibrium with them), or a
// model of the same blade and modes with span_gauss_points = 16 (the report's Eqn 5.45), for which
// the Fourier-series acceleration is used (docs/hubloads.md).
HubLoads compute_hub_loads(const Case& c, const response::BladeModel& hub_model, const response::Controls& controls,
                           const response::ResponseResult& r, const HubLoadOptions& o = {});

// H at the hub model's stations (unsteady model), from the converged response's downwash (its
// evaluations on `threads` threads).
response::FourierSeries hub_station_h(const response::BladeModel& hub_model, const response::Controls& controls,
                                      const response::ResponseResult& r, int threads = 1);

// Rotating root loads (single blade, unconed rotating frame, about the center of rotation when
// about_root_offset is false, about the root offset otherwise) at one azimuth, not normalized.
std::array<double, 6> blade_root_loads(const response::BladeModel& hub_model, const response::Controls& controls,
                                       const response::ResponseResult& r, const response::FourierSeries& H_hub,
                                       double psi, bool about_root_offset);
// True when the model's stations are those of the equations of motion (per-element Gauss points).
inline bool eom_stations(const response::BladeModel& m) { return m.options().span_gauss_points == 0; }

}  // namespace hhc::hubloads
