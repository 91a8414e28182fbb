// Periodic functions of azimuth as Fourier series: constant plus NH harmonics (section 3.4.1).
#pragma once

#include <Eigen/Dense>

#include <cmath>
#include <complex>
#include <vector>

#include "hhc/constants.hpp"

namespace hhc::response {

// Columns of `c`: [a0, a_c1, a_s1, a_c2, a_s2, ...]; rows: components.
struct FourierSeries {
  Eigen::MatrixXd c;
  int harmonics() const { return static_cast<int>((c.cols() - 1) / 2); }
  int rows() const { return static_cast<int>(c.rows()); }
  static FourierSeries zero(int rows, int nh) { return {Eigen::MatrixXd::Zero(rows, 2 * nh + 1)}; }

  // Value and first and second psi derivatives.
  void eval(double psi, Eigen::VectorXd* f, Eigen::VectorXd* fd, Eigen::VectorXd* fdd) const {
    const int nh = harmonics();
    if (f) *f = c.col(0);
    if (fd) fd->setZero(c.rows());
    if (fdd) fdd->setZero(c.rows());
    for (int n = 1; n <= nh; ++n) {
      const double cn = std::cos(n * psi), sn = std::sin(n * psi), dn = n;
      const auto ac = c.col(2 * n - 1), as = c.col(2 * n);
      if (f) *f += ac * cn + as * sn;
      if (fd) *fd += dn * (-ac * sn + as * cn);
      if (fdd) *fdd += -dn * dn * (ac * cn + as * sn);
    }
  }
  // Magnitude of harmonic n (sqrt(a_cn^2 + a_sn^2)); n = 0: abs(a0). Rows x (NH + 1).
  Eigen::MatrixXd magnitudes() const {
    const int nh = harmonics();
    Eigen::MatrixXd M(c.rows(), nh + 1);
    M.col(0) = c.col(0).cwiseAbs();
    for (int n = 1; n <= nh; ++n) M.col(n) = (c.col(2 * n - 1).array().square() + c.col(2 * n).array().square()).sqrt();
    return M;
  }
};

// Fit NH harmonics to N uniform samples over [0, 2 pi) (samples: rows x N; exact for N > 2 NH).
inline FourierSeries fourier_fit(const Eigen::MatrixXd& samples, int nh) {
  const int N = static_cast<int>(samples.cols());
  FourierSeries s = FourierSeries::zero(static_cast<int>(samples.rows()), nh);
  for (int j = 0; j < N; ++j) {
    const double psi = 2.0 * kPi * j / N;
    s.c.col(0) += samples.col(j) / N;
    for (int n = 1; n <= nh; ++n) {
      s.c.col(2 * n - 1) += samples.col(j) * (2.0 * std::cos(n * psi) / N);
      s.c.col(2 * n) += samples.col(j) * (2.0 * std::sin(n * psi) / N);
    }
  }
  return s;
}

}  // namespace hhc::response
