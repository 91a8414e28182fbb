// Modes you can follow (issue 16 item 5; runtime/src/response/branches.cpp): the optimal assignment,
// the identification of the structural exponents with the vacuum modes (unique branch names in
// every analysis: hover and Floquet, quasisteady, frozen H, full) and the tracking of the branches
// over a sweep by continuation (a crossing in frequency and a veering keep the names, where sorting
// by frequency or the per-step identification would swap them).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numeric>
#include <random>
#include <set>

#include "hhc/analysis/rotor_analysis.hpp"
#include "hhc/constants.hpp"
#include "hhc/response/augmented.hpp"
#include "hhc/response/branches.hpp"
#include "hhc/response/hover.hpp"
#include "hhc/response/periodic.hpp"
#include "hhc/studies/studies.hpp"
#include "response_test_util.hpp"

using namespace hhc;
using namespace hhc::response;

namespace {

const std::string kSoft = std::string(HHC_SOURCE_DIR) + "/cases/soft_inplane.toml";

double assignment_cost(const Eigen::MatrixXd& C, const std::vector<int>& col) {
  double s = 0;
  for (std::size_t i = 0; i < col.size(); ++i) s += C(static_cast<Eigen::Index>(i), col[i]);
  return s;
}

// Brute force over all injective maps rows -> columns.
double brute_force_min(const Eigen::MatrixXd& C) {
  const int r = static_cast<int>(C.rows()), c = static_cast<int>(C.cols());
  std::vector<int> cols(static_cast<std::size_t>(c));
  std::iota(cols.begin(), cols.end(), 0);
  double best = 1e300;
  do {
    double s = 0;
    for (int i = 0; i < r; ++i) s += C(i, cols[static_cast<std::size_t>(i)]);
    best = std::min(best, s);
  } while (std::next_permutation(cols.begin(), cols.end()));
  return best;
}

FloquetExponent exponent(double re, double im, int mode, const std::string& branch, const Eigen::VectorXcd& shape) {
  FloquetExponent e;
  e.real = re, e.imag = im, e.mode = mode, e.branch = branch, e.shape = shape.normalized();
  return e;
}

// Both members of a conjugate pair, as an analysis gives them.
void add_pair(std::vector<FloquetExponent>& v, double re, double im, int mode, const std::string& branch,
              const Eigen::VectorXcd& shape) {
  v.push_back(exponent(re, im, mode, branch, shape));
  v.push_back(exponent(re, -im, mode, branch, shape.conjugate()));
}

std::string name_at(const std::vector<TrackedPoint>& step, double imag, double tol = 1e-9) {
  for (const auto& p : step)
    if (std::abs(p.exponent.imag - imag) < tol) return p.branch;
  return "";
}

void expect_unique_structural(const std::vector<FloquetExponent>& v, int modes, const std::string& what) {
  std::map<std::string, int> count;
  std::set<int> mode_set;
  for (const auto& e : v) {
    ++count[e.branch];
    mode_set.insert(e.mode);
    EXPECT_FALSE(e.branch.empty()) << what;
  }
  for (const auto& [b, n] : count) EXPECT_EQ(n, 2) << what << ": branch " << b << " carries " << n << " exponents";
  EXPECT_EQ(static_cast<int>(count.size()), modes) << what;
  EXPECT_EQ(static_cast<int>(mode_set.size()), modes) << what;
}

}  // namespace

TEST(Branches, MinCostAssignmentIsOptimal) {
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 60; ++trial) {
    const int r = 1 + trial % 6, c = r + (trial / 6) % 3;
    Eigen::MatrixXd C(r, c);
    for (int i = 0; i < r; ++i)
      for (int j = 0; j < c; ++j) C(i, j) = u(gen);
    const auto col = min_cost_assignment(C);
    ASSERT_EQ(static_cast<int>(col.size()), r);
    EXPECT_EQ(std::set<int>(col.begin(), col.end()).size(), col.size()) << "columns not distinct";
    // Round-off of a sum of at most 6 terms of size 1.
    EXPECT_NEAR(assignment_cost(C, col), brute_force_min(C), 1e-12) << r << " x " << c;
  }
  EXPECT_THROW(min_cost_assignment(Eigen::MatrixXd::Zero(3, 2)), std::invalid_argument);
}

TEST(Branches, NamesCountEachMotion) {
  const auto n = branch_names({"lag", "flap", "torsion", "flap", "lag", "flap", ""});
  const std::vector<std::string> want = {"lag 1", "flap 1", "torsion 1", "flap 2", "lag 2", "flap 3", "mode 7"};
  EXPECT_EQ(n, want);
}

// The optimal assignment, not the greedy one: exponent pair a participates 0.60 in mode 1 and 0.40
// in mode 2, pair b 0.55 and 0.05. Greedy (largest first) gives a -> 1, b -> 2 (total 0.65); the
// assignment of largest total participation a -> 2, b -> 1 (0.95).
TEST(Branches, AssignmentMaximizesTotalParticipation) {
  Eigen::MatrixXd pm(2, 4);
  pm << 0.60, 0.60, 0.55, 0.55,  //
      0.40, 0.40, 0.05, 0.05;
  const std::vector<bool> structural(4, true);
  const std::vector<int> partner = {1, 0, 3, 2};
  const auto owner = assign_structural(pm, structural, partner);
  EXPECT_EQ(owner, (std::vector<int>{1, 1, 0, 0}));
  // Two real eigenvalues dominated by one mode (an overdamped mode) share that mode.
  Eigen::MatrixXd pr(2, 4);
  pr << 0.9, 0.8, 0.1, 0.2,  //
      0.1, 0.2, 0.9, 0.8;
  EXPECT_EQ(assign_structural(pr, structural, {-1, -1, -1, -1}), (std::vector<int>{0, 0, 1, 1}));
}

// The reproduction of issue 16: the soft-in-plane rotor in hover with unsteady aerodynamics and
// frozen H labelled two exponents (3.36 and 3.07 /rev) "flap, mode 4". Every analysis now gives
// each vacuum mode exactly one pair with a unique branch name; the 3.07 /rev pair is the torsion
// mode (mode 3), as the full linearization's participation says (docs/stability.md section 1).
TEST(Branches, SoftInplaneHoverLabelsAreUnique) {
  auto s = test_util::setup_from_file(kSoft, 9.032 * kDeg);
  Controls c;
  c.theta0 = 9.032 * kDeg;
  c.lambda = 0.05;
  for (const auto aero : {AeroModel::quasisteady, AeroModel::unsteady}) {
    ModelOptions mo;
    mo.aero = aero;
    const auto mm = s.model(mo);
    const auto h = solve_hover(*mm.model, c, HoverOptions{}, mm.labels, {});
    ASSERT_TRUE(h.converged);
    expect_unique_structural(h.eigenvalues, s.n_modes, aero == AeroModel::unsteady ? "frozen H" : "quasisteady");
    for (const auto& e : h.eigenvalues)
      if (std::abs(std::abs(e.imag) - 3.05) < 0.05) {
        EXPECT_EQ(e.mode, 3) << e.imag;
        EXPECT_EQ(e.branch, "torsion 1") << e.imag;
      }
    if (aero == AeroModel::unsteady) {
      const auto full = solve_hover_full(*mm.model, c, HoverOptions{}, mm.labels);
      ASSERT_TRUE(full.hover.converged);
      std::vector<FloquetExponent> st(full.structural.begin(), full.structural.end());
      expect_unique_structural(st, s.n_modes, "full");
      // The same branch names in frozen H and full, frequency by frequency (within 0.1 /rev: the
      // largest shift between the two linearizations in docs/stability.md's table is 0.066).
      for (const auto& e : h.eigenvalues) {
        if (e.imag <= 0) continue;
        const auto it = std::min_element(st.begin(), st.end(), [&](const auto& a, const auto& b) {
          return std::abs(a.imag - e.imag) < std::abs(b.imag - e.imag);
        });
        EXPECT_LT(std::abs(it->imag - e.imag), 0.1);
        EXPECT_EQ(it->branch, e.branch) << e.imag;
      }
    }
  }
}

// Two branches whose frequencies cross: A from 1.0 to 1.4 /rev, B from 1.33 to 1.13, with distinct
// shapes. Tracking keeps the names; naming by frequency order swaps them after the crossing (the
// test checks that it would, so it fails if tracking is replaced by sorting).
TEST(Branches, CrossingFrequenciesKeepTheirNames) {
  Eigen::VectorXcd a(3), b(3);
  a << 1.0, 0.1, 0.0;
  b << 0.05, 1.0, 0.2;
  std::vector<SweepStep> steps;
  for (int k = 0; k <= 4; ++k) {
    SweepStep s;
    s.parameter = 0.1 * k;
    add_pair(s.exponents, -0.30 + 0.01 * k, 1.0 + 0.1 * k, 1, "flap 1", a);
    add_pair(s.exponents, -0.02 - 0.005 * k, 1.33 - 0.05 * k, 2, "lag 1", b);
    steps.push_back(s);
  }
  const auto t = track_branches(steps);
  ASSERT_EQ(t.size(), 5u);
  for (int k = 0; k <= 4; ++k) {
    ASSERT_EQ(t[static_cast<std::size_t>(k)].size(), 2u);
    EXPECT_EQ(name_at(t[static_cast<std::size_t>(k)], 1.0 + 0.1 * k), "flap 1") << k;
    EXPECT_EQ(name_at(t[static_cast<std::size_t>(k)], 1.33 - 0.05 * k), "lag 1") << k;
    for (const auto& p : t[static_cast<std::size_t>(k)]) EXPECT_GT(p.exponent.imag, 0.0);
  }
  // Sorting by frequency names the lower one "flap 1" at each step: wrong after the crossing.
  auto sorted_name = [&](int k, double imag) {
    auto r = branch_representatives(steps[static_cast<std::size_t>(k)].exponents);
    std::sort(r.begin(), r.end(), [](const auto& x, const auto& y) { return x.imag < y.imag; });
    return std::abs(r[0].imag - imag) < 1e-9 ? "flap 1" : "lag 1";
  };
  EXPECT_EQ(sorted_name(4, 1.4), "lag 1");  // the strawman swaps, tracking does not
}

// Veering: the shapes of two branches rotate into each other over the sweep while their
// frequencies stay apart; the per-step identification (the mode of largest participation) swaps
// the names halfway. Continuation follows each branch: it keeps the first step's name, and the
// field `identified` records the per-step identification.
TEST(Branches, VeeringBranchesFollowContinuity) {
  std::vector<SweepStep> steps;
  const int n = 10;
  for (int k = 0; k <= n; ++k) {
    const double th = 0.5 * kPi * k / n;  // 0 .. 90 degrees
    Eigen::VectorXcd a(2), b(2);
    a << std::cos(th), std::sin(th);
    b << -std::sin(th), std::cos(th);
    const bool swapped = th > 0.25 * kPi;  // the identification's mode of largest participation
    SweepStep s;
    s.parameter = k;
    add_pair(s.exponents, -0.1, 2.0 + 0.01 * k, swapped ? 2 : 1, swapped ? "lag 1" : "flap 1", a);
    add_pair(s.exponents, -0.2, 2.3 - 0.01 * k, swapped ? 1 : 2, swapped ? "flap 1" : "lag 1", b);
    steps.push_back(s);
  }
  const auto t = track_branches(steps);
  for (int k = 0; k <= n; ++k) {
    EXPECT_EQ(name_at(t[static_cast<std::size_t>(k)], 2.0 + 0.01 * k), "flap 1") << k;
    EXPECT_EQ(name_at(t[static_cast<std::size_t>(k)], 2.3 - 0.01 * k), "lag 1") << k;
  }
  for (const auto& p : t.back()) {
    EXPECT_NE(p.identified, p.branch);  // the per-step identification swapped; tracking did not
    // Consecutive shapes 9 degrees apart: MAC cos^2(9 deg) = 0.9755.
    EXPECT_NEAR(p.mac, std::pow(std::cos(0.05 * kPi), 2), 1e-12);
  }
}

// A failed step (no exponents) is skipped and the next matched to the last good one; a branch that
// appears later gets a new unique name.
TEST(Branches, FailedStepsAndNewBranches) {
  Eigen::VectorXcd a(2), b(2);
  a << 1.0, 0.0;
  b << 0.0, 1.0;
  std::vector<SweepStep> steps(4);
  for (int k = 0; k < 4; ++k) steps[static_cast<std::size_t>(k)].parameter = k;
  add_pair(steps[0].exponents, -0.1, 1.0, 1, "flap 1", a);
  add_pair(steps[2].exponents, -0.1, 1.02, 1, "flap 1", a);
  add_pair(steps[2].exponents, -0.2, 3.0, 2, "flap 1", b);  // a duplicate identified name
  add_pair(steps[3].exponents, -0.1, 1.03, 1, "flap 1", a);
  add_pair(steps[3].exponents, -0.2, 3.01, 2, "flap 1", b);
  const auto t = track_branches(steps);
  EXPECT_EQ(t[1].size(), 0u);
  ASSERT_EQ(t[2].size(), 2u);
  EXPECT_EQ(name_at(t[2], 1.02), "flap 1");
  EXPECT_EQ(name_at(t[2], 3.0), "flap 1 (new)");
  EXPECT_EQ(name_at(t[3], 3.01), "flap 1 (new)");
}

// A real sweep: the soft-in-plane rotor at given controls, mu 0 to 0.4, quasisteady, frozen H and
// full: unique names at every mu, each branch's MAC with its previous point high, and the frozen-H
// Floquet computed about the converged response (RotorAnalysis::stability, Magnus) equal to the
// quasilinearization's own Floquet pass.
TEST(Branches, SoftInplaneSweepTracksEveryBranch) {
  auto s = test_util::setup_from_file(kSoft, 9.0 * kDeg);
  ResponseOptions ro;
  ro.harmonics = s.c.discretization.harmonics;
  for (const std::string aero : {"quasisteady", "unsteady"}) {
    const auto mo = hhc::studies::model_options(aero);
    std::vector<SweepStep> frozen, full;
    for (double mu : {0.0, 0.1, 0.2, 0.3, 0.4}) {
      Controls c;
      c.mu = mu;
      c.theta0 = 9.0 * kDeg;
      c.theta1s = -12.0 * mu * kDeg;
      c.theta1c = 2.0 * mu * kDeg;
      c.lambda = 0.02 + 0.05 * (0.4 - mu);
      const auto rs = s.rotor->response(c, mo, ro, nullptr, Linearization::frozen_H);
      ASSERT_TRUE(rs.result.converged) << aero << " mu " << mu << ": " << rs.result.failure;
      expect_unique_structural(rs.result.floquet, s.n_modes, aero + " frozen H, mu " + std::to_string(mu));
      frozen.push_back({mu, rs.result.floquet});
      if (aero == "unsteady") {
        const auto fz = s.rotor->stability(rs, ro, Linearization::frozen_H);
        ASSERT_TRUE(fz.converged);
        const auto fl = s.rotor->stability(rs, ro, Linearization::full);
        ASSERT_TRUE(fl.converged) << fl.failure;
        expect_unique_structural(fl.structural, s.n_modes, "full, mu " + std::to_string(mu));
        full.push_back({mu, fl.structural});
        // The frozen-H Floquet about the same response by Magnus (RotorAnalysis::stability with a
        // full-linearization response would use it) against the quasilinearization's CVODE pass:
        // both integrate the same linear system (Magnus to 1e-8, CVODE at the last iteration's
        // rtol); observed differences <= 4e-8 per rev over these sweeps, bound 1e-6.
        FrozenFloquet mg;
        ASSERT_TRUE(frozen_floquet(*rs.modal.model, c, rs.result.y, &rs.result.H, &rs.result.H_TS, ro, rs.modal.labels, mg));
        ASSERT_EQ(mg.floquet.size(), rs.result.floquet.size());
        for (std::size_t i = 0; i < mg.floquet.size(); ++i) {
          EXPECT_NEAR(mg.floquet[i].real, rs.result.floquet[i].real, 1e-6) << "mu " << mu << " " << i;
          EXPECT_NEAR(mg.floquet[i].imag, rs.result.floquet[i].imag, 1e-6) << "mu " << mu << " " << i;
          EXPECT_EQ(mg.floquet[i].branch, rs.result.floquet[i].branch);
        }
      }
    }
    for (const auto* sweep : {&frozen, &full}) {
      if (sweep->empty()) continue;
      const auto t = track_branches(*sweep);
      for (std::size_t k = 0; k < t.size(); ++k) {
        ASSERT_EQ(static_cast<int>(t[k].size()), s.n_modes) << aero << " step " << k;
        std::set<std::string> names;
        for (const auto& p : t[k]) {
          names.insert(p.branch);
          // Steps of 0.1 in mu: the same branch's shape changes little (observed MAC >= 0.877 here,
          // the second flap mode; the other branches' MAC with it are below 0.1).
          EXPECT_GT(p.mac, 0.8) << aero << " step " << k << " " << p.branch;
        }
        EXPECT_EQ(static_cast<int>(names.size()), s.n_modes);
      }
    }
  }
}

// The physical branch of a frequency-locked pair: the soft-in-plane rotor at mu 0.4 with the
// quasisteady full trim's controls (`hhcsim run cases/soft_inplane.toml`, trim.csv: theta0
// 13.23236279, theta1s -8.718665734, theta1c 1.91871957 deg, lambda 0.05929956836). The first flap
// mode's multipliers are real (locked at 1/rev: exponents -0.290 + 1i and -0.396 - 1i). The
// multiplier of the torsion mode (3.04 /rev) then lies near the flap pair's averaged-system
// multipliers too; the rule "nearest averaged multiplier of any mode" put the torsion pair at
// -1.04 /rev and a flap exponent at 3.0 /rev. Per identified mode every exponent is within 0.25 /rev
// of its hover frequency at the same collective (observed shifts up to 0.107, flap 1 locked at 1
// against 1.107 in hover; a wrong branch is off by about an integer).
TEST(Branches, FrequencyLockedFlapStaysOnItsBranch) {
  auto s = test_util::setup_from_file(kSoft, 13.23236279 * kDeg);
  ModelOptions mo;
  mo.aero = AeroModel::quasisteady;
  const auto mm = s.model(mo);
  Controls c;
  c.theta0 = 13.23236279 * kDeg;
  c.lambda = 0.05929956836;
  const auto h = solve_hover(*mm.model, c, HoverOptions{}, mm.labels, {});
  ASSERT_TRUE(h.converged);
  c.mu = 0.4;
  c.theta1s = -8.718665734 * kDeg;
  c.theta1c = 1.91871957 * kDeg;
  ResponseOptions ro;
  ro.harmonics = s.c.discretization.harmonics;
  const auto r = solve_periodic(*mm.model, c, ro, mm.labels);
  ASSERT_TRUE(r.converged) << r.failure;
  expect_unique_structural(r.floquet, s.n_modes, "mu 0.4");
  for (const auto& e : r.floquet) {
    double ref = 1e9;
    for (const auto& hv : h.eigenvalues)
      if (hv.mode == e.mode) ref = std::min(ref, std::abs(std::abs(hv.imag) - std::abs(e.imag)));
    EXPECT_LT(ref, 0.25) << e.branch << " " << e.real << " " << e.imag;
    if (e.branch == "flap 1") {
      EXPECT_NEAR(std::abs(e.imag), 1.0, 1e-12);  // locked: real multipliers, imag = arg/2pi + n = n
    }
  }
  // Locked pair: two real multipliers, the larger one (less damped) takes +1.
  const auto reps = branch_representatives(r.floquet);
  for (const auto& e : reps)
    if (e.branch == "flap 1") {
      EXPECT_NEAR(e.imag, 1.0, 1e-12);
      EXPECT_NEAR(e.real, -0.290, 0.002);  // observed -0.29025 (hhcsim response, these controls)
    }
}

// place_on_branches: each exponent takes the integer shift toward the averaged eigenvalue of its
// own mode, conjugates one each; a tie (real multipliers) gives the larger multiplier +.
TEST(Branches, PlaceOnBranchesUsesTheSameModesAveragedEigenvalues) {
  auto fe = [](double re, double im_true, int mode, double abs_scale = 1.0) {
    FloquetExponent e;
    e.real = re;
    e.mode = mode;
    e.multiplier_abs = std::exp(2 * kPi * re) * abs_scale;
    e.multiplier_arg = std::arg(std::polar(1.0, 2 * kPi * im_true));
    e.imag = 0.0;  // to be placed
    return e;
  };
  std::vector<FloquetExponent> f = {fe(-0.4, 3.04, 3), fe(-0.4, -3.04, 3), fe(-0.29, 0.0, 2), fe(-0.39, 0.0, 2)};
  auto av = [](double re, double im, int mode) {
    FloquetExponent e;
    e.real = re, e.imag = im, e.mode = mode;
    return e;
  };
  // Averaged system: flap at +-1.05, torsion at +-3.02 (listed in another order).
  const std::vector<FloquetExponent> averaged = {av(-0.35, -1.05, 2), av(-0.4, 3.02, 3), av(-0.35, 1.05, 2),
                                                 av(-0.4, -3.02, 3)};
  place_on_branches(f, averaged);
  EXPECT_NEAR(f[0].imag, 3.04, 1e-12);
  EXPECT_NEAR(f[1].imag, -3.04, 1e-12);
  EXPECT_NEAR(f[2].imag, 1.0, 1e-12);   // the larger real multiplier: +1
  EXPECT_NEAR(f[3].imag, -1.0, 1e-12);
}
