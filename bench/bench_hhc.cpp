// HHC benchmarks (docs/performance.md targets: "transfer matrix + 5 closed-loop HHC iterations < 3 s";
// docs/performance.md "HHC"; docs/validation-hhc.md section 6; scripts/perf.sh).
//
// One iteration is what `hhcsim hhc cases/soft_inplane.toml --mu 0.3 [--aero quasisteady]` computes
// with the CLI defaults (fixed-gain controller, global mode, later-study noise, lambda 1, objective
// shears, 5 iterations, the case's harmonics, response tolerance 1e-6), from the case already loaded:
//   trim       full propulsive trim at mu = 0.3 (as trim_at in runtime/app/hhc.cpp)
//   T          the initial transfer matrix, either
//                Increments: baseline + 1/3-degree increments (section 8.4, transfer_matrix_increments)
//                Exact:      from the sensitivity of the periodic solution (transfer_matrix_exact with the
//                            CLI's load step 1e-3 deg, as `hhcsim hhc-open --exact`)
//   loop       run_closed_loop given that T (as `hhcsim run` does): baseline (warm-started) + 5
//              closed-loop responses with hub loads. Both variants share this loop; they differ in T only.
//              (`hhcsim hhc --transfer increments` reuses the increments' baseline: one response fewer.)
// Counters (averages per iteration, CPU ms of the process): trim_ms, transfer_ms (building the plant,
// i.e. the modes at the trimmed collective, and T), loop_ms; responses
// (converged periodic responses); the final N_b/rev peak-to-peak of the three hub shears in percent of
// the baseline (vt_pct, lt_pct, ln_pct), so that the two T's are compared at their outcome too.
// The *_Threads2 variants run the plant and the trim with ResponseOptions::threads = 2 (the plant's
// Floquet analyses beside the next responses, docs/hhc.md "Threads"; *_InTurn: each analysis in its
// turn on both threads, PlantOptions::concurrent_floquet false): their counters are WALL
// ms (the process's CPU time counts both threads) and the benchmark's time is real time; run them
// pinned to two cores (taskset -c 0,1) against the serial ones on one (taskset -c 0). Their result
// counters (responses, *_pct) are those of the serial variants, bit for bit. process_cpu_ms: the CPU
// time of all threads of the process per iteration, trim included (the work done).
#include <benchmark/benchmark.h>

#include <time.h>

#include <string>

#include "hhc/analysis/rotor_analysis.hpp"
#include "hhc/case.hpp"
#include "hhc/hhc/plant.hpp"
#include "hhc/structure/modes.hpp"
#include "hhc/trim/full_trim.hpp"

namespace {

using namespace hhc;

// CPU time of the process in ms (the serial variants): the split below is then comparable with
// Google Benchmark's cpu_time on a machine shared with other jobs.
double cpu_now() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}
// Wall time in ms (the threaded variants).
double wall_now() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

struct Fixture {
  analysis::RotorAnalysis rotor{load_case(std::string(HHC_SOURCE_DIR) + "/cases/soft_inplane.toml")};
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

enum class Transfer { increments, exact };

void hhc_loop(benchmark::State& state, response::AeroModel aero, Transfer transfer,
              response::PeriodicSolver solver = response::PeriodicSolver::quasilinearization, int threads = 1,
              bool concurrent_floquet = true) {
  const auto& f = fixture();
  // Serial: CPU time of the process; threaded: wall time.
  const auto now = threads > 1 ? wall_now : cpu_now;
  const auto ms_since = [&](double t0) { return now() - t0; };
  constexpr double mu = 0.3;
  double trim_ms = 0.0, transfer_ms = 0.0, loop_ms = 0.0, responses = 0.0;
  double pct[3] = {0.0, 0.0, 0.0};
  double process_cpu_ms = 0.0;
  for (auto _ : state) {
    const double c0 = cpu_now();
    double t0 = now();
    trim::FullTrimOptions fo;
    fo.model.aero = aero;
    fo.response.solver = solver;
    fo.response.threads = threads;
    const auto t = f.rotor.trim(analysis::TrimMethod::full, mu, fo);
    if (!t.converged) {
      state.SkipWithError(("trim did not converge: " + t.failure).c_str());
      return;
    }
    const response::Controls ctl = f.rotor.controls(t);
    hhcloop::PlantOptions po;
    po.model.aero = aero;
    po.response.harmonics = f.rotor.rotor_case().discretization.harmonics;
    po.response.tolerance = 1e-6;
    po.response.solver = solver;
    po.response.threads = threads;
    po.concurrent_floquet = concurrent_floquet;
    po.objective = hhcloop::Objective::shears;
    hhcloop::ClosedLoopOptions lo;  // the CLI defaults: fixed-gain, global, later noise, lambda 1
    lo.controller = hhcloop::ControllerKind::fixed_gain;
    lo.mode = control::Model::kGlobal;
    lo.iterations = 5;
    trim_ms += ms_since(t0);
    t0 = now();
    hhcloop::NonlinearPlant plant(f.rotor, ctl, po);  // the model at the trimmed collective
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(6);
    const hhcloop::TransferResult T0 = transfer == Transfer::increments
                                           ? hhcloop::transfer_matrix_increments(plant, zero, 1.0 / 3.0, false)
                                           : hhcloop::transfer_matrix_exact(plant, zero, 1e-3);
    if (!T0.converged) {
      state.SkipWithError(("response did not converge: " + T0.diagnostics.failure).c_str());
      return;
    }
    transfer_ms += ms_since(t0);
    t0 = now();
    const auto res = hhcloop::run_closed_loop(plant, lo, &T0.T);
    if (!res.converged) {
      state.SkipWithError(("response did not converge: " + res.diagnostics.failure).c_str());
      return;
    }
    loop_ms += ms_since(t0);
    process_cpu_ms += cpu_now() - c0;
    responses += plant.responses();
    const auto& b0 = res.evaluations.front().loads;
    const auto& bl = res.evaluations.back().loads;
    for (std::size_t k = 0; k < 3; ++k) pct[k] = 100.0 * bl.hub[k].peak_to_peak / b0.hub[k].peak_to_peak;
    benchmark::DoNotOptimize(res.T_initial.data());
  }
  using C = benchmark::Counter;
  state.counters["trim_ms"] = C(trim_ms, C::kAvgIterations);
  state.counters["transfer_ms"] = C(transfer_ms, C::kAvgIterations);
  state.counters["loop_ms"] = C(loop_ms, C::kAvgIterations);
  state.counters["responses"] = C(responses, C::kAvgIterations);
  state.counters["process_cpu_ms"] = C(process_cpu_ms, C::kAvgIterations);  // all threads, trim included
  state.counters["vt_pct"] = pct[0];
  state.counters["lt_pct"] = pct[1];
  state.counters["ln_pct"] = pct[2];
}

void BM_HHC_Increments_Quasisteady(benchmark::State& s) { hhc_loop(s, response::AeroModel::quasisteady, Transfer::increments); }
void BM_HHC_Exact_Quasisteady(benchmark::State& s) { hhc_loop(s, response::AeroModel::quasisteady, Transfer::exact); }
void BM_HHC_Increments_Unsteady(benchmark::State& s) { hhc_loop(s, response::AeroModel::unsteady, Transfer::increments); }
void BM_HHC_Exact_Unsteady(benchmark::State& s) { hhc_loop(s, response::AeroModel::unsteady, Transfer::exact); }
// The same loop with every trim and plant response by harmonic balance (hhcsim hhc --solver harmonic-balance).
void BM_HHC_Increments_Quasisteady_HB(benchmark::State& s) {
  hhc_loop(s, response::AeroModel::quasisteady, Transfer::increments, response::PeriodicSolver::harmonic_balance);
}
void BM_HHC_Increments_Unsteady_HB(benchmark::State& s) {
  hhc_loop(s, response::AeroModel::unsteady, Transfer::increments, response::PeriodicSolver::harmonic_balance);
}
// The same with the plant on two threads (wall-clock counters).
void BM_HHC_Increments_Quasisteady_HB_Threads2(benchmark::State& s) {
  hhc_loop(s, response::AeroModel::quasisteady, Transfer::increments, response::PeriodicSolver::harmonic_balance, 2);
}
void BM_HHC_Increments_Unsteady_HB_Threads2(benchmark::State& s) {
  hhc_loop(s, response::AeroModel::unsteady, Transfer::increments, response::PeriodicSolver::harmonic_balance, 2);
}
// Two threads, each Floquet analysis in its turn on both (PlantOptions::concurrent_floquet false).
void BM_HHC_Increments_Unsteady_HB_Threads2_InTurn(benchmark::State& s) {
  hhc_loop(s, response::AeroModel::unsteady, Transfer::increments, response::PeriodicSolver::harmonic_balance, 2, false);
}
void BM_HHC_Increments_Unsteady_Threads2(benchmark::State& s) {
  hhc_loop(s, response::AeroModel::unsteady, Transfer::increments, response::PeriodicSolver::quasilinearization, 2);
}

}  // namespace

// Fixed iteration counts: one iteration takes about a second, so the count is the repeat count.
BENCHMARK(BM_HHC_Increments_Quasisteady)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_HHC_Exact_Quasisteady)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_HHC_Increments_Unsteady)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_HHC_Exact_Unsteady)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_HHC_Increments_Quasisteady_HB)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_HHC_Increments_Unsteady_HB)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_HHC_Increments_Quasisteady_HB_Threads2)->Unit(benchmark::kMillisecond)->Iterations(2)->UseRealTime();
BENCHMARK(BM_HHC_Increments_Unsteady_HB_Threads2)->Unit(benchmark::kMillisecond)->Iterations(2)->UseRealTime();
BENCHMARK(BM_HHC_Increments_Unsteady_HB_Threads2_InTurn)->Unit(benchmark::kMillisecond)->Iterations(2)->UseRealTime();
BENCHMARK(BM_HHC_Increments_Unsteady_Threads2)->Unit(benchmark::kMillisecond)->Iterations(2)->UseRealTime();
BENCHMARK_MAIN();
