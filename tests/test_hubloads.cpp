// Hub loads by force integration (Chapter V): equilibrium with the equations of motion, the
// blade-sum harmonics, and the performance coefficients.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "hhc/constants.hpp"
#include "hhc/hubloads/hubloads.hpp"
#include "hhc/response/unsteady.hpp"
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
  EXPECT_TRUE(out->r.converged) << out->r.failure;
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

namespace {

// The hub loads as compute_hub_loads computed them before the lean path (commit 816ca9f): H of the
// hub stations from full residual evaluations, y**_eom from evaluate(..., jacobians = true, ...), one
// cos/sin per sample and harmonic in the analysis. The reference of the test below.
hubloads::Harmonics reference_analyze(const std::vector<double>& f, int nh, int nb) {
  const int N = static_cast<int>(f.size());
  hubloads::Harmonics h;
  h.cos.assign(static_cast<std::size_t>(nh), 0.0);
  h.sin.assign(static_cast<std::size_t>(nh), 0.0);
  for (int j = 0; j < N; ++j) {
    const double psi = 2 * kPi * j / N;
    h.mean += f[static_cast<std::size_t>(j)] / N;
    for (int n = 1; n <= nh; ++n) {
      h.cos[static_cast<std::size_t>(n - 1)] += 2.0 * f[static_cast<std::size_t>(j)] * std::cos(n * psi) / N;
      h.sin[static_cast<std::size_t>(n - 1)] += 2.0 * f[static_cast<std::size_t>(j)] * std::sin(n * psi) / N;
    }
  }
  h.nb_cos = h.cos[static_cast<std::size_t>(nb - 1)];
  h.nb_sin = h.sin[static_cast<std::size_t>(nb - 1)];
  return h;
}

FourierSeries reference_station_h(const BladeModel& m, const Controls& c, const ResponseResult& r) {
  if (m.options().aero != AeroModel::unsteady) return {};
  const int nh = r.y.harmonics(), N = std::max(48, 4 * nh + 4);
  const int ns = static_cast<int>(m.stations().size());
  Eigen::MatrixXd samples(ns, N);
  Evaluation ev;
  Eigen::VectorXd y, yd, ydd;
  for (int j = 0; j < N; ++j) {
    const double psi = 2 * kPi * j / N;
    r.y.eval(psi, &y, &yd, &ydd);
    m.evaluate(y, yd, ydd, psi, c, {}, false, ev);
    for (int s = 0; s < ns; ++s) samples(s, j) = ev.stations[static_cast<std::size_t>(s)].Q;
  }
  Eigen::VectorXd k(ns);
  for (int s = 0; s < ns; ++s) k(s) = (m.stations()[static_cast<std::size_t>(s)].x0 + m.e1()) / m.bR();
  return h_from_q(fourier_fit(samples, nh), k);
}

// Root loads about the center of rotation, as blade_root_loads computed them with the full Jacobians.
std::array<double, 6> reference_root_loads(const BladeModel& m, const Controls& c, const ResponseResult& r,
                                           const FourierSeries& Hhub, double psi) {
  Eigen::VectorXd y, yd, ydd, hv;
  r.y.eval(psi, &y, &yd, &ydd);
  const FourierSeries& hs = m.options().aero == AeroModel::typical_section ? r.H_TS : Hhub;
  std::vector<double> H;
  if (hs.rows() > 0) {
    hs.eval(psi, &hv, nullptr, nullptr);
    H.assign(hv.data(), hv.data() + hv.size());
  }
  Evaluation ev;
  m.evaluate(y, yd, ydd, psi, c, H, true, ev);
  const Eigen::VectorXd ydd_eom = ydd - ev.R_ydd.partialPivLu().solve(ev.R);
  m.evaluate(y, yd, ydd_eom, psi, c, H, false, ev);
  const auto& st = m.stations();
  const double cb = std::cos(m.beta_p()), sb = std::sin(m.beta_p()), e1 = m.e1();
  std::array<double, 6> out{};
  for (std::size_t n = 0; n < st.size(); ++n) {
    const auto& sl = ev.stations[n];
    const double x0 = st[n].x0, wgt = st[n].weight;
    const double PR[3] = {sl.P[0] * cb - sl.P[2] * sb, sl.P[1], sl.P[0] * sb + sl.P[2] * cb};
    const double qR1[3] = {sl.q[0] * cb - sl.q[2] * sb, sl.q[1], sl.q[0] * sb + sl.q[2] * cb};
    const double Rc[3] = {e1 + x0 * cb - sl.w * sb, sl.v, x0 * sb + sl.w * cb};
    const double qR[3] = {Rc[1] * PR[2] - Rc[2] * PR[1] + qR1[0], Rc[2] * PR[0] - Rc[0] * PR[2] + qR1[1],
                          Rc[0] * PR[1] - Rc[1] * PR[0] + qR1[2]};
    for (int i = 0; i < 3; ++i) {
      out[static_cast<std::size_t>(i)] += wgt * PR[i];
      out[static_cast<std::size_t>(3 + i)] += wgt * qR[i];
    }
  }
  return out;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

// compute_hub_loads (acceleration-Jacobian path, downwash-only H samples, one trig table) against the
// previous full-Jacobian computation above, bitwise: the sampled root and hub histories and every
// harmonic, for the unsteady (H of the hub stations), quasisteady and typical-section models of the
// soft-in-plane rotor at mu 0.3 (the same operations on the same operands, so equal bits, not a tolerance).
TEST(HubLoads, LeanPathIsBitwiseTheFullJacobianPath) {
  const std::string soft = std::string(HHC_SOURCE_DIR) + "/cases/soft_inplane.toml";
  const double th0 = 8 * kDeg;
  auto s = test_util::setup_from_file(soft, th0);
  for (const AeroModel aero : {AeroModel::unsteady, AeroModel::quasisteady, AeroModel::typical_section}) {
    ModelOptions mo;
    mo.aero = aero;
    const auto mm = s.model(mo);
    const BladeModel& m = *mm.model;
    Controls c;
    c.mu = 0.3, c.theta0 = th0, c.theta1s = -5 * kDeg, c.theta1c = 1.5 * kDeg, c.lambda = 0.02;
    ResponseOptions ro;
    const ResponseResult r = solve_periodic(m, c, ro, s.labels, nullptr, mode_weights(s.modes));
    ASSERT_TRUE(r.converged) << to_string(aero);
    const hubloads::HubLoads hl = hubloads::compute_hub_loads(s.c, m, c, r);
    const int nb = s.c.rotor.blades, N = static_cast<int>(hl.psi.size());
    ASSERT_EQ(N % nb, 0);
    const FourierSeries Hhub = reference_station_h(m, c, r);
    const FourierSeries Hlean = hubloads::hub_station_h(m, c, r);
    ASSERT_EQ(Hhub.c.size(), Hlean.c.size());
    for (Eigen::Index i = 0; i < Hhub.c.size(); ++i) EXPECT_TRUE(same_bits(Hhub.c.data()[i], Hlean.c.data()[i]));
    std::vector<std::array<double, 6>> B(static_cast<std::size_t>(N));
    for (int j = 0; j < N; ++j) B[static_cast<std::size_t>(j)] = reference_root_loads(m, c, r, Hhub, 2 * kPi * j / N);
    std::array<std::vector<double>, 6> hub, root;
    for (int i = 0; i < 6; ++i) hub[static_cast<std::size_t>(i)].assign(static_cast<std::size_t>(N), 0.0);
    for (int j = 0; j < N; ++j)
      for (int b = 0; b < nb; ++b) {
        const int k = (j + b * N / nb) % N;
        const double psi = 2 * kPi * k / N, sn = std::sin(psi), co = std::cos(psi);
        const auto& L = B[static_cast<std::size_t>(k)];
        const std::size_t u = static_cast<std::size_t>(j);
        hub[0][u] += L[2];
        hub[1][u] += L[0] * sn + L[1] * co;
        hub[2][u] += L[0] * co - L[1] * sn;
        hub[3][u] += L[3] * sn + L[4] * co;
        hub[4][u] += L[3] * co - L[4] * sn;
        hub[5][u] += L[5];
      }
    int compared = 0;
    for (int i = 0; i < 6; ++i) {
      const std::size_t ii = static_cast<std::size_t>(i);
      for (int j = 0; j < N; ++j) {
        std::array<double, 6> Lr = B[static_cast<std::size_t>(j)];
        Lr[4] += m.e1() * Lr[2];
        Lr[5] -= m.e1() * Lr[1];
        root[ii].push_back(Lr[ii] / m.Ib());
        hub[ii][static_cast<std::size_t>(j)] /= m.Ib();
      }
      ASSERT_EQ(hl.hub_history[ii].size(), hub[ii].size());
      for (int j = 0; j < N; ++j) {
        const std::size_t u = static_cast<std::size_t>(j);
        EXPECT_TRUE(same_bits(hl.hub_history[ii][u], hub[ii][u])) << to_string(aero) << " " << hubloads::hub_name(i) << " " << j;
        EXPECT_TRUE(same_bits(hl.root_history[ii][u], root[ii][u])) << to_string(aero) << " " << hubloads::root_name(i) << " " << j;
        compared += 2;
      }
      const hubloads::Harmonics* got[2] = {&hl.hub[ii], &hl.root[ii]};
      const hubloads::Harmonics want[2] = {reference_analyze(hub[ii], 5, nb), reference_analyze(root[ii], 5, nb)};
      for (int w = 0; w < 2; ++w) {
        EXPECT_TRUE(same_bits(got[w]->mean, want[w].mean)) << to_string(aero) << " " << i;
        EXPECT_TRUE(same_bits(got[w]->nb_cos, want[w].nb_cos) && same_bits(got[w]->nb_sin, want[w].nb_sin)) << i;
        for (int n = 0; n < 5; ++n)
          EXPECT_TRUE(same_bits(got[w]->cos[static_cast<std::size_t>(n)], want[w].cos[static_cast<std::size_t>(n)]) &&
                      same_bits(got[w]->sin[static_cast<std::size_t>(n)], want[w].sin[static_cast<std::size_t>(n)]))
              << to_string(aero) << " load " << i << " harmonic " << n + 1;
      }
    }
    EXPECT_EQ(compared, 12 * N);
    EXPECT_GT(std::fabs(hl.hub[0].mean), 0.0) << to_string(aero);
  }
}
