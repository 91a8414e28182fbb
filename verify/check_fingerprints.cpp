// hhc-verify fingerprints [--update]: numerical fingerprints of every derived expression
// (docs/architecture.md, Habits, item 4: the NRPy habit; docs/ordering.md "Fingerprints").
//
// For every program of derive/ (each kernel's outputs and Jacobian entries, implicit and ordered):
// its value, by GiNaC at 40 digits before any lowering, at three reproducible pseudo-random points
// whose coordinates are seeded by the symbol names (so adding a kernel or an input does not move
// the other points). The values are committed under verify/fingerprints/KERNEL.json as printed
// by GiNaC at 40 digits. A harmless rearrangement of the derivation changes them by ~1e-38 (40-digit
// rounding); a change of the model changes them at the 1e-16 level or more. The check fails when an
// entry moved by more than 1e-28 of its scale (the output's magnitude, floored at 1e-6 of the
// kernel's largest output; for a Jacobian entry, its row's largest entry), or when entries appeared
// or disappeared, and says how to update.
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "checks.hpp"
#include "hhc_common/io.hpp"
#include "hhc_derive/model.hpp"
#include "sampling.hpp"

namespace hhc::verify {

namespace {

using json = nlohmann::ordered_json;

std::string fingerprint_dir() { return std::string(HHC_SOURCE_DIR) + "/verify/fingerprints"; }

// The coordinate of input `name` at point `k`: in the middle 60% of its physical range
// (sampling.cpp), from an FNV-1a hash of "name:k". Switches are fixed: k_nc = 1, s_rf = 1.
double coordinate(const std::string& name, int k) {
  if (name == "k_nc" || name == "s_rf") return 1.0;
  std::uint64_t h = 1469598103934665603ULL;
  const std::string key = name + ":" + std::to_string(k);
  for (char c : key) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ULL;
  const double f = static_cast<double>(h >> 11) / 9007199254740992.0;  // [0, 1), 53 bits
  const Range r = input_range(name);
  return r.lo + (r.hi - r.lo) * (0.2 + 0.6 * f);
}

std::string digits(const GiNaC::numeric& x) {
  std::ostringstream s;
  s << x;  // as evaluated, at 40 digits
  return s.str();
}

GiNaC::numeric parse(const std::string& s) {
  const long old = GiNaC::Digits;
  GiNaC::Digits = 40;
  GiNaC::parser reader;
  const GiNaC::ex e = reader(s).evalf();
  GiNaC::Digits = old;
  return GiNaC::ex_to<GiNaC::numeric>(e);
}

json fingerprint(const hhc::derive::Program& p) {
  const auto jp = hhc::derive::build_jacobian(p);
  json j;
  j["kernel"] = p.name;
  j["derivation"] = p.derivation;
  j["digits"] = 40;
  j["points"] = json::array();
  for (int k = 0; k < 3; ++k) {
    std::vector<double> x;
    json in = json::object();
    for (const auto& n : p.inputs) {
      double v = coordinate(n, k);
      if (n == "Rbar") v = 1.0 + (p.input_index("e1") >= 0 ? coordinate("e1", k) : 0.0);
      x.push_back(v);
      std::ostringstream s;
      s << std::setprecision(17) << v;
      in[n] = s.str();
    }
    std::vector<GiNaC::numeric> jac;
    const auto out = hhc::derive::evaluate(p, &jp, x, 40, &jac);
    json e = json::object();
    for (std::size_t i = 0; i < out.size(); ++i) e["out:" + p.outputs[i].name] = digits(out[i]);
    const std::size_t nj = p.jac_inputs.size();
    for (std::size_t i = 0; i < out.size(); ++i)
      for (std::size_t c = 0; c < nj; ++c)
        e["jac:" + p.outputs[i].name + "/" + p.jac_inputs[c]] = digits(jac[i * nj + c]);
    json pt;
    pt["inputs"] = in;
    pt["values"] = e;
    j["points"].push_back(pt);
  }
  return j;
}

}  // namespace

std::vector<Check> check_fingerprints(const Options& o, bool update) {
  const double tol = o.tolerance > 0 ? o.tolerance : 1e-28;
  std::vector<Check> out;
  const auto programs = hhc::derive::all_programs();
  const std::string dir = fingerprint_dir();
  if (update) std::filesystem::create_directories(dir);
  for (const auto& p : programs) {
    if (!o.only.empty() && o.only != p.name) continue;
    Check c;
    c.name = "fingerprints:" + p.name;
    const json now = fingerprint(p);
    const std::string file = dir + "/" + p.name + ".json";
    // --update rewrites only the kernels whose fingerprints moved (or are missing): an unchanged
    // derivation leaves its file byte-identical, so the diff shows what changed.
    const auto write_now = [&]() {
      hhc::io::write_file_atomically(file, now.dump(2) + "\n");  // checked; throws with the reason
      c = Check{};
      c.name = "fingerprints:" + p.name;
      c.passed = true;
      c.extra["written"] = file;
    };
    std::ifstream f(file);
    if (!f && update) {
      write_now();
      out.push_back(c);
      continue;
    }
    if (!f) {
      c.extra["error"] = "no committed fingerprint " + file +
                         ": run `hhc-verify fingerprints --update` and commit verify/fingerprints/ "
                         "with the reason in the commit message";
      out.push_back(c);
      continue;
    }
    json ref;
    try {
      ref = json::parse(f);
    } catch (const json::parse_error& e) {
      if (update) {
        f.close();
        write_now();
      } else {
        c.extra["error"] = file + ": malformed JSON: " + e.what();
      }
      out.push_back(c);
      continue;
    }
    double worst = 0.0;
    int changed = 0, entries = 0;
    std::string worst_entry, structure;
    if (!ref.contains("points") || ref["points"].size() != now["points"].size()) structure = "number of points";
    for (std::size_t k = 0; structure.empty() && k < now["points"].size(); ++k) {
      const auto& a = now["points"][k];
      const auto& b = ref["points"][k];
      if (a["inputs"] != b["inputs"]) structure = "inputs (packing or points) of point " + std::to_string(k);
      if (a["values"].size() != b["values"].size()) structure = "set of outputs or Jacobian entries";
      if (!structure.empty()) break;
      // Scales: outputs by max(|value|, 1e-6 max |output|), Jacobian entries by their row's max.
      std::map<std::string, double> row_max;
      double out_max = 0.0;
      for (const auto& [key, val] : a["values"].items()) {
        const double v = std::fabs(parse(val.get<std::string>()).to_double());
        if (key.rfind("out:", 0) == 0) out_max = std::max(out_max, v);
        else {
          const std::string row = key.substr(0, key.find('/'));
          row_max[row] = std::max(row_max[row], v);
        }
      }
      for (const auto& [key, val] : a["values"].items()) {
        ++entries;
        if (!b["values"].contains(key)) {
          structure = "entry " + key + " is new";
          break;
        }
        const GiNaC::numeric x = parse(val.get<std::string>()), y = parse(b["values"][key].get<std::string>());
        const double d = std::fabs((x - y).to_double());
        double scale;
        if (key.rfind("out:", 0) == 0) scale = std::max(std::fabs(x.to_double()), 1e-6 * out_max);
        else scale = row_max[key.substr(0, key.find('/'))];
        const double rel = scale > 0 ? d / scale : d;
        if (rel > tol) ++changed;
        if (rel > worst) {
          worst = rel;
          worst_entry = key + " at point " + std::to_string(k);
        }
      }
    }
    c.max_relative_error = structure.empty() ? worst : INFINITY;
    c.passed = structure.empty() && changed == 0;
    c.extra["entries"] = entries;
    c.extra["changed"] = changed;
    c.extra["tolerance"] = tol;
    if (!worst_entry.empty()) c.extra["worst_entry"] = worst_entry;
    if (!structure.empty()) c.extra["structure_changed"] = structure;
    if (update) {
      if (c.passed) c.extra["unchanged"] = file;
      else write_now();
      out.push_back(c);
      continue;
    }
    if (!c.passed)
      c.extra["how_to_update"] =
          "the derivation of " + p.name + " changed its values: if intended, run `hhc-verify fingerprints --update` "
          "and commit verify/fingerprints/ with the reason for the change in the commit message";
    out.push_back(c);
  }
  return out;
}

}  // namespace hhc::verify
