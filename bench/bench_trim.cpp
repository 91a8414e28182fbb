// Trim benchmarks (docs/performance.md targets: "full propulsive trim < 1 s"; docs/performance.md "Trim";
// scripts/perf.sh). What `hhcsim trim cases/soft_inplane.toml --mu 0.3 [--aero quasisteady]` runs,
// with the CLI defaults (trim::FullTrimOptions{}, response::ModelOptions{} but the aerodynamics):
//   FullTrim/<aero>   the full propulsive trim (section 3.3.3) at mu = 0.3 from the default start
//   CaseSetup         load_case + analysis::RotorAnalysis (the frequency tuning; done once per command)
// Counters: responses = converged responses of the reduced model per trim, residual = final scaled
// residual norm. A trim that does not converge is reported as an error, never timed.
#include <benchmark/benchmark.h>

#include <string>

#include "hhc/analysis/rotor_analysis.hpp"
#include "hhc/case.hpp"
#include "hhc/structure/modes.hpp"
#include "hhc/trim/full_trim.hpp"

namespace {

using namespace hhc;

std::string case_path() { return std::string(HHC_SOURCE_DIR) + "/cases/soft_inplane.toml"; }

// After the first iteration the analysis's cache holds the reduced model's modes at the theta_0
// the trim tries (a cold trim also solves one 2-element eigenproblem per theta_0).
struct Fixture {
  analysis::RotorAnalysis rotor{load_case(case_path())};
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

void full_trim(benchmark::State& state, response::AeroModel aero, trim::TrimModel tm,
               response::PeriodicSolver solver = response::PeriodicSolver::quasilinearization,
               trim::TrimAlgorithm algorithm = trim::TrimAlgorithm::automatic) {
  const auto& f = fixture();
  trim::FullTrimOptions o;  // the CLI's: tolerance 1e-6, inner 1e-9
  o.model.aero = aero;
  o.trim_model = tm;
  o.response.solver = solver;
  o.algorithm = algorithm;
  int evaluations = 0, accelerator = 0, newton = 0, hub = 0;
  double solves_s = 0.0, hub_s = 0.0, sens_s = 0.0;
  double residual = 0.0, accel_s = 0.0, reported_s = 0.0;
  for (auto _ : state) {
    const auto r = f.rotor.full_trim(0.3, o);
    if (!r.converged) {
      state.SkipWithError(("trim did not converge: " + r.failure).c_str());
      return;
    }
    evaluations = r.response_evaluations;
    accelerator = r.accelerator_evaluations;
    residual = r.residual_norm;
    newton = r.newton_iterations, hub = r.hub_load_evaluations;
    solves_s = r.time_solves_s, hub_s = r.time_hub_loads_s, sens_s = r.time_sensitivity_s;
    accel_s = r.time_accelerator_s, reported_s = r.time_reported_s;
    benchmark::DoNotOptimize(r.x.theta0);
  }
  state.counters["responses"] = evaluations;
  state.counters["accelerator"] = accelerator;
  state.counters["accel_s"] = accel_s;
  state.counters["reported_s"] = reported_s;
  state.counters["residual"] = residual;
  state.counters["newton"] = newton;
  state.counters["hub_loads"] = hub;
  if (newton > 0) {
    state.counters["solves_s"] = solves_s;
    state.counters["hub_s"] = hub_s;
    state.counters["sens_s"] = sens_s;
  }
}

void BM_FullTrim_Quasisteady(benchmark::State& s) {
  full_trim(s, response::AeroModel::quasisteady, trim::TrimModel::reported);
}
void BM_FullTrim_Unsteady(benchmark::State& s) { full_trim(s, response::AeroModel::unsteady, trim::TrimModel::reported); }
// Harmonic balance as the response solver (--solver harmonic-balance): the Newton trim with the
// exact sensitivity of the harmonic-balance solution (the automatic choice), and today's
// accelerator + Broyden trim on the same harmonic-balance responses, for the ratio.
void BM_FullTrimNewtonHB_Quasisteady(benchmark::State& s) {
  full_trim(s, response::AeroModel::quasisteady, trim::TrimModel::reported, response::PeriodicSolver::harmonic_balance);
}
void BM_FullTrimNewtonHB_Unsteady(benchmark::State& s) {
  full_trim(s, response::AeroModel::unsteady, trim::TrimModel::reported, response::PeriodicSolver::harmonic_balance);
}
void BM_FullTrimQuasiNewtonHB_Quasisteady(benchmark::State& s) {
  full_trim(s, response::AeroModel::quasisteady, trim::TrimModel::reported, response::PeriodicSolver::harmonic_balance,
            trim::TrimAlgorithm::quasi_newton);
}
void BM_FullTrimQuasiNewtonHB_Unsteady(benchmark::State& s) {
  full_trim(s, response::AeroModel::unsteady, trim::TrimModel::reported, response::PeriodicSolver::harmonic_balance,
            trim::TrimAlgorithm::quasi_newton);
}
void BM_ReducedTrim_Quasisteady(benchmark::State& s) {
  full_trim(s, response::AeroModel::quasisteady, trim::TrimModel::reduced);
}
void BM_ReducedTrim_Unsteady(benchmark::State& s) { full_trim(s, response::AeroModel::unsteady, trim::TrimModel::reduced); }

void BM_CaseSetup(benchmark::State& state) {
  const std::string path = case_path();
  for (auto _ : state) {
    const analysis::RotorAnalysis rotor(load_case(path));
    benchmark::DoNotOptimize(&rotor);
    benchmark::ClobberMemory();
  }
}

}  // namespace

BENCHMARK(BM_FullTrim_Quasisteady)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_FullTrim_Unsteady)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_FullTrimNewtonHB_Quasisteady)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_FullTrimNewtonHB_Unsteady)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_FullTrimQuasiNewtonHB_Quasisteady)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_FullTrimQuasiNewtonHB_Unsteady)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_ReducedTrim_Quasisteady)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_ReducedTrim_Unsteady)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_CaseSetup)->Unit(benchmark::kMillisecond)->MinTime(0.5);
BENCHMARK_MAIN();
