// Seeded random kinematic states in physical ranges (hhc-verify jacobians / consistency).
#pragma once

#include <random>
#include <string>
#include <vector>

#include "generated/kernels.hpp"

namespace hhc::verify {

struct Sample {
  std::vector<double> in;  // packed as the kernel's in[]
  bool reverse_flow = false;
};

// The physical range of each named input (docs/architecture.md, Validation ladder, rung 3: slopes up to 0.2, mu up to 0.5,
// pitch up to 20 deg, HHC-sized theta_G derivatives, reverse flow included).
struct Range {
  double lo, hi;
};
Range input_range(const std::string& name);

class Sampler {
 public:
  Sampler(const hhc::kernels::KernelInfo& k, unsigned seed);
  // Draw the next sample satisfying the guards: |U''| >= 0.05 (the loads are singular as
  // |U| -> 0) and, for the typical section, |Q_TS| >= 0.05 (F = H_TS / Q_TS).
  Sample next();
  int rejected() const { return rejected_; }

 private:
  const hhc::kernels::KernelInfo& k_;
  std::mt19937_64 rng_;
  int rejected_ = 0;
};

int index_of(const hhc::kernels::KernelInfo& k, const std::string& name);

}  // namespace hhc::verify
