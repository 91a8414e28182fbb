// Case-file parsing (docs/cases.md). One function per TOML table; unknown keys are errors.
#include "hhc/case.hpp"

#include <fmt/format.h>
#include "toml_checked.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "hhc/constants.hpp"
#include "hhc_common/read.hpp"
#include "reader.hpp"
#include "units.hpp"

namespace hhc {

InputError::InputError(const std::string& file, const std::string& key, const std::string& expectation)
    : std::runtime_error(fmt::format("{}: key '{}': expected {}", file, key, expectation)), file_(file), key_(key) {}

double Distribution::at(double x0) const {
  if (x.size() == 1) return value[0];
  if (x0 <= x.front()) return value.front();
  if (x0 >= x.back()) return value.back();
  const auto it = std::upper_bound(x.begin(), x.end(), x0);
  const std::size_t i = static_cast<std::size_t>(it - x.begin());
  const double t = (x0 - x[i - 1]) / (x[i] - x[i - 1]);
  return value[i - 1] + t * (value[i] - value[i - 1]);
}

double Distribution::min_value() const { return *std::min_element(value.begin(), value.end()); }

void Distribution::scale(double s) {
  for (double& v : value) v *= s;
}

namespace {

using detail::TableReader;

void require(const TableReader& r, const std::string& key, bool ok, const std::string& expectation) {
  if (!ok) r.fail(key, expectation);
}

double positive(TableReader& r, const std::string& key, const std::string& meaning) {
  const double v = r.number_required(key, meaning);
  require(r, key, v > 0.0, fmt::format("a positive number ({}), got {}", meaning, v));
  return v;
}

double nonnegative_or(TableReader& r, const std::string& key, double def, const std::string& meaning) {
  const double v = r.number(key).value_or(def);
  require(r, key, v >= 0.0, fmt::format("a number >= 0 ({}), got {}", meaning, v));
  return v;
}

double nonnegative_required(TableReader& r, const std::string& key, const std::string& meaning) {
  const double v = r.number_required(key, meaning);
  require(r, key, v >= 0.0, fmt::format("a number >= 0 ({}), got {}", meaning, v));
  return v;
}

Distribution positive_distribution(TableReader& r, const std::string& key, const std::string& meaning) {
  auto d = r.distribution(key);
  if (!d) r.fail(key, fmt::format("{} (number or table), but the key is missing", meaning));
  require(r, key, d->min_value() > 0.0,
          fmt::format("{} > 0 everywhere (nonphysical value {})", meaning, d->min_value()));
  return *d;
}

FrequencyTarget target(TableReader& t, const std::string& key, const std::vector<std::string>& allowed_by) {
  FrequencyTarget f;
  f.per_rev = t.number(key).value();
  require(t, key, f.per_rev > 0.0 && f.per_rev < 50.0, fmt::format("a frequency in (0, 50) /rev, got {}", f.per_rev));
  const std::string by_key = key + "_tune";
  const std::string by = t.string(by_key).value_or("stiffness");
  std::string list;
  for (const auto& a : allowed_by) list += (list.empty() ? "" : "|") + a;
  if (std::find(allowed_by.begin(), allowed_by.end(), by) == allowed_by.end()) t.fail(by_key, "one of " + list);
  f.by = by == "stiffness" ? TuneBy::stiffness : by == "hinge_spring" ? TuneBy::hinge_spring : TuneBy::pitch_spring;
  return f;
}

HingeRestraint hinge(TableReader& root, const std::string& key, bool tuned) {
  HingeRestraint h;
  auto t = root.table(key);
  if (!t) return h;
  if (tuned && t->has("spring")) {
    t->fail("spring", "no spring here: this spring is solved for from the frequency target");
  }
  h.spring = nonnegative_or(*t, "spring", 0.0, "hinge spring");
  h.damper = nonnegative_or(*t, "damper", 0.0, "hinge viscous damper");
  t->finish();
  return h;
}

// Magnitudes in the report's units (after the in-lbf-s conversion): finite, and within the range in
// which the structural eigenproblem stays well posed in double precision. The stiffness bounds are
// the bracket the frequency tuning searches (structure/modes.cpp); m/m0 is O(1) by its definition.
void check_scaled(const Case& c, const std::string& file, bool dim) {
  const std::string scaled = dim ? " after the in-lbf-s conversion" : "";
  auto range = [&](const std::string& key, double v, double lo, double hi, const std::string& meaning) {
    if (!(std::isfinite(v) && v >= lo && v <= hi)) {
      throw InputError(file, key, fmt::format("{} in [{:g}, {:g}]{} (got {:g}{})", meaning, lo, hi,
                                              dim ? " in the report's nondimensional units" : "", v, scaled));
    }
  };
  const BladeProperties& p = c.blade.properties;
  auto dist = [&](const std::string& key, const Distribution& dd, double lo, double hi, const std::string& meaning) {
    for (double v : dd.value) range("blade.properties." + key, v, lo, hi, meaning);
  };
  // Values solved for by the frequency tuning hold placeholders here: not checked.
  auto solved = [](const std::optional<FrequencyTarget>& t, TuneBy by) { return t && t->by == by; };
  dist("mass", p.mass, 1e-6, 1e6, "a mass per length m/m0");
  if (!solved(c.targets.lag, TuneBy::stiffness)) {
    dist("lag_stiffness", p.lag_stiffness, 1e-8, 1e12, "a stiffness E I2/(m0 Omega^2 l^4)");
  }
  if (!solved(c.targets.flap, TuneBy::stiffness)) {
    dist("flap_stiffness", p.flap_stiffness, 1e-8, 1e12, "a stiffness E I3/(m0 Omega^2 l^4)");
  }
  if (!solved(c.targets.torsion, TuneBy::stiffness)) {
    dist("torsion_stiffness", p.torsion_stiffness, 1e-8, 1e12, "a stiffness GJ/(m0 Omega^2 l^4)");
  }
  const RootCondition& r = c.blade.root;
  range("blade.root.flap_hinge.spring", r.flap_hinge.spring, 0.0, 1e12, "a hinge spring K/(m0 Omega^2 l^3)");
  range("blade.root.flap_hinge.damper", r.flap_hinge.damper, 0.0, 1e12, "a hinge damper C/(m0 Omega l^3)");
  range("blade.root.lag_hinge.spring", r.lag_hinge.spring, 0.0, 1e12, "a hinge spring K/(m0 Omega^2 l^3)");
  range("blade.root.lag_hinge.damper", r.lag_hinge.damper, 0.0, 1e12, "a hinge damper C/(m0 Omega l^3)");
  if (r.pitch_spring && !solved(c.targets.torsion, TuneBy::pitch_spring)) range("blade.root.pitch.spring", *r.pitch_spring, 1e-12, 1e12, "a pitch spring K/(m0 Omega^2 l^3)");
  range("blade.root.pitch.damper", r.pitch_damper, 0.0, 1e12, "a pitch damper C/(m0 Omega l^3)");
  range("blade.damping.lag", c.blade.damping_lag, 0.0, 1e12, "a structural damping");
  range("blade.damping.flap", c.blade.damping_flap, 0.0, 1e12, "a structural damping");
  range("blade.damping.torsion", c.blade.damping_torsion, 0.0, 1e12, "a structural damping");
  if (dim) {
    range("blade.chord", c.blade.chord_over_R, 1e-12, 1.0, "a chord c/R");
    range("rotor.gross_weight", c.rotor.weight_coefficient, 0.0, 1e12, "a weight coefficient C_W");
    range("rotor.flat_plate_area", c.rotor.fuselage_drag_area, 0.0, 1e12, "a drag area f/A");
    range("rotor.fuselage_offset", c.rotor.fuselage_offset, -1e12, 1e12, "an offset h/R");
  }
}

}  // namespace

Case parse_case(const std::string& text, const std::string& file) {
  toml::table doc;
  try {
    doc = toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    std::ostringstream where;
    where << e.source().begin;
    throw InputError(file, "(syntax at " + where.str() + ")", std::string("valid TOML: ") + std::string(e.description()));
  }
  Case c;
  c.file = file;
  TableReader top(doc, file, "");
  c.title = top.string("title").value_or("");
  const std::string units = top.string("units").value_or("nondimensional");
  if (units != "nondimensional" && units != "in-lbf-s") top.fail("units", "\"nondimensional\" or \"in-lbf-s\"");
  const bool dim = units == "in-lbf-s";
  detail::DimensionalInput d;

  // [rotor]
  {
    auto r = top.table("rotor");
    if (!r) top.fail("rotor", "a [rotor] table");
    const auto nb = r->integer("blades");
    if (!nb || *nb < 1 || *nb > 12) r->fail("blades", "an integer number of blades in [1, 12]");
    c.rotor.blades = static_cast<int>(*nb);
    c.rotor.lock_number = positive(*r, "lock_number", "Lock number gamma");
    c.rotor.solidity = positive(*r, "solidity", "solidity sigma");
    require(*r, "solidity", c.rotor.solidity < 1.0, "solidity < 1");
    c.rotor.lift_curve_slope = positive(*r, "lift_curve_slope", "lift-curve slope a, per rad");
    c.rotor.cd0 = nonnegative_required(*r, "cd0", "profile drag coefficient C_d0");
    if (dim) {
      for (const char* k : {"weight_coefficient", "fuselage_drag_area"}) {
        if (r->has(k)) r->fail(k, "no nondimensional key in an in-lbf-s case (gross_weight, lbf; flat_plate_area, in^2)");
      }
      d.radius_in = positive(*r, "radius", "rotor radius R, in");
      d.rpm = positive(*r, "rpm", "rotor speed, rev/min");
      d.gross_weight_lbf = positive(*r, "gross_weight", "gross weight, lbf");
      d.flat_plate_area_in2 = nonnegative_required(*r, "flat_plate_area", "equivalent flat-plate area f, in^2");
      d.air_density_lbf_s2_per_in4 = r->number("air_density").value_or(detail::kSeaLevelDensity);
      require(*r, "air_density", d.air_density_lbf_s2_per_in4 > 0.0, "a positive density, lbf s^2/in^4");
      d.fuselage_offset_in = r->number_required("fuselage_offset", "offset h of the fuselage drag center below the hub, in");
    } else {
      for (const char* k : {"radius", "rpm", "gross_weight", "flat_plate_area", "air_density"}) {
        if (r->has(k)) {
          r->fail(k, "no dimensional key in a nondimensional case (units = \"in-lbf-s\" for inches and pounds; "
                     "without 'units' the case is nondimensional)");
        }
      }
      c.rotor.weight_coefficient = nonnegative_required(*r, "weight_coefficient", "weight coefficient C_W");
      c.rotor.fuselage_drag_area = nonnegative_required(*r, "fuselage_drag_area", "f/A, fuselage flat-plate area over disk area");
      c.rotor.fuselage_offset = r->number_required("fuselage_offset", "h/R, fuselage drag center below the hub");
    }
    r->finish();
  }

  // [blade]
  auto b = top.table("blade");
  if (!b) top.fail("blade", "a [blade] table");
  if (dim) {
    d.chord_in = positive(*b, "chord", "blade chord, in");
    d.root_offset_in = nonnegative_or(*b, "root_offset", 0.0, "root offset e1 from the rotation axis, in");
    require(*b, "root_offset", d.root_offset_in < 0.5 * d.radius_in, "a root offset below half the radius");
    if (auto m0 = b->number("reference_mass")) {
      require(*b, "reference_mass", *m0 > 0.0, "a positive reference mass per length m0, lb/in");
      d.reference_mass_lb_per_in = *m0;
    }
  } else {
    c.blade.chord_over_R = positive(*b, "chord", "chord c/R");
    c.blade.root_offset = nonnegative_or(*b, "root_offset", 0.0, "root offset e1/l");
    require(*b, "root_offset", c.blade.root_offset < 1.0, "e1/l < 1");
  }
  c.blade.elastic_axis_chord_fraction = b->number("elastic_axis_chord_fraction").value_or(0.25);
  require(*b, "elastic_axis_chord_fraction",
          c.blade.elastic_axis_chord_fraction >= 0.0 && c.blade.elastic_axis_chord_fraction <= 1.0,
          "a chord fraction in [0, 1] (elastic axis aft of the leading edge)");
  c.blade.precone = b->number("precone_deg").value_or(0.0) * kDeg;
  require(*b, "precone_deg", std::abs(c.blade.precone) <= 10.0 * kDeg, "a small precone, |beta_p| <= 10 deg");
  c.blade.twist = b->number("twist_deg").value_or(0.0) * kDeg;
  require(*b, "twist_deg", std::abs(c.blade.twist) <= 45.0 * kDeg, "a linear twist with |theta_tw| <= 45 deg");

  // [blade.frequency_targets]
  if (auto t = b->table("frequency_targets")) {
    if (t->has("lag")) c.targets.lag = target(*t, "lag", {"stiffness", "hinge_spring"});
    if (t->has("flap")) c.targets.flap = target(*t, "flap", {"stiffness", "hinge_spring"});
    if (t->has("torsion")) c.targets.torsion = target(*t, "torsion", {"stiffness", "pitch_spring"});
    for (const char* m : {"lag", "flap", "torsion"}) {
      const std::string tune = std::string(m) + "_tune";
      if (t->has(tune) && !t->has(m)) t->fail(tune, fmt::format("a target '{}' in the same table (the {} says what it tunes)", m, tune));
    }
    if (auto e = t->number("tuned_at_root_offset")) {
      require(*t, "tuned_at_root_offset", *e >= 0.0 && *e < 1.0, "a root offset e1/l in [0, 1)");
      if (dim) t->fail("tuned_at_root_offset", "nondimensional cases only");
      c.targets.tuned_at_root_offset = *e;
    }
    const std::string kind = t->string("kind").value_or("uncoupled");
    if (kind != "uncoupled" && kind != "coupled") t->fail("kind", "\"uncoupled\" or \"coupled\"");
    c.targets.coupled = kind == "coupled";
    if (auto rt = t->string("tuned_with_root_type")) {
      if (*rt != "hingeless" && *rt != "articulated") t->fail("tuned_with_root_type", "\"hingeless\" or \"articulated\"");
      c.targets.tuned_with_root_type = *rt == "hingeless" ? RootType::hingeless : RootType::articulated;
      const bool hinge_tuned = (c.targets.lag && c.targets.lag->by == TuneBy::hinge_spring) ||
                               (c.targets.flap && c.targets.flap->by == TuneBy::hinge_spring);
      if (hinge_tuned && *rt == "hingeless") t->fail("tuned_with_root_type", "\"articulated\" when a hinge spring is tuned");
    }
    t->finish();
  }

  // [blade.properties]
  {
    auto p = b->table("properties");
    if (!p) b->fail("properties", "a [blade.properties] table");
    BladeProperties& bp = c.blade.properties;
    bp.mass = positive_distribution(*p, "mass", dim ? "mass per length, lb/in" : "mass per length m/m0");
    auto stiffness = [&](const std::string& key, const std::optional<FrequencyTarget>& tgt, const std::string& dirn) {
      const bool solved = tgt && tgt->by == TuneBy::stiffness;
      if (solved) {
        if (p->has(key)) {
          p->fail(key, fmt::format("no value: the {} stiffness is solved for from blade.frequency_targets.{}; give one or the other", dirn, dirn));
        }
        p->distribution(key);
        return Distribution::uniform(1.0);  // initial value; the frequency tuning replaces it
      }
      if (!p->has(key)) {
        p->fail(key, fmt::format("a {} stiffness{} (number or table), but the key is missing (or give a target "
                                 "blade.frequency_targets.{} to solve for it)", dirn, dim ? ", lbf in^2" : " / (m0 Omega^2 l^4)", dirn));
      }
      return positive_distribution(*p, key, fmt::format("{} stiffness{}", dirn, dim ? ", lbf in^2" : " / (m0 Omega^2 l^4)"));
    };
    bp.lag_stiffness = stiffness("lag_stiffness", c.targets.lag, "lag");
    bp.flap_stiffness = stiffness("flap_stiffness", c.targets.flap, "flap");
    bp.torsion_stiffness = stiffness("torsion_stiffness", c.targets.torsion, "torsion");
    auto nonneg = [&](const std::string& key, const std::string& meaning) {
      auto dd = p->distribution(key);
      if (!dd) p->fail(key, meaning + ", but the key is missing");
      require(*p, key, dd->min_value() >= 0.0, fmt::format("{} >= 0 everywhere (got {})", meaning, dd->min_value()));
      return *dd;
    };
    bp.km2 = nonneg("km2", "radius of gyration k_m2 of the chordwise mass distribution");
    bp.km3 = nonneg("km3", "radius of gyration k_m3 of the thickness-wise mass distribution");
    double min_polar = 1e300;
    for (double x : {0.0, 0.25, 0.5, 0.75, 1.0}) {
      min_polar = std::min(min_polar, bp.km2.at(x) * bp.km2.at(x) + bp.km3.at(x) * bp.km3.at(x));
    }
    for (double x : bp.km2.x) min_polar = std::min(min_polar, bp.km2.at(x) * bp.km2.at(x) + bp.km3.at(x) * bp.km3.at(x));
    for (double x : bp.km3.x) min_polar = std::min(min_polar, bp.km2.at(x) * bp.km2.at(x) + bp.km3.at(x) * bp.km3.at(x));
    require(*p, "km2", min_polar > 0.0, "a positive polar radius of gyration k_m2^2 + k_m3^2 everywhere (torsional inertia)");
    bp.cg_offset = p->distribution("cg_offset").value_or(Distribution::uniform(0.0));
    bp.ac_offset = p->distribution("ac_offset").value_or(Distribution::uniform(0.0));
    p->finish();
  }
  // Offsets must stay inside the chord: -(1 - x_ea) c <= offset <= x_ea c (positive forward).
  {
    const double chord = dim ? d.chord_in : c.blade.chord_over_R * (1.0 + c.blade.root_offset);  // c/l
    const double fwd = c.blade.elastic_axis_chord_fraction * chord;
    const double aft = (1.0 - c.blade.elastic_axis_chord_fraction) * chord;
    auto check = [&](const Distribution& dd, const std::string& key) {
      for (double v : dd.value) {
        if (v > fwd + 1e-12 || v < -aft - 1e-12) {
          throw InputError(file, "blade.properties." + key,
                           fmt::format("an offset from the elastic axis inside the chord, in [{:.5g}, {:.5g}]{} (got {})",
                                       -aft, fwd, dim ? " in" : " (units of l)", v));
        }
      }
    };
    check(c.blade.properties.cg_offset, "cg_offset");
    check(c.blade.properties.ac_offset, "ac_offset");
    // A radius of gyration of a section whose mass lies within the chord cannot exceed the chord.
    for (const char* key : {"km2", "km3"}) {
      const Distribution& dd = std::string(key) == "km2" ? c.blade.properties.km2 : c.blade.properties.km3;
      for (double v : dd.value) {
        if (v > chord * (1.0 + 1e-12)) {
          throw InputError(file, std::string("blade.properties.") + key,
                           fmt::format("a radius of gyration at most the chord, {:.5g}{} (got {})", chord,
                                       dim ? " in" : " (units of l)", v));
        }
      }
    }
  }

  // [blade.damping]: structural (viscous) damping, always nondimensional
  if (auto s = b->table("damping")) {
    c.blade.damping_lag = nonnegative_or(*s, "lag", 0.0, "lag structural damping q_SL/(m0 Omega)");
    c.blade.damping_flap = nonnegative_or(*s, "flap", 0.0, "flap structural damping q_SF/(m0 Omega)");
    c.blade.damping_torsion = nonnegative_or(*s, "torsion", 0.0, "torsion structural damping q_ST/(m0 Omega l^2)");
    if (auto z = s->numbers("modes")) {
      if (z->size() > 200) s->fail("modes", "at most 200 modal damping ratios");
      for (double v : *z)
        if (!(v >= 0.0 && v <= 1.0)) s->fail("modes", fmt::format("modal damping ratios in [0, 1] (got {:g})", v));
      c.blade.modal_damping_ratio = *z;
    }
    s->finish();
  }

  // [blade.root]
  {
    auto r = b->table("root");
    if (!r) b->fail("root", "a [blade.root] table");
    const auto type = r->string("type");
    if (!type || (*type != "hingeless" && *type != "articulated")) r->fail("type", "\"hingeless\" or \"articulated\"");
    RootCondition& rc = c.blade.root;
    rc.type = *type == "hingeless" ? RootType::hingeless : RootType::articulated;
    const bool lag_tuned = c.targets.lag && c.targets.lag->by == TuneBy::hinge_spring;
    const bool flap_tuned = c.targets.flap && c.targets.flap->by == TuneBy::hinge_spring;
    const bool pitch_tuned = c.targets.torsion && c.targets.torsion->by == TuneBy::pitch_spring;
    if (rc.type == RootType::hingeless) {
      if (r->has("flap_hinge")) r->fail("flap_hinge", "no hinge on a hingeless blade (type = \"articulated\" for hinges)");
      if (r->has("lag_hinge")) r->fail("lag_hinge", "no hinge on a hingeless blade (type = \"articulated\" for hinges)");
      if (lag_tuned || flap_tuned) {
        throw InputError(file, "blade.frequency_targets", "*_tune = \"hinge_spring\" only for an articulated blade");
      }
    }
    rc.flap_hinge = hinge(*r, "flap_hinge", flap_tuned);
    rc.lag_hinge = hinge(*r, "lag_hinge", lag_tuned);
    if (auto pt = r->table("pitch")) {
      if (pitch_tuned && pt->has("spring")) pt->fail("spring", "no spring here: it is solved for from blade.frequency_targets.torsion");
      if (auto k = pt->number("spring")) {
        require(*pt, "spring", *k > 0.0, fmt::format("a positive control-system stiffness (omit for a rigid control system), got {}", *k));
        rc.pitch_spring = *k;
      }
      rc.pitch_damper = nonnegative_or(*pt, "damper", 0.0, "pitch-bearing damper");
      pt->finish();
    }
    if (pitch_tuned) rc.pitch_spring = 1.0;  // initial value; the frequency tuning replaces it
    r->finish();
  }
  b->finish();

  // [modes]
  if (auto m = top.table("modes")) {
    const double coll = m->number("collective_deg").value_or(0.0) * kDeg;
    require(*m, "collective_deg", std::abs(coll) <= 30.0 * kDeg, "|collective| <= 30 deg");
    const std::string ref = m->string("collective_reference").value_or("root");
    if (ref != "root" && ref != "three_quarter_radius") m->fail("collective_reference", "\"root\" or \"three_quarter_radius\"");
    c.collective = coll;
    if (ref == "three_quarter_radius") {
      // theta_G(x0) = theta_0 + twist * x0; the 3/4-radius station is x0 = 0.75 R/l - e1/l.
      const double e1 = dim ? d.root_offset_in / (d.radius_in - d.root_offset_in) : c.blade.root_offset;
      const double x75 = 0.75 * (1.0 + e1) - e1;
      c.collective = coll - c.blade.twist * x75;
    }
    m->finish();
  }

  // [discretization]
  if (auto dz = top.table("discretization")) {
    auto el = dz->integer("elements");
    if (el) {
      if (*el < 2 || *el > 200) dz->fail("elements", fmt::format("an integer number of finite elements in [2, 200], got {}", *el));
      c.discretization.elements = static_cast<int>(*el);
    }
    auto nm = dz->integer("modes");
    if (nm) {
      if (*nm < 1 || *nm > 6 * c.discretization.elements) {
        dz->fail("modes", fmt::format("an integer in [1, {}] (at most the free degrees of freedom)", 6 * c.discretization.elements));
      }
      c.discretization.modes = static_cast<int>(*nm);
    }
    auto nh = dz->integer("harmonics");
    if (nh) {
      if (*nh < 1 || *nh > 50) dz->fail("harmonics", "an integer in [1, 50]");
      c.discretization.harmonics = static_cast<int>(*nh);
    }
    dz->finish();
  }
  top.finish();

  if (dim) detail::nondimensionalize(c, d);
  check_scaled(c, file, dim);
  return c;
}

Case load_case(const std::string& path) {
  // A regular file of at most 1 MiB (docs/cases.md, "Limits"): a FIFO, a device or an endless
  // source is refused (exit 2) instead of blocking or growing memory.
  std::string text;
  if (const auto expected = io::read_regular_file(path, io::kInputLimitBytes, &text))
    throw InputError(path, "(file)", "a case file: " + *expected);
  return parse_case(text, path);
}

}  // namespace hhc
