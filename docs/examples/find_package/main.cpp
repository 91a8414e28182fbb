// hhc_modes_example CASE.toml: a program built against an installed hhc (find_package(hhc)).
// Loads a case file, computes the rotating coupled modes at the case's collective (section 3.1),
// calls one generated kernel directly, and solves one periodic response at given controls
// (quasisteady aerodynamics, section 3.4) with its Floquet exponents.
// Exit codes as hhc's tools: 0 success, 2 bad input, 3 not converged, 1 anything else.
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "generated/kernels.hpp"  // hhc::kernels: the generated kernels with analytic Jacobians
#include "hhc/analysis/rotor_analysis.hpp"  // hhc::analysis::RotorAnalysis: case -> tuned blade -> modes -> models
#include "hhc/case.hpp"

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

int run(const std::string& case_file) {
  // 1. The case file and its frequency targets (the tuned blade), then the rotating modes.
  const hhc::analysis::RotorAnalysis rotor(hhc::load_case(case_file));
  const hhc::Case& c = rotor.rotor_case();
  const int elements = c.discretization.elements;
  const hhc::structure::ModeSet& modes = *rotor.modes(c.collective);
  std::printf("case: %s\n", case_file.c_str());
  std::printf("elements: %d  collective_deg: %.6f\n", elements, c.collective / kDeg);
  double first_lag = NAN;
  for (const auto& m : modes.modes()) {
    const std::string dominant = hhc::structure::to_string(m.dominant);
    std::printf("mode %d: %.12f /rev %s\n", m.index, m.frequency_per_rev, dominant.c_str());
    if (dominant == "lag" && std::isnan(first_lag)) first_lag = m.frequency_per_rev;
  }
  std::printf("first_lag_per_rev: %.12f\n", first_lag);

  // 2. A generated kernel, called by name through the kernel index: the structural operator at
  //    zero pitch and twist with a pure lag curvature v_xx (Eqn 4.4: M_v = E I2 v_xx there).
  const hhc::kernels::KernelInfo* k = hhc::kernels::find_kernel("structural");
  if (k == nullptr) {
    std::fprintf(stderr, "hhc_modes_example: no generated kernel 'structural'\n");
    return 1;
  }
  std::vector<double> in(static_cast<std::size_t>(k->n_in), 0.0);
  std::vector<double> out(static_cast<std::size_t>(k->n_out), 0.0);
  std::vector<double> jac(static_cast<std::size_t>(k->n_out * k->n_jac), 0.0);
  double* EI_lag = nullptr;
  double* v_xx = nullptr;
  for (int i = 0; i < k->n_in; ++i) {
    const std::string name = k->in_names[i];
    if (name == "EI_lag") EI_lag = &in[static_cast<std::size_t>(i)];
    if (name == "v_xx") v_xx = &in[static_cast<std::size_t>(i)];
    if (name == "EI_flap") in[static_cast<std::size_t>(i)] = 30.0;
    if (name == "GJ") in[static_cast<std::size_t>(i)] = 2.0;
  }
  if (EI_lag == nullptr || v_xx == nullptr) {
    std::fprintf(stderr, "hhc_modes_example: kernel 'structural' has no input EI_lag or v_xx\n");
    return 1;
  }
  *EI_lag = 12.5;
  *v_xx = 0.02;
  k->fn(in.data(), out.data(), jac.data());
  std::printf("kernels: %d\n", hhc::kernels::kernel_count());
  std::printf("kernel structural: EI_lag %.6g v_xx %.6g -> %s %.17g\n", *EI_lag, *v_xx, k->out_names[0], out[0]);

  // 3. One periodic response at given controls (quasisteady aerodynamics, modes at the collective).
  hhc::response::Controls controls;
  controls.mu = 0.3;
  controls.theta0 = 8.0 * kDeg;
  controls.theta1s = -5.0 * kDeg;
  controls.theta1c = 1.5 * kDeg;
  controls.lambda = 0.02;
  controls.hhc_frequency = c.rotor.blades;
  hhc::response::ModelOptions mo;
  mo.aero = hhc::response::AeroModel::quasisteady;
  hhc::response::ResponseOptions ro;
  ro.harmonics = c.discretization.harmonics;
  const auto r = rotor.response(controls, mo, ro).result;
  if (!r.converged) {
    std::fprintf(stderr, "hhc_modes_example: periodic response did not converge: %s\n", r.failure.c_str());
    return 3;
  }
  std::printf("response: mu 0.3 theta0 8 theta1s -5 theta1c 1.5 deg lambda 0.02 quasisteady: converged in %d iterations\n",
              r.iterations);
  std::printf("response y1_mean: %.17g\n", r.y.c(0, 0));
  for (std::size_t i = 0; i < r.floquet.size(); ++i) {
    const auto& e = r.floquet[i];
    std::printf("floquet %zu: %.17g %+.17g i %s\n", i + 1, e.real, e.imag, e.dominant.c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: hhc_modes_example CASE.toml\n");
    return 2;
  }
  try {
    return run(argv[1]);
  } catch (const hhc::InputError& e) {
    std::fprintf(stderr, "hhc_modes_example: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hhc_modes_example: %s\n", e.what());
    return 1;
  }
}
