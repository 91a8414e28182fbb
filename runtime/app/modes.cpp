// `hhcsim modes CASE`: rotating coupled modes and uncoupled fundamentals (section 3.1).
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "hhc/analysis/rotor_analysis.hpp"
#include "hhc/case.hpp"
#include "hhc/cli.hpp"
#include "hhc/constants.hpp"
#include "hhc/structure/modes.hpp"
#include "hhc/studies/io.hpp"

namespace hhc::cli {

namespace {

struct ModesOptions {
  std::string case_file;
  bool json = false;
  std::string csv;
  int elements = 0;  // 0: the case's value
  double collective_deg = 1e300;
  int stations = 101;
};

int run_modes(const ModesOptions& o) {
  Case c = load_case(o.case_file);
  if (o.elements != 0) {
    if (o.elements < 2 || o.elements > 200) throw InputError(o.case_file, "--elements", "an element count in [2, 200]");
    c.discretization.elements = o.elements;
    if (c.discretization.modes > 6 * o.elements) {
      throw InputError(o.case_file, "--elements", fmt::format("at least {} elements for the case's {} modes",
                                                              (c.discretization.modes + 5) / 6, c.discretization.modes));
    }
  }
  if (o.collective_deg < 1e299) c.collective = o.collective_deg * kPi / 180.0;
  for (const auto& n : c.notes) std::cerr << "hhcsim modes: " << n << "\n";
  const analysis::RotorAnalysis rotor(c);
  const std::vector<std::string>& notes = rotor.tuning_notes();
  const Blade& blade = rotor.blade();
  for (const auto& n : notes) std::cerr << "hhcsim modes: " << n << "\n";
  const int E = c.discretization.elements;
  const structure::ModeSet& modes = *rotor.modes(c.collective);
  const structure::UncoupledFundamentals unc = structure::uncoupled_fundamentals(blade, E);

  if (!o.csv.empty()) {
    write_file_atomically(o.csv, studies::io::modes_csv(modes, o.stations));
    std::cerr << "hhcsim modes: wrote " << o.csv << "\n";
  }

  if (o.json) {
    // The document of the run's modes.json, keys sorted (as this command always printed them), and
    // the dimensional root springs when the case is dimensional.
    nlohmann::json j = nlohmann::json::parse(studies::io::modes_json(o.case_file, rotor, modes).dump());
    if (c.scales.dimensional) {
      // Root springs and dampers back in in-lbf(-s)/rad (tuned values included).
      const ReferenceScales& sc = c.scales;
      const double l3 = sc.elastic_length_in * sc.elastic_length_in * sc.elastic_length_in;
      const double spring = sc.m0_lbf_s2_per_in2 * sc.omega_rad_s * sc.omega_rad_s * l3;
      const double damper = sc.m0_lbf_s2_per_in2 * sc.omega_rad_s * l3;
      nlohmann::json dj = {{"radius_in", sc.radius_in},
                           {"elastic_length_in", sc.elastic_length_in},
                           {"m0_lbf_s2_per_in2", sc.m0_lbf_s2_per_in2},
                           {"omega_rad_s", sc.omega_rad_s},
                           {"lag_hinge_spring_in_lbf_per_rad", blade.root.lag_hinge.spring * spring},
                           {"lag_hinge_damper_in_lbf_s_per_rad", blade.root.lag_hinge.damper * damper},
                           {"flap_hinge_spring_in_lbf_per_rad", blade.root.flap_hinge.spring * spring}};
      if (blade.root.pitch_spring) dj["pitch_spring_in_lbf_per_rad"] = *blade.root.pitch_spring * spring;
      j["blade_dimensional"] = dj;
    }
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << fmt::format("{}: {} elements, collective {:.3f} deg\n", o.case_file, E, c.collective * 180.0 / kPi);
    std::cout << fmt::format("uncoupled fundamentals /rev: lag {:.4f}  flap {:.4f}  torsion {:.4f}\n", unc.lag, unc.flap, unc.torsion);
    for (const auto& m : modes.modes()) {
      std::cout << fmt::format("mode {}: {:.4f} /rev  {:<7}  (lag {:.3f} flap {:.3f} torsion {:.3f})\n", m.index,
                               m.frequency_per_rev, structure::to_string(m.dominant), m.energy_fraction[0],
                               m.energy_fraction[1], m.energy_fraction[2]);
    }
  }
  return 0;
}

}  // namespace

void register_modes(CLI::App& app, Action& action) {
  auto opts = std::make_shared<ModesOptions>();
  CLI::App* sub = app.add_subcommand("modes", "rotating coupled modes of the case's blade (section 3.1)");
  sub->add_option("case", opts->case_file, "case file (TOML)")->required();
  sub->add_flag("--json", opts->json, "print JSON to stdout");
  sub->add_option("--csv", opts->csv, "write the mode shapes (v, v_x, v_xx, w, ..., phi_x) to this CSV file");
  sub->add_option("--elements", opts->elements, "override the number of finite elements");
  sub->add_option("--collective-deg", opts->collective_deg, "override the root collective pitch, deg");
  sub->add_option("--stations", opts->stations, "CSV stations per mode")->check(CLI::Range(2, 10001));
  sub->callback([opts, &action]() { action = [opts]() { return run_modes(*opts); }; });
}

}  // namespace hhc::cli
