// Monodromy matrix of a linear periodic system x' = A(psi) x by a structured fixed-step integrator:
// the fourth-order Magnus method (two Gauss points per step, Omega = h/2 (A1 + A2) + sqrt(3)/12 h^2
// [A2, A1], Phi <- exp(Omega) Phi), with the number of uniform steps chosen from an error estimate:
// the period is integrated with N and 2N steps; the Richardson estimate |Phi_2N - Phi_N| / 15 (the
// method's error is c h^4 + O(h^6)) relative to |Phi_2N| must be below the tolerance, else N is
// raised to the value the h^4 law predicts for half the tolerance (at least doubled) and the pair
// recomputed. The extrapolation Phi_2N + (Phi_2N - Phi_N) / 15 (order 6) is returned, so the estimate
// bounds its error from above.
// Used for the Floquet exponents of the harmonic-balance solver (section 3.4.1's Eqn 3.34) and for
// any larger linear periodic system (e.g. with the aerodynamic states), given as a callable A(psi)
// or as a table of samples (PeriodicMatrix). docs/response.md describes it.
#pragma once

#include <Eigen/Dense>

#include <functional>
#include <vector>

namespace hhc::response {

// A periodic matrix function of azimuth stored as a trigonometric series, from N uniform samples
// over [0, 2 pi) (N odd: trigonometric interpolation through every sample).
class PeriodicMatrix {
 public:
  PeriodicMatrix() = default;
  // samples[j] = A(2 pi j / N), all of the same size.
  static PeriodicMatrix from_samples(const std::vector<Eigen::MatrixXd>& samples);
  // A(psi) by the series (cosines and sines by recurrence).
  void eval(double psi, Eigen::MatrixXd& A) const;
  const Eigen::MatrixXd& mean() const { return c_.front(); }
  int harmonics() const { return static_cast<int>((c_.size() - 1) / 2); }
  Eigen::Index rows() const { return c_.empty() ? 0 : c_.front().rows(); }
  Eigen::Index cols() const { return c_.empty() ? 0 : c_.front().cols(); }

 private:
  std::vector<Eigen::MatrixXd> c_;  // a0, a1, b1, a2, b2, ...
};

// A periodic vector function given by its trigonometric coefficients (C: rows x (2 nh + 1), columns
// a0, a1, b1, ..., a_nh, b_nh; f(psi) = C [1, cos psi, sin psi, ..., cos nh psi, sin nh psi]),
// evaluated at many azimuths cheaply: f on a uniform grid of M = factor (2 nh + 1) azimuths (one
// product, at build), then at psi by Lagrange interpolation through the 12 grid values around it
// (12 instead of 2 nh + 1 multiply-adds per entry). The departure from the trigonometric value is
// the 12-point rule's, at most max|prod_j (t - j)| / 12! (about 5.5e-5) times (2 pi k / M)^12 times
// the size of harmonic k, summed over k: measured 3.1e-11 of the largest value on a table whose
// harmonics fall to 2e-6 up to harmonic 32 with M = 4 x 65 (the full linearization's tables fall to
// 1e-7 to 1e-6), tests/test_floquet_integrator.cpp.
class LocalTrigGrid {
 public:
  static constexpr int points = 12;
  void build(const Eigen::MatrixXd& C, int factor = 4);
  bool empty() const { return grid_.cols() == 0; }
  // out[0 .. rows) = the interpolated f(psi), any psi (periodic).
  void eval(double psi, double* out) const;
  // The trigonometric value itself, for comparison.
  static void eval_trig(const Eigen::MatrixXd& C, double psi, double* out);

 private:
  Eigen::MatrixXd grid_;  // rows x M: f(2 pi j / M)
};

struct MonodromyOptions {
  double period = 2.0 * M_PI;
  // Relative error bound on the monodromy (max-abs entry norm): the Richardson estimate must be below it.
  double tolerance = 1e-8;
  int initial_steps = 16;     // first N
  int max_steps = 1 << 15;    // refuse to go further (the result is then flagged not converged)
  // monodromy_lawson8 only: the coarse pass of each pair on this many random-sign columns instead of
  // the whole identity (0, or >= n: the whole coarse pass and the extrapolated result).
  int sketch_columns = 0;
};

struct MonodromyInfo {
  int steps = 0;              // steps of the finer integration of the accepted pair (N, 2N)
  double error_estimate = 0;  // estimate of its relative error (Magnus, Lawson RK4: the extrapolation's is
                              // smaller; affine_period_dop853: the larger of its two parts')
  long evaluations = 0;       // calls of A (split systems: products N X)
  long total_steps = 0;       // steps of all passes (monodromy_lawson8, affine_period_dop853; the others leave it 0)
  bool converged = false;     // error_estimate <= tolerance within max_steps
};

// Phi(period) of x' = A(psi) x, Phi(0) = I. A(psi, out) fills the n x n matrix at psi.
Eigen::MatrixXd monodromy_magnus4(const std::function<void(double, Eigen::MatrixXd&)>& A, int n,
                                  const MonodromyOptions& options = {}, MonodromyInfo* info = nullptr);
// The same for a tabulated A.
Eigen::MatrixXd monodromy_magnus4(const PeriodicMatrix& A, const MonodromyOptions& options = {},
                                  MonodromyInfo* info = nullptr);

// A linear periodic system split as x' = (A0 + N(psi)) x: A0 constant, stiff, with an exponential the
// caller applies exactly (e.g. block diagonal), N(psi) the rest, applied as a product (never formed).
// Used for the full linearization's aerodynamic states (augmented.hpp), whose 2 x 2 blocks of Eqn
// 4.21 are constant and whose outer-station roots (down to about -11 per rad) make explicit or
// Adams integrators step-size bound.
struct SplitPeriodicSystem {
  int n = 0;
  // Y = N(psi) X (X, Y: n x c).
  std::function<void(double psi, const Eigen::MatrixXd& X, Eigen::MatrixXd& Y)> apply_N;
  // X <- exp(A0 tau) X, for the step fractions tau the method uses (Lawson RK4: tau = h/2; Lawson-DOP853:
  // tau = +-c_i h and h, negative too).
  std::function<void(double tau, Eigen::MatrixXd& X)> apply_exp_A0;
  // Optional (Lawson-DOP853): one stage in one call, K = exp(-A0 tau) N(psi) exp(A0 tau) W, or
  // K = N(psi) exp(A0 tau) W when !back (W may be overwritten). Without it the stage is
  // apply_exp_A0(tau, W), apply_N(psi, W, K), apply_exp_A0(-tau, K); with it the system can fold the
  // exponentials into the sparse input and output of N (the same operator, fewer operations; the
  // result differs by rounding only).
  std::function<void(double psi, double tau, bool back, Eigen::MatrixXd& W, Eigen::MatrixXd& K)> apply_stage;
  // Optional: told before a pass every azimuth at which that pass will call apply_N (the same
  // doubles, in any order, repeats allowed), so that N(psi) can be prepared for all of them at once.
  std::function<void(const std::vector<double>& psi)> prepare;
  // Optional: told before a pass every tau at which that pass will call apply_exp_A0 (the same
  // doubles), so that the exponentials can be formed before it.
  std::function<void(const std::vector<double>& tau)> prepare_exp;
  // Lawson-DOP853 only: the passes run on up to this many threads, each integrating a block of
  // columns of the transition matrix (the columns evolve independently; lawson8_column_blocks).
  // apply_N and apply_exp_A0 are then called concurrently, on disjoint blocks, once prepare and
  // prepare_exp have been called on the calling thread: they must be safe to call so. The result is
  // bitwise that of one thread when they compute a column independently of the others
  // (tests/test_augmented.cpp checks it on the full linearization).
  int threads = 1;
};

// Phi(period) of the split system by Lawson's integrating-factor method on the classical
// fourth-order Runge-Kutta scheme (v = exp(-A0 psi) x integrated by RK4, so A0 is exact and only N
// limits the step), N and 2N uniform steps with the same Richardson estimate and step-count rule
// as monodromy_magnus4 (error c h^4 + O(h^5): the extrapolation is of order 5). Cost per step: four
// products N X on the n x n matrix and the exponentials of A0 (docs/response.md).
Eigen::MatrixXd monodromy_lawson4(const SplitPeriodicSystem& system, const MonodromyOptions& options = {},
                                  MonodromyInfo* info = nullptr);

// The same split system by the Lawson form of Dormand & Prince's 8th-order explicit Runge-Kutta
// method (the 12-stage DOP853 of Hairer, Norsett & Wanner): in the frame of the step start,
//   Z_i = X_n + h sum_j a_ij K_j,  K_i = exp(-A0 c_i h) N(t_n + c_i h) exp(A0 c_i h) Z_i,
//   X_{n+1} = exp(A0 h) (X_n + h sum_i b_i K_i),
// so A0 is exact and the global error is c8 h^8 + O(h^9) in N alone. Uniform steps, the count from
// step doubling: passes with N and 2N steps (N = initial_steps first); the estimate of P(2N)'s error is
// |P(2N) - P(N)| / 63 relative to its largest entry (valid for an observed order >= 6: the h^9 term
// is not small at the step counts used, see the .cpp); when it is above the tolerance the fine count is
// predicted from the h^8 law for half the tolerance and the pair recomputed (the fine pass reused as
// the next coarse one when a doubling is the cheaper way there). Returns the extrapolation
// P(2N) + (P(2N) - P(N)) / 255, whose error the estimate bounds; with options.sketch_columns = k
// (0 < k < n) the coarse pass integrates only k random-sign columns R (lawson8_sketch), the estimate
// is |P(2N) R - P_N(R)| / 63 relative to the largest entry of P(2N), and P(2N) is returned. A step
// costs 12 stages: 12 products N X and 22 exponential applications (apply_exp_A0 is called with the
// taus +-c_i h and h: cache them), or 12 calls of apply_stage;
// MonodromyInfo::steps is the fine pass, total_steps all passes.
Eigen::MatrixXd monodromy_lawson8(const SplitPeriodicSystem& system, const MonodromyOptions& options = {},
                                  MonodromyInfo* info = nullptr);
// The n x k random-sign matrix (entries +-1, a fixed splitmix64 sequence) of the sketched coarse pass.
Eigen::MatrixXd lawson8_sketch(int n, int k);
// The column blocks of a Lawson-DOP853 pass of an n-state system on `threads` threads: the
// boundaries b (block p = columns [b[p], b[p + 1])); a single block when threads <= 1 or n < 48.
std::vector<int> lawson8_column_blocks(int n, int threads);
// One Lawson-DOP853 pass of `steps` uniform steps over `period`, no error control (the method alone:
// its order of convergence is tested on it). evaluations (optional) is increased by the products N X.
Eigen::MatrixXd lawson8_steps(const SplitPeriodicSystem& system, int steps, double period = 2.0 * M_PI,
                              long* evaluations = nullptr);

// One period of the affine periodic system x' = A(psi) x + f(psi) (n states), as each iteration of the
// quasilinearization needs it (Eqns 3.29-3.33): Z = [p, Phi] (n x (n + 1)), Z(0) = [0, I],
// Z' = A(psi) Z + [f(psi), 0], so column 0 is the particular solution from p(0) = 0 and the others the
// transition matrix. Integrated by DOP853 (the tableau of monodromy_lawson8, here with A0 = 0: the
// explicit method itself, global error c8 h^8 + ...) in uniform steps whose count is a multiple of
// `outputs`, so that Z is sampled at psi_j = period j / outputs. The step count from step doubling:
// passes with N and 2N steps, N a multiple of outputs / 2 (outputs even) or of outputs (odd), so 2N is a
// multiple of outputs (of 2 outputs when outputs is odd); the first N the smallest such count not below
// options.initial_steps. The estimate of the fine pass's error at the period end is |Z(2N) - Z(N)| / 63
// relative to the largest entry, separately for the particular solution (column 0) and the transition
// matrix, the larger of the two (they differ in size by orders of magnitude: one norm over both would
// leave the particular solution unchecked). For a method of order 8 the error ratio of the two passes
// would be 255; 63 (order 6) is the conservative divisor of monodromy_lawson8 (the h^9 term is not small
// at the step counts used), so the estimate is about 2-4x the actual error (measured 2.3-2.6x,
// tests/test_floquet_integrator.cpp). It covers the integration of the given Af, not Af's own error (a
// table interpolation's, about 3e-11 for the quasilinearization's, is a floor for tight tolerances).
// Above options.tolerance the fine count is raised to the h^8 law's prediction for half the tolerance
// (rounded up as above, at most 4x per retry), the fine pass reused as the next coarse one when that is
// a doubling; a pair that is not finite (a step count outside the method's stability region for a stiff
// system, or a diverging A) is recomputed with four times the steps. Stops, not converged, when the
// next fine pass would exceed options.max_steps (error_estimate +inf when no pair was compared). The
// fine pass's samples and end point are returned (not extrapolated: the samples and the end are of one
// pass). Af(psi, out) fills the n x (n + 1) matrix [A(psi), f(psi)]; a pass calls it 11 N + 1 times
// (MonodromyInfo::evaluations).
struct AffinePeriod {
  std::vector<Eigen::MatrixXd> samples;  // Z(period j / outputs), j = 0 .. outputs - 1
  Eigen::MatrixXd end;                   // Z(period)
  MonodromyInfo info;                    // steps: the fine pass; total_steps: all passes
};
// With threads >= 2 the two passes of a new pair run on two threads (Af is then called concurrently:
// it must be safe to call so); the result is bitwise that of one thread.
AffinePeriod affine_period_dop853(const std::function<void(double, Eigen::MatrixXd&)>& Af, int n, int outputs,
                                  const MonodromyOptions& options = {}, int threads = 1);

}  // namespace hhc::response
