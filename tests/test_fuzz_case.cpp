// Structure-aware fuzzing of the case-file parser (docs/fuzzing.md).
//
// Each of the six valid rotors in cases/ is parsed into a toml::table; a deterministic generator
// (seeded mt19937_64) applies one to three mutations to it -- drop a key or a whole table, rename a
// key, retype a value, out-of-range / NaN / inf / huge / tiny numbers, spanwise distributions with
// bad arrays, enum strings, unknown and misplaced keys -- or damages the serialized text (duplicate
// tables and keys, truncation, byte flips). The text goes to hhc::parse_case and, when it loads, to
// the steps `hhcsim modes` takes next (frequency tuning, rotating modes). The outcome must be clean:
//   * it loads, and every value of the Case (and of the tuned blade and its modes) is finite and in
//     the documented range (docs/cases.md); mutations that are invalid by construction (NaN, a value
//     outside the documented range, a wrong type, an unknown key) must not load; or
//   * it throws hhc::InputError whose message names the file, a key related to the mutated one (that
//     key, its table, a key of the same table, or a documented cross-key dependency listed below)
//     and what was expected.
// Any other exception type, an accepted NaN or out-of-range value, or an unrelated key is a failure.
//
// HHC_FUZZ_ITERATIONS and HHC_FUZZ_SEED override the defaults (20000, 20261215); ctest's "long"
// label runs 60000 mutations of another seed (tests/cli/fuzz.cmake).
#include <gtest/gtest.h>
#include "../runtime/src/case/toml_checked.hpp"  // toml++ through hhc's checked include

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "hhc/constants.hpp"
#include "hhc/analysis/rotor_analysis.hpp"
#include "hhc/case.hpp"
#include "hhc/structure/modes.hpp"

using namespace hhc;

namespace {

using hhc::kDeg;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
const char* kFile = "fuzz_case.toml";

using Path = std::vector<std::string>;

std::string join(const Path& p) {
  std::string s;
  for (const auto& k : p) s += (s.empty() ? "" : ".") + k;
  return s;
}

bool starts_with(const std::string& s, const std::string& prefix) { return s.compare(0, prefix.size(), prefix) == 0; }

// key is `prefix` or inside it
bool within(const std::string& key, const std::string& prefix) {
  return prefix.empty() || key == prefix || starts_with(key, prefix + ".");
}

std::string parent_of(const std::string& key) {
  const auto p = key.rfind('.');
  return p == std::string::npos ? std::string() : key.substr(0, p);
}

std::string last_of(const std::string& key) {
  const auto p = key.rfind('.');
  return p == std::string::npos ? key : key.substr(p + 1);
}

// ------------------------------------------------------------------------------------------------
// The documented ranges (docs/cases.md; runtime/src/case/case.cpp enforces them). A numeric key
// with a spec gets out-of-range mutations that must be rejected.
struct Spec {
  enum Kind { positive, nonnegative, range, half_open, open, integer, any } kind;
  double lo = 0.0, hi = 0.0;  // range: [lo, hi]; half_open: [lo, hi); open: (lo, hi); integer: [lo, hi]
};

std::optional<Spec> spec_of(const std::string& key, bool dimensional) {
  static const std::map<std::string, Spec> specs = {
      {"rotor.blades", {Spec::integer, 1, 12}},
      {"rotor.lock_number", {Spec::positive}},
      {"rotor.solidity", {Spec::open, 0.0, 1.0}},
      {"rotor.lift_curve_slope", {Spec::positive}},
      {"rotor.cd0", {Spec::nonnegative}},
      {"rotor.weight_coefficient", {Spec::nonnegative}},
      {"rotor.fuselage_drag_area", {Spec::nonnegative}},
      {"rotor.fuselage_offset", {Spec::any}},
      {"rotor.radius", {Spec::positive}},
      {"rotor.rpm", {Spec::positive}},
      {"rotor.gross_weight", {Spec::positive}},
      {"rotor.flat_plate_area", {Spec::nonnegative}},
      {"rotor.air_density", {Spec::positive}},
      {"blade.chord", {Spec::positive}},
      {"blade.elastic_axis_chord_fraction", {Spec::range, 0.0, 1.0}},
      {"blade.precone_deg", {Spec::range, -10.0, 10.0}},
      {"blade.twist_deg", {Spec::range, -45.0, 45.0}},
      {"blade.reference_mass", {Spec::positive}},
      {"blade.frequency_targets.lag", {Spec::open, 0.0, 50.0}},
      {"blade.frequency_targets.flap", {Spec::open, 0.0, 50.0}},
      {"blade.frequency_targets.torsion", {Spec::open, 0.0, 50.0}},
      {"blade.frequency_targets.tuned_at_root_offset", {Spec::half_open, 0.0, 1.0}},
      {"blade.properties.mass", {Spec::positive}},
      {"blade.properties.lag_stiffness", {Spec::positive}},
      {"blade.properties.flap_stiffness", {Spec::positive}},
      {"blade.properties.torsion_stiffness", {Spec::positive}},
      {"blade.properties.km2", {Spec::nonnegative}},
      {"blade.properties.km3", {Spec::nonnegative}},
      {"blade.damping.lag", {Spec::nonnegative}},
      {"blade.damping.flap", {Spec::nonnegative}},
      {"blade.damping.torsion", {Spec::nonnegative}},
      {"blade.root.flap_hinge.spring", {Spec::nonnegative}},
      {"blade.root.flap_hinge.damper", {Spec::nonnegative}},
      {"blade.root.lag_hinge.spring", {Spec::nonnegative}},
      {"blade.root.lag_hinge.damper", {Spec::nonnegative}},
      {"blade.root.pitch.spring", {Spec::positive}},
      {"blade.root.pitch.damper", {Spec::nonnegative}},
      {"modes.collective_deg", {Spec::range, -30.0, 30.0}},
      {"discretization.elements", {Spec::integer, 2, 200}},
      {"discretization.harmonics", {Spec::integer, 1, 50}},
  };
  if (key == "blade.root_offset") {
    if (dimensional) return Spec{Spec::nonnegative};  // and below R/2: not a fixed bound
    return Spec{Spec::half_open, 0.0, 1.0};
  }
  const auto it = specs.find(key);
  if (it == specs.end()) return std::nullopt;
  return it->second;
}

// ------------------------------------------------------------------------------------------------
// Documented cross-key dependencies: a mutation of `from` may legitimately surface as an error at a
// key within `to` (the first key the parser or the frequency tuning finds wrong).
struct Dependency {
  const char* from;
  const char* to;
  const char* why;
};
const Dependency kDependencies[] = {
    {"units", "", "the unit system changes which keys exist and what every number means"},
    {"blade.frequency_targets", "blade.properties", "a target replaces the matching stiffness"},
    {"blade.frequency_targets", "blade.root", "a hinge/pitch-spring target replaces the spring"},
    {"blade.properties", "blade.frequency_targets", "the blade sets which targets are reachable"},
    {"blade.root", "blade.frequency_targets", "hinge and pitch springs set which targets are reachable"},
    {"blade.root_offset", "blade.frequency_targets", "the offset sets which targets are reachable"},
    {"blade.twist_deg", "blade.frequency_targets", "coupled targets: the collective at 3/4 radius"},
    {"blade.chord", "blade.frequency_targets", "dimensional cases: chord in inches (no effect otherwise)"},
    {"rotor", "blade.frequency_targets", "dimensional cases: R and rpm set the nondimensional blade"},
    {"rotor", "blade.root_offset", "dimensional cases: the root offset must stay below R/2"},
    {"rotor", "blade.properties", "dimensional cases: R and rpm scale the stiffnesses and offsets"},
    {"rotor.radius", "blade.properties", "dimensional cases: offsets within the chord (in)"},
    {"blade.reference_mass", "blade.frequency_targets", "m0 scales the nondimensional blade"},
    {"blade.reference_mass", "blade.properties", "m0 scales the nondimensional blade"},
    {"modes", "blade.frequency_targets", "coupled targets are tuned at the case's collective"},
    {"discretization.elements", "blade.frequency_targets", "targets are tuned with the case's elements"},
    {"discretization.elements", "discretization.modes", "at most 6 modes per element"},
    {"blade.chord", "blade.properties", "cg and ac offsets must stay within the chord"},
    {"blade.elastic_axis_chord_fraction", "blade.properties", "cg and ac offsets must stay within the chord"},
    {"blade.root_offset", "blade.properties", "cg and ac offsets within c/l = c/R (1 + e1/l)"},
    {"blade.frequency_targets", "blade.frequency_targets", "kind, tune and root type interact"},
    // The structure's accepted range (uncoupled fundamentals at most 50 /rev) names the stiffness or
    // target of the motion; springs, offset, elements and units move those fundamentals.
    {"blade.root", "blade.properties", "the pitch spring sets the torsion fundamental's cap"},
    {"discretization.elements", "blade.properties", "the fundamentals are computed with the case's elements"},
    {"blade.properties", "blade.frequency_targets", "inertia sets the tuned fundamental's cap"},
};

// Does an error at `ek` name the mutation of `mk`?
bool names_mutation(const std::string& ek, const std::string& mk) {
  if (within(ek, mk) || within(mk, ek)) return true;               // the key, a key inside it, its table
  if (!mk.empty() && parent_of(ek) == parent_of(mk)) return true;  // a key of the same table
  for (const auto& d : kDependencies) {
    if (within(mk, d.from) && within(ek, d.to)) return true;
  }
  return false;
}

// ------------------------------------------------------------------------------------------------
// Oracle for an accepted case: finite values in the documented ranges.
struct Problems {
  std::vector<std::string> list;
  void check(bool ok, const std::string& what) {
    if (!ok) list.push_back(what);
  }
  void finite(double v, const std::string& what) { check(std::isfinite(v), what + " not finite"); }
};

void check_distribution(Problems& pr, const Distribution& d, const std::string& name, double lower, bool strict) {
  pr.check(!d.x.empty() && d.x.size() == d.value.size(), name + ": x/value sizes");
  if (d.x.empty() || d.x.size() != d.value.size()) return;
  if (d.x.size() > 1) {
    pr.check(d.x.front() == 0.0 || std::abs(d.x.front()) <= 1e-12, name + ": first station 0");
    pr.check(std::abs(d.x.back() - 1.0) <= 1e-12, name + ": last station 1");
    for (std::size_t i = 1; i < d.x.size(); ++i) pr.check(d.x[i] > d.x[i - 1], name + ": increasing stations");
  }
  for (double x : d.x) pr.finite(x, name + ".x");
  for (double v : d.value) {
    pr.finite(v, name + " value");
    if (std::isfinite(lower)) pr.check(strict ? v > lower : v >= lower, name + " value " + std::to_string(v) + " out of range");
  }
}

void check_blade(Problems& pr, const Blade& b, const std::string& tag) {
  pr.finite(b.root_offset, tag + "root_offset");
  pr.check(b.root_offset >= 0.0 && b.root_offset < 1.0, tag + "root_offset in [0,1)");
  pr.check(std::isfinite(b.chord_over_R) && b.chord_over_R > 0.0, tag + "chord > 0");
  pr.check(b.elastic_axis_chord_fraction >= 0.0 && b.elastic_axis_chord_fraction <= 1.0, tag + "EA fraction");
  pr.check(std::abs(b.precone) <= 10.0 * kDeg + 1e-15, tag + "precone");
  pr.check(std::abs(b.twist) <= 45.0 * kDeg + 1e-15, tag + "twist");
  const BladeProperties& p = b.properties;
  check_distribution(pr, p.mass, tag + "mass", 0.0, true);
  check_distribution(pr, p.lag_stiffness, tag + "lag_stiffness", 0.0, true);
  check_distribution(pr, p.flap_stiffness, tag + "flap_stiffness", 0.0, true);
  check_distribution(pr, p.torsion_stiffness, tag + "torsion_stiffness", 0.0, true);
  check_distribution(pr, p.km2, tag + "km2", 0.0, false);
  check_distribution(pr, p.km3, tag + "km3", 0.0, false);
  // magnitudes in the report's units (docs/cases.md, "Ranges")
  for (double v : p.mass.value) pr.check(v >= 1e-6 && v <= 1e6, tag + "m/m0 in [1e-6, 1e6]");
  for (const auto* d : {&p.lag_stiffness, &p.flap_stiffness, &p.torsion_stiffness}) {
    for (double v : d->value) pr.check(v >= 1e-8 && v <= 1e12, tag + "stiffness in [1e-8, 1e12]");
  }
  const double chord_over_l = b.chord_over_R * (1.0 + b.root_offset);
  for (const auto* d : {&p.km2, &p.km3}) {
    for (double v : d->value) pr.check(v <= chord_over_l * (1.0 + 1e-9), tag + "radius of gyration within the chord");
  }
  check_distribution(pr, p.cg_offset, tag + "cg_offset", -kInf, false);
  check_distribution(pr, p.ac_offset, tag + "ac_offset", -kInf, false);
  for (double v : {b.damping_lag, b.damping_flap, b.damping_torsion, b.root.flap_hinge.spring, b.root.flap_hinge.damper,
                   b.root.lag_hinge.spring, b.root.lag_hinge.damper, b.root.pitch_damper}) {
    pr.check(std::isfinite(v) && v >= 0.0 && v <= 1e12, tag + "damping/hinge value " + std::to_string(v) + " not in [0, 1e12]");
  }
  if (b.root.pitch_spring) pr.check(std::isfinite(*b.root.pitch_spring) && *b.root.pitch_spring > 0.0, tag + "pitch spring > 0");
  if (b.root.type == RootType::hingeless) {
    pr.check(b.root.flap_hinge.spring == 0.0 && b.root.lag_hinge.spring == 0.0 && b.root.flap_hinge.damper == 0.0 &&
                 b.root.lag_hinge.damper == 0.0,
             tag + "hinge restraint on a hingeless blade");
  }
}

std::vector<std::string> check_case(const Case& c) {
  Problems pr;
  pr.check(c.rotor.blades >= 1 && c.rotor.blades <= 12, "blades in [1,12]");
  pr.check(std::isfinite(c.rotor.lock_number) && c.rotor.lock_number > 0.0, "lock_number > 0");
  pr.check(std::isfinite(c.rotor.solidity) && c.rotor.solidity > 0.0 && c.rotor.solidity < 1.0, "solidity in (0,1)");
  pr.check(std::isfinite(c.rotor.lift_curve_slope) && c.rotor.lift_curve_slope > 0.0, "lift_curve_slope > 0");
  pr.check(std::isfinite(c.rotor.cd0) && c.rotor.cd0 >= 0.0, "cd0 >= 0");
  pr.check(std::isfinite(c.rotor.weight_coefficient) && c.rotor.weight_coefficient >= 0.0, "C_W >= 0");
  pr.check(std::isfinite(c.rotor.fuselage_drag_area) && c.rotor.fuselage_drag_area >= 0.0, "f/A >= 0");
  pr.finite(c.rotor.fuselage_offset, "h/R");
  check_blade(pr, c.blade, "");
  for (const auto* t : {&c.targets.lag, &c.targets.flap, &c.targets.torsion}) {
    if (*t) pr.check((*t)->per_rev > 0.0 && (*t)->per_rev < 50.0, "target in (0, 50)");
  }
  if (c.targets.tuned_at_root_offset) {
    pr.check(*c.targets.tuned_at_root_offset >= 0.0 && *c.targets.tuned_at_root_offset < 1.0, "tuned_at_root_offset");
  }
  const Discretization& d = c.discretization;
  pr.check(d.elements >= 2 && d.elements <= 200, "elements in [2,200]");
  pr.check(d.modes >= 1 && d.modes <= 6 * d.elements, "modes in [1, 6E]");
  pr.check(d.harmonics >= 1 && d.harmonics <= 50, "harmonics in [1,50]");
  pr.check(std::isfinite(c.collective) && std::abs(c.collective) <= 30.0 * kDeg + 45.0 * kDeg, "collective");
  if (c.scales.dimensional) {
    for (double v : {c.scales.radius_in, c.scales.elastic_length_in, c.scales.m0_lbf_s2_per_in2, c.scales.omega_rad_s}) {
      pr.check(std::isfinite(v) && v > 0.0, "reference scale not finite and > 0");
    }
  }
  return pr.list;
}

// ------------------------------------------------------------------------------------------------
// Mutations.
enum class Kind {
  drop_key,
  drop_table,
  rename_key,
  rename_to_sibling,
  retype,
  out_of_range,
  in_range_edge,
  nonfinite,
  huge_tiny,
  bad_distribution,
  good_distribution,
  enum_string,
  unknown_key,
  misplaced_key,
  integer_edge,
  add_optional,
  text_duplicate_table,
  text_duplicate_key,
  text_truncate,
  text_byte,
  count
};

const char* kind_name(Kind k) {
  static const char* names[] = {"drop_key",       "drop_table",         "rename_key",         "rename_to_sibling",
                                "retype",         "out_of_range",       "in_range_edge",      "nonfinite",
                                "huge_tiny",      "bad_distribution",   "good_distribution",  "enum_string",
                                "unknown_key",    "misplaced_key",      "integer_edge",       "add_optional",       "text_duplicate_table",
                                "text_duplicate_key", "text_truncate",  "text_byte"};
  return names[static_cast<int>(k)];
}

bool is_text(Kind k) { return k >= Kind::text_duplicate_table; }

struct Mutation {
  Kind kind;
  std::string key;            // dotted path of the mutated key (rename: the old name)
  std::string key2;           // rename: the new name
  bool must_reject = false;   // invalid by construction
  std::string what;           // description
};

struct Entry {
  Path path;
  const toml::node* node;
};

void collect(const toml::table& t, Path& prefix, std::vector<Entry>& out) {
  for (const auto& [k, v] : t) {
    prefix.push_back(std::string(k.str()));
    out.push_back({prefix, &v});
    if (const auto* sub = v.as_table()) collect(*sub, prefix, out);
    prefix.pop_back();
  }
}

toml::table* table_at(toml::table& root, const Path& path, std::size_t depth) {
  toml::table* t = &root;
  for (std::size_t i = 0; i < depth; ++i) {
    auto* n = t->get(path[i]);
    t = n ? n->as_table() : nullptr;
    if (!t) return nullptr;
  }
  return t;
}

// Keys used in the six cases, per table (for renames to siblings and misplaced keys).
const std::vector<std::string> kAllKeys = {
    "title", "units", "rotor", "blades", "lock_number", "solidity", "lift_curve_slope", "cd0", "weight_coefficient",
    "fuselage_drag_area", "fuselage_offset", "radius", "rpm", "gross_weight", "flat_plate_area", "air_density",
    "blade", "chord", "root_offset", "precone_deg", "twist_deg", "elastic_axis_chord_fraction", "reference_mass",
    "frequency_targets", "lag", "flap", "torsion", "lag_tune", "flap_tune", "torsion_tune", "kind",
    "tuned_at_root_offset", "tuned_with_root_type", "properties", "mass", "lag_stiffness", "flap_stiffness",
    "torsion_stiffness", "km2", "km3", "cg_offset", "ac_offset", "damping", "root", "type", "flap_hinge",
    "lag_hinge", "pitch", "spring", "damper", "modes", "collective_deg", "collective_reference", "discretization",
    "elements", "harmonics", "x", "value"};

const std::vector<std::string> kEnumValues = {
    "nondimensional", "in-lbf-s", "hingeless", "articulated", "stiffness", "hinge_spring", "pitch_spring",
    "uncoupled", "coupled", "root", "three_quarter_radius", "", " hingeless", "Hingeless", "COUPLED",
    "in-lbf-s ", "teetering", "gimballed", "\xc3\xa9", "nan", "1.0"};

class Mutator {
 public:
  explicit Mutator(std::uint64_t seed) : rng_(seed) {}

  std::size_t pick(std::size_t n) { return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng_); }
  bool coin(double p = 0.5) { return std::uniform_real_distribution<double>(0.0, 1.0)(rng_) < p; }
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }

  Kind pick_kind() {
    // weights: structural mutations dominate; text-level damage ~15%
    static const std::vector<std::pair<Kind, int>> w = {
        {Kind::drop_key, 8},          {Kind::drop_table, 3},        {Kind::rename_key, 6},
        {Kind::rename_to_sibling, 3}, {Kind::retype, 10},           {Kind::out_of_range, 12},
        {Kind::in_range_edge, 6},     {Kind::nonfinite, 6},         {Kind::huge_tiny, 8},
        {Kind::bad_distribution, 8},  {Kind::good_distribution, 4}, {Kind::enum_string, 6},
        {Kind::unknown_key, 4},       {Kind::misplaced_key, 4},     {Kind::integer_edge, 4},
        {Kind::add_optional, 5},
        {Kind::text_duplicate_table, 3}, {Kind::text_duplicate_key, 3}, {Kind::text_truncate, 2},
        {Kind::text_byte, 2}};
    int total = 0;
    for (const auto& [k, n] : w) total += n;
    int r = static_cast<int>(pick(static_cast<std::size_t>(total)));
    for (const auto& [k, n] : w) {
      if (r < n) return k;
      r -= n;
    }
    return Kind::retype;
  }

  // Apply one structural mutation of kind k to doc; false if not applicable (no suitable key).
  bool mutate(toml::table& doc, Kind k, bool dimensional, Mutation& m) {
    std::vector<Entry> entries;
    Path prefix;
    collect(doc, prefix, entries);
    std::vector<Entry> cand;
    for (const auto& e : entries) {
      const bool table = e.node->is_table();
      const bool number = e.node->is_number();
      const bool str = e.node->is_string();
      const std::string key = join(e.path);
      const bool spec = spec_of(key, dimensional).has_value();
      switch (k) {
        case Kind::drop_key: case Kind::rename_key: case Kind::rename_to_sibling: case Kind::retype:
        case Kind::nonfinite: case Kind::huge_tiny:
          if (k == Kind::nonfinite || k == Kind::huge_tiny) {
            if (number) cand.push_back(e);
          } else {
            cand.push_back(e);
          }
          break;
        case Kind::drop_table: case Kind::unknown_key:
          if (table) cand.push_back(e);
          break;
        case Kind::out_of_range: case Kind::in_range_edge:
          if (spec && (number || e.node->is_table())) cand.push_back(e);
          break;
        case Kind::integer_edge:
          if (e.node->is_integer()) cand.push_back(e);
          break;
        case Kind::bad_distribution: case Kind::good_distribution:
          if (e.path.size() == 3 && e.path[0] == "blade" && e.path[1] == "properties") cand.push_back(e);
          break;
        case Kind::enum_string:
          if (str && e.path.back() != "title") cand.push_back(e);
          break;
        case Kind::misplaced_key:
          if (!table) cand.push_back(e);
          break;
        default:
          break;
      }
    }
    if (k == Kind::unknown_key) {
      // also the top level
      if (cand.empty() || coin(0.15)) cand.push_back({Path{}, &doc});
    }
    if (k == Kind::add_optional) return add_optional(doc, m);
    if (cand.empty()) return false;
    const Entry e = cand[pick(cand.size())];
    const std::string key = join(e.path);
    toml::table* parent = e.path.empty() ? nullptr : table_at(doc, e.path, e.path.size() - 1);
    const std::string leaf = e.path.empty() ? "" : e.path.back();
    // properties of the node before it is replaced
    const bool was_table = e.node->is_table(), was_number = e.node->is_number(), was_int = e.node->is_integer();
    const bool was_float = e.node->is_floating_point(), was_string = e.node->is_string();
    const std::int64_t int_value = was_int ? *e.node->value<std::int64_t>() : 0;
    const std::string num_text = number_text(*e.node);
    m.kind = k;
    m.key = key;
    switch (k) {
      case Kind::drop_key:
      case Kind::drop_table:
        parent->erase(leaf);
        m.what = "drop " + key;
        return true;
      case Kind::rename_key: {
        static const std::vector<std::string> suffix = {"_", "s", "_deg", "2", " ", "-x", "X"};
        std::string nn = coin(0.3) ? capitalize(leaf) : leaf + suffix[pick(suffix.size())];
        if (nn == leaf || parent->contains(nn)) return false;
        move_key(*parent, leaf, nn);
        m.key2 = join(Path(e.path.begin(), e.path.end() - 1)) + (e.path.size() > 1 ? "." : "") + nn;
        m.must_reject = true;  // nn is no key anywhere: unknown (finish() of every table)
        m.what = "rename " + key + " -> " + nn;
        return true;
      }
      case Kind::rename_to_sibling: {
        const std::string nn = kAllKeys[pick(kAllKeys.size())];
        if (nn == leaf || parent->contains(nn)) return false;
        move_key(*parent, leaf, nn);
        m.key2 = join(Path(e.path.begin(), e.path.end() - 1)) + (e.path.size() > 1 ? "." : "") + nn;
        m.what = "rename " + key + " -> " + nn;
        return true;
      }
      case Kind::retype: {
        const int choice = static_cast<int>(pick(7));
        // valid_alt: the new type can be valid for this key (integer for a float, float for a float...)
        bool valid_alt = false;
        std::string desc;
        switch (choice) {
          case 0:  // string
            parent->insert_or_assign(leaf, was_number ? num_text : std::string("text"));
            valid_alt = was_string;
            desc = "string";
            break;
          case 1:  // integer
            parent->insert_or_assign(leaf, static_cast<std::int64_t>(was_number ? 3 : 1));
            valid_alt = was_int || was_float;
            desc = "integer";
            break;
          case 2:  // float
            parent->insert_or_assign(leaf, was_int ? static_cast<double>(int_value) : 0.5);
            valid_alt = was_float || (was_int && !is_integer_key(key));
            desc = "float";
            break;
          case 3:  // bool
            parent->insert_or_assign(leaf, coin());
            desc = "bool";
            break;
          case 4: {  // array
            toml::array a;
            const int len = static_cast<int>(pick(4));
            for (int i = 0; i < len; ++i) {
              if (coin()) a.push_back(1.0);
              else a.push_back(static_cast<std::int64_t>(2));
            }
            parent->insert_or_assign(leaf, std::move(a));
            desc = "array";
            break;
          }
          case 5: {  // table
            toml::table t;
            if (coin()) t.insert("value", 1.0);
            parent->insert_or_assign(leaf, std::move(t));
            valid_alt = was_table;  // a table's content replaced: may still be valid (optional tables)
            desc = "table";
            break;
          }
          default:  // date
            parent->insert_or_assign(leaf, toml::date{2026, 12, 15});
            desc = "date";
            break;
        }
        m.must_reject = !valid_alt;
        m.what = "retype " + key + " -> " + desc;
        return true;
      }
      case Kind::out_of_range:
      case Kind::in_range_edge: {
        const Spec s = *spec_of(key, dimensional);
        std::optional<double> v;
        if (k == Kind::out_of_range) {
          v = outside(s);
        } else {
          v = inside_edge(s);
        }
        if (!v) return false;
        if (s.kind == Spec::integer) {
          parent->insert_or_assign(leaf, static_cast<std::int64_t>(*v));
        } else {
          parent->insert_or_assign(leaf, *v);
        }
        m.must_reject = k == Kind::out_of_range;
        m.what = fmt_value(k == Kind::out_of_range ? "out of range " : "in range edge ", key, *v);
        return true;
      }
      case Kind::nonfinite: {
        static const double vals[] = {kNaN, kInf, -kInf, -kNaN};
        const double v = vals[pick(4)];
        parent->insert_or_assign(leaf, v);
        m.must_reject = true;
        m.what = fmt_value("nonfinite ", key, v);
        return true;
      }
      case Kind::huge_tiny: {
        static const double vals[] = {1e308, -1e308, 1e300, 1e200, 1e100, 1e30, 1e-30, 1e-100, 1e-300, 5e-324,
                                      -5e-324, 1.7976931348623157e308, 2.2250738585072014e-308, 1e15, 0.0, -0.0};
        const double v = vals[pick(sizeof(vals) / sizeof(vals[0]))];
        if (was_int && coin()) {
          static const std::int64_t iv[] = {std::numeric_limits<std::int64_t>::max(),
                                            std::numeric_limits<std::int64_t>::min(), 4294967297LL, 2147483648LL,
                                            -2147483649LL, 1000000};
          const std::int64_t x = iv[pick(6)];
          parent->insert_or_assign(leaf, x);
          m.what = "huge integer " + key + " = " + std::to_string(x);
        } else {
          parent->insert_or_assign(leaf, v);
          m.what = fmt_value("huge/tiny ", key, v);
        }
        const auto s = spec_of(key, dimensional);
        if (s) {
          // a value outside the documented range (or a float for an integer key) must be rejected
          const auto* nv = parent->get(leaf);
          const double x = nv->is_integer() ? static_cast<double>(*nv->value<std::int64_t>()) : *nv->value<double>();
          m.must_reject = !in_spec(*s, x) || (s->kind == Spec::integer && !nv->is_integer());
        }
        return true;
      }
      case Kind::bad_distribution:
      case Kind::good_distribution: {
        toml::table d = k == Kind::good_distribution ? good_distribution(key) : bad_distribution(m.what);
        parent->insert_or_assign(leaf, std::move(d));
        m.must_reject = k == Kind::bad_distribution;
        if (k == Kind::good_distribution) m.what = "good distribution at " + key;
        else m.what = "bad distribution (" + m.what + ") at " + key;
        return true;
      }
      case Kind::enum_string: {
        const std::string v = kEnumValues[pick(kEnumValues.size())];
        parent->insert_or_assign(leaf, v);
        static const std::vector<std::string> valid = {"nondimensional", "in-lbf-s", "hingeless", "articulated",
                                                       "stiffness", "hinge_spring", "pitch_spring", "uncoupled",
                                                       "coupled", "root", "three_quarter_radius"};
        m.must_reject = std::find(valid.begin(), valid.end(), v) == valid.end();
        m.what = "enum " + key + " = \"" + v + "\"";
        return true;
      }
      case Kind::unknown_key: {
        toml::table* t = e.path.empty() ? &doc : const_cast<toml::table*>(e.node->as_table());
        static const std::vector<std::string> names = {"rotor_speed", "Blades", "lag_damper", "extra", "x0", "notes",
                                                       "mass_", "\"quoted\"", "with space", "d\xc3\xa9j\xc3\xa0"};
        const std::string nn = names[pick(names.size())];
        if (t->contains(nn)) return false;
        if (coin()) t->insert(nn, 1.0);
        else t->insert(nn, std::string("value"));
        m.key = (key.empty() ? "" : key + ".") + nn;
        m.must_reject = true;
        m.what = "unknown key " + m.key;
        return true;
      }
      case Kind::misplaced_key: {
        // move a value key into another table
        std::vector<Entry> tables;
        tables.push_back({Path{}, &doc});
        for (const auto& x : entries)
          if (x.node->is_table()) tables.push_back(x);
        const Entry& dst = tables[pick(tables.size())];
        toml::table* t = dst.path.empty() ? &doc : table_at(doc, dst.path, dst.path.size());
        if (t == nullptr || t == parent || t->contains(leaf)) return false;
        const toml::node* n = parent->get(leaf);
        if (n == nullptr) return false;
        copy_node(*t, leaf, *n);
        parent->erase(leaf);
        m.key2 = (dst.path.empty() ? "" : join(dst.path) + ".") + leaf;
        m.what = "move " + key + " -> " + m.key2;
        return true;
      }
      case Kind::integer_edge: {
        static const std::int64_t vals[] = {0, -1, 1, 2, 12, 13, 50, 51, 200, 201, 31, 30, 36, 37, 1000};
        const std::int64_t v = vals[pick(sizeof(vals) / sizeof(vals[0]))];
        parent->insert_or_assign(leaf, v);
        const auto s = spec_of(key, dimensional);
        if (s) m.must_reject = !in_spec(*s, static_cast<double>(v));
        m.what = "integer " + key + " = " + std::to_string(v);
        return true;
      }
      default:
        return false;
    }
  }

  // Insert a documented optional key that the case does not give (valid value, or a bad one).
  bool add_optional(toml::table& doc, Mutation& m) {
    struct Opt {
      Path table;
      const char* key;
      double good, bad;
    };
    static const std::vector<Opt> opts = {
        {{"blade"}, "reference_mass", 0.2, -0.2},
        {{"rotor"}, "air_density", 1.1e-7, 0.0},
        {{"blade", "root", "pitch"}, "spring", 0.5, -1.0},
        {{"blade", "root", "pitch"}, "damper", 0.01, -0.01},
        {{"blade", "root", "lag_hinge"}, "spring", 0.01, -0.01},
        {{"blade", "root", "flap_hinge"}, "spring", 0.01, -0.01},
        {{"blade", "frequency_targets"}, "tuned_at_root_offset", 0.0, 1.0},
        {{"blade"}, "elastic_axis_chord_fraction", 0.3, 1.5},
        {{"blade", "properties"}, "cg_offset", 0.001, 10.0},
        {{"modes"}, "collective_deg", 5.0, 45.0},
        {{"discretization"}, "modes", 4.0, 0.0},
    };
    static const std::vector<std::pair<std::string, std::string>> strings = {
        {"frequency_targets.lag_tune", "hinge_spring"}, {"frequency_targets.flap_tune", "hinge_spring"},
        {"frequency_targets.torsion_tune", "pitch_spring"}, {"frequency_targets.tuned_with_root_type", "hingeless"},
        {"frequency_targets.kind", "coupled"}, {"modes.collective_reference", "three_quarter_radius"}};
    if (coin(0.3)) {
      const auto& [where, value] = strings[pick(strings.size())];
      const std::string tbl = where.substr(0, where.find('.')), key = where.substr(where.find('.') + 1);
      Path tp = tbl == "modes" ? Path{"modes"} : Path{"blade", tbl};
      toml::table* t = table_at(doc, tp, tp.size());
      if (t == nullptr || t->contains(key)) return false;
      t->insert(key, value);
      m.kind = Kind::add_optional;
      m.key = join(tp) + "." + key;
      m.what = "add " + m.key + " = \"" + value + "\"";
      return true;
    }
    const Opt& o = opts[pick(opts.size())];
    toml::table* t = table_at(doc, o.table, o.table.size());
    if (t == nullptr) {
      // create the table (an articulated blade's pitch table, say) under an existing parent
      toml::table* parent = table_at(doc, o.table, o.table.size() - 1);
      if (parent == nullptr || parent->contains(o.table.back())) return false;
      parent->insert(o.table.back(), toml::table{});
      t = table_at(doc, o.table, o.table.size());
    }
    if (t->contains(o.key)) return false;
    const bool good = coin(0.7);
    if (std::string(o.key) == "modes") t->insert(o.key, static_cast<std::int64_t>(good ? o.good : o.bad));
    else t->insert(o.key, good ? o.good : o.bad);
    m.kind = Kind::add_optional;
    m.key = join(o.table) + "." + o.key;
    m.must_reject = !good;  // every bad value is outside its documented range
    std::ostringstream v;
    v << (good ? o.good : o.bad);
    m.what = "add " + m.key + " = " + v.str();
    return true;
  }

  // Text-level damage of serialized text; returns the mutated key (or "" if it cannot be named).
  bool mutate_text(std::string& text, Kind k, Mutation& m) {
    m.kind = k;
    std::vector<std::string> lines;
    {
      std::istringstream in(text);
      std::string l;
      while (std::getline(in, l)) lines.push_back(l);
    }
    if (lines.empty()) return false;
    std::string table;
    std::vector<std::pair<std::size_t, std::string>> headers, keys;  // line index, name (dotted)
    for (std::size_t i = 0; i < lines.size(); ++i) {
      const std::string& l = lines[i];
      if (!l.empty() && l[0] == '[') {
        table = l.substr(1, l.find(']') - 1);
        headers.push_back({i, table});
      } else if (l.find(" = ") != std::string::npos && l[0] != ' ' &&
                 std::count(l.begin(), l.end(), '[') == std::count(l.begin(), l.end(), ']') &&
                 std::count(l.begin(), l.end(), '{') == std::count(l.begin(), l.end(), '}')) {
        // a complete one-line key = value (not the first line of a multi-line array)
        keys.push_back({i, (table.empty() ? "" : table + ".") + l.substr(0, l.find(" = "))});
      }
    }
    switch (k) {
      case Kind::text_duplicate_table: {
        if (headers.empty()) return false;
        const auto& h = headers[pick(headers.size())];
        // at a statement boundary: the end, or before another table header (not inside a
        // multi-line array, where the error is about the array)
        const std::size_t at = coin() ? lines.size() : headers[pick(headers.size())].first;
        lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(at), {"[" + h.second + "]", "blades = 4"});
        m.key = h.second;
        m.must_reject = true;
        m.what = "duplicate table [" + h.second + "] at line " + std::to_string(at + 1);
        break;
      }
      case Kind::text_duplicate_key: {
        if (keys.empty()) return false;
        const auto& kk = keys[pick(keys.size())];
        lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(kk.first + 1), lines[kk.first]);
        m.key = kk.second;
        m.must_reject = true;
        m.what = "duplicate key " + kk.second;
        break;
      }
      case Kind::text_truncate: {
        const std::size_t at = pick(text.size());
        text.resize(at);
        m.key = "";
        m.what = "truncate at byte " + std::to_string(at);
        return true;
      }
      case Kind::text_byte: {
        static const char bytes[] = {'[', ']', '=', '"', '\'', '\n', '#', '\0', '\x7f', '\xff', '{', ',', '.', '-'};
        const std::size_t at = pick(text.size());
        const char b = bytes[pick(sizeof(bytes))];
        if (coin()) text[at] = b;
        else text.insert(text.begin() + static_cast<std::ptrdiff_t>(at), b);
        m.key = "";
        m.what = "byte " + std::to_string(static_cast<int>(static_cast<unsigned char>(b))) + " at " + std::to_string(at);
        return true;
      }
      default:
        return false;
    }
    text.clear();
    for (const auto& l : lines) text += l + "\n";
    return true;
  }

 private:
  static std::string capitalize(std::string s) {
    if (!s.empty()) s[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(s[0])));
    return s;
  }
  static bool is_integer_key(const std::string& key) {
    return key == "rotor.blades" || key == "discretization.elements" || key == "discretization.modes" ||
           key == "discretization.harmonics";
  }
  static std::string number_text(const toml::node& n) {
    std::ostringstream s;
    if (const auto* f = n.as_floating_point()) s << f->get();
    if (const auto* i = n.as_integer()) s << i->get();
    return s.str();
  }
  // copy by value through a fresh node of the same type
  static void copy_node(toml::table& t, const std::string& to, const toml::node& n) {
    if (const auto* sub = n.as_table()) t.insert(to, toml::table(*sub));
    else if (const auto* a = n.as_array()) t.insert(to, toml::array(*a));
    else if (const auto* f = n.as_floating_point()) t.insert(to, f->get());
    else if (const auto* i = n.as_integer()) t.insert(to, i->get());
    else if (const auto* s = n.as_string()) t.insert(to, s->get());
    else if (const auto* b = n.as_boolean()) t.insert(to, b->get());
    else t.insert(to, 0.0);
  }
  static void move_key(toml::table& t, const std::string& from, const std::string& to) {
    copy_node(t, to, *t.get(from));
    t.erase(from);
  }
  static std::string fmt_value(const std::string& what, const std::string& key, double v) {
    std::ostringstream s;
    s << what << key << " = " << v;
    return s.str();
  }
  static bool in_spec(const Spec& s, double v) {
    if (!std::isfinite(v)) return false;
    switch (s.kind) {
      case Spec::positive: return v > 0.0;
      case Spec::nonnegative: return v >= 0.0;
      case Spec::range: case Spec::integer: return v >= s.lo && v <= s.hi;
      case Spec::half_open: return v >= s.lo && v < s.hi;
      case Spec::open: return v > s.lo && v < s.hi;
      case Spec::any: return true;
    }
    return true;
  }
  std::optional<double> outside(const Spec& s) {
    const double eps = coin() ? 1e-9 : uniform(0.01, 10.0);
    switch (s.kind) {
      case Spec::positive: return coin(0.4) ? 0.0 : -eps * (coin() ? 1.0 : 1e6);
      case Spec::nonnegative: return coin(0.2) ? -5e-324 : -eps;
      case Spec::range: return coin() ? s.lo - eps * (1.0 + std::abs(s.lo)) : s.hi + eps * (1.0 + std::abs(s.hi));
      case Spec::half_open: return coin() ? s.lo - eps : s.hi + (coin() ? 0.0 : eps);
      case Spec::open: return coin() ? s.lo - (coin() ? 0.0 : eps) : s.hi + (coin() ? 0.0 : eps);
      case Spec::integer: return coin() ? s.lo - 1.0 - static_cast<double>(pick(3)) : s.hi + 1.0 + static_cast<double>(pick(3));
      case Spec::any: return std::nullopt;
    }
    return std::nullopt;
  }
  std::optional<double> inside_edge(const Spec& s) {
    switch (s.kind) {
      case Spec::positive: return coin() ? 1e-6 : 1e3;
      case Spec::nonnegative: return coin() ? 0.0 : 1e-6;
      case Spec::range: return coin() ? s.lo : s.hi;
      case Spec::half_open: return coin() ? s.lo : s.hi - 1e-9;
      case Spec::open: return coin() ? s.lo + 1e-9 : s.hi - 1e-9;
      case Spec::integer: return coin() ? s.lo : s.hi;
      case Spec::any: return coin() ? -1e3 : 1e3;
    }
    return std::nullopt;
  }
  toml::table good_distribution(const std::string& key) {
    const int n = 2 + static_cast<int>(pick(5));
    toml::array x, v;
    const bool nonneg = key.find("km") != std::string::npos;
    const bool offset = key.find("offset") != std::string::npos;
    const bool integers = coin();  // x = [0, ..., 1] with integer end stations (TOML integers)
    for (int i = 0; i < n; ++i) {
      if (integers && (i == 0 || i == n - 1)) x.push_back(static_cast<std::int64_t>(i == 0 ? 0 : 1));
      else x.push_back(static_cast<double>(i) / (n - 1));
      double val = offset ? 0.0 : (nonneg ? 0.01 : 0.5 + uniform(0.0, 1.0));
      if (i == n - 1 && coin()) val = offset ? 0.0 : 1.0;
      v.push_back(val);
    }
    toml::table t;
    t.insert("x", std::move(x));
    t.insert("value", std::move(v));
    return t;
  }
  toml::table bad_distribution(std::string& what) {
    toml::table t;
    toml::array x{0.0, 0.5, 1.0}, v{1.0, 1.0, 1.0};
    switch (pick(12)) {
      case 0: x = toml::array{}; v = toml::array{}; what = "empty arrays"; break;
      case 1: x = toml::array{0.0}; v = toml::array{1.0}; what = "one station"; break;
      case 2: v = toml::array{1.0, 1.0}; what = "length mismatch"; break;
      case 3: x = toml::array{0.0, 0.7, 0.5, 1.0}; v = toml::array{1.0, 1.0, 1.0, 1.0}; what = "decreasing x"; break;
      case 4: x = toml::array{0.1, 0.5, 1.0}; what = "first station not 0"; break;
      case 5: x = toml::array{0.0, 0.5, 0.9}; what = "last station not 1"; break;
      case 6: v = toml::array{1.0, "one", 1.0}; what = "string element"; break;
      case 7: v = toml::array{1.0, toml::array{1.0}, 1.0}; what = "nested array element"; break;
      case 8: v = toml::array{1.0, kNaN, 1.0}; what = "NaN element"; break;
      case 9: x = toml::array{0.0, 0.5, 0.5, 1.0}; v = toml::array{1.0, 1.0, 1.0, 1.0}; what = "repeated station"; break;
      case 10: t.insert("extra", 1); what = "extra key"; break;
      default: v = toml::array{1.0, true, 1.0}; what = "bool element"; break;
    }
    if (what != "empty arrays" || coin()) t.insert("x", std::move(x));
    t.insert("value", std::move(v));
    if (what == "empty arrays" && !t.contains("x")) what = "missing x";
    return t;
  }

  std::mt19937_64 rng_;
};

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::uint64_t env_u64(const char* name, std::uint64_t def) {
  const char* v = std::getenv(name);
  if (v == nullptr || *v == '\0') return def;
  return std::strtoull(v, nullptr, 10);
}

// The steps `hhcsim modes` takes right after loading: frequency tuning, the rotating modes and
// the uncoupled fundamentals at the case's discretization (skipped when expensive).
// Only called for cases with at most kTuneMaxElements elements (the cost grows as E^3).
constexpr int kTuneMaxElements = 10;
std::vector<std::string> check_after_load(const Case& c) {
  Problems pr;
  const analysis::RotorAnalysis rotor(c);
  const Blade& blade = rotor.blade();
  check_blade(pr, blade, "tuned ");
  if (!pr.list.empty()) return pr.list;
  const int E = c.discretization.elements;
  const auto& modes = *rotor.modes(c.collective);
  for (const auto& m : modes.modes()) pr.finite(m.frequency_per_rev, "mode frequency");
  const auto unc = structure::uncoupled_fundamentals(blade, E);
  for (double f : {unc.lag, unc.flap, unc.torsion}) pr.finite(f, "uncoupled fundamental");
  return pr.list;
}

struct Stats {
  long tries = 0, accepted = 0, rejected_parse = 0, rejected_tuning = 0, failures = 0, tuned = 0;
  std::map<std::string, std::array<long, 3>> per_kind;  // tried, accepted, rejected
  std::vector<std::string> examples;
};

}  // namespace

TEST(FuzzCase, MutatedCasesLoadCleanlyOrNameTheKey) {
  const std::uint64_t iterations = env_u64("HHC_FUZZ_ITERATIONS", 20000);
  const std::uint64_t seed = env_u64("HHC_FUZZ_SEED", 20261215);
  const bool verbose = env_u64("HHC_FUZZ_VERBOSE", 0) != 0;  // one line per mutation: what, outcome
  const std::vector<std::string> names = {"soft_inplane", "stiff_inplane", "torsionally_stiff",
                                          "hingeless_offset5", "articulated_offset5", "oh6a"};
  std::vector<toml::table> bases;
  std::vector<bool> dimensional;
  for (const auto& n : names) {
    const std::string text = read_text(std::string(HHC_SOURCE_DIR) + "/cases/" + n + ".toml");
    ASSERT_FALSE(text.empty()) << n;
    bases.push_back(toml::parse(text, n));
    dimensional.push_back(bases.back()["units"].value_or(std::string()) == "in-lbf-s");
    ASSERT_NO_THROW(parse_case(text, n)) << n;  // the seeds are valid
  }
  Mutator mut(seed);
  Stats st;
  const auto t0 = std::chrono::steady_clock::now();
  // Frequency tuning costs ~ms: run it on every 8th accepted case (all of them in the long run).
  // HHC_FUZZ_TUNE_EVERY overrides it (scripts/fuzz_coverage.sh: the -O0 build is ~30x slower).
  const std::uint64_t tune_every = std::max<std::uint64_t>(1, env_u64("HHC_FUZZ_TUNE_EVERY", iterations >= 50000 ? 1 : 8));
  for (std::uint64_t it = 0; it < iterations; ++it) {
    const std::size_t ci = mut.pick(bases.size());
    toml::table doc = bases[ci];
    const int n_mut = mut.coin(0.7) ? 1 : (mut.coin(0.6) ? 2 : 3);
    std::vector<Mutation> applied;
    std::string text;
    bool text_done = false;
    for (int j = 0; j < n_mut && !text_done; ++j) {
      Kind k = mut.pick_kind();
      Mutation m;
      if (is_text(k)) {
        std::ostringstream ss;
        ss << doc;
        text = ss.str();
        if (mut.mutate_text(text, k, m)) {
          applied.push_back(m);
          text_done = true;
        }
      } else {
        // the unit system as the parser will see it
        const bool dim = doc["units"].value_or(std::string()) == "in-lbf-s";
        for (int attempt = 0; attempt < 5; ++attempt) {
          if (mut.mutate(doc, k, dim, m)) {
            // A key mutated twice: the second mutation's "invalid by construction" was judged from
            // the first one's value, not from what the key expects.
            for (const auto& prev : applied) {
              for (const std::string& ka : {prev.key, prev.key2}) {
                if (!ka.empty() && (within(m.key, ka) || within(ka, m.key))) m.must_reject = false;
              }
            }
            applied.push_back(m);
            break;
          }
        }
      }
    }
    if (applied.empty()) continue;
    if (!text_done) {
      std::ostringstream ss;
      ss << doc;
      text = ss.str();
    }
    ++st.tries;
    const std::string kname = kind_name(applied.front().kind) + std::string(applied.size() > 1 ? "+" : "");
    auto& pk = st.per_kind[kname];
    ++pk[0];
    // A mutation invalid by construction stays so unless a later one touches the same key (drops,
    // renames or resets it, or the table holding it).
    bool must_reject = false;
    for (std::size_t a = 0; a < applied.size(); ++a) {
      if (!applied[a].must_reject) continue;
      bool overridden = false;
      for (std::size_t b = a + 1; b < applied.size(); ++b) {
        for (const std::string& ka : {applied[a].key, applied[a].key2}) {
          for (const std::string& kb : {applied[b].key, applied[b].key2}) {
            if (!ka.empty() && !kb.empty() && (within(ka, kb) || within(kb, ka))) overridden = true;
          }
        }
      }
      must_reject = must_reject || !overridden;
    }
    std::string what;
    for (const auto& m : applied) what += (what.empty() ? "" : "; ") + m.what;
    std::string failure;
    std::string last_message = "accepted";
    auto check_error = [&](const InputError& e, bool tuning) {
      const std::string msg = e.what();
      last_message = msg;
      if (msg.find(kFile) == std::string::npos) failure = "message does not name the file: " + msg;
      const auto ex = msg.find("expected ");
      if (ex == std::string::npos || ex + 9 >= msg.size()) failure = "message does not say what was expected: " + msg;
      if (e.key().empty() || msg.find("'" + e.key() + "'") == std::string::npos) failure = "message does not name the key: " + msg;
      if (!failure.empty()) return;
      if (starts_with(e.key(), "(syntax at ")) {
        // TOML syntax: only text damage (or a serializer bug) may produce it
        if (!text_done) failure = "syntax error from a structural mutation: " + msg;
        if (msg.find("valid TOML") == std::string::npos) failure = "syntax error without 'valid TOML': " + msg;
        for (const auto& m : applied) {
          if (m.kind == Kind::text_duplicate_table || m.kind == Kind::text_duplicate_key) {
            if (msg.find(last_of(m.key)) == std::string::npos) failure = "syntax error does not name " + m.key + ": " + msg;
          }
        }
        return;
      }
      bool named = false;
      for (const auto& m : applied) {
        if (m.kind == Kind::text_truncate || m.kind == Kind::text_byte) named = true;  // the damaged key is unknown
        named = named || names_mutation(e.key(), m.key) || (!m.key2.empty() && names_mutation(e.key(), m.key2));
      }
      if (!named) failure = std::string(tuning ? "tuning " : "") + "error names an unrelated key: " + msg;
    };
    try {
      const Case c = parse_case(text, kFile);
      auto problems = check_case(c);
      bool tuned_rejected = false;
      if (problems.empty() && c.discretization.elements <= kTuneMaxElements &&
          ((st.accepted % static_cast<long>(tune_every)) == 0 || must_reject)) {
        ++st.tuned;
        try {
          problems = check_after_load(c);
        } catch (const InputError& e) {
          check_error(e, true);
          tuned_rejected = true;
        }
      }
      if (!problems.empty()) {
        failure = "accepted with " + problems.front();
      } else if (tuned_rejected) {
        ++st.rejected_tuning;
        ++pk[2];
      } else if (must_reject) {
        failure = "accepted input that is invalid by construction";
      } else {
        ++st.accepted;
        ++pk[1];
      }
    } catch (const InputError& e) {
      ++st.rejected_parse;
      ++pk[2];
      check_error(e, false);
    } catch (const std::exception& e) {
      failure = std::string("exception other than InputError: ") + typeid(e).name() + ": " + e.what();
    } catch (...) {
      failure = "unknown exception";
    }
    if (verbose) std::printf("%s | %s | %s\n", names[ci].c_str(), what.c_str(), last_message.c_str());
    if (!failure.empty()) {
      ++st.failures;
      if (st.examples.size() < 25) {
        st.examples.push_back("#" + std::to_string(it) + " case " + names[ci] + " [" + what + "]: " + failure);
      }
    }
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("fuzz case: seed %llu, %ld tries, %ld accepted, %ld rejected by the parser, %ld rejected by the "
              "frequency tuning, %ld failures; %ld tuned + modes; %.2f s\n",
              static_cast<unsigned long long>(seed), st.tries, st.accepted, st.rejected_parse, st.rejected_tuning,
              st.failures, st.tuned, secs);
  for (const auto& [k, v] : st.per_kind) std::printf("  %-24s tried %6ld accepted %6ld rejected %6ld\n", k.c_str(), v[0], v[1], v[2]);
  for (const auto& ex : st.examples) std::printf("  FAIL %s\n", ex.c_str());
  RecordProperty("tries", static_cast<int>(st.tries));
  RecordProperty("accepted", static_cast<int>(st.accepted));
  RecordProperty("rejected", static_cast<int>(st.rejected_parse + st.rejected_tuning));
  RecordProperty("failures", static_cast<int>(st.failures));
  EXPECT_EQ(st.failures, 0);
  // The generator must exercise every kind, each with outcomes of both signs overall.
  EXPECT_GT(st.tries, static_cast<long>(iterations * 9 / 10));
  EXPECT_GT(st.accepted, st.tries / 20);
  EXPECT_GT(st.rejected_parse, st.tries / 2);
  for (int k = 0; k < static_cast<int>(Kind::count); ++k) {
    const auto it = st.per_kind.find(kind_name(static_cast<Kind>(k)));
    ASSERT_NE(it, st.per_kind.end()) << kind_name(static_cast<Kind>(k));
    EXPECT_GT(it->second[0], 0) << kind_name(static_cast<Kind>(k));
  }
}

// The oracle itself: every check above can fail.
TEST(FuzzCase, OracleDetectsBadValuesAndUnrelatedKeys) {
  const std::string soft = read_text(std::string(HHC_SOURCE_DIR) + "/cases/soft_inplane.toml");
  Case c = parse_case(soft, kFile);
  EXPECT_TRUE(check_case(c).empty());
  Case bad = c;
  bad.rotor.lock_number = kNaN;
  EXPECT_FALSE(check_case(bad).empty());
  bad = c;
  bad.blade.properties.mass = Distribution{{0.0, 1.0}, {1.0, 0.0}};
  EXPECT_FALSE(check_case(bad).empty());
  bad = c;
  bad.discretization.modes = 6 * bad.discretization.elements + 1;
  EXPECT_FALSE(check_case(bad).empty());
  EXPECT_TRUE(names_mutation("blade.properties.mass", "blade.properties.mass"));
  EXPECT_TRUE(names_mutation("blade.properties.mass", "blade.properties.mass.x"));
  EXPECT_TRUE(names_mutation("blade.properties", "blade.properties.mass"));
  EXPECT_TRUE(names_mutation("blade.frequency_targets.lag", "blade.properties.km2"));
  EXPECT_FALSE(names_mutation("rotor.blades", "blade.properties.mass"));
  EXPECT_FALSE(names_mutation("discretization.harmonics", "rotor.solidity"));
  EXPECT_FALSE(names_mutation("blade.root.type", "modes.collective_deg"));
}

// The findings of the fuzzer, fixed in runtime/src/case/case.cpp (docs/fuzzing.md), as fixed inputs.
namespace {
std::string with(std::string text, const std::string& from, const std::string& to) {
  const auto p = text.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  if (p != std::string::npos) text.replace(p, from.size(), to);
  return text;
}
void expect_rejected(const std::string& text, const std::string& key, const std::string& fragment) {
  try {
    const Case c = parse_case(text, kFile);
    ADD_FAILURE() << "accepted; expected an error at " << key;
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), key) << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}
}  // namespace

TEST(FuzzCase, FixedFindings) {
  const std::string dir = std::string(HHC_SOURCE_DIR) + "/cases/";
  const std::string soft = read_text(dir + "soft_inplane.toml");
  const std::string oh6a = read_text(dir + "oh6a.toml");
  const std::string art = read_text(dir + "articulated_offset5.toml");
  // 1. In-lbf-s numbers whose nondimensional form under/overflows were accepted with a zero stiffness.
  expect_rejected(with(oh6a, "radius = 157.98", "radius = 1e200"), "blade.properties.lag_stiffness",
                  "after the in-lbf-s conversion");
  expect_rejected(with(oh6a, "mass = 0.2011", "mass = 1e300"), "blade.properties.lag_stiffness", "in [1e-08, 1e+12]");
  // 2. Extreme magnitudes made the structural eigenproblem fail (std::runtime_error, exit 1).
  expect_rejected(with(soft, "km2 = 0.0165", "km2 = 1e200"), "blade.properties.km2", "at most the chord");
  expect_rejected(with(oh6a, "km3 = 0.25", "km3 = 1e308"), "blade.properties.km3", "at most the chord");
  expect_rejected(with(art, "spring = 0.0\ndamper = 0.0", "spring = 1e308\ndamper = 0.0"),
                  "blade.root.flap_hinge.spring", "a hinge spring");
  expect_rejected(with(art, "mass = 1.0", "mass = 5e-324"), "blade.properties.mass", "m/m0 in [1e-06, 1e+06]");
  // 3. Unclear messages.
  expect_rejected(with(soft, "torsion = 3.17", "torsion_tune = \"stiffness\""), "blade.frequency_targets.torsion_tune",
                  "a target 'torsion'");
  expect_rejected(with(soft, "[rotor]\n", "[rotor]\nradius = 100.0\n"), "rotor.radius", "units = \"in-lbf-s\"");
  expect_rejected(with(soft, "lag = 0.735\n", ""), "blade.properties.lag_stiffness", "blade.frequency_targets.lag");
  try {
    load_case(dir);
    ADD_FAILURE() << "a folder loaded as a case";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "(file)");
    EXPECT_NE(std::string(e.what()).find("not a folder"), std::string::npos) << e.what();
  }
}

// 4. A table header that does not start with a key (byte flips of the fuzzer make `[[[`, `[[=`)
// breaks a precondition of toml++ 3.3.0's parse_key(). This test compiled toml++ header-only, and
// its asserting copy of the parser replaced the shared library's: the process aborted under the
// sanitizer build (FuzzCase.MutatedCasesLoadCleanlyOrNameTheKey). Now every user of toml++ links
// the shared library (runtime/src/case/toml_checked.hpp), which reports a parse error with the line.
TEST(FuzzCase, TableHeaderWithoutAKeyIsAnInputError) {
  const std::string soft = read_text(std::string(HHC_SOURCE_DIR) + "/cases/soft_inplane.toml");
  const std::size_t rotor = soft.find("[rotor]\n");
  ASSERT_NE(rotor, std::string::npos);
  const int line = 1 + static_cast<int>(std::count(soft.begin(), soft.begin() + static_cast<std::ptrdiff_t>(rotor), '\n'));
  for (const std::string bad : {"[[[1]]]", "[[[a]]]", "[[[]]", "[[=", "[ =", "[[ ?x]]"}) {
    SCOPED_TRACE(bad);
    const std::string text = with(soft, "[rotor]\n", bad + "\n[rotor]\n");
    try {
      const Case c = parse_case(text, kFile);
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind(kFile, 0), 0u) << what;
      EXPECT_NE(what.find("valid TOML"), std::string::npos) << what;
      EXPECT_NE(what.find("line " + std::to_string(line)), std::string::npos) << what;
    }
  }
}
