// hhc-verify jacobians: generated analytic Jacobians vs Ceres numerical differentiation.
#include <ceres/ceres.h>
#include <ceres/dynamic_numeric_diff_cost_function.h>

#include <algorithm>
#include <cmath>

#include "checks.hpp"
#include "hhc_common/fault.hpp"
#include "generated/kernels.hpp"
#include "sampling.hpp"

namespace hhc::verify {

namespace {

// The kernel as a Ceres cost function of its Jacobian inputs (other inputs held fixed).
class KernelCost final : public ceres::CostFunction {
 public:
  KernelCost(const hhc::kernels::KernelInfo& k, std::vector<double> base) : k_(k), base_(std::move(base)) {
    set_num_residuals(k.n_out);
    mutable_parameter_block_sizes()->push_back(k.n_jac);
  }
  bool Evaluate(double const* const* p, double* residuals, double** jacobians) const override {
    std::vector<double> in = base_;
    for (int j = 0; j < k_.n_jac; ++j) in[static_cast<std::size_t>(k_.jac_cols[j])] = p[0][j];
    k_.fn(in.data(), residuals, (jacobians && jacobians[0]) ? jacobians[0] : nullptr);
    if (jacobians && jacobians[0] && k_.name == std::string(hhc::fault::argument("jacobian"))) {
      // Test hook (HHC_TEST_FAULT=jacobian:KERNEL): a deliberately wrong derivative, the largest
      // entry off by a relative 1e-4, which the comparison below must report.
      double* J = jacobians[0];
      const int n = k_.n_out * k_.n_jac;
      int big = 0;
      for (int i = 1; i < n; ++i)
        if (std::fabs(J[i]) > std::fabs(J[big])) big = i;
      J[big] *= 1.0 + 1e-4;
    }
    for (int i = 0; i < k_.n_out; ++i)
      if (!std::isfinite(residuals[i])) return false;
    return true;
  }

 private:
  const hhc::kernels::KernelInfo& k_;
  std::vector<double> base_;
};

// The kernel without its Jacobian, for Ceres' numerical differentiation.
struct KernelFunctor {
  const hhc::kernels::KernelInfo* k;
  const std::vector<double>* base;
  bool operator()(double const* const* p, double* residuals) const {
    std::vector<double> in = *base;
    for (int j = 0; j < k->n_jac; ++j) in[static_cast<std::size_t>(k->jac_cols[j])] = p[0][j];
    k->fn(in.data(), residuals, nullptr);
    for (int i = 0; i < k->n_out; ++i)
      if (!std::isfinite(residuals[i])) return false;
    return true;
  }
};

}  // namespace

std::vector<Check> check_jacobians(const Options& o) {
  const double tol = o.tolerance > 0 ? o.tolerance : 1e-6;
  std::vector<Check> out;
  for (int ki = 0; ki < hhc::kernels::kernel_count(); ++ki) {
    const auto& k = hhc::kernels::kernel(ki);
    if (!o.only.empty() && o.only != k.name) continue;
    if (k.n_jac == 0) continue;
    Sampler sampler(k, o.seed + static_cast<unsigned>(ki));
    Check c;
    c.name = std::string("jacobian:") + k.name;
    double worst = 0.0;
    int reverse = 0, worst_sample = -1;
    std::string worst_entry;
    for (int s = 0; s < o.samples; ++s) {
      const Sample smp = sampler.next();
      reverse += smp.reverse_flow;
      KernelCost cost(k, smp.in);
      std::vector<double> x(static_cast<std::size_t>(k.n_jac));
      for (int j = 0; j < k.n_jac; ++j) x[static_cast<std::size_t>(j)] = smp.in[static_cast<std::size_t>(k.jac_cols[j])];
      // Numerical Jacobian by Ceres (central differences, Ceres' default relative step 1e-6),
      // of the same kernel called without its Jacobian output.
      KernelFunctor functor{&k, &smp.in};
      ceres::DynamicNumericDiffCostFunction<KernelFunctor, ceres::CENTRAL> numeric(&functor, ceres::DO_NOT_TAKE_OWNERSHIP);
      numeric.AddParameterBlock(k.n_jac);
      numeric.SetNumResiduals(k.n_out);
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> A(k.n_out, k.n_jac), N(k.n_out, k.n_jac);
      std::vector<double> res(static_cast<std::size_t>(k.n_out));
      const double* params[] = {x.data()};
      double* ja[] = {A.data()};
      double* jn[] = {N.data()};
      cost.Evaluate(params, res.data(), ja);
      numeric.Evaluate(params, res.data(), jn);
      double gmax = 0.0;
      for (int i = 0; i < k.n_out; ++i)
        for (int j = 0; j < k.n_jac; ++j) gmax = std::max({gmax, std::fabs(A(i, j)), std::fabs(N(i, j))});
      for (int i = 0; i < k.n_out; ++i) {
        // Error scaled by the magnitude of the kernel's Jacobian row (floor: 1e-6 of the largest
        // entry of the whole Jacobian, so that rows that are zero to round-off are not amplified).
        double rmax = 1e-6 * gmax;
        for (int j = 0; j < k.n_jac; ++j) rmax = std::max({rmax, std::fabs(A(i, j)), std::fabs(N(i, j))});
        for (int j = 0; j < k.n_jac; ++j) {
          const double e = rmax > 0 ? std::fabs(A(i, j) - N(i, j)) / rmax : 0.0;
          if (!(e <= worst)) {
            worst = std::isfinite(e) ? e : INFINITY;
            worst_sample = s;
            worst_entry = std::string("d ") + k.out_names[i] + " / d " + k.in_names[k.jac_cols[j]];
          }
        }
      }
    }
    c.max_relative_error = worst;
    c.passed = worst <= tol;
    c.extra["samples"] = o.samples;
    c.extra["reverse_flow_samples"] = reverse;
    c.extra["rejected_by_guards"] = sampler.rejected();
    c.extra["tolerance"] = tol;
    c.extra["worst_entry"] = worst_entry;
    c.extra["worst_sample"] = worst_sample;
    c.extra["method"] = "ceres::DynamicNumericDiffCostFunction, central differences, relative step 1e-6";
    out.push_back(c);
  }
  return out;
}

}  // namespace hhc::verify
