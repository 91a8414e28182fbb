// Independent check of the HHC transfer matrix T = dZ/dtheta (Z: Eqn 6.93, 4/rev hub shears
// normalized by I_b, Eqns 5.55-5.60; theta: Eqn 6.92 in degrees) on the rigid flapping blade of
// tests/response_test_util.hpp (articulated, no offset, uniform; quasisteady aerodynamics without
// apparent mass unless stated; given controls, no trim). docs/validation-hhc-rigid.md has the
// derivations, the commands and the numbers.
//
//  - Hover, zero base (theta0 = lambda = 0: the base response is beta = 0, so T is exactly the
//    linear rigid-blade result): the collective block against the closed form, with and without
//    apparent mass.
//  - Hover symmetry of the full 6x6 T for 4 blades at a loaded base.
//  - Forward flight (mu = 0.3) and loaded hover: the vertical-shear row against the independent
//    Python model scripts/independent/rigid_blade_hhc.py (values transcribed below with the
//    command that produced them).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>

#include "hhc/hhc/plant.hpp"
#include "response_test_util.hpp"

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

struct Condition {
  double lock = 8.0;
  double mu = 0.0, lambda = 0.0, theta0_deg = 0.0, theta1s_deg = 0.0, theta1c_deg = 0.0;
  int modes = 1;          // 1: the rigid flap mode only; 3: the case's modes (+ lag 20.3/rev, flap 109/rev)
  int harmonics = 5;
  bool apparent_mass = false;
  hhc::response::ReverseFlow reverse_flow = hhc::response::ReverseFlow::eqn_4_31;
};

struct Transfer {
  Eigen::MatrixXd exact, central;
  double semichord = 0.0, Ib = 0.0;
};

// Our T at theta = 0: the exact sensitivity (transfer_matrix_exact) and, optionally, central
// differences (h = 0.01 deg) of the converged nonlinear response.
Transfer our_transfer(const Condition& k, bool central) {
  hhc::Case c = hhc::parse_case(hhc::test_util::rigid_flap_case(k.lock), "<test case>");
  c.discretization.modes = k.modes;
  const hhc::analysis::RotorAnalysis rotor(c);
  hhc::response::Controls ctl;
  ctl.mu = k.mu;
  ctl.lambda = k.lambda;
  ctl.theta0 = k.theta0_deg * kDeg;
  ctl.theta1s = k.theta1s_deg * kDeg;
  ctl.theta1c = k.theta1c_deg * kDeg;
  hhc::hhcloop::PlantOptions po;
  po.model.aero = hhc::response::AeroModel::quasisteady;
  po.model.apparent_mass = k.apparent_mass;
  po.model.reverse_flow = k.reverse_flow;
  po.response.harmonics = k.harmonics;
  po.response.tolerance = 1e-10;  // N_c: central differences over 0.02 deg resolve T to ~1e-8 relative
  po.response.floquet = false;
  hhc::hhcloop::NonlinearPlant plant(rotor, ctl, po);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(6);
  Transfer t;
  t.exact = hhc::hhcloop::transfer_matrix_exact(plant, zero).T;
  if (central) t.central = hhc::hhcloop::transfer_matrix_central(plant, zero, 0.01).T;
  t.semichord = 0.5 * rotor.blade().chord_over_R;
  t.Ib = rotor.model(0.0, po.model).model->Ib();
  return t;
}

// Closed form (docs/validation-hhc-rigid.md section 2): rigid articulated blade, no offset, uniform,
// I_b = 1/3, hover, zero base, quasisteady lift L = U_T Q with Q = U_T theta - U_P + b theta*,
// U_T = x, U_P = x beta*, and (apparent_mass) L_nc = (b/2)(-x beta** + x theta* + (b/2) theta**):
//   beta** + beta = (gamma/2) int x F dx,   S = (gamma/6) int F dx - beta**/2,   Z = N_b S / I_b.
// For theta = Re(Th e^{i w psi}) (Th = theta_0c - i theta_0s), Z = Re(G Th e^{i w psi}) and the
// block in rows [s_vt_s4, s_vt_c4], columns [theta_0s, theta_0c] is [[Re G, -Im G], [Im G, Re G]].
Eigen::Matrix2d closed_form(double gamma, double b, int blades, bool apparent_mass) {
  using cd = std::complex<double>;
  const cd iw(0.0, blades);  // HHC frequency w = N_b
  const double w2 = double(blades) * blades, k = apparent_mass ? 1.0 : 0.0;
  // int x F dx = Th (1/4 + b iw/3 + k (b/2)(iw/3 - b w^2/4)) - B (iw/4 - k (b/2) w^2/3)
  // int F dx   = Th (1/3 + b iw/2 + k (b/2)(iw/2 - b w^2/2)) - B (iw/3 - k (b/2) w^2/2)
  const cd a1 = 0.25 + b * iw / 3.0 + k * (b / 2) * (iw / 3.0 - b * w2 / 4), c1 = iw / 4.0 - k * (b / 2) * w2 / 3;
  const cd a0 = 1.0 / 3.0 + b * iw / 2.0 + k * (b / 2) * (iw / 2.0 - b * w2 / 2), c0 = iw / 3.0 - k * (b / 2) * w2 / 2;
  // (1 - w^2) B = (gamma/2)(a1 Th - c1 B)
  const cd B = (gamma / 2) * a1 / (1.0 - w2 + (gamma / 2) * c1);
  const cd S = (gamma / 6) * (a0 - c0 * B) + 0.5 * w2 * B;  // -beta**/2 = +w^2 B/2
  const cd G = double(blades) * S * 3.0 * kDeg;             // / I_b = 1/3, per degree
  Eigen::Matrix2d T;
  T << G.real(), -G.imag(), G.imag(), G.real();
  return T;
}

double max_abs(const Eigen::MatrixXd& M) { return M.cwiseAbs().maxCoeff(); }

void print(const char* name, const Eigen::MatrixXd& T) {
  std::printf("[measured] %s\n", name);
  for (int i = 0; i < T.rows(); ++i) {
    std::printf("[measured]  ");
    for (int j = 0; j < T.cols(); ++j) std::printf(" % .9e", T(i, j));
    std::printf("\n");
  }
}

// Hover, zero base, the rigid flap mode alone: our T (exact sensitivity and central differences)
// equals the closed form. What is left is the CVODE tolerance (1e-10) and the response tolerance
// over the central-difference step (~1e-8); the bound 1e-7 of max|T| leaves margin above them.
// Measured (gamma 8, no apparent mass): T_exact = [[-1.670108700e-02, 5.477549693e-03], ...],
// closed form [[-1.6701086994e-02, 5.477549693e-03], ...]: 4e-10 relative.
TEST(HhcRigid, HoverClosedFormCollectiveBlock) {
  for (bool am : {false, true})
    for (double lock : {8.0, 5.5}) {
      Condition k;
      k.lock = lock;
      k.apparent_mass = am;
      const Transfer t = our_transfer(k, true);
      ASSERT_NEAR(t.Ib, 1.0 / 3.0, 1e-12);
      const Eigen::Matrix2d cf = closed_form(lock, t.semichord, 4, am);
      const double scale = max_abs(cf);
      const double e_ex = max_abs(t.exact.block<2, 2>(0, 0) - cf) / scale;
      const double e_cd = max_abs(t.central.block<2, 2>(0, 0) - cf) / scale;
      std::printf("[measured] hover gamma %.1f apparent mass %d: closed form [[% .10e, % .10e]]; exact %.2e, "
                  "central %.2e relative\n", lock, am ? 1 : 0, cf(0, 0), cf(0, 1), e_ex, e_cd);
      EXPECT_LT(e_ex, 1e-7) << "gamma " << lock << " apparent mass " << am;
      EXPECT_LT(e_cd, 1e-7) << "gamma " << lock << " apparent mass " << am;
    }
}

// The same with the case's three modes: the elastic flap mode (109/rev) adds a small physical
// correction to the rigid result (measured 8.7e-4 of max|T| at gamma 8). Bound 2e-3: the flap
// stiffness EI = 50 is chosen so that the blade is rigid to this level, not exactly.
TEST(HhcRigid, HoverThreeModesCloseToRigid) {
  Condition k;
  k.modes = 3;
  const Transfer t = our_transfer(k, false);
  const Eigen::Matrix2d cf = closed_form(k.lock, t.semichord, 4, false);
  const double e = max_abs(t.exact.block<2, 2>(0, 0) - cf) / max_abs(cf);
  std::printf("[measured] hover, 3 modes: exact vs rigid closed form %.3e relative\n", e);
  EXPECT_LT(e, 2e-3);
}

// Hover symmetry of the full 6x6 T for 4 blades (loaded base theta0 8 deg, lambda 0.05, the case's
// three modes, so that the lag mode gives in-plane shears): collective HHC (4/rev blade pitch)
// gives no 4/rev in-plane hub shear, cyclic HHC (3 and 5/rev blade pitch) no 4/rev vertical
// shear. Measured <= 3e-12 of max|T|: the roundoff of the hub-load harmonics (~1e-16 of the O(1)
// loads) over the load step 1e-3 deg of transfer_exact. Bound 1e-10. The blocks that must not
// vanish are checked too (the symmetry is not vacuous).
TEST(HhcRigid, HoverSymmetryFullTransferMatrix) {
  Condition k;
  k.modes = 3;
  k.lambda = 0.05;
  k.theta0_deg = 8.0;
  const Transfer t = our_transfer(k, false);
  print("hover loaded, 3 modes, T_exact (6x6)", t.exact);
  const double scale = max_abs(t.exact);
  const double coll_inplane = max_abs(t.exact.block<4, 2>(2, 0)) / scale;
  const double cyc_vertical = max_abs(t.exact.block<2, 4>(0, 2)) / scale;
  std::printf("[measured] hover symmetry: collective -> in-plane %.2e, cyclic -> vertical %.2e of max|T| %.6e\n",
              coll_inplane, cyc_vertical, scale);
  EXPECT_LT(coll_inplane, 1e-10);
  EXPECT_LT(cyc_vertical, 1e-10);
  EXPECT_GT(max_abs(t.exact.block<2, 2>(0, 0)) / scale, 0.5);   // vertical <- collective
  EXPECT_GT(max_abs(t.exact.block<4, 4>(2, 2)) / scale, 0.05);  // in-plane <- cyclic
}

// Values of the independent model, transcribed. Rows s_vt_s4, s_vt_c4; columns theta_0s, theta_0c,
// theta_cs, theta_cc, theta_ss, theta_sc; per degree, normalized by I_b.
//
// mu 0.3, zero base:   scripts/independent/rigid_blade_hhc.py --mu 0.3 --json
const double kIndepForwardZero[2][6] = {
    {-1.4716909891e-02, 5.3609380735e-03, -1.1938330837e-04, 1.3619504276e-04, -8.5494404514e-04, 1.5907178438e-03},
    {-5.3600797779e-03, -1.4722721015e-02, -1.3796989410e-04, -1.3090824873e-04, -1.5952373512e-03, -8.5367353095e-04}};
// mu 0.3, zero base, Eqn 4.29 (lift U_T Q, sign-reversed in reverse flow):
//   scripts/independent/rigid_blade_hhc.py --mu 0.3 --reverse-flow 4.29 --json
const double kIndepForwardZero429[2][6] = {
    {-1.3751182772e-02, 6.0118414828e-03, -2.4529764636e-04, 1.3425186000e-04, -1.7086583906e-03, 1.0414023513e-03},
    {-6.0118460792e-03, -1.3751187682e-02, -1.3419135556e-04, -2.4499465673e-04, -1.0410984606e-03, -1.7087152291e-03}};
// mu 0.3, lambda 0.03, theta0 6, theta1s -3, theta1c 1 deg, exact rigid-rotation kinematics:
//   scripts/independent/rigid_blade_hhc.py --mu 0.3 --lambda 0.03 --theta0-deg 6 --theta1s-deg -3
//   --theta1c-deg 1 --kinematics exact --json        (beta0 = 0.0525 rad)
const double kIndepForwardLoaded[2][6] = {
    {-1.4611384062e-02, 5.3655557141e-03, -1.3989602883e-04, 1.5525625546e-04, -8.5412507731e-04, 1.5760419702e-03},
    {-5.3647830129e-03, -1.4617235952e-02, -1.5729150299e-04, -1.5160999144e-04, -1.5806575126e-03, -8.5273260415e-04}};
// hover, lambda 0.05, theta0 8 deg, exact kinematics (beta0 = 0.0727 rad); the cyclic columns are 0:
//   scripts/independent/rigid_blade_hhc.py --lambda 0.05 --theta0-deg 8 --kinematics exact --json
const double kIndepHoverLoaded[2][2] = {{-1.6529597287e-02, 5.4956032436e-03}, {-5.4956032436e-03, -1.6529597287e-02}};

// Our code's values at the same conditions (regression; they agree with the independent model as
// asserted below). Measured with the rigid flap mode, 8 harmonics.
const double kOursForwardZero[2][6] = {
    {-1.471690956e-02, 5.360890783e-03, -1.193536399e-04, 1.361922555e-04, -8.549424014e-04, 1.590798716e-03},
    {-5.359965757e-03, -1.472274913e-02, -1.379729833e-04, -1.309067596e-04, -1.595349635e-03, -8.536457864e-04}};
const double kOursForwardLoaded[2][6] = {
    {-1.459149663e-02, 5.376976152e-03, -1.404926221e-04, 1.554185121e-04, -8.404935736e-04, 1.572123291e-03},
    {-5.376226940e-03, -1.459736356e-02, -1.574414804e-04, -1.522193348e-04, -1.576717243e-03, -8.391137328e-04}};

Eigen::MatrixXd rows(const double (*v)[6]) {
  Eigen::MatrixXd M(2, 6);
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 6; ++j) M(i, j) = v[i][j];
  return M;
}

// mu = 0.3 about the zero base: the linearization is the classical periodic rigid-blade system
// with reverse flow (lift |U_T| Q, Eqn 4.31), exact in both models. 8 harmonics (5 leave a Fourier
// truncation of 1.4e-4 of max|T| in the cyclic columns; 8 and 12 agree to 1e-10). Measured
// difference 7.7e-6 of max|T|; with the independent model on our spanwise stations (--elements 4
// --gauss 8, Gauss points straddling the reverse-flow boundary) 3.0e-6: most of it is the
// quadrature of the kink of |U_T| at x = -mu sin psi, the rest the resolution in azimuth of the
// loads' kinks where stations cross it (with Eqn 4.29, no kink, the models agree to 4e-10: next
// test). Bound 2e-5 of max|T|. The in-plane shear rows vanish at this base to first order (no base
// lift, lag decoupled): asserted to 1e-10 of max|T|.
TEST(HhcRigid, ForwardFlightZeroBaseMatchesIndependentModel) {
  Condition k;
  k.mu = 0.3;
  k.harmonics = 8;
  const Transfer t = our_transfer(k, true);
  print("mu 0.3, zero base, T_exact (6x6)", t.exact);
  const Eigen::MatrixXd ind = rows(kIndepForwardZero), ours = rows(kOursForwardZero);
  const double scale = max_abs(ind);
  const double e = max_abs(t.exact.topRows(2) - ind) / scale, ec = max_abs(t.central.topRows(2) - ind) / scale;
  std::printf("[measured] mu 0.3 zero base: exact vs independent %.2e, central vs independent %.2e of max|T|\n", e, ec);
  EXPECT_LT(e, 2e-5);
  EXPECT_LT(ec, 2e-5);
  EXPECT_LT(max_abs(t.exact.bottomRows(4)) / scale, 1e-10);
  EXPECT_LT(max_abs(t.exact.topRows(2) - ours) / scale, 1e-6);  // regression
}

// The same with the report's Eqn 4.29 (lift U_T Q: no kink, the loads are polynomial in x and
// smooth in psi, so both quadratures are exact). Measured 4.0e-10 of max|T|: CVODE (rtol 1e-10)
// and RK4 (1440 steps, ~1e-9) accuracy. Bound 1e-8. This isolates the 7.7e-6 of Eqn 4.31 above as
// the resolution of the reverse-flow kink, not a difference of the models.
TEST(HhcRigid, ForwardFlightZeroBaseEqn429MatchesIndependentModel) {
  Condition k;
  k.mu = 0.3;
  k.harmonics = 8;
  k.reverse_flow = hhc::response::ReverseFlow::eqn_4_29;
  const Transfer t = our_transfer(k, false);
  const Eigen::MatrixXd ind = rows(kIndepForwardZero429);
  const double e = max_abs(t.exact.topRows(2) - ind) / max_abs(ind);
  print("mu 0.3, zero base, Eqn 4.29, T_exact vertical row", t.exact.topRows(2));
  std::printf("[measured] mu 0.3 zero base, Eqn 4.29: exact vs independent %.2e of max|T|\n", e);
  EXPECT_LT(e, 1e-8);
}

// mu = 0.3 about a loaded base (beta0 = 0.053 rad): our moderate-deflection kinematics (slopes to
// second order, foreshortening) against the exact rigid rotation of the independent model. They
// differ at O(beta^2) ~ 3e-3 times the amplification of the aerodynamic / inertial cancellation in
// the vertical shear (the small-angle independent model, --kinematics small, is 0.9% away; the
// exact one 0.14%). Measured 1.4e-3 of max|T|. Bound 5e-3.
TEST(HhcRigid, ForwardFlightLoadedMatchesIndependentModel) {
  Condition k;
  k.mu = 0.3;
  k.lambda = 0.03;
  k.theta0_deg = 6.0;
  k.theta1s_deg = -3.0;
  k.theta1c_deg = 1.0;
  k.harmonics = 8;
  const Transfer t = our_transfer(k, false);
  print("mu 0.3, loaded base, T_exact vertical row", t.exact.topRows(2));
  const Eigen::MatrixXd ind = rows(kIndepForwardLoaded), ours = rows(kOursForwardLoaded);
  const double scale = max_abs(ind);
  const double e = max_abs(t.exact.topRows(2) - ind) / scale;
  std::printf("[measured] mu 0.3 loaded: exact vs independent %.2e of max|T|\n", e);
  EXPECT_LT(e, 5e-3);
  EXPECT_LT(max_abs(t.exact.topRows(2) - ours) / scale, 1e-6);  // regression
}

// Loaded hover (beta0 = 0.073 rad), the rigid flap mode: measured 1.8e-3 of max|T| against the
// exact-kinematics independent model (the small-angle one: 1.4e-2; the zero-base closed form:
// 1.2e-2). Bound 5e-3, as for forward flight.
TEST(HhcRigid, HoverLoadedMatchesIndependentModel) {
  Condition k;
  k.lambda = 0.05;
  k.theta0_deg = 8.0;
  const Transfer t = our_transfer(k, false);
  Eigen::Matrix2d ind;
  ind << kIndepHoverLoaded[0][0], kIndepHoverLoaded[0][1], kIndepHoverLoaded[1][0], kIndepHoverLoaded[1][1];
  const double e = max_abs(t.exact.block<2, 2>(0, 0) - ind) / max_abs(ind);
  std::printf("[measured] hover loaded, 1 mode: exact vs independent %.2e; T = [[% .9e, % .9e]]\n", e,
              t.exact(0, 0), t.exact(0, 1));
  EXPECT_LT(e, 5e-3);
}

}  // namespace
