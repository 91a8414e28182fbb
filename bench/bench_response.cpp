// Response, Floquet and hub-load benchmarks (docs/performance.md targets), measured side by side in one run:
// the soft-in-plane blade at mu = 0.3, unsteady aerodynamics, given controls, convergence norm 1e-6;
// analytic vs finite-difference Jacobians (same kernels, same tolerances). The full trim is in
// bench_trim.cpp, the HHC loop in bench_hhc.cpp; scripts/perf.sh runs them all.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>

#include "hhc/analysis/rotor_analysis.hpp"
#include "hhc/case.hpp"
#include "hhc/constants.hpp"
#include "hhc/hubloads/hubloads.hpp"
#include "hhc/response/augmented.hpp"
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

void response_floquet(benchmark::State& state, response::JacobianMode mode, int tabulate,
                      response::Linearization lin = response::Linearization::frozen_H, int gauss_per_element = 8) {
  const auto& f = fixture();
  response::ModelOptions mo;
  mo.aero = response::AeroModel::unsteady;
  mo.gauss_per_element = gauss_per_element;
  const auto mm = f.rotor.model(8 * kDeg, mo);
  const response::BladeModel& model = *mm.model;
  response::ResponseOptions ro;
  ro.jacobian = mode;
  ro.tabulate = tabulate;
  const bool full = lin == response::Linearization::full;
  ro.floquet = !full;  // full: the augmented Floquet analysis replaces the frozen-H one
  const auto& labels = mm.labels;
  int iterations = 0;
  for (auto _ : state) {
    auto r = response::solve_periodic(model, f.ctl(), ro, labels);
    if (!r.converged) state.SkipWithError("response did not converge");
    iterations = r.iterations;
    if (full) {
      response::AugmentedFloquet af;
      const double rtol = std::clamp(0.01 * r.history.back().norm, ro.rtol_min, r.history.back().rtol);
      if (!response::augmented_floquet(model, f.ctl(), r.y, r.H, ro, rtol, labels, af))
        state.SkipWithError("augmented Floquet failed");
      benchmark::DoNotOptimize(af.structural.data());
    }
    benchmark::DoNotOptimize(r.floquet.data());
  }
  state.counters["qlin_iterations"] = iterations;
  state.counters["states"] = 2 * model.modes() + (lin == response::Linearization::full ? 2 * static_cast<int>(model.stations().size()) : 0);
}

// The default: frozen H (12 Floquet states).
void BM_ResponseFloquet_Analytic(benchmark::State& s) { response_floquet(s, response::JacobianMode::analytic, 65); }
// The full linearization (the augmented states of the 40 stations in the Floquet state: 92 states),
// side by side with the one above.
void BM_ResponseFloquet_Full(benchmark::State& s) {
  response_floquet(s, response::JacobianMode::analytic, 65, response::Linearization::full);
}
// Growth with stations: 5 elements x {4, 8, 12} Gauss points = 20, 40, 60 stations (52, 92, 132 states).
void BM_ResponseFloquet_Full_GaussPerElement(benchmark::State& s) {
  response_floquet(s, response::JacobianMode::analytic, 65, response::Linearization::full, static_cast<int>(s.range(0)));
}
void BM_ResponseFloquet_FrozenH_GaussPerElement(benchmark::State& s) {
  response_floquet(s, response::JacobianMode::analytic, 65, response::Linearization::frozen_H, static_cast<int>(s.range(0)));
}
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
BENCHMARK(BM_ResponseFloquet_Full)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_ResponseFloquet_Full_GaussPerElement)->Arg(4)->Arg(8)->Arg(12)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ResponseFloquet_FrozenH_GaussPerElement)->Arg(4)->Arg(8)->Arg(12)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ResponseFloquet_FD)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_ResponseFloquet_Analytic_NoTable)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_HubLoads)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
