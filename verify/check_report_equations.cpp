// hhc-verify report-equations: the ordered loads against the printed 4.53-4.55 and 5.29-5.34
// (as transcribed in derive/src/report_equations.cpp), term by term (docs/architecture.md, Validation ladder, rung 4;
// docs/ordering.md "Comparison with the printed equations").
//
// Both sides are expanded into monomials of the registry symbols (sin psi, cos psi as atoms with
// cos^2 psi = 1 - sin^2 psi; for the report variant of the inertia loads, sin theta_G and
// cos theta_G as atoms as printed; otherwise every function of an O(eps^k) argument is expanded),
// each monomial with its order of magnitude. Conventions of the comparison (the report's own):
// u, u*, u** = 0 in the aerodynamic loads (section 4.3.2: "neglected in calculating the
// aerodynamic loads"), k_nc = 1, forward flow (s_rf = sign U_y'' = 1), aero_unsteady (H input).
// Each monomial of (ordered - printed) is classified:
//   dropped_by_report   in the ordered form only: a term of relative order < eps^2 the report drops
//   kept_beyond_rule    in the print only, at relative order >= eps^2: kept against Eqn 4.2
//   printed_only        in the print only, at a retained order: needs an explanation (OCR / print)
//   coefficient         in both with different coefficients: needs an explanation
// The check fails on any printed_only or coefficient monomial not in the table of known
// differences (report_equation_differences.cpp).
#include <map>
#include <sstream>

#include "checks.hpp"
#include "hhc_derive/model.hpp"
#include "hhc_derive/ordering.hpp"
#include "hhc_derive/registry.hpp"
#include "hhc_derive/report_equations.hpp"
#include "report_equation_differences.hpp"

namespace hhc::verify {

namespace {

using GiNaC::ex;
using GiNaC::numeric;

struct Mono {
  numeric coef;
  numeric order;
};
using MonoMap = std::map<ex, Mono, GiNaC::ex_is_less>;

ex psi_identity(const ex& e) {
  ex r = e.expand();
  for (int it = 0; it < 4; ++it) {
    ex n = r.subs(GiNaC::pow(GiNaC::cos(hhc::derive::S("psi")), 2) == 1 - GiNaC::pow(GiNaC::sin(hhc::derive::S("psi")), 2),
                  GiNaC::subs_options::algebraic)
               .expand();
    if ((n - r).is_zero()) break;
    r = n;
  }
  return r;
}

void split(const ex& e, const numeric& order, MonoMap& m) {
  const ex x = psi_identity(e);
  auto one = [&](const ex& t) {
    numeric c = 1;
    ex rest = 1;
    if (GiNaC::is_a<GiNaC::mul>(t)) {
      for (std::size_t i = 0; i < t.nops(); ++i) {
        if (GiNaC::is_a<numeric>(t.op(i))) c *= GiNaC::ex_to<numeric>(t.op(i));
        else rest *= t.op(i);
      }
    } else if (GiNaC::is_a<numeric>(t)) {
      c = GiNaC::ex_to<numeric>(t);
    } else {
      rest = t;
    }
    auto it = m.find(rest);
    if (it == m.end()) m[rest] = Mono{c, order};
    else it->second.coef += c;
  };
  if (x.is_zero()) return;
  if (GiNaC::is_a<GiNaC::add>(x)) {
    for (std::size_t i = 0; i < x.nops(); ++i) one(x.op(i));
  } else {
    one(x);
  }
}

// Monomials of e by order, every order up to (leading + 4) (beyond that nothing is printed).
MonoMap monomials(const ex& e, const hhc::derive::OrderingRule& base, numeric* leading) {
  hhc::derive::OrderingRule r = base;
  r.relative_cutoff = 4;
  r.report_extra = 0;
  const auto t = hhc::derive::OrderingEngine(r).truncate(e);
  MonoMap m;
  if (t.zero) return m;
  if (leading) *leading = t.leading;
  for (const auto& s : t.kept_slices) split(s.terms, s.order, m);
  for (auto it = m.begin(); it != m.end();) it = it->second.coef.is_zero() ? m.erase(it) : std::next(it);
  return m;
}

std::string str(const ex& e) {
  std::ostringstream s;
  s << e;
  return s.str();
}

}  // namespace

std::vector<Check> check_report_equations(const Options& o) {
  const auto programs = hhc::derive::all_programs();
  auto prog = [&](const std::string& n) -> const hhc::derive::Program& {
    for (const auto& p : programs)
      if (p.name == n) return p;
    throw std::runtime_error("report-equations: no program " + n);
  };
  const auto& reg = hhc::derive::Registry::instance();
  struct Eq {
    const char* eqn;
    const char* quantity;
    const char* kernel;  // implicit kernel
    int out;             // output index
  };
  const Eq eqs[] = {{"4.53", "P_za", "aero_unsteady", 2}, {"4.54", "P_ya", "aero_unsteady", 1},
                    {"4.55", "q_xa", "aero_unsteady", 3}, {"5.29", "P_xi", "inertia", 0},
                    {"5.30", "P_yi", "inertia", 1},       {"5.31", "P_zi", "inertia", 2},
                    {"5.32", "q_xi", "inertia", 3},       {"5.33", "q_yi", "inertia", 4},
                    {"5.34", "q_zi", "inertia", 5}};
  const auto aero = hhc::derive::transcribed_explicit_aero();
  const auto inertia = hhc::derive::transcribed_explicit_inertia();
  std::vector<Check> out;
  // The rule the printed equations follow (docs/ordering.md), variant "report-F": the report's
  // steps (4.50-4.52; sin, cos theta_G kept as atoms), then Eqn 4.2 with F1..F7 as units: e1
  // (which enters only as x0 + e1, i.e. in F1) and the x_A inside F4, F5, F7 counted O(1). In 4.53,
  // 4.54 (and the inertia loads) x_A appears only inside F4, F5, F7; in 4.55 it is also the moment
  // arm (x_A L_c, O(eps)), so there only e1 is counted O(1) and the printed F-internal x_A terms
  // show up as kept beyond the rule.
  hhc::derive::OrderingRule f_rule, f_rule_arm;
  f_rule.order_overrides = {{"e1", numeric(0)}, {"x_A", numeric(0)}};
  f_rule_arm.order_overrides = {{"e1", numeric(0)}};
  const hhc::derive::Program f_aero = hhc::derive::report_ordered_program(prog("aero_unsteady"), f_rule);
  const hhc::derive::Program f_aero_arm = hhc::derive::report_ordered_program(prog("aero_unsteady"), f_rule_arm);
  const hhc::derive::Program f_inertia = hhc::derive::report_ordered_program(prog("inertia"), f_rule_arm);
  for (const char* variant : {"consistent", "report", "report-F"}) {
    const bool rep = std::string(variant) != "consistent";
    const bool frule = std::string(variant) == "report-F";
    for (const auto& q : eqs) {
      const std::string kname = std::string(q.kernel) + (rep ? "_ordered_report" : "_ordered");
      if (!o.only.empty() && o.only != kname && o.only != q.kernel) continue;
      const bool is_aero = std::string(q.kernel).rfind("aero", 0) == 0;
      const bool arm = std::string(q.quantity) == "q_xa";
      const auto& p = frule ? (is_aero ? (arm ? f_aero_arm : f_aero) : f_inertia) : prog(kname);
      GiNaC::exmap conv;  // the report's conventions (file comment)
      for (const auto& st : p.stages) conv[st.sym] = 1;  // sign of U_y'': forward flow
      conv[reg("s_rf")] = 1;
      conv[reg("k_nc")] = 1;
      if (is_aero)
        for (const char* n : {"u", "u_d", "u_dd"}) conv[reg(n)] = 0;
      const ex ordered = p.outputs[static_cast<std::size_t>(q.out)].expr.subs(conv);
      const auto& tr = hhc::derive::find_transcribed(is_aero ? aero : inertia, q.quantity);
      const ex printed = tr.expr.subs(conv);
      hhc::derive::OrderingRule rule = frule ? (is_aero && !arm ? f_rule : f_rule_arm) : hhc::derive::OrderingRule{};
      if (rep && !is_aero) {
        const ex th = reg("theta_G");
        rule.atoms = {{GiNaC::sin(th), numeric(1, 2)}, {GiNaC::cos(th), numeric(0)}};
      }
      // sin^2 + cos^2 = 1 for the atoms sin(theta_G), cos(theta_G) (an identity, applied before
      // the orders are assigned).
      auto identities = [&](const ex& e) {
        if (!(rep && !is_aero)) return e;
        const ex th = reg("theta_G");
        ex r = e.expand();
        for (int it = 0; it < 8; ++it) {
          const ex n = r.subs(GiNaC::pow(GiNaC::cos(th), 2) == 1 - GiNaC::pow(GiNaC::sin(th), 2),
                              GiNaC::subs_options::algebraic)
                           .expand();
          if ((n - r).is_zero()) break;
          r = n;
        }
        return r;
      };
      numeric L = 0, Lp = 0, Lk = 0;
      const MonoMap mo = monomials(identities(ordered), rule, &L);
      const MonoMap mp = monomials(identities(printed), rule, &Lp);
      const numeric cut = L + 2;
      // ordered - printed at the retained orders (< L + 2), and the printed terms beyond them.
      ex full = 0, beyond = 0;
      int n_agree = 0, n_beyond = 0;
      std::map<std::string, int> beyond_by_order;
      for (const auto& [k, m] : mo) {
        if (m.order >= cut) continue;  // (after sin^2 + cos^2 = 1 an ordered term can move up)
        auto it = mp.find(k);
        const numeric cp = it == mp.end() ? numeric(0) : it->second.coef;
        if (cp == m.coef) ++n_agree;
        else full += (m.coef - cp) * k;
      }
      for (const auto& [k, m] : mp) {
        if (mo.count(k) && mo.at(k).order < cut) continue;
        if (m.order >= cut) {
          beyond += m.coef * k;
          ++n_beyond;
          std::ostringstream os;
          os << "eps^" << m.order;
          ++beyond_by_order[os.str()];
        } else {
          full -= m.coef * k;
        }
      }
      // The known differences (OCR / print errors, conventions), at the retained orders.
      const KnownReportDifference known = known_report_difference(q.eqn, variant);
      const KnownReportDifference open = open_report_difference(q.eqn, variant);
      auto retained = [&](const ex& e) {
        ex r = 0;
        for (const auto& [k, m] : monomials(identities(e.subs(conv)), rule, &Lk))
          if (m.order < cut) r += m.coef * k;
        return r;
      };
      const ex known_retained = retained(known.difference);
      const ex open_retained = retained(open.difference);
      // What remains must be terms of the ordered form alone (the report drops them although its
      // rule keeps them); anything else (a printed term, a different coefficient) is unexplained.
      const ex rest = psi_identity(full - known_retained - open_retained);
      MonoMap mr;
      split(rest, 0, mr);
      ex dropped = 0, unexplained = 0;
      int n_dropped = 0;
      std::map<std::string, int> dropped_by_order;
      for (const auto& [k, m] : mr) {
        if (m.coef.is_zero()) continue;
        auto io = mo.find(k);
        if (io != mo.end() && io->second.coef == m.coef && !mp.count(k)) {
          dropped += m.coef * k;
          ++n_dropped;
          std::ostringstream os;
          os << "eps^" << io->second.order;
          ++dropped_by_order[os.str()];
        } else {
          unexplained += m.coef * k;
        }
      }
      Check c;
      c.name = std::string("report-equations:") + q.eqn + " " + q.quantity + " (" + variant + ")";
      c.passed = unexplained.is_zero() && (open_retained.is_zero() || o.accept_open);
      c.max_relative_error = full.is_zero() && n_beyond == 0 ? 0.0 : 1.0;  // symbolic: 0 = identical
      c.extra["ordered_kernel"] = kname;
      c.extra["leading_order"] = L.to_double();
      c.extra["printed_leading_order"] = Lp.to_double();
      c.extra["monomials_ordered"] = static_cast<int>(mo.size());
      c.extra["monomials_printed"] = static_cast<int>(mp.size());
      c.extra["agree"] = n_agree;
      c.extra["dropped_by_report"] = n_dropped;
      c.extra["dropped_by_report_by_order"] = dropped_by_order;
      c.extra["kept_beyond_rule"] = n_beyond;
      c.extra["kept_beyond_rule_by_order"] = beyond_by_order;
      c.extra["explained_difference"] = str(known_retained);
      c.extra["explanation"] = known.explanation;
      c.extra["unexplained"] = str(unexplained);
      c.extra["open"] = str(open_retained);
      c.extra["open_explanation"] = open.explanation;
      c.extra["ocr_notes"] = static_cast<int>(tr.notes.size());
      if (o.terms) {
        c.extra["dropped_terms"] = str(dropped);
        c.extra["beyond_terms"] = str(beyond);
      }
      out.push_back(c);
    }
  }
  return out;
}

}  // namespace hhc::verify
