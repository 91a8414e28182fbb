// `hhcsim run CASE --out DIR [--quick]`: the studies the report made with one rotor, written to DIR
// (JSON, CSV, PNG figures) with a summary table on stdout and progress on stderr (issue 8, item 1).
// The studies are library code (hhc/studies/studies.hpp: modes, trims, trimmed responses, HHC
// transfer matrix and cautious closed loop, open loop and fixed gain per aerodynamic model) and so
// are their writers (hhc/studies/io.hpp); this file keeps the flags, the files, the figures
// (trim.png, stability.png, stability_map.png, hubloads.png, hub_history.png, phase.png, linearity.png, loops.png by
// scripts/plot_run.py, /usr/bin/python3 + matplotlib) and the progress.
// summary.json records every study with `converged`; a study that does not converge is listed as not
// converged (no values) and the command exits 3 at the end. A bad case file exits 2 before anything
// is written. --quick: mu = --hhc-mu and quasisteady only. --jobs N: the independent studies on N
// threads (studies::run_studies); the files and stdout are those of the serial run (--jobs 1), apart
// from the timings (summary.json wall_s, the seconds on stdout).
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>
#include <nlohmann/json.hpp>

#include "hhc/analysis/rotor_analysis.hpp"
#include "hhc/case.hpp"
#include "hhc/cli.hpp"
#include "hhc/studies/formulations.hpp"
#include "hhc/studies/io.hpp"
#include "hhc/studies/studies.hpp"
#include "hhc_common/fault.hpp"
#include "hhc_common/process.hpp"
#include "output_folder.hpp"

namespace hhc::cli {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;

struct RunOptions {
  std::string case_file, out;
  bool no_plots = false;
  int jobs = 0;  // 0: default_jobs()
  std::string solver = "quasilinearization";  // --solver
  studies::StudyPlan plan;
  // --formulations: the formulations compared end to end (hhc/studies/formulations.hpp) at
  // --formulations-mu (default --hhc-mu) for the run's aerodynamic models; empty: not run.
  std::vector<std::string> formulations;
  std::vector<double> formulations_mu;
};

// The closed-loop iterations of the formulations comparison (as the HHC study's loop).
constexpr int kFormulationsLoop = 5;

// The comparison's plan from the run's options: the run's aerodynamic models (--quick: quasisteady),
// --formulations-mu or the HHC advance ratio, exact T and the 5-iteration deterministic global loop
// for every formulation.
studies::FormulationsPlan formulations_plan(const RunOptions& o) {
  studies::FormulationsPlan fp;
  fp.formulations = o.formulations;
  if (std::find(fp.formulations.begin(), fp.formulations.end(), "implicit") == fp.formulations.end())
    fp.formulations.insert(fp.formulations.begin(), "implicit");
  fp.aero = o.plan.aeros();
  fp.mu = o.formulations_mu.empty() ? std::vector<double>{o.plan.hhc_mu} : o.formulations_mu;
  fp.transfer = true;
  fp.closed_loop = kFormulationsLoop;
  fp.solver = o.plan.solver;
  return fp;
}

// --jobs by default: the machine's cores (std::thread::hardware_concurrency; 1 if it cannot tell).
int default_jobs() { return static_cast<int>(std::max(1u, std::thread::hardware_concurrency())); }

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// Progress on stderr, one whole line per start and per done of a step, [k/N] the step's number in
// the plan's serial order (the same in a serial and a parallel run). With --jobs > 1 steps overlap
// (their lines interleave, a step may start before an earlier-numbered one) and every done line adds
// how many of the N steps have finished. Called from the studies' threads: serialized here.
class Progress {
 public:
  Progress(int total, bool parallel) : total_(total), parallel_(parallel), steps_(static_cast<std::size_t>(total) + 1) {}
  void start(int k, const std::string& what) {
    const std::lock_guard<std::mutex> lock(mutex_);
    Step& s = step(k);
    s.what = what;
    s.t = Clock::now();
    std::cerr << fmt::format("hhcsim run: [{}/{}] {} ...\n", k, total_, what);
  }
  void done(int k, bool converged) {
    const std::lock_guard<std::mutex> lock(mutex_);
    const Step& s = step(k);
    ++finished_;
    std::string line = fmt::format("hhcsim run: [{}/{}] {}: {} ({:.1f} s", k, total_, s.what,
                                   converged ? "done" : "NOT CONVERGED", seconds_since(s.t));
    if (parallel_) line += fmt::format("; {}/{} finished", finished_, total_);
    std::cerr << line + ")\n";
  }
  studies::StepProgress callbacks() {
    return {[this](int k, const std::string& w) { start(k, w); }, [this](int k, bool c) { done(k, c); }};
  }

 private:
  struct Step {
    std::string what;
    Clock::time_point t;
  };
  Step& step(int k) {
    if (k < 1 || k > total_) throw std::logic_error(fmt::format("hhcsim run: progress step {} of {}", k, total_));
    return steps_[static_cast<std::size_t>(k)];
  }
  int total_;
  bool parallel_;
  std::vector<Step> steps_;  // [1..total]
  int finished_ = 0;
  std::mutex mutex_;
};

// ------------------------------------------------------------------------------------------------
// Figures.

// scripts/plot_run.py at a path the build knows: the source tree's (build tree) or the installed
// copy (runtime/CMakeLists.txt); empty when neither exists.
std::string plot_script() {
  std::error_code ec;
  for (const char* p : {HHC_PLOT_RUN_SOURCE, HHC_PLOT_RUN_INSTALLED})
    if (fs::exists(p, ec)) return p;
  return {};
}

// Runs /usr/bin/python3 SCRIPT DIR (no shell: an argument vector; common/process.hpp: own process
// group, terminated with us); returns its exit status, -1 if it could not run.
int run_python(const std::string& script, const std::string& dir) {
  hhc::process::Options po;
  po.stdout_to_stderr = true;  // stdout is the summary table
  po.fault_point = "plot";
  return hhc::process::run({"/usr/bin/python3", script, dir}, po);
}

json make_figures(const RunOptions& o, Progress& progress, int step, const std::vector<std::string>& files) {
  progress.start(step, "figures (scripts/plot_run.py)");
  json f;
  if (o.no_plots) {
    f = {{"status", "skipped"}, {"reason", "--no-plots"}};
  } else if (!fs::exists("/usr/bin/python3")) {
    f = {{"status", "skipped"}, {"reason", "/usr/bin/python3 not found"}};
  } else {
    const std::string script = plot_script();
    if (script.empty()) {
      f = {{"status", "skipped"}, {"reason", "scripts/plot_run.py not found"}};
    } else {
      const int rc = run_python(script, o.out);
      if (rc == 0) {
        f = {{"status", "written"}, {"files", files}};
      } else if (rc == 4) {
        f = {{"status", "skipped"}, {"reason", "matplotlib is not installed for /usr/bin/python3"}};
      } else {
        f = {{"status", "failed"}, {"reason", fmt::format("scripts/plot_run.py exited with {}", rc)}};
      }
    }
  }
  if (f["status"] != "written") std::cerr << "hhcsim run: warning: no figures: " + f["reason"].get<std::string>() + "\n";
  progress.done(step, true);
  return f;
}

// ------------------------------------------------------------------------------------------------

int run_studies(const RunOptions& o) {
  const auto t_start = Clock::now();
  // Bad input first (exit 2, nothing written): the case and its frequency targets.
  const analysis::RotorAnalysis rotor(load_case(o.case_file));
  const bool compare = !o.formulations.empty();
  const studies::FormulationsPlan fplan = compare ? formulations_plan(o) : studies::FormulationsPlan{};
  if (compare) {
    try {
      studies::check_plan(fplan);
    } catch (const std::invalid_argument& e) {
      throw InputError("(command line)", "--formulations", e.what());
    }
  }
  // A new or empty folder, or one a previous `hhcsim run` wrote (its files removed first; manifest.json).
  OutputFolder folder(o.out, "hhcsim run", "--out");
  const auto file = [&](const std::string& name) { return folder.file(name); };

  const int jobs = o.jobs > 0 ? o.jobs : default_jobs();
  const int extra = compare ? 2 : 1;  // + the formulations comparison, + the figures
  Progress progress(o.plan.steps() + extra, jobs > 1);
  const studies::RunResult r = studies::run_studies(rotor, o.plan, progress.callbacks(), jobs);

  namespace io = studies::io;
  write_file_atomically(file("modes.json"), io::modes_json(o.case_file, rotor, *r.modes).dump(2) + "\n");
  write_file_atomically(file("modes.csv"), io::modes_csv(*r.modes));
  hhc::fault::point("study");  // tests: a signal after the first result files are written
  write_file_atomically(file("trim.csv"), io::trim_csv(r.trims));
  write_file_atomically(file("response.csv"), io::response_csv(r.responses, rotor.rotor_case().discretization.modes));
  write_file_atomically(file("floquet.csv"), io::floquet_csv(r.responses));
  // The stability map: a post-pass tracking the branches over mu (docs/stability.md section 5).
  write_file_atomically(file("stability_map.csv"), io::stability_map_csv(studies::stability_map(r.responses)));
  // The hub-load time history at the HHC advance ratio (0.3; the OH-6A's 0.253).
  write_file_atomically(file("hub_history.csv"), io::hub_history_csv(r.responses, o.plan.hhc_mu));
  write_file_atomically(file("hhc.json"), io::hhc_json(o.case_file, r.hhc).dump(2) + "\n");
  json oj = json::array();
  for (const auto& s : r.open_loop) oj.push_back(io::open_loop_json(s));
  write_file_atomically(file("hhc_open_loop.json"), oj.dump(2) + "\n");
  write_file_atomically(file("phase.csv"), io::phase_csv(r.open_loop));
  write_file_atomically(file("linearity.csv"), io::linearity_csv(r.open_loop));
  write_file_atomically(file("loops.csv"), io::loops_csv(r.open_loop));

  // The formulations compared (--formulations): after the studies, one point after the other (each
  // trim and loop warm-starts its own responses).
  json comparison;
  if (compare) {
    const int step = o.plan.steps() + 1;
    progress.start(step, "formulations compared (" + std::to_string(fplan.formulations.size()) + " formulations)");
    studies::FormulationsProgress fprog;
    fprog.done = [](const std::string& aero, double mu, const std::string& f, bool converged, const std::string& stage,
                    double seconds) {
      std::cerr << fmt::format("hhcsim run:   formulation {} {} mu {:g}: {} ({:.1f} s)\n", f, aero, mu,
                               converged ? "converged" : "NOT CONVERGED (" + stage + ")", seconds);
    };
    comparison = studies::compare_formulations(rotor, o.case_file, fplan, fprog);
    write_file_atomically(file("formulations.json"), comparison.dump(2) + "\n");
    write_file_atomically(file("formulations.txt"), studies::formulations_table(comparison));
    progress.done(step, comparison["converged"].get<bool>());
  }

  json summary = io::summary_json(o.case_file, r);
  std::vector<std::string> figures = {"trim.png", "stability.png", "stability_map.png", "hubloads.png", "hub_history.png",
                                      "phase.png", "linearity.png", "loops.png"};
  if (compare) figures.push_back("formulations.png");
  folder.record(figures);
  if (compare)
    summary["studies"]["formulations"] = {{"converged", comparison["converged"]},
                                          {"formulations", fplan.formulations},
                                          {"aero", fplan.aero},
                                          {"mu", fplan.mu},
                                          {"closed_loop_iterations", fplan.closed_loop},
                                          {"files", {"formulations.json", "formulations.txt"}}};
  summary["figures"] = make_figures(o, progress, o.plan.steps() + extra, figures);
  const bool all_converged = r.converged() && (!compare || comparison["converged"].get<bool>());
  summary["converged"] = all_converged;
  summary["wall_s"] = seconds_since(t_start);
  write_file_atomically(file("summary.json"), summary.dump(2) + "\n");
  folder.finish();

  std::cout << io::summary_table(o.case_file, o.out, rotor, r);
  if (compare)
    std::cout << "\nformulations compared (formulations.txt; HHC: exact T, then the deterministic global loop, "
              << kFormulationsLoop << " iterations):\n"
              << studies::formulations_table(comparison);
  std::cout << fmt::format("\nfigures: {}\nconverged: {}   ({:.1f} s; summary.json)\n",
                           summary["figures"]["status"].get<std::string>(), all_converged ? "true" : "false",
                           seconds_since(t_start));
  if (!all_converged) {
    std::cerr << "hhcsim run: some studies did not converge (summary.json: converged false)\n";
    return 3;
  }
  return 0;
}

}  // namespace

void register_run(CLI::App& app, Action& action) {
  auto o = std::make_shared<RunOptions>();
  CLI::App* s = app.add_subcommand("run", "the report's studies of one rotor: modes, trim, response, hub loads, HHC");
  s->add_option("case", o->case_file, "case file (TOML)")->required();
  s->add_option("--out", o->out, "output folder (created)")->required();
  s->add_flag("--quick", o->plan.quick, "only mu = --hhc-mu and quasisteady aerodynamics");
  s->add_option("--mu", o->plan.mu, "advance ratios of the trim and response sweep (default 0 0.1 0.2 0.3 0.4)")
      ->expected(1, 20)
      ->check(CLI::Range(0.0, 0.99));
  s->add_option("--aero", o->plan.aero, "aerodynamic models of the studies (default quasisteady unsteady; OH-6A, chapter XI: unsteady)")
      ->expected(1, 2)
      ->check(CLI::IsMember({"quasisteady", "unsteady"}));
  s->add_option("--hhc-mu", o->plan.hhc_mu, "advance ratio of the HHC study (report: 0.3; OH-6A, chapter XI: 0.253)")
      ->check(CLI::Range(0.0, 0.99));
  s->add_option("--solver", o->solver,
                "periodic solver of every trim, response and HHC plant: quasilinearization (the report's, section 3.4) | "
                "harmonic-balance (Newton on the harmonics; docs/response.md)")
      ->check(CLI::IsMember({"quasilinearization", "harmonic-balance"}));
  s->add_flag("--no-plots", o->no_plots, "do not run scripts/plot_run.py");
  s->add_option("--formulations", o->formulations,
                "also compare these formulations (--loads variants, e.g. implicit ordered ordered-report; implicit is "
                "the reference and is added when missing) end to end: trim, Floquet, hub loads, exact T and a "
                "5-iteration deterministic global HHC loop each, at --formulations-mu for the run's --aero: "
                "formulations.json, formulations.txt, formulations.png (docs/ordering.md 6)")
      ->expected(1, 40);
  s->add_option("--formulations-mu", o->formulations_mu, "advance ratios of --formulations (default: --hhc-mu)")
      ->expected(1, 20)
      ->check(CLI::Range(0.0, 0.99));
  s->add_option("--jobs", o->jobs,
                "threads for the independent studies (default: the machine's cores; 1: one after the other); "
                "the output is the same for every N")
      ->check(CLI::Range(1, 256));
  s->callback([o, &action]() {
    o->plan.solver = response::parse_periodic_solver(o->solver);
    action = [o]() { return run_studies(*o); };
  });
}

}  // namespace hhc::cli
