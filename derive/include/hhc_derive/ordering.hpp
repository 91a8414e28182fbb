// The ordering scheme of the report (section 4.3.3, Eqn 4.2), as a truncation engine.
//
// Every registry symbol x carries its order of magnitude eps^order(x). Substituting
// x -> t^(2 order(x)) x with t = eps^(1/2) (all orders are multiples of 1/2, so every exponent of t
// is an integer) turns an expression into a Laurent series in t. The engine computes that series
// (truncated power-series arithmetic over the expression DAG: sums, products, integer and
// fractional powers, and any differentiable function by its Taylor series about the O(1) part of
// its argument), finds the leading power t^L of the expression and keeps the terms t^L .. t^(L+3),
// i.e. it drops every term of relative order eps^2 and higher (Eqn 4.2: O(1) + O(eps^2) = O(1),
// applied relative to the leading order of the expression). Setting t = 1 gives the ordered form.
// The dropped terms are reported order by order up to a horizon (docs/ordering.md).
#pragma once

#include <ginac/ginac.h>

#include <string>
#include <utility>
#include <vector>

#include "hhc_derive/program.hpp"

namespace hhc::derive {

struct OrderingRule {
  // Terms of relative order eps^cutoff and higher are dropped (Eqn 4.2: cutoff 2).
  GiNaC::numeric relative_cutoff = 2;
  // Report the dropped terms up to relative order eps^(cutoff + report_extra) (exclusive).
  GiNaC::numeric report_extra = 1;
  // Subexpressions treated as atoms with a given order before expansion (e.g. the report keeps
  // sin(theta_G) ~ eps^1/2 and cos(theta_G) ~ 1 unexpanded in its inertia loads 5.29-5.34).
  std::vector<std::pair<GiNaC::ex, GiNaC::numeric>> atoms;
  // Orders overriding the registry's (name -> order), for experiments and tests.
  std::vector<std::pair<std::string, GiNaC::numeric>> order_overrides;
};

// One order of an expression: eps^order * terms.
struct OrderSlice {
  GiNaC::numeric order;
  GiNaC::ex terms;
};

struct Truncation {
  bool zero = false;            // the expression vanishes to the computed order
  GiNaC::numeric leading;       // order of the leading part (eps^leading)
  GiNaC::ex kept;               // the ordered form (sum of kept slices, t = 1)
  std::vector<OrderSlice> kept_slices;
  std::vector<OrderSlice> dropped_slices;  // from leading + cutoff up to the horizon (exclusive)
  GiNaC::numeric horizon;       // dropped terms of order >= horizon are not listed
  bool complete = false;        // true when the expansion is finite (a polynomial in t): nothing
                                // beyond the horizon was dropped
};

class OrderingEngine {
 public:
  explicit OrderingEngine(OrderingRule rule = {});
  // Truncate e (in registry symbols and the symbols of `stages`, which are inlined through their
  // series). Throws std::runtime_error if the leading order cannot be found below eps^12.
  Truncation truncate(const GiNaC::ex& e, const std::vector<Stage>& stages = {}) const;
  // The order of magnitude (leading power) of e alone.
  GiNaC::numeric order_of(const GiNaC::ex& e, const std::vector<Stage>& stages = {}) const;
  // Several expressions sharing one series cache (the outputs of a program).
  std::vector<Truncation> truncate_all(const std::vector<GiNaC::ex>& es,
                                       const std::vector<Stage>& stages = {}) const;
  const OrderingRule& rule() const { return rule_; }

 private:
  OrderingRule rule_;
};

// The implicit program with the report's small-angle reduction of 4.29-4.33 to 4.50-4.52 applied
// (not yet ordered): what report_ordered_program orders, for aero_* programs.
Program report_small_angle_program(const Program& implicit);

// Count the additive terms of an expanded expression (for the dropped-term reports).
std::size_t count_terms(const GiNaC::ex& e);

// The ordered variants of the kernels (docs/ordering.md). Same inputs, packing and Jacobian
// columns as the implicit kernel `implicit.name`, outputs truncated by the rule; the name gets the
// suffix "_ordered". The Jacobian is the derivative of the ordered outputs (build_jacobian).
// `log`, when not null, receives one line per output: leading order and dropped-term counts.
Program ordered_program(const Program& implicit, const std::string& suffix, const OrderingRule& rule,
                        std::vector<std::string>* log = nullptr);

// "consistent": the rule applied uniformly to the implicit forms (aero_*_ordered, inertia_ordered).
Program consistent_ordered_program(const Program& implicit, std::vector<std::string>* log = nullptr);
// "report": the report's own steps (aero_*_ordered_report, inertia_ordered_report):
//  aero: the small-angle reduction of 4.29-4.33 to 4.50-4.52 (drops relative-O(eps) terms because
//        theta_G is O(eps^1/2)), then the rule; inertia: sin(theta_G), cos(theta_G) kept as atoms
//        of order eps^1/2 and 1 (as printed in 5.29-5.34), then the rule.
Program report_ordered_program(const Program& implicit, std::vector<std::string>* log = nullptr);
// The same with a given rule (e.g. order overrides: the comparison with the printed equations
// tests the rule the report followed, docs/ordering.md).
Program report_ordered_program(const Program& implicit, const OrderingRule& rule,
                               std::vector<std::string>* log = nullptr);

}  // namespace hhc::derive

namespace hhc::derive {

// The restore kernels (docs/ordering.md section 6.5): the consistent ordered kernel with one group
// of its dropped terms restored exactly, for the attribution of the ordered-vs-implicit difference
// by physical origin. A group is marked in the implicit program by a symbol g of order 0 (x -> g x
// for the group's symbols, or f(a) -> its small-angle part + g (f(a) - small-angle part) for the
// trigonometric groups). With f(g) the marked outputs and K(g) the kept part of their series
// (relative to the leading order of the unmarked outputs, so K(1) is the ordered kernel):
//   restore GROUP:  K(0) + f(1) - f(0)      (every term of the group exact, every other ordered)
//   restore "all":  the same with every group of the kernel marked by one g
//   restore "other": K(1) + f(0) - K(0)     (all groups marked: the dropped terms of no group)
// so that restore_all + restore_other - ordered = implicit (an identity the tests check).
struct RestoreGroup {
  std::string name;         // kernel suffix: NAME_ordered_restore_<name>
  std::string description;  // what the group's terms are
};
// The groups of one implicit kernel (inertia, aero_unsteady, aero_quasisteady; empty for others),
// in kernel order, "all" and "other" last.
std::vector<RestoreGroup> restore_groups(const std::string& implicit_name);
// Every restore kernel of one implicit kernel, in the order of restore_groups (one series
// expansion shared by all). Same inputs, packing, outputs and Jacobian columns as `implicit`.
std::vector<Program> restored_ordered_programs(const Program& implicit, std::vector<std::string>* log = nullptr);

}  // namespace hhc::derive
