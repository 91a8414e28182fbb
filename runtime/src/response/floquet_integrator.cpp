#include "hhc/response/floquet_integrator.hpp"

#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>
#include <stdexcept>

namespace hhc::response {

PeriodicMatrix PeriodicMatrix::from_samples(const std::vector<Eigen::MatrixXd>& samples) {
  const int N = static_cast<int>(samples.size());
  if (N < 1 || N % 2 == 0) throw std::invalid_argument("PeriodicMatrix::from_samples: an odd number of samples is needed");
  const int nh = (N - 1) / 2;
  PeriodicMatrix p;
  const Eigen::Index r = samples.front().rows(), c = samples.front().cols();
  p.c_.assign(static_cast<std::size_t>(2 * nh + 1), Eigen::MatrixXd::Zero(r, c));
  for (int j = 0; j < N; ++j) {
    const Eigen::MatrixXd& s = samples[static_cast<std::size_t>(j)];
    if (s.rows() != r || s.cols() != c) throw std::invalid_argument("PeriodicMatrix::from_samples: samples differ in size");
    const double psi = 2 * M_PI * j / N;
    p.c_[0] += s / N;
    for (int h = 1; h <= nh; ++h) {
      p.c_[static_cast<std::size_t>(2 * h - 1)] += s * (2.0 * std::cos(h * psi) / N);
      p.c_[static_cast<std::size_t>(2 * h)] += s * (2.0 * std::sin(h * psi) / N);
    }
  }
  return p;
}

void PeriodicMatrix::eval(double psi, Eigen::MatrixXd& A) const {
  A = c_.front();
  const int nh = harmonics();
  const double c1 = std::cos(psi), s1 = std::sin(psi);
  double ch = 1.0, sh = 0.0;
  for (int h = 1; h <= nh; ++h) {
    const double cn = ch * c1 - sh * s1, sn = sh * c1 + ch * s1;  // cos(h psi), sin(h psi) by recurrence
    ch = cn, sh = sn;
    A.noalias() += c_[static_cast<std::size_t>(2 * h - 1)] * ch;
    A.noalias() += c_[static_cast<std::size_t>(2 * h)] * sh;
  }
}

namespace {

double max_abs(const Eigen::MatrixXd& M) { return M.cwiseAbs().maxCoeff(); }

// N uniform Magnus-4 steps over the period.
Eigen::MatrixXd magnus_pass(const std::function<void(double, Eigen::MatrixXd&)>& A, int n, double T, int N, long& evals) {
  const double h = T / N, c1 = 0.5 - std::sqrt(3.0) / 6.0, c2 = 0.5 + std::sqrt(3.0) / 6.0, k = std::sqrt(3.0) / 12.0;
  Eigen::MatrixXd Phi = Eigen::MatrixXd::Identity(n, n), A1(n, n), A2(n, n), Om(n, n), E(n, n), tmp(n, n);
  for (int s = 0; s < N; ++s) {
    const double t = s * h;
    A(t + c1 * h, A1);
    A(t + c2 * h, A2);
    evals += 2;
    Om = (0.5 * h) * (A1 + A2);
    Om.noalias() += (k * h * h) * (A2 * A1);
    Om.noalias() -= (k * h * h) * (A1 * A2);
    E = Om.exp();
    tmp.noalias() = E * Phi;
    Phi.swap(tmp);
  }
  return Phi;
}

}  // namespace

Eigen::MatrixXd monodromy_magnus4(const std::function<void(double, Eigen::MatrixXd&)>& A, int n,
                                  const MonodromyOptions& o, MonodromyInfo* info) {
  if (n < 1) throw std::invalid_argument("monodromy_magnus4: n must be positive");
  MonodromyInfo inf;
  int N = std::max(1, o.initial_steps);
  Eigen::MatrixXd result;
  for (;;) {
    const Eigen::MatrixXd coarse = magnus_pass(A, n, o.period, N, inf.evaluations);
    const Eigen::MatrixXd fine = magnus_pass(A, n, o.period, 2 * N, inf.evaluations);
    inf.steps = 2 * N;
    // Magnus 4 is symmetric: its global error is c h^4 + O(h^6), so Phi_2N's error is about
    // (Phi_2N - Phi_N) / 15, and the extrapolation Phi_2N + (Phi_2N - Phi_N) / 15 is of order 6: the
    // estimate bounds the returned matrix's error from above.
    inf.error_estimate = max_abs(fine - coarse) / 15.0 / std::max(max_abs(fine), 1e-300);
    result = fine + (fine - coarse) / 15.0;
    if (!std::isfinite(inf.error_estimate)) break;
    if (inf.error_estimate <= o.tolerance) {
      inf.converged = true;
      break;
    }
    // The step count that brings the h^4 estimate to half the tolerance (at least a doubling).
    const double grow = std::pow(2.0 * inf.error_estimate / o.tolerance, 0.25);
    const double next = std::ceil(N * std::max(2.0, std::min(grow, 64.0)));
    if (2 * next > o.max_steps) break;
    N = static_cast<int>(next);
  }
  if (info) *info = inf;
  return result;
}

Eigen::MatrixXd monodromy_magnus4(const PeriodicMatrix& A, const MonodromyOptions& o, MonodromyInfo* info) {
  if (A.rows() != A.cols() || A.rows() == 0) throw std::invalid_argument("monodromy_magnus4: A must be square");
  return monodromy_magnus4([&A](double psi, Eigen::MatrixXd& out) { A.eval(psi, out); }, static_cast<int>(A.rows()), o,
                           info);
}

}  // namespace hhc::response
