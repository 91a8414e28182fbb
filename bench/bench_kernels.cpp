// Kernel benchmarks (docs/performance.md targets; docs/performance.md "Kernels"; scripts/bench_kernels.sh).
//
// For every load kernel (implicit and ordered aerodynamic and inertia loads) at one physical state:
//   load          out only (jac = nullptr)
//   load_jac      out and the analytic Jacobian
//   fd_jac        central-difference Jacobian of the same kernel: 2 n_jac load evaluations
//                 (relative step 1e-6, as `hhc-verify jacobians`)
//   ginac         the same Program evaluated by hhc::derive::evaluate at 16 digits (GiNaC subs +
//                 evalf of every stage and output: the symbolic path the generated code replaces)
// Counters: ops = the generator's operation count of what is timed (KernelInfo::ops_load or
// ops_total; for fd_jac 2 n_jac ops_load), so GFLOP/s = ops / time. Ratios are computed from one
// run by scripts/bench_kernels.sh; nothing here is asserted.
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "generated/kernels.hpp"
#include "hhc/constants.hpp"
#include "hhc_derive/model.hpp"

namespace hk = hhc::kernels;

namespace {

// One physical state (forward flight, mu = 0.3, psi = 60 deg, station x0 = 0.75, HHC-sized pitch
// rates): every input of every kernel has a value here.
double state_value(const std::string& n) {
  static const std::map<std::string, double> v = {
      {"v", 0.01}, {"w", 0.04}, {"phi", 0.02}, {"v_x", 0.03}, {"w_x", 0.08},
      {"v_d", 0.01}, {"w_d", -0.05}, {"phi_d", 0.03}, {"v_x_d", 0.01}, {"w_x_d", -0.06},
      {"v_dd", -0.02}, {"w_dd", 0.05}, {"phi_dd", 0.1}, {"v_x_dd", 0.02}, {"w_x_dd", 0.04},
      {"u", -0.002}, {"u_d", 0.001}, {"u_dd", 0.0005},
      {"theta_G", 0.15}, {"theta_G_d", 0.2}, {"theta_G_dd", 0.8},
      {"H", 0.04}, {"H_TS", 0.03}, {"Q_TS", 0.08}, {"psi", hhc::kPi / 3}, {"x0", 0.75}, {"e1", 0.0},
      {"beta_p", 0.0}, {"mu", 0.3}, {"lambda", 0.04}, {"Rbar", 1.0}, {"bR", 0.0275}, {"x_A", 0.0},
      {"CD0_a", 0.01 / (2 * hhc::kPi)}, {"k_nc", 1.0}, {"s_rf", 1.0}, {"m", 1.0}, {"x_I", 0.0},
      {"I_m2", 5e-4}, {"I_m3", 5e-5}, {"EI_lag", 0.03}, {"EI_flap", 0.01}, {"GJ", 0.005},
      {"v_xx", 0.1}, {"w_xx", 0.1}, {"phi_x", 0.05}};
  auto it = v.find(n);
  return it == v.end() ? 0.1 : it->second;
}

std::vector<double> inputs_of(const hk::KernelInfo& k) {
  std::vector<double> x(static_cast<std::size_t>(k.n_in));
  for (int i = 0; i < k.n_in; ++i) x[static_cast<std::size_t>(i)] = state_value(k.in_names[i]);
  return x;
}

bool is_load_kernel(const std::string& n) { return n.rfind("aero_", 0) == 0 || n.rfind("inertia", 0) == 0; }

void BM_load(benchmark::State& st, const hk::KernelInfo* k) {
  std::vector<double> x = inputs_of(*k), out(static_cast<std::size_t>(k->n_out));
  for (auto _ : st) {
    k->fn(x.data(), out.data(), nullptr);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  st.counters["ops"] = static_cast<double>(k->ops_load);
  st.counters["flops"] = benchmark::Counter(static_cast<double>(k->ops_load), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_load_jac(benchmark::State& st, const hk::KernelInfo* k) {
  std::vector<double> x = inputs_of(*k), out(static_cast<std::size_t>(k->n_out)),
      jac(static_cast<std::size_t>(k->n_out * k->n_jac));
  for (auto _ : st) {
    k->fn(x.data(), out.data(), jac.data());
    benchmark::DoNotOptimize(jac.data());
    benchmark::ClobberMemory();
  }
  st.counters["ops"] = static_cast<double>(k->ops_total);
  st.counters["flops"] = benchmark::Counter(static_cast<double>(k->ops_total), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_fd_jac(benchmark::State& st, const hk::KernelInfo* k) {
  std::vector<double> x = inputs_of(*k), out(static_cast<std::size_t>(k->n_out)),
      op(static_cast<std::size_t>(k->n_out)), om(static_cast<std::size_t>(k->n_out)),
      jac(static_cast<std::size_t>(k->n_out * k->n_jac));
  for (auto _ : st) {
    k->fn(x.data(), out.data(), nullptr);
    for (int j = 0; j < k->n_jac; ++j) {
      const std::size_t c = static_cast<std::size_t>(k->jac_cols[j]);
      const double x0 = x[c], h = 1e-6 * std::max(1.0, std::fabs(x0));
      x[c] = x0 + h;
      k->fn(x.data(), op.data(), nullptr);
      x[c] = x0 - h;
      k->fn(x.data(), om.data(), nullptr);
      x[c] = x0;
      for (int i = 0; i < k->n_out; ++i)
        jac[static_cast<std::size_t>(i * k->n_jac + j)] =
            (op[static_cast<std::size_t>(i)] - om[static_cast<std::size_t>(i)]) / (2 * h);
    }
    benchmark::DoNotOptimize(jac.data());
    benchmark::ClobberMemory();
  }
  const double ops = static_cast<double>((2 * k->n_jac + 1) * k->ops_load);
  st.counters["ops"] = ops;
  st.counters["flops"] = benchmark::Counter(ops, benchmark::Counter::kIsIterationInvariantRate);
}

const std::vector<hhc::derive::Program>& programs() {
  static const std::vector<hhc::derive::Program> p = hhc::derive::all_programs();
  return p;
}

void BM_ginac(benchmark::State& st, const hk::KernelInfo* k) {
  const hhc::derive::Program* prog = nullptr;
  for (const auto& p : programs())
    if (p.name == k->name) prog = &p;
  if (!prog) {
    st.SkipWithError("no program");
    return;
  }
  const std::vector<double> x = inputs_of(*k);
  for (auto _ : st) {
    auto r = hhc::derive::evaluate(*prog, nullptr, x, 16, nullptr);
    benchmark::DoNotOptimize(r.data());
  }
  st.counters["ops"] = static_cast<double>(k->ops_load);
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  for (int i = 0; i < hk::kernel_count(); ++i) {
    const hk::KernelInfo* k = &hk::kernel(i);
    if (!is_load_kernel(k->name)) continue;
    const std::string n = k->name;
    benchmark::RegisterBenchmark(("load/" + n).c_str(), BM_load, k);
    benchmark::RegisterBenchmark(("load_jac/" + n).c_str(), BM_load_jac, k);
    benchmark::RegisterBenchmark(("fd_jac/" + n).c_str(), BM_fd_jac, k);
    benchmark::RegisterBenchmark(("ginac/" + n).c_str(), BM_ginac, k)->Unit(benchmark::kMicrosecond);
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
