// Writers of the studies of hhc/studies/studies.hpp: the JSON documents and CSV tables `hhcsim run`
// writes (docs/cli.md, docs/contracts.md). Each returns text; writing files is the caller's.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "hhc/studies/studies.hpp"

namespace hhc::studies::io {

using json = nlohmann::ordered_json;

// modes.json (the keys of `hhcsim modes --json`) and modes.csv (the shapes of `modes --csv`).
json modes_json(const std::string& case_file, const analysis::RotorAnalysis& rotor, const structure::ModeSet& modes);
std::string modes_csv(const structure::ModeSet& modes, int stations = 101);

json trim_row_json(const TrimRow& t);
std::string trim_csv(const std::vector<TrimRow>& rows);

json response_row_json(const ResponseRow& r);
std::string response_csv(const std::vector<ResponseRow>& rows, int modes);
std::string floquet_csv(const std::vector<ResponseRow>& rows);
// stability_map.csv: the tracked structural branches (studies::stability_map), one row per
// (aero, linearization, mu, branch): real, imag (per rev), frequency |lambda| (per rev), damping
// ratio -real/|lambda|, the vacuum mode and motion it is identified with at that mu, the
// identification's name there, and the MAC with the branch's point at the previous mu.
std::string stability_map_csv(const std::vector<StabilityMapRow>& rows);
// hub_history.csv: aero, psi (deg), the six hub loads and the six root loads (over I_b) of the
// converged responses at advance ratio mu (the HHC advance ratio in hhcsim run).
std::string hub_history_csv(const std::vector<ResponseRow>& rows, double mu);

json hhc_json(const std::string& case_file, const HhcStudy& h);  // hhc.json
json open_loop_json(const OpenLoopStudy& s);                    // one entry of hhc_open_loop.json
// Rows (with header) of phase.csv, linearity.csv, loops.csv over the open-loop studies.
std::string phase_csv(const std::vector<OpenLoopStudy>& v);
std::string linearity_csv(const std::vector<OpenLoopStudy>& v);
std::string loops_csv(const std::vector<OpenLoopStudy>& v);

// summary.json without the figures and the wall time (the caller adds them).
json summary_json(const std::string& case_file, const RunResult& r);
// The summary table printed on stdout (figures status and wall time supplied by the caller).
std::string summary_table(const std::string& case_file, const std::string& out, const analysis::RotorAnalysis& rotor,
                          const RunResult& r);

}  // namespace hhc::studies::io
