// The ordering engine (section 4.3.3, Eqn 4.2; derive/src/ordering.cpp): known answers on small
// expressions whose orders follow from the registry (v, w, phi, lambda, bR: eps; theta_G: eps^1/2;
// theta_G**: eps^-1/2; u, x_I: eps^2; x0, mu, psi: 1), the dropped-term report, and the ordered
// programs' contract (same packing as their implicit kernels).
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>

#include "hhc_derive/model.hpp"
#include "hhc_derive/ordering.hpp"
#include "hhc_derive/registry.hpp"

using namespace hhc::derive;
using GiNaC::ex;
using GiNaC::numeric;

namespace {

bool same(const ex& a, const ex& b) { return (a - b).expand().is_zero(); }

const OrderSlice* slice(const std::vector<OrderSlice>& v, const numeric& order) {
  for (const auto& s : v)
    if (s.order == order) return &s;
  return nullptr;
}

}  // namespace

TEST(DeriveOrdering, PolynomialKeepsBelowRelativeEpsSquared) {
  const ex x0 = S("x0"), v = S("v"), w = S("w");
  OrderingRule rule;
  rule.report_extra = 2;  // list the dropped terms up to relative eps^4
  const OrderingEngine eng(rule);
  const Truncation t = eng.truncate(x0 + v + v * w + v * v * v);
  EXPECT_FALSE(t.zero);
  EXPECT_EQ(t.leading, numeric(0));
  EXPECT_TRUE(same(t.kept, x0 + v));
  ASSERT_EQ(t.dropped_slices.size(), 2u);
  EXPECT_TRUE(same(slice(t.dropped_slices, 2)->terms, v * w));
  EXPECT_TRUE(same(slice(t.dropped_slices, 3)->terms, v * v * v));
  EXPECT_TRUE(t.complete);  // a polynomial: every dropped term is listed
  EXPECT_EQ(t.horizon, numeric(4));
}

TEST(DeriveOrdering, HorizonLimitsTheDroppedReport) {
  const ex x0 = S("x0"), v = S("v"), w = S("w");
  const OrderingEngine eng;  // report_extra = 1: dropped terms of relative order eps^2, eps^5/2
  const Truncation t = eng.truncate(x0 + v + v * w + v * v * v);
  ASSERT_EQ(t.dropped_slices.size(), 1u);
  EXPECT_TRUE(same(t.dropped_slices[0].terms, v * w));
  EXPECT_FALSE(t.complete);  // v^3 lies beyond the horizon
  EXPECT_EQ(count_terms(t.dropped_slices[0].terms), 1u);
}

TEST(DeriveOrdering, TruncationIsRelativeToTheLeadingOrder) {
  // theta_G (1 + phi + phi^2): leading eps^1/2, so theta_G phi^2 (eps^5/2) is the only drop.
  const ex th = S("theta_G"), phi = S("phi");
  const Truncation t = OrderingEngine().truncate(th * (1 + phi + phi * phi));
  EXPECT_EQ(t.leading, numeric(1, 2));
  EXPECT_TRUE(same(t.kept, th + th * phi));
  ASSERT_EQ(t.dropped_slices.size(), 1u);
  EXPECT_EQ(t.dropped_slices[0].order, numeric(5, 2));
  // The same terms without the theta_G factor: leading eps^0, phi^2 (eps^2) dropped too.
  EXPECT_TRUE(same(OrderingEngine().truncate(1 + phi + phi * phi).kept, 1 + phi));
}

TEST(DeriveOrdering, PitchAccelerationIsLarge) {
  // Section 4.3.3: theta_G** is O(eps^-1/2), so bR theta_G** is O(eps^1/2) and leads.
  const ex bR = S("bR"), thdd = S("theta_G_dd"), th = S("theta_G"), v = S("v"), w = S("w");
  const Truncation t = OrderingEngine().truncate(bR * thdd + bR * th + bR * v * w);
  EXPECT_EQ(t.leading, numeric(1, 2));
  EXPECT_TRUE(same(t.kept, bR * thdd + bR * th));
  ASSERT_EQ(t.kept_slices.size(), 2u);
  EXPECT_EQ(t.kept_slices[1].order, numeric(3, 2));
}

TEST(DeriveOrdering, TrigonometricFunctionsAreExpanded) {
  const ex th = S("theta_G"), phi = S("phi"), psi = S("psi");
  // cos(theta_G) = 1 - theta_G^2/2 + theta_G^4/24: the last is relative eps^2.
  EXPECT_TRUE(same(OrderingEngine().truncate(GiNaC::cos(th)).kept, 1 - th * th / 2));
  // sin(theta_G + phi): leading eps^1/2; kept through relative eps^3/2 (order eps^2).
  const ex s = OrderingEngine().truncate(GiNaC::sin(th + phi)).kept;
  EXPECT_TRUE(same(s, th + phi - GiNaC::pow(th, 3) / 6 - th * th * phi / 2));
  // An O(1) argument stays inside the function: sin(psi + v) = sin psi + v cos psi - v^2 sin psi / 2.
  const ex sp = OrderingEngine().truncate(GiNaC::sin(psi + S("v"))).kept;
  EXPECT_TRUE(same(sp, GiNaC::sin(psi) + S("v") * GiNaC::cos(psi)));
}

TEST(DeriveOrdering, SquareRootsAndSigns) {
  const ex x0 = S("x0"), lambda = S("lambda"), v = S("v");
  // sqrt(x0^2 + lambda^2) = sqrt(x0^2) (1 + lambda^2 / (2 x0^2) + ...): the correction is eps^2.
  const Truncation t = OrderingEngine().truncate(GiNaC::sqrt(x0 * x0 + lambda * lambda));
  EXPECT_TRUE(same(t.kept, GiNaC::sqrt(x0 * x0)));
  ASSERT_FALSE(t.dropped_slices.empty());
  EXPECT_EQ(t.dropped_slices[0].order, numeric(2));
  // 1/(x0 + v) = 1/x0 - v/x0^2 (+ v^2/x0^3 dropped).
  EXPECT_TRUE(same(OrderingEngine().truncate(1 / (x0 + v)).kept, 1 / x0 - v / (x0 * x0)));
  // The sign of a series is the sign of its leading coefficient.
  EXPECT_TRUE(same(OrderingEngine().truncate(GiNaC::csgn(x0 + v)).kept, GiNaC::csgn(x0)));
}

TEST(DeriveOrdering, AtomsKeepFunctionsUnexpanded) {
  // The report's inertia loads keep sin(theta_G) ~ eps^1/2, cos(theta_G) ~ 1 unexpanded.
  const ex th = S("theta_G"), x0 = S("x0");
  OrderingRule rule;
  rule.atoms = {{GiNaC::sin(th), numeric(1, 2)}, {GiNaC::cos(th), numeric(0)}};
  const ex e = GiNaC::sin(th) * GiNaC::cos(th) * x0 + GiNaC::pow(GiNaC::sin(th), 5);
  const Truncation t = OrderingEngine(rule).truncate(e);
  EXPECT_EQ(t.leading, numeric(1, 2));
  EXPECT_TRUE(same(t.kept, GiNaC::sin(th) * GiNaC::cos(th) * x0));
  ASSERT_EQ(t.dropped_slices.size(), 1u);
  EXPECT_TRUE(same(t.dropped_slices[0].terms, GiNaC::pow(GiNaC::sin(th), 5)));
}

TEST(DeriveOrdering, ZeroAndIdentities) {
  const ex psi = S("psi"), v = S("v");
  // sin^2 + cos^2 - 1 multiplied by an O(1) factor vanishes: the leading order skips it.
  const ex e = (GiNaC::pow(GiNaC::sin(psi), 2) + GiNaC::pow(GiNaC::cos(psi), 2) - 1) * S("x0") + v;
  const Truncation t = OrderingEngine().truncate(e);
  EXPECT_EQ(t.leading, numeric(1));
  EXPECT_TRUE(OrderingEngine().truncate(v - v).zero);
}

TEST(DeriveOrdering, StagesAreInlinedThroughTheirSeries) {
  Program p;
  p.name = "ordering_test";
  p.inputs = {"x0", "v", "w", "theta_G"};
  p.jac_inputs = {"v", "w", "theta_G"};
  const ex a = p.let("ordering_test_a", S("x0") + S("v") + GiNaC::pow(S("theta_G"), 4), "test");
  p.output("f", a * a, "test", "a^2");
  std::vector<std::string> log;
  const Program o = ordered_program(p, "_ordered", OrderingRule{}, &log);
  EXPECT_EQ(o.name, "ordering_test_ordered");
  EXPECT_EQ(o.inputs, p.inputs);
  EXPECT_EQ(o.jac_inputs, p.jac_inputs);
  ASSERT_EQ(o.outputs.size(), 1u);
  const ex x0 = S("x0"), v = S("v");
  EXPECT_TRUE(same(o.outputs[0].expr, x0 * x0 + 2 * x0 * v));
  ASSERT_EQ(log.size(), 1u);
  EXPECT_NE(log[0].find("leading eps^0"), std::string::npos) << log[0];
}

TEST(DeriveOrdering, OrderedKernelsKeepTheImplicitPacking) {
  const auto programs = all_programs();
  int n_ordered = 0;
  for (const auto& p : programs) {
    for (const std::string suffix : {"_ordered_report", "_ordered"}) {
      if (p.name.size() <= suffix.size() || p.name.substr(p.name.size() - suffix.size()) != suffix) continue;
      const std::string base = p.name.substr(0, p.name.size() - suffix.size());
      const Program* imp = nullptr;
      for (const auto& q : programs)
        if (q.name == base) imp = &q;
      ASSERT_NE(imp, nullptr) << p.name;
      EXPECT_EQ(p.inputs, imp->inputs) << p.name;
      EXPECT_EQ(p.jac_inputs, imp->jac_inputs) << p.name;
      ASSERT_EQ(p.outputs.size(), imp->outputs.size()) << p.name;
      for (std::size_t i = 0; i < p.outputs.size(); ++i) EXPECT_EQ(p.outputs[i].name, imp->outputs[i].name);
      ++n_ordered;
      break;
    }
  }
  EXPECT_EQ(n_ordered, 8);  // {aero_unsteady, aero_quasisteady, aero_typical_section, inertia} x 2
}

TEST(DeriveOrdering, ReportSmallAngleStepIsEqn450To452) {
  // 4.50-4.52: P_z'' = L_c + L_nc, P_y'' = -U_z'' (H + Q/2) - L_nc (theta_G + phi) - C_D0/a U_y''^2,
  // q_x'' = M_c + M_nc (unsteady: L_c = U_y'' (H + Q/2), 4.23).
  const Program q = report_small_angle_program(aero_program("aero_unsteady"));
  const ex Uy2 = S("U_y2"), Uz2 = S("U_z2"), Q = S("Q"), H = S("H");
  int seen = 0;
  for (const auto& st : q.stages) {
    if (st.name == "P_za2") {
      EXPECT_TRUE(same(st.expr, S("L_c") + S("L_nc")));
      ++seen;
    }
    if (st.name == "P_ya2") {
      EXPECT_TRUE(same(st.expr, -Uz2 * (H + Q / 2) - S("L_nc") * (S("theta_G") + S("phi")) - S("CD0_a") * Uy2 * Uy2));
      ++seen;
    }
    if (st.name == "q_xa2") {
      EXPECT_TRUE(same(st.expr, S("M_c") + S("M_nc")));
      ++seen;
    }
  }
  EXPECT_EQ(seen, 3);
  EXPECT_THROW(report_small_angle_program(inertia_program()), std::invalid_argument);
}

TEST(DeriveOrdering, SignStageOfTheConsistentAeroKernelHasZeroGradient) {
  // The consistent aero kernels carry sgn(U_y'') at leading order as a piecewise-constant stage:
  // exactly one, listed in zero_gradient_stages, so its Jacobian contributions vanish.
  const Program p = consistent_ordered_program(aero_program("aero_quasisteady"));
  ASSERT_EQ(p.zero_gradient_stages.size(), 1u);
  ASSERT_EQ(p.stages.size(), 1u);
  EXPECT_EQ(p.stages[0].name, p.zero_gradient_stages[0]);
  EXPECT_TRUE(GiNaC::is_a<GiNaC::function>(p.stages[0].expr));
  // At leading order U_y'' is x0 + mu R sin psi: its sign depends on no state (no Jacobian input),
  // so holding it constant loses nothing; were it to depend on one, zero_gradient_stages keeps the
  // chain rule away from the derivative of csgn (GiNaC's D[0](csgn)).
  for (const auto& n : p.jac_inputs) EXPECT_FALSE(p.stages[0].expr.has(S(n))) << n;
  EXPECT_TRUE(p.stages[0].expr.has(S("x0")));
  const JacobianProgram jp = build_jacobian(p);
  ASSERT_EQ(jp.jac.size(), p.outputs.size());
  int derivatives_of_functions = 0;  // e.g. D[0](csgn): would not lower to C++
  for (const auto& row : jp.jac)
    for (const auto& e : row)
      for (auto it = e.preorder_begin(); it != e.preorder_end(); ++it)
        derivatives_of_functions += GiNaC::is_a<GiNaC::fderivative>(*it) ? 1 : 0;
  for (const auto& st : jp.stages)
    for (auto it = st.expr.preorder_begin(); it != st.expr.preorder_end(); ++it)
      derivatives_of_functions += GiNaC::is_a<GiNaC::fderivative>(*it) ? 1 : 0;
  EXPECT_EQ(derivatives_of_functions, 0);
}

// The restore kernels (docs/ordering.md 6.5): restore_all + restore_other - ordered = implicit (the
// groups and "other" partition the dropped terms, and K(1) is the consistent ordered kernel), and
// a restore kernel equals the ordered kernel where its group vanishes (its symbols zero, or the
// angle of its trigonometric group zero), and differs from it elsewhere. GiNaC at 30 digits.
TEST(DeriveOrdering, RestoreKernelsPartitionTheDroppedTerms) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(0.05, 0.3);
  // The inputs that make each group vanish.
  const std::map<std::string, std::vector<std::string>> zero_of = {
      {"foreshortening", {"u", "u_d", "u_dd"}}, {"cg", {"x_I"}}, {"section_inertia", {"I_m2", "I_m3"}},
      {"pitch_trig", {"theta_G"}}, {"drag", {"CD0_a"}}, {"apparent_mass", {"k_nc"}},
      {"incidence_trig", {"theta_G", "phi"}}, {"torsion_trig", {"phi"}}};
  int n_kernels = 0;
  for (const char* base : {"inertia", "aero_unsteady", "aero_quasisteady"}) {
    const Program imp = base == std::string("inertia") ? inertia_program() : aero_program(base);
    const Program ord = consistent_ordered_program(imp);
    const auto restored = restored_ordered_programs(imp);
    ASSERT_EQ(restored.size(), restore_groups(base).size()) << base;
    const Program *all = nullptr, *other = nullptr;
    for (const auto& r : restored) {
      EXPECT_EQ(r.inputs, imp.inputs) << r.name;
      EXPECT_EQ(r.jac_inputs, imp.jac_inputs) << r.name;
      if (r.name == imp.name + "_ordered_restore_all") all = &r;
      if (r.name == imp.name + "_ordered_restore_other") other = &r;
    }
    ASSERT_TRUE(all && other) << base;
    for (int trial = 0; trial < 3; ++trial) {
      std::vector<double> x(imp.inputs.size());
      for (auto& xi : x) xi = U(rng);
      const auto fi = evaluate(imp, nullptr, x, 30, nullptr);
      const auto fo = evaluate(ord, nullptr, x, 30, nullptr);
      const auto fa = evaluate(*all, nullptr, x, 30, nullptr);
      const auto fr = evaluate(*other, nullptr, x, 30, nullptr);
      for (std::size_t o = 0; o < fi.size(); ++o) {
        const double sum = (fa[o] + fr[o] - fo[o]).to_double(), ref = fi[o].to_double();
        EXPECT_NEAR(sum, ref, 1e-20 * (1.0 + std::fabs(ref))) << base << " " << imp.outputs[o].name;
      }
      for (const auto& r : restored) {
        const std::string g = r.name.substr(imp.name.size() + std::string("_ordered_restore_").size());
        const auto z = zero_of.find(g);
        if (z == zero_of.end()) continue;
        ++n_kernels;
        const auto fg = evaluate(r, nullptr, x, 30, nullptr);
        double moved = 0.0;
        for (std::size_t o = 0; o < fg.size(); ++o) moved = std::max(moved, std::fabs((fg[o] - fo[o]).to_double()));
        EXPECT_GT(moved, 1e-12) << r.name << ": restores nothing at a generic state";
        std::vector<double> x0 = x;
        for (const auto& n : z->second) x0[static_cast<std::size_t>(imp.input_index(n))] = 0.0;
        const auto fg0 = evaluate(r, nullptr, x0, 30, nullptr);
        const auto fo0 = evaluate(ord, nullptr, x0, 30, nullptr);
        for (std::size_t o = 0; o < fg0.size(); ++o)
          EXPECT_NEAR(fg0[o].to_double(), fo0[o].to_double(), 1e-20 * (1.0 + std::fabs(fo0[o].to_double())))
              << r.name << " " << imp.outputs[o].name << ": differs from ordered where the group vanishes";
      }
    }
  }
  EXPECT_EQ(n_kernels, 3 * (4 + 4 + 4));  // 3 states x (4 inertia + 2 x 4 aerodynamic groups)
}
