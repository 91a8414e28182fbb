// The Lawson integrators of split periodic systems x' = (A0 + N(psi)) x (runtime/src/response/
// floquet_integrator.cpp): monodromy_lawson8 (Lawson form of DOP853) and monodromy_lawson4 (Lawson
// RK4) on synthetic systems whose monodromy is known in closed form. Checks: the order of convergence
// (constant A: the monodromy is exp(A T); a periodic one: a periodic change of variables of a constant
// system), the step-doubling estimate against the actual error, and that the step count follows the
// estimate (a tighter tolerance takes more steps).
#include <gtest/gtest.h>

#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>
#include <cstdio>
#include <cstring>

#include "hhc/response/floquet_integrator.hpp"

using namespace hhc::response;

namespace {

// A0 = blockdiag([0 1; -w^2 -2 z w] (a structural-like oscillator), [0 1; a21 a22] (two stiff
// "aerodynamic" blocks with roots down to about -11)); its exponential in closed form by Eigen.
struct Split {
  Eigen::MatrixXd A0;
  Split() {
    A0 = Eigen::MatrixXd::Zero(6, 6);
    A0.block<2, 2>(0, 0) << 0.0, 1.0, -7.5 * 7.5, -0.3;
    A0.block<2, 2>(2, 2) << 0.0, 1.0, -17.7, -14.6;  // roots about -1.4 and -12.6 (k ~ 36 in 4.57)
    A0.block<2, 2>(4, 4) << 0.0, 1.0, -4.4, -8.3;
  }
  std::function<void(double, Eigen::MatrixXd&)> exp_A0() const {
    return [A0 = A0](double tau, Eigen::MatrixXd& X) {
      const Eigen::MatrixXd E = (A0 * tau).exp();
      X = E * X;
    };
  }
};

double rel_err(const Eigen::MatrixXd& P, const Eigen::MatrixXd& ref) {
  return (P - ref).cwiseAbs().maxCoeff() / ref.cwiseAbs().maxCoeff();
}

// A coupling with the stiff blocks: constant N0.
Eigen::MatrixXd coupling() {
  Eigen::MatrixXd N0(6, 6);
  N0 << 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,    //
      0.4, -0.2, 0.8, 0.3, -0.5, 0.1,    //
      0.0, 0.0, 0.0, 0.0, 0.0, 0.0,      //
      1.5, 0.7, 0.0, 0.0, 0.2, 0.0,      //
      0.0, 0.0, 0.0, 0.0, 0.0, 0.0,      //
      -0.9, 0.6, 0.1, 0.0, 0.0, 0.0;
  return N0;
}

// The periodic system x = P(psi) z, z' = B z with P = exp(S sin psi) (P(0) = P(2 pi) = I, periodic):
// x' = (S cos psi + P B P^-1) x, monodromy exp(2 pi B). Split: A0 as above, N = A(psi) - A0.
struct Periodic {
  Split sp;
  Eigen::MatrixXd S, B;
  Periodic() {
    B = sp.A0 + coupling();
    S = Eigen::MatrixXd::Zero(6, 6);
    S(0, 1) = 0.03, S(1, 0) = -0.2, S(1, 3) = 0.05, S(3, 0) = 0.1, S(5, 1) = -0.05, S(4, 5) = 0.02;
  }
  Eigen::MatrixXd A(double psi) const {
    const Eigen::MatrixXd P = (S * std::sin(psi)).exp(), Pi = (-S * std::sin(psi)).exp();
    return S * std::cos(psi) + P * B * Pi;
  }
  SplitPeriodicSystem split_system() const {
    SplitPeriodicSystem s;
    s.n = 6;
    s.apply_N = [this](double psi, const Eigen::MatrixXd& X, Eigen::MatrixXd& Y) { Y = (A(psi) - sp.A0) * X; };
    s.apply_exp_A0 = sp.exp_A0();
    return s;
  }
  Eigen::MatrixXd monodromy() const { return (B * (2 * M_PI)).exp(); }
};

// One accepted pair (N, 2N) whatever the estimate: a huge tolerance returns P(2N).
MonodromyOptions fixed_pair(int N) {
  MonodromyOptions o;
  o.initial_steps = N;
  o.tolerance = 1e300;
  return o;
}

}  // namespace

// Constant A = A0 + N0: the monodromy is exp(2 pi A). Lawson-DOP853's error falls as h^8 (single
// passes, lawson8_steps), and a step is 12 products N X.
TEST(FloquetIntegrator, Lawson8OrderOnAConstantSystem) {
  const Split sp;
  const Eigen::MatrixXd N0 = coupling(), ref = ((sp.A0 + N0) * (2 * M_PI)).exp();
  SplitPeriodicSystem s;
  s.n = 6;
  s.apply_N = [&](double, const Eigen::MatrixXd& X, Eigen::MatrixXd& Y) { Y = N0 * X; };
  s.apply_exp_A0 = sp.exp_A0();
  long ev = 0;
  const double e1 = rel_err(lawson8_steps(s, 24, 2 * M_PI, &ev), ref);
  const double e2 = rel_err(lawson8_steps(s, 48, 2 * M_PI, &ev), ref);
  const double order = std::log2(e1 / e2);
  std::printf("constant system: 24 steps %.2e, 48 steps %.2e: order %.2f\n", e1, e2, order);
  EXPECT_EQ(ev, 12 * (24 + 48));
  EXPECT_GT(order, 7.5);
  EXPECT_LT(order, 8.7);
  // The error-controlled driver: the accepted pair's fine pass and all passes in MonodromyInfo.
  MonodromyInfo info;
  monodromy_lawson8(s, fixed_pair(16), &info);
  EXPECT_EQ(info.steps, 32);
  EXPECT_EQ(info.total_steps, 16 + 32);
  EXPECT_EQ(info.evaluations, 12 * (16 + 32));
}

// The periodic system of known monodromy: order 8 for single Lawson-DOP853 passes (7.4 and 7.8 from
// 64 to 256 steps), and the estimate of monodromy_lawson8 (pair N, 2N) bounds the actual errors of both
// P(2N) and the returned extrapolation.
TEST(FloquetIntegrator, Lawson8OrderOnAPeriodicSystem) {
  const Periodic p;
  const SplitPeriodicSystem s = p.split_system();
  const Eigen::MatrixXd ref = p.monodromy();
  double prev = 0.0;
  for (int N : {32, 64, 128, 256}) {
    const double e = rel_err(lawson8_steps(s, N), ref);
    MonodromyInfo info;
    const double ex = rel_err(monodromy_lawson8(s, fixed_pair(N / 2), &info), ref);
    std::printf("periodic system: %d steps: error %.2e; pair (%d, %d): estimate %.2e, error of the extrapolation %.2e", N, e,
                N / 2, N, info.error_estimate, ex);
    if (prev > 0.0) std::printf(", order %.2f", std::log2(prev / e));
    std::printf("\n");
    EXPECT_LE(ex, info.error_estimate) << N << " steps";
    EXPECT_LE(e, info.error_estimate) << N << " steps";
    if (prev > 0.0 && N >= 128) {  // 32 -> 64 steps: 6.8, not yet in the h^8 range
      EXPECT_GT(std::log2(prev / e), 7.0) << N << " steps";
      EXPECT_LT(std::log2(prev / e), 8.7) << N << " steps";
    }
    prev = e;
  }
}

// The step count follows the estimate: a tighter tolerance takes more steps, each run stops at the
// first pair whose estimate is below its tolerance, and the estimate bounds the actual error.
TEST(FloquetIntegrator, Lawson8StepCountFromErrorEstimate) {
  const Periodic p;
  const SplitPeriodicSystem s = p.split_system();
  const Eigen::MatrixXd ref = p.monodromy();
  MonodromyOptions loose, tight;
  loose.initial_steps = tight.initial_steps = 8;
  loose.tolerance = 1e-6;
  tight.tolerance = 1e-11;
  MonodromyInfo il, it;
  const double el = rel_err(monodromy_lawson8(s, loose, &il), ref);
  const double et = rel_err(monodromy_lawson8(s, tight, &it), ref);
  std::printf("loose: %d steps (%ld in all), estimate %.1e, error %.1e; tight: %d steps (%ld), estimate %.1e, error %.1e\n",
              il.steps, il.total_steps, il.error_estimate, el, it.steps, it.total_steps, it.error_estimate, et);
  EXPECT_TRUE(il.converged && it.converged);
  EXPECT_GT(it.steps, il.steps);
  EXPECT_LE(il.error_estimate, loose.tolerance);
  EXPECT_LE(it.error_estimate, tight.tolerance);
  EXPECT_LE(el, loose.tolerance);
  EXPECT_LE(et, tight.tolerance);
  // Not a constant: the accepted fine pass is larger than the first one for the tight tolerance.
  EXPECT_GT(it.steps, 2 * tight.initial_steps);
}

// Lawson RK4 (the `structured` integrator) on the same periodic system: its returned double
// extrapolation is within its estimate, and Lawson-DOP853 reaches the same tolerance in far fewer steps.
TEST(FloquetIntegrator, Lawson4AndLawson8AgreeOnAPeriodicSystem) {
  const Periodic p;
  const SplitPeriodicSystem s = p.split_system();
  const Eigen::MatrixXd ref = p.monodromy();
  MonodromyOptions o;
  o.tolerance = 1e-9;
  MonodromyInfo i4, i8;
  const double e4 = rel_err(monodromy_lawson4(s, o, &i4), ref);
  const double e8 = rel_err(monodromy_lawson8(s, o, &i8), ref);
  std::printf("tolerance 1e-9: Lawson RK4 %d steps (%ld evaluations), error %.1e; Lawson-DOP853 %d steps (%ld), error %.1e\n",
              i4.steps, i4.evaluations, e4, i8.steps, i8.evaluations, e8);
  EXPECT_TRUE(i4.converged && i8.converged);
  EXPECT_LE(e4, o.tolerance);
  EXPECT_LE(e8, o.tolerance);
  EXPECT_LT(i8.total_steps, i4.steps);
}

// The local interpolation of a trigonometric series on a uniform grid (LocalTrigGrid, what the
// structured integrators of the full linearization integrate): coefficients with the decay of the
// full linearization's block tables (harmonic 1 about 0.2 of the mean, falling as k^-3 to a floor of
// 2e-6 up to harmonic 32, measured on the soft-in-plane blade at mu 0.3), 50 entries, random signs.
// At 3000 azimuths (some outside [0, 2 pi)) the 12-point rule on the grid of 4 x 65 points departs
// from the series by less than 1e-10 of its largest value (3.1e-11 measured), and by over 1000 times
// less than on a grid of 2 x 65 points (the rule's h^12 error: 2^12 asymptotically).
TEST(FloquetIntegrator, LocalTrigGridMatchesTheSeries) {
  const int rows = 50, nh = 32;
  Eigen::MatrixXd C(rows, 2 * nh + 1);
  unsigned s = 12345u;
  auto uniform = [&s] { return (s = s * 1664525u + 1013904223u) / 4294967296.0 * 2.0 - 1.0; };
  for (int r = 0; r < rows; ++r) {
    C(r, 0) = uniform();
    for (int k = 1; k <= nh; ++k) {
      const double a = std::max(0.2 * std::pow(k, -3.0), 2e-6);
      C(r, 2 * k - 1) = a * uniform(), C(r, 2 * k) = a * uniform();
    }
  }
  LocalTrigGrid g4, g2;
  g4.build(C, 4);
  g2.build(C, 2);
  Eigen::VectorXd ref(rows), v4(rows), v2(rows);
  double e4 = 0.0, e2 = 0.0, big = 0.0;
  for (int i = 0; i < 3000; ++i) {
    const double psi = -1.0 + 9.0 * i / 3000.0;
    LocalTrigGrid::eval_trig(C, psi, ref.data());
    g4.eval(psi, v4.data());
    g2.eval(psi, v2.data());
    e4 = std::max(e4, (v4 - ref).cwiseAbs().maxCoeff());
    e2 = std::max(e2, (v2 - ref).cwiseAbs().maxCoeff());
    big = std::max(big, ref.cwiseAbs().maxCoeff());
  }
  std::printf("local interpolation, 12 points: grid 4 x 65 %.1e, grid 2 x 65 %.1e (relative to %.2f)\n", e4 / big, e2 / big, big);
  EXPECT_LT(e4 / big, 1e-10);
  EXPECT_GT(e2 / e4, 1000.0);
}

// The sketched coarse pass (MonodromyOptions::sketch_columns = 8) on a 24-state periodic system of
// known monodromy (four copies of the system above with different couplings and changes of
// variables, block diagonal): the estimate bounds the actual error of the returned fine pass at
// 32-128 steps; and the retry by doubling (the fine pass times R reused as the next coarse sketch),
// forced by a tolerance 100 times below the first estimate: 16 + 32 + 64 steps, converged, the error
// below the estimate.
TEST(FloquetIntegrator, SketchedLawson8EstimateAndDoubling) {
  struct Copy {
    Eigen::MatrixXd S, B;
  };
  const Periodic p;
  std::vector<Copy> copies;
  for (int i = 0; i < 4; ++i) copies.push_back({p.S * (1.0 + 0.2 * i), p.sp.A0 + (1.0 + 0.3 * i) * coupling()});
  const int n = 24;
  Eigen::MatrixXd A0 = Eigen::MatrixXd::Zero(n, n), ref = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < 4; ++i) {
    A0.block(6 * i, 6 * i, 6, 6) = p.sp.A0;
    ref.block(6 * i, 6 * i, 6, 6) = (copies[static_cast<std::size_t>(i)].B * (2 * M_PI)).exp();
  }
  SplitPeriodicSystem s;
  s.n = n;
  s.apply_N = [&](double psi, const Eigen::MatrixXd& X, Eigen::MatrixXd& Y) {
    Y.resize(n, X.cols());
    for (int i = 0; i < 4; ++i) {
      const Copy& c = copies[static_cast<std::size_t>(i)];
      const Eigen::MatrixXd P = (c.S * std::sin(psi)).exp(), Pi = (-c.S * std::sin(psi)).exp();
      const Eigen::MatrixXd Ai = c.S * std::cos(psi) + P * c.B * Pi - p.sp.A0;
      Y.middleRows(6 * i, 6) = Ai * X.middleRows(6 * i, 6);
    }
  };
  s.apply_exp_A0 = [&](double tau, Eigen::MatrixXd& X) { X = (A0 * tau).exp() * X; };
  for (int N : {16, 32, 64}) {
    MonodromyOptions o = fixed_pair(N);
    o.sketch_columns = 8;
    MonodromyInfo info;
    const double e = rel_err(monodromy_lawson8(s, o, &info), ref);
    std::printf("sketched pair (%d, %d): estimate %.2e, error of the fine pass %.2e\n", N, 2 * N, info.error_estimate, e);
    EXPECT_LE(e, info.error_estimate) << N;
    EXPECT_EQ(info.total_steps, 3 * N);
    EXPECT_EQ(info.evaluations, 12L * 3 * N);
  }
  MonodromyOptions o = fixed_pair(16);
  o.sketch_columns = 8;
  MonodromyInfo first;
  monodromy_lawson8(s, o, &first);
  o.tolerance = first.error_estimate / 100.0;
  MonodromyInfo info;
  const double e = rel_err(monodromy_lawson8(s, o, &info), ref);
  std::printf("doubling: %d steps (%ld in all), estimate %.2e (tolerance %.2e), error %.2e\n", info.steps, info.total_steps,
              info.error_estimate, o.tolerance, e);
  EXPECT_TRUE(info.converged);
  EXPECT_EQ(info.steps, 64);
  EXPECT_EQ(info.total_steps, 16 + 32 + 64);
  EXPECT_LE(info.error_estimate, o.tolerance);
  EXPECT_LE(e, info.error_estimate);
}

// The affine period of the quasilinearization (affine_period_dop853) on the periodic system of known
// monodromy with a forcing: x = P(psi) z, z' = B z + g (g constant) gives x' = A(psi) x + P(psi) g, the
// transition matrix P(psi) exp(B psi) and the particular solution from x(0) = 0,
// P(psi) (exp(B psi) - I) B^-1 g, at every sample azimuth. Order 8 (single pairs, the fine passes at
// 96, 192, 384 steps), the fine pass's sample count a multiple of the outputs, every sample within a
// small multiple of the end-point estimate; the error-controlled run meets its tolerance.
TEST(FloquetIntegrator, AffinePeriodSamplesAndOrder) {
  const Periodic p;
  Eigen::VectorXd g(6);
  g << 0.0, 0.3, 0.0, -0.2, 0.0, 0.5;
  const Eigen::MatrixXd Binv = p.B.inverse();
  auto exact = [&](double psi) {
    const Eigen::MatrixXd P = (p.S * std::sin(psi)).exp(), E = (p.B * psi).exp();
    Eigen::MatrixXd Z(6, 7);
    Z.col(0) = P * (E - Eigen::MatrixXd::Identity(6, 6)) * Binv * g;
    Z.rightCols(6) = P * E;
    return Z;
  };
  auto Af = [&](double psi, Eigen::MatrixXd& out) {
    out.resize(6, 7);
    out.leftCols(6) = p.A(psi);
    out.col(6) = (p.S * std::sin(psi)).exp() * g;
  };
  const int outputs = 48;
  auto worst = [&](const AffinePeriod& r) {  // over the samples and the end, per part as the estimate
    double e = 0.0;
    for (int j = 0; j <= outputs; ++j) {
      const Eigen::MatrixXd ref = exact(2 * M_PI * j / outputs);
      const Eigen::MatrixXd& Z = j < outputs ? r.samples[static_cast<std::size_t>(j)] : r.end;
      const double ep = j == 0 ? 0.0 : (Z.col(0) - ref.col(0)).cwiseAbs().maxCoeff() / ref.col(0).cwiseAbs().maxCoeff();
      e = std::max({e, ep, rel_err(Z.rightCols(6), ref.rightCols(6))});
    }
    return e;
  };
  double prev = 0.0;
  for (int N : {48, 96, 192}) {
    const AffinePeriod r = affine_period_dop853(Af, 6, outputs, fixed_pair(N));
    ASSERT_EQ(r.samples.size(), static_cast<std::size_t>(outputs));
    EXPECT_EQ(r.info.steps, 2 * N);
    EXPECT_EQ(r.info.total_steps, 3 * N);
    EXPECT_EQ(r.info.evaluations, (11 * N + 1) + (11 * 2 * N + 1));  // the last stage serves the next step
    const double e = worst(r);
    std::printf("affine period: pair (%d, %d): estimate %.2e, largest error over the samples %.2e", N, 2 * N,
                r.info.error_estimate, e);
    if (prev > 0.0) std::printf(", order %.2f", std::log2(prev / e));
    std::printf("\n");
    EXPECT_LT(e, 3.0 * r.info.error_estimate) << N;
    if (prev > 0.0) {
      EXPECT_GT(std::log2(prev / e), 7.0) << N;
    }
    prev = e;
  }
  MonodromyOptions o;
  o.tolerance = 1e-10;
  o.initial_steps = outputs / 2;
  const AffinePeriod r = affine_period_dop853(Af, 6, outputs, o);
  EXPECT_TRUE(r.info.converged);
  EXPECT_LE(r.info.error_estimate, 1e-10);
  EXPECT_EQ(r.info.steps % outputs, 0);
  EXPECT_LT(worst(r), 3e-10);
  std::printf("affine period at tolerance 1e-10: %d fine steps (%ld in all), estimate %.2e, error %.2e\n", r.info.steps,
              r.info.total_steps, r.info.error_estimate, worst(r));
  // Odd sample count: coarse counts multiples of 7, fine ones of 14; sample j at 2 pi j / 7.
  MonodromyOptions o7;
  o7.tolerance = 1e-9;
  o7.initial_steps = 30;
  const AffinePeriod r7 = affine_period_dop853(Af, 6, 7, o7);
  ASSERT_TRUE(r7.info.converged);
  ASSERT_EQ(r7.samples.size(), 7u);
  EXPECT_EQ(r7.info.steps % 14, 0);
  double e7 = 0.0;
  for (int j = 1; j < 7; ++j) {
    const Eigen::MatrixXd ref = exact(2 * M_PI * j / 7);
    e7 = std::max({e7, rel_err(r7.samples[static_cast<std::size_t>(j)].rightCols(6), ref.rightCols(6)),
                   rel_err(r7.samples[static_cast<std::size_t>(j)].col(0), ref.col(0))});
  }
  std::printf("7 samples: %d fine steps, estimate %.2e, largest sample error %.2e\n", r7.info.steps, r7.info.error_estimate, e7);
  EXPECT_LT(e7, 3e-9);
}

// A pair that is not finite (here: A returns NaN during the first pair, as an overflowing pass or a
// diverging iterate gives) is recomputed at four times the steps, a new pair: the exact sequence
// 4 + 8 (not finite), then 16 + 32 (accepted) on a smooth constant system.
TEST(FloquetIntegrator, AffinePeriodRecomputesANonFinitePair) {
  Eigen::MatrixXd A(2, 2);
  A << 0.0, 1.0, -4.0, -0.2;
  long calls = 0;
  const long first_pair = (11 * 4 + 1) + (11 * 8 + 1);
  auto Af = [&](double, Eigen::MatrixXd& out) {
    out.resize(2, 3);
    out.leftCols(2) = A;
    out(0, 2) = 0.0, out(1, 2) = 1.0;
    if (calls++ < first_pair) out(1, 0) = std::nan("");
  };
  MonodromyOptions o;
  o.tolerance = 1e-6;
  o.initial_steps = 4;
  const AffinePeriod r = affine_period_dop853(Af, 2, 8, o);
  ASSERT_TRUE(r.info.converged);
  EXPECT_EQ(r.info.steps, 32);
  EXPECT_EQ(r.info.total_steps, 4 + 8 + 16 + 32);
  EXPECT_TRUE(r.end.allFinite());
  Eigen::MatrixXd aug = Eigen::MatrixXd::Zero(3, 3);
  aug.topLeftCorner(2, 2) = A;
  aug(1, 2) = 1.0;
  const Eigen::MatrixXd E = (aug * (2 * M_PI)).exp();
  EXPECT_LT((r.end.rightCols(2) - E.topLeftCorner(2, 2)).cwiseAbs().maxCoeff() / E.topLeftCorner(2, 2).cwiseAbs().maxCoeff(), 1e-6);
  // Never finite: not converged, the estimate +inf, at the last fine pass below max_steps.
  calls = -1000000000L;
  o.max_steps = 128;
  const AffinePeriod bad = affine_period_dop853(Af, 2, 8, o);
  EXPECT_FALSE(bad.info.converged);
  EXPECT_FALSE(std::isfinite(bad.info.error_estimate));
  EXPECT_EQ(bad.info.steps, 128);  // 4 + 8, 16 + 32, 64 + 128, then 256 + 512 would exceed 128
  // A first pair beyond max_steps: nothing integrated, not converged, estimate +inf.
  o.initial_steps = 100;
  const AffinePeriod none = affine_period_dop853(Af, 2, 8, o);
  EXPECT_FALSE(none.info.converged);
  EXPECT_EQ(none.info.steps, 0);
  EXPECT_FALSE(std::isfinite(none.info.error_estimate));
}

// A stiff, lightly damped system (60 per rev) from a start far below what its accuracy needs: the step
// count grows (at most 4x per retry) to the tolerance, and the result matches the exponential of the
// augmented matrix within the estimate.
TEST(FloquetIntegrator, AffinePeriodOnAStiffSystem) {
  Eigen::MatrixXd A(2, 2);
  A << 0.0, 1.0, -3600.0, -1.0;
  auto Af = [&](double, Eigen::MatrixXd& out) {
    out.resize(2, 3);
    out.leftCols(2) = A;
    out(0, 2) = 0.0, out(1, 2) = 1.0;
  };
  MonodromyOptions o;
  o.tolerance = 1e-8;
  o.initial_steps = 4;
  const AffinePeriod r = affine_period_dop853(Af, 2, 8, o);
  ASSERT_TRUE(r.info.converged);
  Eigen::MatrixXd aug = Eigen::MatrixXd::Zero(3, 3);
  aug.topLeftCorner(2, 2) = A;
  aug(1, 2) = 1.0;
  const Eigen::MatrixXd E = (aug * (2 * M_PI)).exp();
  const double ephi = (r.end.rightCols(2) - E.topLeftCorner(2, 2)).cwiseAbs().maxCoeff() / E.topLeftCorner(2, 2).cwiseAbs().maxCoeff();
  const double ep = (r.end.col(0) - E.topRightCorner(2, 1)).cwiseAbs().maxCoeff() / E.topRightCorner(2, 1).cwiseAbs().maxCoeff();
  std::printf("stiff system: %d fine steps, %ld in all; errors %.2e (transition), %.2e (particular), estimate %.2e\n",
              r.info.steps, r.info.total_steps, ephi, ep, r.info.error_estimate);
  EXPECT_LT(ephi, 1e-8);
  EXPECT_LT(ep, 1e-8);
  EXPECT_LE(std::max(ephi, ep), r.info.error_estimate);
}

// Two threads: the passes of each new pair run concurrently; samples, end point and bookkeeping are
// bitwise those of one thread (a tolerance that needs a retry, so that both a new pair and a
// doubling occur).
TEST(FloquetIntegrator, AffinePeriodOnTwoThreadsIsBitwiseTheSerialOne) {
  const Periodic p;
  Eigen::VectorXd g(6);
  g << 0.0, 0.3, 0.0, -0.2, 0.0, 0.5;
  auto Af = [&](double psi, Eigen::MatrixXd& out) {
    out.resize(6, 7);
    out.leftCols(6) = p.A(psi);
    out.col(6) = (p.S * std::sin(psi)).exp() * g;
  };
  MonodromyOptions o;
  o.tolerance = 1e-10;
  o.initial_steps = 24;
  const AffinePeriod a = affine_period_dop853(Af, 6, 48, o, 1), b = affine_period_dop853(Af, 6, 48, o, 2);
  ASSERT_TRUE(a.info.converged);
  EXPECT_GT(a.info.total_steps, 3L * a.info.steps / 2);  // more than one pair
  EXPECT_EQ(a.info.steps, b.info.steps);
  EXPECT_EQ(a.info.total_steps, b.info.total_steps);
  EXPECT_EQ(a.info.evaluations, b.info.evaluations);
  EXPECT_EQ(a.info.error_estimate, b.info.error_estimate);
  EXPECT_EQ(a.end.size(), b.end.size());
  EXPECT_EQ(std::memcmp(a.end.data(), b.end.data(), sizeof(double) * static_cast<std::size_t>(a.end.size())), 0);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t j = 0; j < a.samples.size(); ++j)
    EXPECT_EQ(std::memcmp(a.samples[j].data(), b.samples[j].data(),
                          sizeof(double) * static_cast<std::size_t>(a.samples[j].size())), 0) << j;
}
