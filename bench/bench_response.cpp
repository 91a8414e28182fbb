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
#include "hhc/response/harmonic_balance.hpp"
#include "hhc/response/periodic.hpp"
#include "hhc/structure/modes.hpp"

#include "generated/interface.hpp"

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
                      response::Linearization lin = response::Linearization::frozen_H, int gauss_per_element = 8,
                      response::ResponseOptions::AugmentedIntegrator integ = response::ResponseOptions::AugmentedIntegrator::structured,
                      int modes = -1) {
  const auto& f = fixture();
  response::ModelOptions mo;
  mo.aero = response::AeroModel::unsteady;
  mo.gauss_per_element = gauss_per_element;
  const auto mm = modes > 0 ? f.rotor.model(8 * kDeg, mo, 5, modes) : f.rotor.model(8 * kDeg, mo);  // 5: the case's elements
  const response::BladeModel& model = *mm.model;
  response::ResponseOptions ro;
  ro.jacobian = mode;
  ro.tabulate = tabulate;
  ro.augmented_integrator = integ;
  const bool full = lin == response::Linearization::full;
  ro.floquet = !full;  // full: the augmented Floquet analysis replaces the frozen-H one
  const auto& labels = mm.labels;
  int iterations = 0, fl_steps = 0;
  long fl_rhs = 0;
  for (auto _ : state) {
    auto r = response::solve_periodic(model, f.ctl(), ro, labels);
    if (!r.converged) state.SkipWithError(("response did not converge: " + r.failure).c_str());
    iterations = r.iterations;
    if (full) {
      response::AugmentedFloquet af;
      const double rtol = std::clamp(0.01 * r.history.back().norm, ro.rtol_min, r.history.back().rtol);
      if (!response::augmented_floquet(model, f.ctl(), r.y, r.H, ro, rtol, labels, af))
        state.SkipWithError("augmented Floquet failed");
      benchmark::DoNotOptimize(af.structural.data());
      fl_steps = af.steps;
      fl_rhs = af.rhs_evaluations;
    }
    benchmark::DoNotOptimize(r.floquet.data());
  }
  state.counters["qlin_iterations"] = iterations;
  if (full) state.counters["floquet_steps"] = fl_steps, state.counters["floquet_rhs"] = static_cast<double>(fl_rhs);
  state.counters["states"] = 2 * model.modes() + (lin == response::Linearization::full ? 2 * static_cast<int>(model.stations().size()) : 0);
}

// The default: frozen H (12 Floquet states).
void BM_ResponseFloquet_Analytic(benchmark::State& s) { response_floquet(s, response::JacobianMode::analytic, 65); }
// The full linearization (the augmented states of the 40 stations in the Floquet state: 92 states),
// side by side with the one above.
void BM_ResponseFloquet_Full(benchmark::State& s) {
  response_floquet(s, response::JacobianMode::analytic, 65, response::Linearization::full);
}
void BM_ResponseFloquet_Full_Integrator(benchmark::State& s) {
  response_floquet(s, response::JacobianMode::analytic, 65, response::Linearization::full, 8,
                   static_cast<response::ResponseOptions::AugmentedIntegrator>(s.range(0)));
}
// Arg 0: the structured Lawson RK4 integrator; 1: CVODE Adams, the reference; 2: Lawson-DOP853.
BENCHMARK(BM_ResponseFloquet_Full_Integrator)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);
// Growth with stations: 5 elements x {4, 8, 12} Gauss points = 20, 40, 60 stations (52, 92, 132 states).
void BM_ResponseFloquet_Full_GaussPerElement(benchmark::State& s) {
  response_floquet(s, response::JacobianMode::analytic, 65, response::Linearization::full, static_cast<int>(s.range(0)));
}
void BM_ResponseFloquet_FrozenH_GaussPerElement(benchmark::State& s) {
  response_floquet(s, response::JacobianMode::analytic, 65, response::Linearization::frozen_H, static_cast<int>(s.range(0)));
}
// Growth with modes (range 0: 4, 6, 8, 12) of response + Floquet with the full linearization (the case's
// 5 elements x 8 Gauss points: 2m + 80 Floquet states).
void BM_ResponseFloquet_Full_Modes(benchmark::State& s) {
  response_floquet(s, response::JacobianMode::analytic, 65, response::Linearization::full, 8,
                   response::ResponseOptions::AugmentedIntegrator::structured, static_cast<int>(s.range(0)));
}
// Response + full-linearization Floquet as the product runs it (response::full_floquet after the periodic
// solver), the issue-15 point (6 modes, 5 harmonics, the case's 5 elements x 8 Gauss points, unsteady,
// mu = 0.3: 92 Floquet states), with ResponseOptions::threads = threads.
void full_floquet_point(benchmark::State& state, response::PeriodicSolver solver, int threads) {
  const auto& f = fixture();
  response::ModelOptions mo;
  mo.aero = response::AeroModel::unsteady;
  const auto mm = f.rotor.model(8 * kDeg, mo);
  const response::BladeModel& model = *mm.model;
  response::ResponseOptions ro;
  ro.solver = solver;
  ro.floquet = false;  // the full-linearization analysis replaces the frozen-H one
  ro.threads = threads;
  int iterations = 0, steps = 0;
  for (auto _ : state) {
    auto r = response::solve_periodic(model, f.ctl(), ro, mm.labels);
    response::AugmentedFloquet af;
    if (!response::full_floquet(model, f.ctl(), ro, mm.labels, r, af))
      state.SkipWithError(("response or full Floquet failed: " + r.failure).c_str());
    iterations = r.iterations;
    steps = af.steps;
    benchmark::DoNotOptimize(r.floquet.data());
  }
  state.counters["iterations"] = iterations;
  state.counters["floquet_steps"] = steps;
}
// Arg 0: quasilinearization, the default; 1: harmonic balance; one thread.
void BM_ResponseFloquet_Full_Solver(benchmark::State& state) {
  full_floquet_point(state,
                     state.range(0) != 0 ? response::PeriodicSolver::harmonic_balance
                                         : response::PeriodicSolver::quasilinearization,
                     1);
}
// Harmonic balance on range(0) threads (wall time: the threads run the column blocks of the
// full-linearization Floquet analysis, docs/performance.md).
void BM_ResponseFloquet_Full_Threads(benchmark::State& state) {
  full_floquet_point(state, response::PeriodicSolver::harmonic_balance, static_cast<int>(state.range(0)));
}
void BM_ResponseFloquet_FD(benchmark::State& s) { response_floquet(s, response::JacobianMode::fd, 65); }
void BM_ResponseFloquet_Analytic_NoTable(benchmark::State& s) { response_floquet(s, response::JacobianMode::analytic, 0); }

// Harmonic balance (Newton on the harmonics, Magnus Floquet) against quasilinearization, the same
// case, controls and harmonics; and the growth of both with modes (range 0), harmonics (range 1) and
// finite elements (range 2). Counter `floor_ms`: the kernel work alone (model evaluations x the time
// of one evaluation with Jacobians, measured in BM_Evaluate), filled by scripts reading the output.
void solver_scaling(benchmark::State& state, response::PeriodicSolver solver, int threads = 1) {
  const auto& f = fixture();
  const int modes = static_cast<int>(state.range(0)), nh = static_cast<int>(state.range(1)),
            elements = static_cast<int>(state.range(2));
  response::ModelOptions mo;
  mo.aero = response::AeroModel::unsteady;
  const auto mm = f.rotor.model(8 * kDeg, mo, elements, modes);
  const response::BladeModel& model = *mm.model;
  response::ResponseOptions ro;
  ro.harmonics = nh;
  ro.solver = solver;
  ro.threads = threads;
  const auto& labels = mm.labels;
  int iterations = 0;
  long evaluations = 0;
  double jacobian_s = 0.0;
  for (auto _ : state) {
    auto r = response::solve_periodic(model, f.ctl(), ro, labels);
    if (!r.converged) state.SkipWithError(("response did not converge: " + r.failure).c_str());
    iterations = r.iterations;
    evaluations = r.model_evaluations + r.rhs_evaluations;
    jacobian_s += r.time_jacobian_s;
    benchmark::DoNotOptimize(r.floquet.data());
  }
  state.counters["iterations"] = iterations;
  state.counters["linearizations"] = static_cast<double>(evaluations);
  // Wall time per response in the evaluations with Jacobians (the QL table, the HB passes and the
  // Floquet tables: the parts that run on ResponseOptions::threads).
  if (state.iterations() > 0) state.counters["jacobian_ms"] = 1e3 * jacobian_s / static_cast<double>(state.iterations());
}
void BM_Response_HarmonicBalance(benchmark::State& s) { solver_scaling(s, response::PeriodicSolver::harmonic_balance); }
void BM_Response_Quasilinearization(benchmark::State& s) { solver_scaling(s, response::PeriodicSolver::quasilinearization); }
// Threads inside one analysis (ResponseOptions::threads, docs/performance.md "Threads inside one
// analysis"): {modes, harmonics, elements, threads}, timed by the wall clock (UseRealTime: the CPU
// time of the calling thread alone would leave out the others); the results are bitwise those of
// one thread (tests/test_parallel.cpp). Run pinned to as many CPUs as threads (taskset -c 0,1).
void BM_Response_HarmonicBalanceThreads(benchmark::State& s) {
  solver_scaling(s, response::PeriodicSolver::harmonic_balance, static_cast<int>(s.range(3)));
}
void BM_Response_QuasilinearizationThreads(benchmark::State& s) {
  solver_scaling(s, response::PeriodicSolver::quasilinearization, static_cast<int>(s.range(3)));
}

// One model evaluation: arg 0 a residual only; 1 with the Jacobians and the parameter Jacobians (what a
// collocation point of the harmonic balance and a full-linearization table point cost); 2 with the
// Jacobians R_y, R_y*, R_y** only (a B(psi) table point of the quasilinearization and the frozen-H Floquet);
// 3 the residual and R_y** only (evaluate_acceleration_jacobian: an azimuth of the hub loads).
void BM_Evaluate(benchmark::State& state) {
  const auto& f = fixture();
  const auto mm = f.rotor.model(8 * kDeg, response::ModelOptions{});
  const response::BladeModel& model = *mm.model;
  const int m = model.modes();
  Eigen::VectorXd y = Eigen::VectorXd::Constant(m, 0.01), yd = y, ydd = y;
  const std::vector<double> H(model.stations().size(), 0.01);
  response::Evaluation ev;
  response::ParameterJacobians pj;
  const bool jac = state.range(0) != 0, with_pj = state.range(0) == 1;
  const bool acceleration = state.range(0) == 3;
  for (auto _ : state) {
    if (acceleration)
      model.evaluate_acceleration_jacobian(y, yd, ydd, 0.7, f.ctl(), H, ev);
    else
      model.evaluate(y, yd, ydd, 0.7, f.ctl(), H, jac, ev, 0.0, with_pj ? &pj : nullptr);
    benchmark::DoNotOptimize(ev.R.data());
  }
}

// The floor of one evaluation: the generated kernels alone (inertia, structural and unsteady
// aerodynamics, arg 1: with their Jacobians, 0: loads only) at every station of the model of BM_Evaluate,
// inputs gathered once outside the timed loop: no gathering, projection or residual.
void BM_EvaluateKernelsOnly(benchmark::State& state) {
  namespace hk = hhc::kernels;
  namespace ks = hk::spec;
  const auto& f = fixture();
  const auto mm = f.rotor.model(8 * kDeg, response::ModelOptions{});
  const auto& st = mm.model->stations();
  const bool jac = state.range(0) != 0;
  auto inputs = [&](const auto& symbols, const response::Station& s) {
    std::vector<double> in;
    for (hk::Symbol q : symbols) {
      double v = 0.01;  // states and their derivatives
      switch (q) {
        case hk::Symbol::psi: v = 0.7; break;
        case hk::Symbol::x0: v = s.x0; break;
        case hk::Symbol::theta_G: v = 8 * kDeg + s.twist; break;
        case hk::Symbol::mu: v = 0.3; break;
        case hk::Symbol::lambda: v = 0.02; break;
        case hk::Symbol::Rbar: v = mm.model->Rbar(); break;
        case hk::Symbol::bR: v = mm.model->bR(); break;
        case hk::Symbol::e1: v = mm.model->e1(); break;
        case hk::Symbol::beta_p: v = mm.model->beta_p(); break;
        case hk::Symbol::x_A: v = s.x_A; break;
        case hk::Symbol::m: v = s.m; break;
        case hk::Symbol::x_I: v = s.x_I; break;
        case hk::Symbol::I_m2: v = s.I_m2; break;
        case hk::Symbol::I_m3: v = s.I_m3; break;
        case hk::Symbol::EI_lag: v = s.EI_lag; break;
        case hk::Symbol::EI_flap: v = s.EI_flap; break;
        case hk::Symbol::GJ: v = s.GJ; break;
        case hk::Symbol::k_nc: case hk::Symbol::s_rf: case hk::Symbol::Q_TS: v = 1.0; break;
        default: break;
      }
      in.push_back(v);
    }
    return in;
  };
  std::vector<std::vector<double>> ia, ii, is;
  for (const auto& s : st) {
    ia.push_back(inputs(ks::aero_unsteady::in_symbols, s));
    ii.push_back(inputs(ks::inertia::in_symbols, s));
    is.push_back(inputs(ks::structural::in_symbols, s));
  }
  double out[16], J[16 * 64];
  for (auto _ : state) {
    for (std::size_t n = 0; n < st.size(); ++n) {
      ks::inertia::fn(ii[n].data(), out, jac ? J : nullptr);
      ks::structural::fn(is[n].data(), out, jac ? J : nullptr);
      ks::aero_unsteady::fn(ia[n].data(), out, jac ? J : nullptr);
      benchmark::DoNotOptimize(out[0]);
      benchmark::DoNotOptimize(J[0]);
    }
  }
  state.counters["stations"] = static_cast<double>(st.size());
}

void BM_HubLoads(benchmark::State& state) {
  const auto& f = fixture();
  const auto s = f.rotor.response(f.ctl(), response::ModelOptions{}, response::ResponseOptions{});
  for (auto _ : state) {
    auto h = f.rotor.hub_loads(s);
    benchmark::DoNotOptimize(h.CT);
  }
}
// The same on range(0) threads (HubLoadOptions::threads), wall clock.
void BM_HubLoadsThreads(benchmark::State& state) {
  const auto& f = fixture();
  const auto s = f.rotor.response(f.ctl(), response::ModelOptions{}, response::ResponseOptions{});
  hubloads::HubLoadOptions ho;
  ho.threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    auto h = f.rotor.hub_loads(s, analysis::HubQuadrature::eom, ho);
    benchmark::DoNotOptimize(h.CT);
  }
}

}  // namespace

BENCHMARK(BM_ResponseFloquet_Analytic)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_ResponseFloquet_Full)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_ResponseFloquet_Full_GaussPerElement)->Arg(4)->Arg(8)->Arg(12)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ResponseFloquet_FrozenH_GaussPerElement)->Arg(4)->Arg(8)->Arg(12)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ResponseFloquet_Full_Modes)->Arg(4)->Arg(6)->Arg(8)->Arg(12)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ResponseFloquet_Full_Solver)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_ResponseFloquet_Full_Threads)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(BM_ResponseFloquet_FD)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_ResponseFloquet_Analytic_NoTable)->Unit(benchmark::kMillisecond)->MinTime(2.0);
// {modes, harmonics, elements}: the point (6, 5, case's 5) first, then one parameter varied.
#define HHC_SCALING(B)                                                                                       \
  BENCHMARK(B)                                                                                              \
      ->Args({6, 5, 5})                                                                                     \
      ->Args({3, 5, 5})                                                                                     \
      ->Args({9, 5, 5})                                                                                     \
      ->Args({12, 5, 5})                                                                                    \
      ->Args({6, 3, 5})                                                                                     \
      ->Args({6, 8, 5})                                                                                     \
      ->Args({6, 10, 5})                                                                                    \
      ->Args({6, 5, 10})                                                                                    \
      ->Args({6, 5, 20})                                                                                    \
      ->Unit(benchmark::kMillisecond)
HHC_SCALING(BM_Response_HarmonicBalance);
HHC_SCALING(BM_Response_Quasilinearization);
BENCHMARK(BM_Evaluate)->Arg(0)->Arg(1)->Arg(2)->Arg(3)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_EvaluateKernelsOnly)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_HubLoads)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Response_QuasilinearizationThreads)->Args({6, 5, 5, 1})->Args({6, 5, 5, 2})->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Response_HarmonicBalanceThreads)->Args({6, 5, 5, 1})->Args({6, 5, 5, 2})->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_HubLoadsThreads)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
