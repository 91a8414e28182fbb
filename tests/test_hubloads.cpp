// Hub loads by force integration (Chapter V): equilibrium with the equations of motion, the
// blade-sum harmonics, and the performance coefficients.
#include <gtest/gtest.h>

#include <cmath>

#include "hhc/constants.hpp"
#include "hhc/hubloads/hubloads.hpp"
#include "response_test_util.hpp"

using namespace hhc;
using namespace hhc::response;

namespace {

using hhc::kDeg;

std::string blade_case(const std::string& root, int blades, double e1) {
  return R"(
title = "hub-load test blade"
[rotor]
blades = )" + std::to_string(blades) + R"(
lock_number = 5.5
solidity = 0.07
lift_curve_slope = 6.283185307179586
cd0 = 0.01
weight_coefficient = 0.005
fuselage_drag_area = 0.01
fuselage_offset = 0.3
[blade]
chord = 0.055
root_offset = )" + std::to_string(e1) + R"(
[blade.properties]
mass = 1.0
lag_stiffness = 0.03
flap_stiffness = 0.015
torsion_stiffness = 0.0015
km2 = 0.0165
km3 = 0.002
cg_offset = 0.0
ac_offset = 0.0
[blade.root]
)" + root + R"(
[discretization]
elements = 5
modes = 6
harmonics = 5
)";
}

struct Run {
  explicit Run(test_util::Setup&& x) : s(std::move(x)) {}
  test_util::Setup s;
  std::shared_ptr<const BladeModel> model, hub;
  Controls c;
  ResponseResult r;
};

std::unique_ptr<Run> run(const std::string& text, double mu) {
  const double th0 = 8 * kDeg;
  auto out = std::make_unique<Run>(test_util::setup_from_text(text, th0));
  ModelOptions mo;
  mo.aero = AeroModel::quasisteady;
  out->model = out->s.model(mo).model;
  out->hub = out->s.model(mo).model;  // same stations
  out->c.mu = mu, out->c.theta0 = th0, out->c.theta1s = -5 * kDeg, out->c.theta1c = 1.5 * kDeg, out->c.lambda = 0.02;
  out->c.hhc_frequency = out->s.c.rotor.blades;
  ResponseOptions ro;
  out->r = solve_periodic(*out->model, out->c, ro, out->s.labels, nullptr, mode_weights(out->s.modes));
  EXPECT_TRUE(out->r.converged);
  return out;
}

}  // namespace

// Equations of motion against hub loads: for an articulated blade with its flap hinge at the center
// of rotation, the rigid flap rotation is an exact mode, and the loads use the equations-of-motion
// acceleration, so the integrated root flap moment (5.43) equals the elastic terms of that modal
// equation to round-off. Those are not zero: the moderate-deflection flap equation 4.5 carries
// -(GJ phi_x v_xx)_x, which a rigid rotation does not annihilate (an O(eps^2) inconsistency of the
// printed equations); it is 1e-5 of a hingeless blade's root flap moment. So the blade transmits no
// flap moment up to that term (docs/hubloads.md).
TEST(HubLoads, ArticulatedZeroOffsetFlapMomentIsTheElasticTermOnly) {
  const std::string art = "type = \"articulated\"\n[blade.root.flap_hinge]\nspring = 0.0\n[blade.root.lag_hinge]\nspring = 0.2\n"
                          "[blade.root.pitch]\nspring = 0.05\n";
  auto a = run(blade_case(art, 4, 0.0), 0.3);
  auto h = run(blade_case("type = \"hingeless\"\n", 4, 0.0), 0.3);
  // The rigid flap mode of the articulated blade.
  int kf = -1;
  for (int k = 0; k < a->s.modes.size(); ++k)
    if (std::fabs(a->s.modes.eval(k, 0.5).w - 0.5) < 1e-12 && std::fabs(a->s.modes.eval(k, 1.0).w - 1.0) < 1e-12) kf = k;
  ASSERT_GE(kf, 0) << "no exactly rigid flap mode";
  const auto Hh = hubloads::hub_station_h(*h->hub, h->c, h->r);
  double max_art = 0.0, max_hinge = 0.0, max_mismatch = 0.0;
  for (int j = 0; j < 24; ++j) {
    const double psi = 2 * M_PI * j / 24;
    const double qy = hubloads::blade_root_loads(*a->hub, a->c, a->r, {}, psi, false)[4];
    // The elastic terms of the rigid-flap modal equation at the same state.
    Eigen::VectorXd y, yd, ydd;
    a->r.y.eval(psi, &y, &yd, &ydd);
    Evaluation ev;
    a->hub->evaluate(y, yd, ydd, psi, a->c, {}, true, ev);
    const Eigen::VectorXd yddE = ydd - ev.R_ydd.partialPivLu().solve(ev.R);
    a->hub->evaluate(y, yd, yddE, psi, a->c, {}, false, ev);
    double E = (a->hub->root_stiffness() * y + a->hub->linear_damping() * yd)(kf);
    const auto& st = a->hub->stations();
    for (std::size_t n = 0; n < st.size(); ++n) {
      const auto& sh = st[n].shape;
      const double* c = ev.stations[n].elastic;
      E += st[n].weight * (c[0] * sh(kf, kVxx) + c[1] * sh(kf, kWxx) + c[2] * sh(kf, kVx) + c[3] * sh(kf, kWx) +
                           c[4] * sh(kf, kPhix) + c[5] * sh(kf, kPhi));
    }
    // R_k = E_k + q_y^B for the rigid flap mode (its virtual rotation is -dw_x about e_y): R = 0.
    max_mismatch = std::max(max_mismatch, std::fabs(qy + E));
    max_art = std::max(max_art, std::fabs(qy));
    max_hinge = std::max(max_hinge, std::fabs(hubloads::blade_root_loads(*h->hub, h->c, h->r, Hh, psi, false)[4]));
  }
  std::cout << "[measured] root flap moment: articulated " << max_art << ", hingeless " << max_hinge
            << ", articulated minus its elastic modal terms " << max_mismatch << "\n";
  EXPECT_GT(max_hinge, 1e-3);
  EXPECT_LT(max_mismatch, 1e-12 * max_hinge);  // round-off of the projections
  EXPECT_LT(max_art, 1e-4 * max_hinge);        // the O(eps^2) elastic term only
}

// Summing N_b blades leaves only multiples of N_b/rev in the fixed-frame loads (5.54).
TEST(HubLoads, ThreeBladedRotorKeepsOnlyMultiplesOfThree) {
  auto r = run(blade_case("type = \"hingeless\"\n", 3, 0.0), 0.3);
  const auto hl = hubloads::compute_hub_loads(r->s.c, *r->hub, r->c, r->r);
  for (int i = 0; i < 6; ++i) {
    const auto& h = hl.hub[static_cast<std::size_t>(i)];
    double scale = std::fabs(h.mean);
    for (int n = 1; n <= 5; ++n) scale = std::max(scale, std::hypot(h.cos[n - 1], h.sin[n - 1]));
    ASSERT_GT(scale, 0.0);
    for (int n = 1; n <= 5; ++n) {
      const double amp = std::hypot(h.cos[static_cast<std::size_t>(n - 1)], h.sin[static_cast<std::size_t>(n - 1)]);
      if (n % 3 != 0) {
        EXPECT_LT(amp, 1e-12 * scale) << hubloads::hub_name(i) << " harmonic " << n;
      }
    }
    EXPECT_GT(std::hypot(h.nb_cos, h.nb_sin), 1e-9 * scale) << hubloads::hub_name(i);
  }
}

// C_T from the hub vertical shear against blade-element theory with the same controls and inflow
// in hover, for a blade stiff in flap, lag and torsion (so that the elastic deformation, which the
// rigid-blade formula ignores, is negligible): C_T = sigma (a/2) int_0^1 x^2 (x theta - lambda) /
// sqrt(x^2 + lambda^2) dx (Eqn 4.31 with U_y'' = x, U_z'' = lambda, unit lift deficiency).
// With the soft blade of the other tests the elastic twist, coning and the flap-lag kinematic
// coupling of 4.44 change C_T by 0.5 % to 15 % (a measured fact, not a defect).
TEST(HubLoads, HoverThrustMatchesBladeElementTheory) {
  std::string text = blade_case("type = \"hingeless\"\n", 4, 0.0);
  text.replace(text.find("torsion_stiffness = 0.0015"), 26, "torsion_stiffness = 10.000");
  text.replace(text.find("lag_stiffness = 0.03"), 20, "lag_stiffness = 10.0");
  text.replace(text.find("flap_stiffness = 0.015"), 22, "flap_stiffness = 10.000");
  text.replace(text.find("cd0 = 0.01"), 10, "cd0 = 0.00");
  auto r = run(text, 0.0);
  r->c.theta1s = r->c.theta1c = 0.0;
  r->c.lambda = 0.05;
  ResponseOptions ro;
  r->r = solve_periodic(*r->model, r->c, ro, r->s.labels);
  ASSERT_TRUE(r->r.converged);
  const auto hl = hubloads::compute_hub_loads(r->s.c, *r->hub, r->c, r->r);
  const double sigma = 0.07, a = 2 * M_PI, th = 8 * kDeg, lam = 0.05;
  double I = 0.0;
  const int N = 20000;
  for (int j = 0; j < N; ++j) {
    const double x = (j + 0.5) / N;
    I += x * x * (x * th - lam) / std::sqrt(x * x + lam * lam) / N;
  }
  const double CT_bet = sigma * a / 2 * I;
  std::cout << "[measured] hover C_T " << hl.CT << " vs blade-element " << CT_bet << "\n";
  // Remaining difference: the small elastic deformation of the stiff blade (measured ~1e-4).
  EXPECT_NEAR(hl.CT / CT_bet, 1.0, 1e-3);
}
