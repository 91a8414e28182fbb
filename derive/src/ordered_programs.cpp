// The ordered kernels (section 4.3.3 and Eqn 4.2; docs/ordering.md): consistent and report variants.
#include <functional>
#include <sstream>
#include <stdexcept>

#include "hhc_derive/model.hpp"
#include "hhc_derive/ordering.hpp"
#include "hhc_derive/registry.hpp"

namespace hhc::derive {

using GiNaC::ex;
using GiNaC::numeric;

Program ordered_program(const Program& implicit, const std::string& suffix, const OrderingRule& rule,
                        std::vector<std::string>* log) {
  Program p;
  p.name = implicit.name + suffix;
  p.inputs = implicit.inputs;          // same packing as the implicit kernel (runtime swaps them)
  p.jac_inputs = implicit.jac_inputs;  // same Jacobian columns
  p.with_jacobian = implicit.with_jacobian;
  std::vector<ex> es;
  for (const auto& o : implicit.outputs) es.push_back(o.expr);
  const OrderingEngine engine(rule);
  const auto tr = engine.truncate_all(es, implicit.stages);
  // Signs (csgn) of leading coefficients become piecewise-constant stages (zero gradient).
  GiNaC::exmap signs;
  int n_signs = 0;
  for (const auto& t : tr) {
    for (GiNaC::const_preorder_iterator it = t.kept.preorder_begin(); it != t.kept.preorder_end(); ++it) {
      if (!GiNaC::is_a<GiNaC::function>(*it) || GiNaC::ex_to<GiNaC::function>(*it).get_name() != "csgn") continue;
      if (signs.count(*it)) continue;
      const std::string nm = "sgn" + std::to_string(n_signs++) + "_" + p.name;
      signs[*it] = p.let(nm, *it, "sign of U_y'' at leading order (4.31)");
      p.zero_gradient_stages.push_back(nm);
    }
  }
  // Recursive (Horner) form in the inputs, in packing order: the expanded sums of products become
  // nested sums, which the IR's common-subexpression elimination then shares across outputs.
  // (Measured on aero_unsteady_ordered: 4000 operations expanded, 1266 in packing order, 1552 in
  // reverse packing order.)
  GiNaC::lst vars;
  for (const auto& n : p.inputs) vars.append(S(n));
  for (std::size_t i = 0; i < tr.size(); ++i) {
    const auto& o = implicit.outputs[i];
    ex e = signs.empty() ? tr[i].kept : tr[i].kept.subs(signs);
    e = e.collect(vars, false);
    p.output(o.name, e, o.eqn + ", ordered (4.2)", o.description);
    if (log) {
      std::size_t kept = 0, dropped = 0;
      for (const auto& s : tr[i].kept_slices) kept += count_terms(s.terms);
      for (const auto& s : tr[i].dropped_slices) dropped += count_terms(s.terms);
      std::ostringstream line;
      line << p.name << ":" << o.name << " leading eps^" << tr[i].leading << ", kept " << kept
           << " terms, dropped " << dropped << " terms below eps^" << tr[i].horizon;
      log->push_back(line.str());
    }
  }
  return p;
}

namespace {

// An exact rewrite of 4.31-4.32 for U_y'' != 0 (no truncation): with r = U_z''/U_y'',
//   U_y''/|U| = sgn(U_y'') / sqrt(1 + r^2),   L_c U_z''/|U| = sgn(U_y'') (L_c/U_y'') U_z'' / sqrt(1 + r^2),
// so that the series in eps has no |U_y''| = sqrt(U_y''^2) in its coefficients (L_c/U_y'' is the
// factor H + Q/2, Q or (1/2 + F) Q of 4.23 / 4.24, exactly).
Program with_sign_factored(const Program& implicit) {
  Program q = implicit;
  if (implicit.name.rfind("aero_", 0) != 0) return q;
  const ex Uy2 = S("U_y2"), Uz2 = S("U_z2"), Lc = S("L_c"), Lnc = S("L_nc"), D = S("D");
  ex Lc_over_Uy;
  for (const auto& st : q.stages)
    if (st.name == "L_c") Lc_over_Uy = st.expr / Uy2;
  if (Lc_over_Uy.has(Uy2)) throw std::logic_error("with_sign_factored: L_c is not U_y'' times a factor");
  const ex al = S("theta_G") + S("phi");
  const ex root = GiNaC::pow(1 + GiNaC::pow(Uz2 / Uy2, 2), numeric(-1, 2));
  const ex sgn = GiNaC::csgn(Uy2), s_rf = S("s_rf");
  for (auto& st : q.stages) {
    if (st.name == "P_za2") st.expr = Lc * s_rf * sgn * root + Lnc * GiNaC::cos(al);
    if (st.name == "P_ya2") st.expr = -Lc_over_Uy * s_rf * sgn * Uz2 * root - Lnc * GiNaC::sin(al) - D;
  }
  return q;
}

}  // namespace

Program consistent_ordered_program(const Program& implicit, std::vector<std::string>* log) {
  Program p = ordered_program(with_sign_factored(implicit), "_ordered", OrderingRule{}, log);
  p.description = "ordered (consistent: Eqn 4.2 applied to the implicit forms) " + implicit.description.substr(
      implicit.description.rfind("implicit ", 0) == 0 ? 9 : 0);
  p.derivation = "hhc::derive::consistent_ordered_program(" + implicit.derivation + ")";
  return p;
}

Program report_ordered_program(const Program& implicit, std::vector<std::string>* log) {
  return report_ordered_program(implicit, OrderingRule{}, log);
}

Program report_ordered_program(const Program& implicit, const OrderingRule& base_rule,
                               std::vector<std::string>* log) {
  const std::string rest =
      implicit.description.substr(implicit.description.rfind("implicit ", 0) == 0 ? 9 : 0);
  if (implicit.name == "inertia") {
    // 5.29-5.34 keep sin(theta_G) ~ eps^1/2 and cos(theta_G) ~ 1 (section 4.3.3) unexpanded.
    OrderingRule rule = base_rule;
    const ex th = S("theta_G");
    rule.atoms = {{GiNaC::sin(th), numeric(1, 2)}, {GiNaC::cos(th), numeric(0)}};
    Program p = ordered_program(implicit, "_ordered_report", rule, log);
    p.description = "ordered (report: sin, cos theta_G kept as in 5.29-5.34) " + rest;
    p.derivation = "hhc::derive::report_ordered_program(" + implicit.derivation + ")";
    return p;
  }
  if (implicit.name.rfind("aero_", 0) != 0 || implicit.name == "aero")
    throw std::invalid_argument("report_ordered_program: " + implicit.name);
  Program p = ordered_program(report_small_angle_program(implicit), "_ordered_report", base_rule, log);
  p.description = "ordered (report: small-angle 4.50-4.52, then Eqn 4.2) " + rest;
  p.derivation = "hhc::derive::report_ordered_program(" + implicit.derivation + ")";
  return p;
}

Program report_small_angle_program(const Program& implicit) {
  // The small-angle reduction of 4.29-4.33 to 4.50-4.52: U_y''/|U| -> 1, U_z''/|U| -> U_z''/U_y'',
  // cos(theta_G + phi) -> 1, sin(theta_G + phi) -> theta_G + phi, drag C_D0/a (U_y'')^2.
  if (implicit.name.rfind("aero_", 0) != 0) throw std::invalid_argument("report_small_angle_program: " + implicit.name);
  Program q = implicit;
  const ex Uy2 = S("U_y2"), Uz2 = S("U_z2"), Lc = S("L_c"), Lnc = S("L_nc"), Mc = S("M_c"), Mnc = S("M_nc");
  ex Lc_over_Uy;
  for (const auto& st : q.stages)
    if (st.name == "L_c") Lc_over_Uy = st.expr / Uy2;  // L_c = U_y'' (H + Q/2) (4.23) etc.
  if (Lc_over_Uy.has(Uy2)) throw std::logic_error("report_ordered_program: L_c is not U_y'' times a factor");
  for (auto& st : q.stages) {
    if (st.name == "P_za2") { st.expr = Lc + Lnc; st.eqn = "4.50"; }
    if (st.name == "P_ya2") {
      st.expr = -Uz2 * Lc_over_Uy - Lnc * (S("theta_G") + S("phi")) - S("CD0_a") * Uy2 * Uy2;
      st.eqn = "4.51";
    }
    if (st.name == "q_xa2") { st.expr = Mc + Mnc; st.eqn = "4.52"; }
  }
  return q;
}

// ---- The restore kernels (docs/ordering.md section 6.5) ----

namespace {

struct GroupMark {
  RestoreGroup group;
  // The marking substitution with mark symbol g: x -> g x, or f(a) -> small(a) + g (f(a) - small(a)).
  std::function<GiNaC::exmap(const ex& g)> marks;
};

std::function<GiNaC::exmap(const ex&)> scale_symbols(std::vector<std::string> names) {
  return [names](const ex& g) {
    GiNaC::exmap m;
    for (const auto& n : names) m[S(n)] = g * S(n);
    return m;
  };
}

std::function<GiNaC::exmap(const ex&)> trig_beyond_small_angle(const ex& a) {
  return [a](const ex& g) {
    GiNaC::exmap m;
    m[GiNaC::sin(a)] = a + g * (GiNaC::sin(a) - a);
    m[GiNaC::cos(a)] = 1 + g * (GiNaC::cos(a) - 1);
    return m;
  };
}

std::vector<GroupMark> group_marks(const std::string& implicit_name) {
  std::vector<GroupMark> v;
  if (implicit_name == "inertia") {
    v.push_back({{"foreshortening", "the axial (foreshortening) displacement u, u*, u** (O(eps^2))"},
                 scale_symbols({"u", "u_d", "u_dd"})});
    v.push_back({{"cg", "the center-of-mass offset x_I (O(eps^2))"}, scale_symbols({"x_I"})});
    v.push_back({{"section_inertia", "the section mass moments of inertia I_m2, I_m3 (O(eps^2))"},
                 scale_symbols({"I_m2", "I_m3"})});
    v.push_back({{"pitch_trig", "sin, cos theta_G beyond theta_G, 1 (the pitch angle's trigonometry)"},
                 trig_beyond_small_angle(S("theta_G"))});
  } else if (implicit_name == "aero_unsteady" || implicit_name == "aero_quasisteady") {
    v.push_back({{"drag", "the profile drag C_d0/a (O(eps^3/2))"}, scale_symbols({"CD0_a"})});
    v.push_back({{"apparent_mass", "the noncirculatory (apparent-mass) loads L_nc, M_nc (k_nc)"},
                 scale_symbols({"k_nc"})});
    v.push_back({{"incidence_trig",
                  "sin, cos (theta_G + phi) of 4.31-4.32 beyond theta_G + phi, 1 (the incidence's trigonometry)"},
                 trig_beyond_small_angle(S("theta_G") + S("phi"))});
    v.push_back({{"torsion_trig", "sin, cos phi of 4.13 (velocities in the twisted frame) beyond phi, 1"},
                 trig_beyond_small_angle(S("phi"))});
  }
  return v;
}

ex mark(const ex& e, const GiNaC::exmap& m) { return m.empty() ? e : e.subs(m, GiNaC::subs_options::no_pattern); }

}  // namespace

std::vector<RestoreGroup> restore_groups(const std::string& implicit_name) {
  std::vector<RestoreGroup> v;
  for (const auto& gm : group_marks(implicit_name)) v.push_back(gm.group);
  if (!v.empty()) {
    v.push_back({"all", "every group of this kernel at once"});
    v.push_back({"other", "the dropped terms that no group of this kernel contains"});
  }
  return v;
}

std::vector<Program> restored_ordered_programs(const Program& implicit, std::vector<std::string>* log) {
  const auto gms = group_marks(implicit.name);
  std::vector<Program> out;
  if (gms.empty()) return out;
  const std::size_t n = gms.size();
  // One mark symbol per group (order 0: unknown to the registry, the engine gives it order 0).
  std::vector<GiNaC::symbol> g;
  for (std::size_t i = 0; i < n; ++i) g.emplace_back("g_restore_" + gms[i].group.name);
  GiNaC::exmap all_marks;
  for (std::size_t i = 0; i < n; ++i)
    for (const auto& [k, v] : gms[i].marks(g[i])) {
      if (all_marks.count(k)) throw std::logic_error("restore: " + implicit.name + ": two groups mark the same quantity");
      all_marks[k] = v;
    }
  // K(g_1 .. g_n): the kept part of the marked outputs, from the form the consistent kernel orders.
  const Program base = with_sign_factored(implicit);
  std::vector<Stage> marked_stages = base.stages;
  for (auto& st : marked_stages) st.expr = mark(st.expr, all_marks);
  std::vector<ex> es;
  for (const auto& o : base.outputs) es.push_back(mark(o.expr, all_marks));
  const auto tr = OrderingEngine(OrderingRule{}).truncate_all(es, marked_stages);

  const std::vector<RestoreGroup> groups = restore_groups(implicit.name);
  for (std::size_t gi = 0; gi < groups.size(); ++gi) {
    const RestoreGroup& grp = groups[gi];
    const bool named = gi < n, other = grp.name == "other";
    Program p;
    p.name = implicit.name + "_ordered_restore_" + grp.name;
    p.inputs = implicit.inputs;
    p.jac_inputs = implicit.jac_inputs;
    p.with_jacobian = implicit.with_jacobian;
    const std::string rest =
        implicit.description.substr(implicit.description.rfind("implicit ", 0) == 0 ? 9 : 0);
    p.description = "ordered (consistent), dropped terms restored (docs/ordering.md 6.5) of: " + grp.description +
                    "; " + rest;
    p.derivation = "hhc::derive::restored_ordered_programs(" + implicit.derivation + ")";
    // The marks at 0 (the group removed): g_i = 0 for the restored groups, 1 for the others.
    GiNaC::exmap at0, at1;
    for (std::size_t i = 0; i < n; ++i) {
      at0[g[i]] = (named && i != gi) ? 1 : 0;
      at1[g[i]] = 1;
    }
    // f(1): the implicit stages as they are; f(0): copies of the stages the group changes.
    GiNaC::exmap zero_marks;  // the group's quantities at g = 0 (implicit form, not sign-factored)
    for (std::size_t i = 0; i < n; ++i)
      if (!named || i == gi)
        for (const auto& [k, v] : gms[i].marks(g[i])) zero_marks[k] = v.subs(GiNaC::exmap{{g[i], 0}});
    p.stages = implicit.stages;
    GiNaC::exmap rename;
    for (const auto& st : implicit.stages) {
      ex e0 = mark(st.expr, zero_marks);
      if (!rename.empty()) e0 = e0.subs(rename, GiNaC::subs_options::no_pattern);
      if (e0.is_equal(st.expr)) continue;
      rename[st.sym] = p.let(st.name + "__" + grp.name, e0, st.eqn + ", without the group");
    }
    auto f0 = [&](const ex& e) {
      ex r = mark(e, zero_marks);
      return rename.empty() ? r : r.subs(rename, GiNaC::subs_options::no_pattern);
    };
    // Signs (csgn) of the kept part become piecewise-constant stages, as in ordered_program.
    std::vector<ex> kept(tr.size());
    for (std::size_t o = 0; o < tr.size(); ++o) {
      const ex K0 = tr[o].kept.subs(at0).expand();
      kept[o] = other ? (tr[o].kept.subs(at1) - K0).expand() : K0;
    }
    GiNaC::exmap signs;
    int n_signs = 0;
    for (const auto& k : kept)
      for (GiNaC::const_preorder_iterator it = k.preorder_begin(); it != k.preorder_end(); ++it) {
        if (!GiNaC::is_a<GiNaC::function>(*it) || GiNaC::ex_to<GiNaC::function>(*it).get_name() != "csgn") continue;
        if (signs.count(*it)) continue;
        const std::string nm = "sgn" + std::to_string(n_signs++) + "_" + p.name;
        signs[*it] = p.let(nm, *it, "sign of U_y'' at leading order (4.31)");
        p.zero_gradient_stages.push_back(nm);
      }
    GiNaC::lst vars;
    for (const auto& nm : p.inputs) vars.append(S(nm));
    std::size_t n_terms = 0;
    for (std::size_t o = 0; o < tr.size(); ++o) {
      const auto& io = implicit.outputs[o];
      ex k = signs.empty() ? kept[o] : kept[o].subs(signs);
      n_terms += count_terms(k);
      k = k.collect(vars, false);
      // restore GROUP / all: K(0) + f(1) - f(0); other: K(1) - K(0) + f(0) (all groups at 0).
      const ex e = other ? k + f0(io.expr) : k + io.expr - f0(io.expr);
      p.output(io.name, e, io.eqn + ", ordered (4.2), " + grp.name + " restored (6.5)", io.description);
    }
    if (log) {
      std::ostringstream line;
      line << p.name << ": " << grp.description << "; " << rename.size() << " stages copied without the group, "
           << n_terms << " kept terms " << (other ? "in the groups" : "outside the group" + std::string(named ? "" : "s"));
      log->push_back(line.str());
    }
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace hhc::derive
