// Symbol registry of the derivation (docs/architecture.md: Data flow; Habits, item 2).
//
// Every quantity of the report's nondimensional kinematics is a named GiNaC symbol, created in
// one fixed order (the order of registry.cpp) before any derivation, so that GiNaC's canonical
// term order (which follows symbol creation) is the same in every run. Each symbol carries its
// order of magnitude in powers of eps (report section 4.3.3) and, where it varies with azimuth,
// the symbol of its azimuth derivative d/dpsi (the report's star).
#pragma once

#include <ginac/ginac.h>

#include <map>
#include <string>
#include <vector>

namespace hhc::derive {

enum class SymbolKind {
  State,      // elastic displacement, slope, curvature or a psi derivative of one (Jacobian input)
  Control,    // theta_G and its psi derivatives (Jacobian input)
  Aero,       // aerodynamic-state input such as H (Jacobian input)
  Parameter,  // station, rotor and section constants (no Jacobian)
  Azimuth,    // psi
  Intermediate  // a named intermediate of a staged derivation (never a kernel input)
};

struct SymbolInfo {
  std::string name;         // C++-safe identifier used in packing comments and JSON
  std::string description;  // what it is, with the report's notation
  GiNaC::symbol sym;
  GiNaC::numeric order;     // order of magnitude: eps^order (section 4.3.3)
  SymbolKind kind;
  std::string deriv;        // name of the symbol equal to d/dpsi of this one; "" = constant
  bool deriv_unavailable = false;  // d/dpsi is needed but not represented (third derivatives)
};

class Registry {
 public:
  // The single registry of the process: all report symbols, created once in fixed order.
  static Registry& instance();

  const GiNaC::symbol& operator()(const std::string& name) const;  // throws on unknown name
  const SymbolInfo& info(const std::string& name) const;
  const SymbolInfo* find(const GiNaC::symbol& s) const;  // nullptr if not registered
  bool has(const std::string& name) const;
  const std::vector<SymbolInfo>& all() const { return symbols_; }

  // Register a named intermediate (e.g. U_y1 for U_y') and optionally its psi derivative.
  const GiNaC::symbol& intermediate(const std::string& name, const std::string& description,
                                    const std::string& deriv = "");
  void set_deriv(const std::string& name, const std::string& deriv);
  void set_constant(const std::string& name);  // d/dpsi = 0 (e.g. section coordinates)

  // d/dpsi of an expression: sum over registered symbols s of d(expr)/ds * d(s)/dpsi, with
  // d(psi)/dpsi = 1. Throws if the expression depends on a symbol whose derivative is unavailable.
  GiNaC::ex ddpsi(const GiNaC::ex& e) const;

  // Substitution map scaling every non-intermediate symbol x by s^order(x) (the ordering test).
  GiNaC::exmap scaling(const GiNaC::symbol& s) const;

 private:
  Registry();
  const SymbolInfo& add(const std::string& name, const std::string& description,
                        GiNaC::numeric order, SymbolKind kind, const std::string& deriv = "",
                        bool deriv_unavailable = false);
  std::vector<SymbolInfo> symbols_;
  std::map<std::string, std::size_t> by_name_;
  std::map<GiNaC::ex, std::size_t, GiNaC::ex_is_less> by_symbol_;
};

// Shorthand: the registered symbol named `name`.
inline const GiNaC::symbol& S(const std::string& name) { return Registry::instance()(name); }

}  // namespace hhc::derive
