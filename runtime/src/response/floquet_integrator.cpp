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

// N uniform Lawson-RK4 steps over the period (E(tau) = exp(A0 tau)):
//   K1 = N(t) Z,                       Z2 = E(h/2) (Z + h/2 K1),   K2 = N(t + h/2) Z2,
//   Z3 = E(h/2) Z + h/2 K2,             K3 = N(t + h/2) Z3,
//   Z4 = E(h) Z + h E(h/2) K3,          K4 = N(t + h) Z4,
//   Z <- E(h) Z + h/6 (E(h) K1 + 2 E(h/2) (K2 + K3) + K4).
Eigen::MatrixXd lawson_pass(const SplitPeriodicSystem& S, double T, int N, long& evals) {
  const int n = S.n;
  const double h = T / N;
  Eigen::MatrixXd Z = Eigen::MatrixXd::Identity(n, n), K1(n, n), K2(n, n), K3(n, n), K4(n, n), W(n, n), EZh(n, n),
                  EZ2(n, n);
  if (S.prepare) {  // the azimuths of the loop below, computed the same way
    std::vector<double> psi;
    psi.reserve(static_cast<std::size_t>(3 * N));
    for (int s = 0; s < N; ++s) {
      const double t = s * h;
      psi.push_back(t), psi.push_back(t + 0.5 * h), psi.push_back(t + h);
    }
    S.prepare(psi);
  }
  for (int s = 0; s < N; ++s) {
    const double t = s * h;
    S.apply_N(t, Z, K1);
    EZ2 = Z;
    S.apply_exp_A0(0.5 * h, EZ2);  // E(h/2) Z
    W = Z + (0.5 * h) * K1;
    S.apply_exp_A0(0.5 * h, W);
    S.apply_N(t + 0.5 * h, W, K2);
    W = EZ2 + (0.5 * h) * K2;
    S.apply_N(t + 0.5 * h, W, K3);
    EZh = EZ2;
    S.apply_exp_A0(0.5 * h, EZh);  // E(h) Z
    W = K3;
    S.apply_exp_A0(0.5 * h, W);
    W = EZh + h * W;
    S.apply_N(t + h, W, K4);
    evals += 4;
    // Z <- E(h) Z + h/6 (E(h) K1 + 2 E(h/2) (K2 + K3) + K4), with E(h) = E(h/2) E(h/2).
    K1 *= (h / 6.0);
    S.apply_exp_A0(0.5 * h, K1);
    K1 += (h / 3.0) * (K2 + K3);
    S.apply_exp_A0(0.5 * h, K1);
    Z = EZh + K1 + (h / 6.0) * K4;
  }
  return Z;
}

// Accepted pair (N, 2N) by the Richardson estimate of a method of global order 4.
template <class Pass>
Eigen::MatrixXd richardson_order4(const Pass& pass, const MonodromyOptions& o, MonodromyInfo& inf) {
  int N = std::max(1, o.initial_steps);
  Eigen::MatrixXd result;
  for (;;) {
    const Eigen::MatrixXd coarse = pass(N);
    const Eigen::MatrixXd fine = pass(2 * N);
    inf.steps = 2 * N;
    // Global error c h^4 + O(h^5): Phi_2N's error is about (Phi_2N - Phi_N) / 15, and the
    // extrapolation Phi_2N + (Phi_2N - Phi_N) / 15 cancels the h^4 term.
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
  return result;
}

}  // namespace

Eigen::MatrixXd monodromy_lawson4(const SplitPeriodicSystem& S, const MonodromyOptions& o, MonodromyInfo* info) {
  if (S.n < 1 || !S.apply_N || !S.apply_exp_A0) throw std::invalid_argument("monodromy_lawson4: incomplete system");
  MonodromyInfo inf;
  // Passes with N, 2N, 4N, ... steps (each new level one more pass). Lawson RK4's global error is
  // c4 h^4 + c5 h^5 + ...: the first extrapolation R(N) = P(2N) + (P(2N) - P(N)) / 15 is of order 5,
  // the second R(2N) + (R(2N) - R(N)) / 31 of order 6; |R(2N) - R(N)| / 31 estimates R(2N)'s error and
  // so bounds the returned second extrapolation's from above.
  int N = std::max(1, o.initial_steps);
  Eigen::MatrixXd p0 = lawson_pass(S, o.period, N, inf.evaluations);
  Eigen::MatrixXd p1 = lawson_pass(S, o.period, 2 * N, inf.evaluations);
  Eigen::MatrixXd r0 = p1 + (p1 - p0) / 15.0, result;
  for (;;) {
    if (8 * N > o.max_steps) break;
    const Eigen::MatrixXd p2 = lawson_pass(S, o.period, 4 * N, inf.evaluations);
    const Eigen::MatrixXd r1 = p2 + (p2 - p1) / 15.0;
    inf.steps = 4 * N;
    inf.error_estimate = max_abs(r1 - r0) / 31.0 / std::max(max_abs(r1), 1e-300);
    result = r1 + (r1 - r0) / 31.0;
    if (!std::isfinite(inf.error_estimate)) break;
    if (inf.error_estimate <= o.tolerance) {
      inf.converged = true;
      break;
    }
    N *= 2;
    p1 = p2;
    r0 = r1;
  }
  if (info) *info = inf;
  return result;
}

Eigen::MatrixXd monodromy_magnus4(const std::function<void(double, Eigen::MatrixXd&)>& A, int n,
                                  const MonodromyOptions& o, MonodromyInfo* info) {
  if (n < 1) throw std::invalid_argument("monodromy_magnus4: n must be positive");
  MonodromyInfo inf;
  // Magnus 4 is symmetric (error c h^4 + O(h^6)): the extrapolation is of order 6.
  Eigen::MatrixXd result =
      richardson_order4([&](int N) { return magnus_pass(A, n, o.period, N, inf.evaluations); }, o, inf);
  if (info) *info = inf;
  return result;
}

Eigen::MatrixXd monodromy_magnus4(const PeriodicMatrix& A, const MonodromyOptions& o, MonodromyInfo* info) {
  if (A.rows() != A.cols() || A.rows() == 0) throw std::invalid_argument("monodromy_magnus4: A must be square");
  return monodromy_magnus4([&A](double psi, Eigen::MatrixXd& out) { A.eval(psi, out); }, static_cast<int>(A.rows()), o,
                           info);
}

}  // namespace hhc::response
