#include "hhc/response/floquet_integrator.hpp"

#include "hhc/parallel.hpp"

#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>
#include <cstdint>
#include <limits>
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

void LocalTrigGrid::build(const Eigen::MatrixXd& C, int factor) {
  if (C.cols() < 1 || C.cols() % 2 == 0 || factor < 1)
    throw std::invalid_argument("LocalTrigGrid: 2 nh + 1 coefficient columns and a positive factor are needed");
  const int nh = static_cast<int>((C.cols() - 1) / 2), M = std::max(factor * static_cast<int>(C.cols()), points);
  Eigen::MatrixXd T(C.cols(), M);
  for (int j = 0; j < M; ++j) {
    const double p = 2 * M_PI * j / M;
    T(0, j) = 1.0;
    for (int h = 1; h <= nh; ++h) T(2 * h - 1, j) = std::cos(h * p), T(2 * h, j) = std::sin(h * p);
  }
  grid_.noalias() = C * T;
}

void LocalTrigGrid::eval(double psi, double* out) const {
  constexpr int L = points, half = L / 2 - 1;  // the nodes first .. first + L - 1, psi between the middle two
  const int M = static_cast<int>(grid_.cols());
  const double u = psi / (2 * M_PI) * M, fl = std::floor(u), t = u - fl + half;  // t in [half, half + 1)
  const int first = static_cast<int>(fl) - half;
  double w[L];
  for (int a = 0; a < L; ++a) {
    double num = 1.0, den = 1.0;
    for (int k = 0; k < L; ++k)
      if (k != a) num *= t - k, den *= a - k;
    w[a] = num / den;
  }
  const double* g[L];
  for (int a = 0; a < L; ++a) g[a] = grid_.col(((first + a) % M + M) % M).data();
  const Eigen::Index rows = grid_.rows();
  static_assert(L % 4 == 0, "LocalTrigGrid: points in fours");
  for (Eigen::Index e = 0; e < rows; ++e) out[e] = w[0] * g[0][e] + w[1] * g[1][e] + w[2] * g[2][e] + w[3] * g[3][e];
  for (int a = 4; a < L; a += 4) {
    const double *g0 = g[a], *g1 = g[a + 1], *g2 = g[a + 2], *g3 = g[a + 3];
    const double w0 = w[a], w1 = w[a + 1], w2 = w[a + 2], w3 = w[a + 3];
    for (Eigen::Index e = 0; e < rows; ++e) out[e] += w0 * g0[e] + w1 * g1[e] + w2 * g2[e] + w3 * g3[e];
  }
}

void LocalTrigGrid::eval_trig(const Eigen::MatrixXd& C, double psi, double* out) {
  const int nh = static_cast<int>((C.cols() - 1) / 2);
  thread_local Eigen::VectorXd trig;  // no allocation per call (the CVODE path calls it per right-hand side)
  trig.resize(C.cols());
  trig(0) = 1.0;
  for (int h = 1; h <= nh; ++h) trig(2 * h - 1) = std::cos(h * psi), trig(2 * h) = std::sin(h * psi);
  Eigen::Map<Eigen::VectorXd>(out, C.rows()).noalias() = C * trig;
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

// Dormand & Prince's explicit Runge-Kutta pair 8(5,3), 12 stages, order 8: the coefficients as
// published by E. Hairer, S. P. Norsett, G. Wanner, "Solving Ordinary Differential Equations I",
// 2nd ed., Springer 1993, section II.10 (the method of Dormand & Prince 1980 as revised there), and
// in the same authors' code dop853.f (its PARAMETER statements): c_i, the nonzero a_ij, b_i. The
// embedded weights of that code are not used here (the step count is controlled by step doubling:
// monodromy_lawson8).
namespace dop853 {
constexpr int stages = 12;
constexpr double c[stages] = {0.0,
                              0.526001519587677318785587544488e-01,
                              0.789002279381515978178381316732e-01,
                              0.118350341907227396726757197510e+00,
                              0.281649658092772603273242802490e+00,
                              0.333333333333333333333333333333e+00,
                              0.25e+00,
                              0.307692307692307692307692307692e+00,
                              0.651282051282051282051282051282e+00,
                              0.6e+00,
                              0.857142857142857142857142857142e+00,
                              1.0};
// The nonzero a_ij (0-based stage indices i > j).
struct Entry {
  int i, j;
  double a;
};
constexpr Entry a[] = {
    {1, 0, 5.26001519587677318785587544488e-02},
    {2, 0, 1.97250569845378994544595329183e-02},  {2, 1, 5.91751709536136983633785987549e-02},
    {3, 0, 2.95875854768068491816892993775e-02},  {3, 2, 8.87627564304205475450678981324e-02},
    {4, 0, 2.41365134159266685502369798665e-01},  {4, 2, -8.84549479328286085344864962717e-01},
    {4, 3, 9.24834003261792003115737966543e-01},
    {5, 0, 3.7037037037037037037037037037e-02},   {5, 3, 1.70828608729473871279604482173e-01},
    {5, 4, 1.25467687566822425016691814123e-01},
    {6, 0, 3.7109375e-02},                        {6, 3, 1.70252211019544039314978060272e-01},
    {6, 4, 6.02165389804559606850219397283e-02},  {6, 5, -1.7578125e-02},
    {7, 0, 3.70920001185047927108779319836e-02},  {7, 3, 1.70383925712239993810214054705e-01},
    {7, 4, 1.07262030446373284651809199168e-01},  {7, 5, -1.53194377486244017527936158236e-02},
    {7, 6, 8.27378916381402288758473766002e-03},
    {8, 0, 6.24110958716075717114429577812e-01},  {8, 3, -3.36089262944694129406857109825e+00},
    {8, 4, -8.68219346841726006818189891453e-01}, {8, 5, 2.75920996994467083049415600797e+01},
    {8, 6, 2.01540675504778934086186788979e+01},  {8, 7, -4.34898841810699588477366255144e+01},
    {9, 0, 4.77662536438264365890433908527e-01},  {9, 3, -2.48811461997166764192642586468e+00},
    {9, 4, -5.90290826836842996371446475743e-01}, {9, 5, 2.12300514481811942347288949897e+01},
    {9, 6, 1.52792336328824235832596922938e+01},  {9, 7, -3.32882109689848629194453265587e+01},
    {9, 8, -2.03312017085086261358222928593e-02},
    {10, 0, -9.3714243008598732571704021658e-01}, {10, 3, 5.18637242884406370830023853209e+00},
    {10, 4, 1.09143734899672957818500254654e+00}, {10, 5, -8.14978701074692612513997267357e+00},
    {10, 6, -1.85200656599969598641566180701e+01}, {10, 7, 2.27394870993505042818970056734e+01},
    {10, 8, 2.49360555267965238987089396762e+00}, {10, 9, -3.0467644718982195003823669022e+00},
    {11, 0, 2.27331014751653820792359768449e+00}, {11, 3, -1.05344954667372501984066689879e+01},
    {11, 4, -2.00087205822486249909675718444e+00}, {11, 5, -1.79589318631187989172765950534e+01},
    {11, 6, 2.79488845294199600508499808837e+01}, {11, 7, -2.85899827713502369474065508674e+00},
    {11, 8, -8.87285693353062954433549289258e+00}, {11, 9, 1.23605671757943030647266201528e+01},
    {11, 10, 6.43392746015763530355970484046e-01},
};
constexpr double b[stages] = {5.42937341165687622380535766363e-02,
                              0.0,
                              0.0,
                              0.0,
                              0.0,
                              4.45031289275240888144113950566e+00,
                              1.89151789931450038304281599044e+00,
                              -5.8012039600105847814672114227e+00,
                              3.1116436695781989440891606237e-01,
                              -1.52160949662516078556178806805e-01,
                              2.01365400804030348374776537501e-01,
                              4.47106157277725905176885569043e-02};
}  // namespace dop853

// W = X + sum_t f_t K_t over the whole matrices, in chunks that stay in the first-level cache, six, four,
// two or one terms per sweep over a chunk (one load and store of W per sweep, not per term). Elementwise:
// each entry's arithmetic is the same whatever the matrices' column count.
void combine(Eigen::MatrixXd& W, const Eigen::MatrixXd& X, const double* f, const Eigen::MatrixXd* const* K, int terms) {
  const Eigen::Index size = X.size(), chunk = 512;
  double* w = W.data();
  const double* x = X.data();
  for (Eigen::Index o = 0; o < size; o += chunk) {
    const Eigen::Index len = std::min(chunk, size - o);
    double* wc = w + o;
    for (Eigen::Index e = 0; e < len; ++e) wc[e] = x[o + e];
    int t = 0;
    for (; t + 6 <= terms; t += 6) {
      const double *k0 = K[t]->data() + o, *k1 = K[t + 1]->data() + o, *k2 = K[t + 2]->data() + o,
                   *k3 = K[t + 3]->data() + o, *k4 = K[t + 4]->data() + o, *k5 = K[t + 5]->data() + o;
      const double f0 = f[t], f1 = f[t + 1], f2 = f[t + 2], f3 = f[t + 3], f4 = f[t + 4], f5 = f[t + 5];
      for (Eigen::Index e = 0; e < len; ++e)
        wc[e] += f0 * k0[e] + f1 * k1[e] + f2 * k2[e] + f3 * k3[e] + f4 * k4[e] + f5 * k5[e];
    }
    for (; t + 4 <= terms; t += 4) {
      const double *k0 = K[t]->data() + o, *k1 = K[t + 1]->data() + o, *k2 = K[t + 2]->data() + o,
                   *k3 = K[t + 3]->data() + o;
      const double f0 = f[t], f1 = f[t + 1], f2 = f[t + 2], f3 = f[t + 3];
      for (Eigen::Index e = 0; e < len; ++e) wc[e] += f0 * k0[e] + f1 * k1[e] + f2 * k2[e] + f3 * k3[e];
    }
    for (; t + 2 <= terms; t += 2) {
      const double *k0 = K[t]->data() + o, *k1 = K[t + 1]->data() + o;
      const double f0 = f[t], f1 = f[t + 1];
      for (Eigen::Index e = 0; e < len; ++e) wc[e] += f0 * k0[e] + f1 * k1[e];
    }
    for (; t < terms; ++t) {
      const double* k0 = K[t]->data() + o;
      const double f0 = f[t];
      for (Eigen::Index e = 0; e < len; ++e) wc[e] += f0 * k0[e];
    }
  }
}

// K = exp(-A0 tau) N(psi) exp(A0 tau) W (without the left factor when !back); W is scratch. The
// system's fused stage when it has one, else the three calls.
void lawson_stage(const SplitPeriodicSystem& S, double psi, double tau, bool back, Eigen::MatrixXd& W, Eigen::MatrixXd& K) {
  if (S.apply_stage) return S.apply_stage(psi, tau, back, W, K);
  S.apply_exp_A0(tau, W);
  S.apply_N(psi, W, K);
  if (back) S.apply_exp_A0(-tau, K);
}

// N uniform Lawson-DOP853 steps over the period, in the frame of the step start (E(tau) = exp(A0 tau)):
//   Z_i = X_n + h sum_{j<i} a_ij K_j,   K_i = E(-c_i h) N(t_n + c_i h) E(c_i h) Z_i,
//   X_{n+1} = E(h) (X_n + h sum_i b_i K_i).
// The last stage has c = 1: its term is added after the exponential (E(h) E(-h) = I), so a step
// costs 12 stages (products N X with 22 exponential applications, or the system's fused stages).
// The pass from the initial block X (n x c: columns of the identity, or the sketch); psi[12 step + i]
// is the azimuth of stage i of the step (computed once for the pass: the prefetched doubles).
Eigen::MatrixXd lawson8_block(const SplitPeriodicSystem& S, double h, int N, const std::vector<double>& psi,
                              Eigen::MatrixXd X) {
  using namespace dop853;
  const int n = S.n, last = stages - 1;
  const Eigen::Index nc = X.cols();
  Eigen::MatrixXd W(n, nc), Y(n, nc);
  std::vector<Eigen::MatrixXd> K(static_cast<std::size_t>(stages), Eigen::MatrixXd(n, nc));
  constexpr int na = static_cast<int>(sizeof a / sizeof a[0]);
  double f[stages];
  const Eigen::MatrixXd* terms[stages];
  for (int step = 0; step < N; ++step) {
    const double* at = psi.data() + static_cast<std::size_t>(stages) * static_cast<std::size_t>(step);
    S.apply_N(at[0], X, K[0]);
    int e = 0;
    for (int i = 1; i < stages; ++i) {
      int nt = 0;
      for (; e < na && a[e].i == i; ++e, ++nt) f[nt] = h * a[e].a, terms[nt] = &K[static_cast<std::size_t>(a[e].j)];
      combine(W, X, f, terms, nt);
      lawson_stage(S, at[i], c[i] * h, i != last, W, i == last ? Y : K[static_cast<std::size_t>(i)]);
    }
    int nt = 0;
    for (int i = 0; i < last; ++i)
      if (b[i] != 0.0) f[nt] = h * b[i], terms[nt++] = &K[static_cast<std::size_t>(i)];
    combine(W, X, f, terms, nt);
    S.apply_exp_A0(h, W);
    X.noalias() = W + (h * b[last]) * Y;
  }
  return X;
}

// N uniform Lawson-DOP853 steps over the period, in the frame of the step start (E(tau) = exp(A0 tau)):
//   Z_i = X_n + h sum_{j<i} a_ij K_j,   K_i = E(-c_i h) N(t_n + c_i h) E(c_i h) Z_i,
//   X_{n+1} = E(h) (X_n + h sum_i b_i K_i).
// The last stage has c = 1: its term is added after the exponential (E(h) E(-h) = I), so a step
// costs 12 products N X and 22 exponential applications. With S.threads > 1 the columns are
// integrated in blocks, one per thread (each column's arithmetic is the same in any block).
// With X0 (a sketch, n x k) the pass integrates X0 instead of the identity, as one block.
Eigen::MatrixXd lawson8_pass(const SplitPeriodicSystem& S, double T, int N, long& evals,
                             const Eigen::MatrixXd* X0 = nullptr) {
  using namespace dop853;
  const int n = S.n;
  const double h = T / N;
  std::vector<double> psi;  // the stage azimuths, computed once: those prepared are those used
  psi.reserve(static_cast<std::size_t>(stages * N));
  for (int step = 0; step < N; ++step) {
    const double t = step * h;
    psi.push_back(t);
    // The last stage (c = 1) at the next step's start, the same double: one interpolation, not two.
    for (int i = 1; i < stages; ++i) psi.push_back(c[i] == 1.0 ? (step + 1) * h : t + c[i] * h);
  }
  if (S.prepare) S.prepare(psi);
  if (S.prepare_exp) {  // the taus of the loop, in the order it first uses them
    std::vector<double> tau;
    for (int i = 1; i < stages; ++i) {
      tau.push_back(c[i] * h);
      if (i != stages - 1) tau.push_back(-c[i] * h);
    }
    tau.push_back(h);
    S.prepare_exp(tau);
  }
  evals += static_cast<long>(stages) * N;
  auto block = [&](const Eigen::MatrixXd& X) { return lawson8_block(S, h, N, psi, X); };
  if (X0) return block(*X0);
  const std::vector<int> cut = lawson8_column_blocks(n, S.threads);
  auto identity_block = [n](int c0, int c1) -> Eigen::MatrixXd { return Eigen::MatrixXd::Identity(n, n).middleCols(c0, c1 - c0); };
  if (cut.size() <= 2) return block(identity_block(0, n));
  std::vector<Eigen::MatrixXd> part(cut.size() - 1);
  parallel_ranges(static_cast<int>(part.size()), static_cast<int>(part.size()), [&](int p0, int p1) {
    for (int p = p0; p < p1; ++p)
      part[static_cast<std::size_t>(p)] =
          block(identity_block(cut[static_cast<std::size_t>(p)], cut[static_cast<std::size_t>(p) + 1]));
  });
  Eigen::MatrixXd X(n, n);
  for (std::size_t p = 0; p < part.size(); ++p) X.middleCols(cut[p], part[p].cols()) = part[p];
  return X;
}

// N uniform DOP853 steps of Z' = A Z + [f, 0] from Z(0) = [0, I] over the period (affine_period_dop853);
// when samples is given, Z at every (N / outputs)-th step (N a multiple of outputs). The last stage of a
// step (c = 1) is at the next step's start azimuth, the same double: its [A f] serves the next step's
// first stage too, so a pass calls Af 11 N + 1 times.
Eigen::MatrixXd affine_pass(const std::function<void(double, Eigen::MatrixXd&)>& Af, int n, double T, int N, long& evals,
                            int outputs = 0, std::vector<Eigen::MatrixXd>* samples = nullptr) {
  using namespace dop853;
  const double h = T / N;
  const int last = stages - 1, every = samples ? N / outputs : 0;
  constexpr int na = static_cast<int>(sizeof a / sizeof a[0]);
  Eigen::MatrixXd Z = Eigen::MatrixXd::Zero(n, n + 1), W(n, n + 1), Bf(n, n + 1), Bend(n, n + 1);
  Z.rightCols(n).setIdentity();
  std::vector<Eigen::MatrixXd> K(static_cast<std::size_t>(stages), Eigen::MatrixXd(n, n + 1));
  double f[stages];
  const Eigen::MatrixXd* terms[stages];
  if (samples) samples->assign(static_cast<std::size_t>(outputs), Eigen::MatrixXd());
  auto apply = [n](const Eigen::MatrixXd& Bfv, const Eigen::MatrixXd& X, Eigen::MatrixXd& Kout) {
    Kout.noalias() = Bfv.leftCols(n) * X;
    Kout.col(0) += Bfv.col(n);
  };
  Af(0.0, Bend);
  for (int step = 0; step < N; ++step) {
    if (samples && step % every == 0) (*samples)[static_cast<std::size_t>(step / every)] = Z;
    const double t = step * h;
    apply(Bend, Z, K[0]);  // [A f] at t: the previous step's last stage (or psi = 0)
    int e = 0;
    for (int i = 1; i < stages; ++i) {
      int nt = 0;
      for (; e < na && a[e].i == i; ++e, ++nt) f[nt] = h * a[e].a, terms[nt] = &K[static_cast<std::size_t>(a[e].j)];
      combine(W, Z, f, terms, nt);
      if (i == last) {
        Af((step + 1) * h, Bend);  // c = 1: the next step's start azimuth, the same double as its t
        apply(Bend, W, K[static_cast<std::size_t>(i)]);
      } else {
        Af(t + c[i] * h, Bf);
        apply(Bf, W, K[static_cast<std::size_t>(i)]);
      }
    }
    int nt = 0;
    for (int i = 0; i < stages; ++i)
      if (b[i] != 0.0) f[nt] = h * b[i], terms[nt++] = &K[static_cast<std::size_t>(i)];
    combine(W, Z, f, terms, nt);
    Z.swap(W);
  }
  evals += static_cast<long>(stages - 1) * N + 1;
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

std::vector<int> lawson8_column_blocks(int n, int threads) {
  // Blocks of at least 24 columns, starting at multiples of 8: every product of a pass then has at
  // least 20 columns, so Eigen takes its blocked product for it as for the whole matrix (not the
  // coefficient-based one it uses when rows + depth + columns < 20), and each column keeps its place
  // in the product kernel's column panels (4 wide here, 8 on some targets).
  const int parts = std::max(1, std::min(threads, n / 24));
  return partition(n, parts, 8);
}

Eigen::MatrixXd lawson8_steps(const SplitPeriodicSystem& S, int steps, double period, long* evaluations) {
  if (S.n < 1 || !S.apply_N || !S.apply_exp_A0 || steps < 1) throw std::invalid_argument("lawson8_steps: incomplete system");
  long ev = 0;
  Eigen::MatrixXd P = lawson8_pass(S, period, steps, ev);
  if (evaluations) *evaluations += ev;
  return P;
}

Eigen::MatrixXd lawson8_sketch(int n, int k) {
  // splitmix64 from a fixed seed (the same bits on every platform, unlike <random>'s distributions).
  std::uint64_t z = 0x9E3779B97F4A7C15ULL;
  Eigen::MatrixXd R(n, k);
  for (Eigen::Index j = 0; j < R.cols(); ++j)
    for (Eigen::Index i = 0; i < R.rows(); ++i) {
      std::uint64_t x = (z += 0x9E3779B97F4A7C15ULL);
      x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
      x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
      x ^= x >> 31;
      R(i, j) = (x >> 63) != 0 ? 1.0 : -1.0;
    }
  return R;
}

Eigen::MatrixXd monodromy_lawson8(const SplitPeriodicSystem& S, const MonodromyOptions& o, MonodromyInfo* info) {
  if (S.n < 1 || !S.apply_N || !S.apply_exp_A0) throw std::invalid_argument("monodromy_lawson8: incomplete system");
  MonodromyInfo inf;
  // Step doubling: passes with N and 2N uniform steps. Lawson-DOP853's global error is
  // c8 h^8 + c9 h^9 + ..., but the h^9 term is not small at the step counts used: on the full
  // linearization (soft-in-plane, mu 0.3) the ratio of the errors of P(N) and P(2N) is 118-224 at
  // N = 24-96 (observed order 6.9-7.8), so |P(2N) - P(N)| / 255 would underestimate P(2N)'s error
  // by up to 2x. The estimate is |P(2N) - P(N)| / 63 (relative to the largest entry of P(2N)), an
  // upper estimate of P(2N)'s error for any observed order >= 6.
  //
  // Sketched (o.sketch_columns = k, 0 < k < n): the coarse pass integrates only X(0) = R, k fixed
  // random-sign columns, and the estimate is |P(2N) R - P_N(R)| / 63 relative to the largest entry of
  // P(2N): the coarse pass costs k / n of a full one, and P(2N) is returned (no extrapolation without
  // the whole P(N)). (P(2N) - P(N)) R sums each row's errors with random signs, so its largest entry is
  // typically the size of the largest row norm of P(2N) - P(N) while the denominator is an entry: usually
  // above the whole pair's estimate (1.0-1.9x on the six cases), but a statistical estimate, not a bound
  // (a row whose errors cancelled in all k sums would be underestimated).
  //
  // Full (k = 0 or k >= n): the coarse pass is the whole P(N), and the returned
  // P(2N) + (P(2N) - P(N)) / 255 removes the h^8 term (there: 1.9-8x smaller error than P(2N) at
  // 48-192 steps), so the estimate bounds its error too.
  const bool sketched = o.sketch_columns > 0 && o.sketch_columns < S.n;
  const Eigen::MatrixXd R = sketched ? lawson8_sketch(S.n, o.sketch_columns) : Eigen::MatrixXd();
  auto coarse_pass = [&](int steps) {
    return lawson8_pass(S, o.period, steps, inf.evaluations, sketched ? &R : nullptr);
  };
  int N = std::max(1, o.initial_steps);
  Eigen::MatrixXd coarse = coarse_pass(N), fine, fine_r, result;
  inf.total_steps = N;
  for (;;) {
    if (2 * N > o.max_steps) break;
    fine = lawson8_pass(S, o.period, 2 * N, inf.evaluations);
    inf.total_steps += 2 * N;
    inf.steps = 2 * N;
    if (sketched) {
      fine_r.noalias() = fine * R;
      inf.error_estimate = max_abs(fine_r - coarse) / 63.0 / std::max(max_abs(fine), 1e-300);
      result = fine;
    } else {
      inf.error_estimate = max_abs(fine - coarse) / 63.0 / std::max(max_abs(fine), 1e-300);
      result = fine + (fine - coarse) / 255.0;
    }
    if (!std::isfinite(inf.error_estimate)) break;
    if (inf.error_estimate <= o.tolerance) {
      inf.converged = true;
      break;
    }
    // The fine-pass step count that brings the estimate to half the tolerance by the h^8 law; the
    // cheaper of a doubling (the fine pass reused as the next coarse one: 4N steps) and a new pair
    // reaching it (want fine steps and want / 2 coarse ones, a sketched coarse step costing k / n of a
    // whole one), at most 4 times the steps per retry (an estimate far above the tolerance is not in
    // the h^8 range).
    const double grow = std::pow(2.0 * inf.error_estimate / o.tolerance, 0.125);
    const double want = std::ceil(2 * N * std::min(grow, 4.0));
    const double coarse_share = sketched ? static_cast<double>(o.sketch_columns) / S.n : 1.0;
    if (want <= 4 * N && 4 * N <= (1.0 + 0.5 * coarse_share) * want) {
      if (sketched) coarse.swap(fine_r);
      else coarse.swap(fine);
      N *= 2;
    } else {
      N = static_cast<int>(std::ceil(want / 2));
      if (2 * N > o.max_steps) break;
      coarse = coarse_pass(N);
      inf.total_steps += N;
    }
  }
  if (info) *info = inf;
  return result;
}

AffinePeriod affine_period_dop853(const std::function<void(double, Eigen::MatrixXd&)>& Af, int n, int outputs,
                                  const MonodromyOptions& o, int threads) {
  if (n < 1 || outputs < 1 || !Af) throw std::invalid_argument("affine_period_dop853: n and outputs must be positive");
  AffinePeriod res;
  MonodromyInfo& inf = res.info;
  // Coarse counts are multiples of `unit` so that the fine count 2N is a multiple of outputs.
  const int unit = outputs % 2 == 0 ? outputs / 2 : outputs;
  auto round_up = [unit](double steps) { return unit * std::max(1, static_cast<int>(std::ceil(steps / unit))); };
  auto estimate = [n](const Eigen::MatrixXd& fine, const Eigen::MatrixXd& coarse) {
    // Not finite (an overflowing pass): +inf, explicitly (maxCoeff over NaN is undefined).
    if (!fine.allFinite() || !coarse.allFinite()) return std::numeric_limits<double>::infinity();
    const double ep = max_abs(fine.col(0) - coarse.col(0)) / 63.0 / std::max(max_abs(fine.col(0)), 1e-300);
    const double et = max_abs(fine.rightCols(n) - coarse.rightCols(n)) / 63.0 / std::max(max_abs(fine.rightCols(n)), 1e-300);
    return std::max(ep, et);
  };
  int N = round_up(std::max(1, o.initial_steps));
  inf.error_estimate = std::numeric_limits<double>::infinity();  // until a pair is compared
  Eigen::MatrixXd coarse;
  bool have_coarse = false;  // the previous fine pass, after a doubling
  for (;;) {
    if (2 * N > o.max_steps) break;
    if (have_coarse) {
      res.end = affine_pass(Af, n, o.period, 2 * N, inf.evaluations, outputs, &res.samples);
      inf.total_steps += 2 * N;
    } else {
      // A new pair: the two passes are independent, on two threads when there are (each pass's
      // arithmetic is the same on any thread, so the result is bitwise that of one).
      long ev[2] = {0, 0};
      parallel_ranges(std::min(threads, 2), 2, [&](int b, int e) {
        for (int p = b; p < e; ++p) {
          if (p == 0) coarse = affine_pass(Af, n, o.period, N, ev[0]);
          else res.end = affine_pass(Af, n, o.period, 2 * N, ev[1], outputs, &res.samples);
        }
      });
      inf.evaluations += ev[0] + ev[1];
      inf.total_steps += 3 * N;
    }
    inf.steps = 2 * N;
    inf.error_estimate = estimate(res.end, coarse);
    if (!std::isfinite(inf.error_estimate)) {
      // A pass outside the explicit method's stability region (a stiff system at a step count its
      // eigenvalues do not allow, or a diverging A): four times the steps, a new pair.
      N *= 4;
      have_coarse = false;
      continue;
    }
    if (inf.error_estimate <= o.tolerance) {
      inf.converged = true;
      break;
    }
    // As monodromy_lawson8: the h^8 law for half the tolerance, at most 4x the steps per retry; a
    // doubling reuses the fine pass as the next coarse one.
    const double grow = std::pow(2.0 * inf.error_estimate / o.tolerance, 0.125);
    const int want = 2 * round_up(N * std::min(grow, 4.0));
    if (want <= 4 * N) {
      coarse = res.end;  // a copy: res.end stays the fine pass of res.samples if the loop stops here
      have_coarse = true;
      N *= 2;
    } else {
      N = want / 2;
      have_coarse = false;
    }
  }
  return res;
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
