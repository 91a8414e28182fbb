// Response, Floquet and hub-load benchmarks (docs/performance.md targets), measured side by side in one run:
// the soft-in-plane blade at mu = 0.3, unsteady aerodynamics, given controls, convergence norm 1e-6;
// analytic vs finite-difference Jacobians (same kernels, same tolerances). The full trim is in
// bench_trim.cpp, the HHC loop in bench_hhc.cpp; scripts/perf.sh runs them all.
#include <benchmark/benchmark.h>

#include <cmath>

#include "hhc/analysis/rotor_analysis.hpp"
#include "hhc/case.hpp"
#include "hhc/constants.hpp"
#include "hhc/hubloads/hubloads.hpp"
#include "hhc/response/periodic.hpp"
#include "hhc/structure/modes.hpp"

namespace {

using namespace hhc;

struct Fixture {
  analysis::RotorAnalysis rotor{load_case(std::string(HHC_SOURCE_DIR) + "/cases/soft_inplane.toml")};
  response::Controls ctl() const {
    response::Controls x;
    x.mu = 0.3, x.theta0 = 8 * kDeg, x.theta1s = -5 * kDeg, x.theta1c = 1.5 * kDeg, x.lambda = 0.02;
    return x;
  }
};

const Fixture& fixture() {
  static Fixture f;
  return f;
}

void response_floquet(benchmark::State& state, response::JacobianMode mode, int tabulate) {
  const auto& f = fixture();
  response::ModelOptions mo;
  mo.aero = response::AeroModel::unsteady;
  const auto mm = f.rotor.model(8 * kDeg, mo);
  const response::BladeModel& model = *mm.model;
  response::ResponseOptions ro;
  ro.jacobian = mode;
  ro.tabulate = tabulate;
  const auto& labels = mm.labels;
  int iterations = 0;
  for (auto _ : state) {
    auto r = response::solve_periodic(model, f.ctl(), ro, labels);
    if (!r.converged) state.SkipWithError("response did not converge");
    iterations = r.iterations;
    benchmark::DoNotOptimize(r.floquet.data());
  }
  state.counters["qlin_iterations"] = iterations;
}

void BM_ResponseFloquet_Analytic(benchmark::State& s) { response_floquet(s, response::JacobianMode::analytic, 65); }
void BM_ResponseFloquet_FD(benchmark::State& s) { response_floquet(s, response::JacobianMode::fd, 65); }
void BM_ResponseFloquet_Analytic_NoTable(benchmark::State& s) { response_floquet(s, response::JacobianMode::analytic, 0); }

void BM_HubLoads(benchmark::State& state) {
  const auto& f = fixture();
  const auto s = f.rotor.response(f.ctl(), response::ModelOptions{}, response::ResponseOptions{});
  for (auto _ : state) {
    auto h = f.rotor.hub_loads(s);
    benchmark::DoNotOptimize(h.CT);
  }
}

}  // namespace

BENCHMARK(BM_ResponseFloquet_Analytic)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_ResponseFloquet_FD)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_ResponseFloquet_Analytic_NoTable)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_HubLoads)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
