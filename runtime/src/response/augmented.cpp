#include "hhc/response/augmented.hpp"

#include <unsupported/Eigen/MatrixFunctions>

#include "hhc/response/branches.hpp"
#include "hhc/response/floquet_integrator.hpp"
#include "hhc/parallel.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <complex>
#include <limits>
#include <tuple>
#include <unordered_map>
#include <unordered_set>
#include <numeric>
#include <stdexcept>

namespace hhc::response {

namespace {
// A number for a message: three significant digits in scientific notation (std::to_string's fixed
// six decimals print 1e-9 as 0.000000).
std::string sci(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3e", v);
  return b;
}
}  // namespace

const char* to_string(Linearization l) { return l == Linearization::full ? "full" : "frozen-H"; }

bool has_aerodynamic_states(AeroModel aero) { return aero == AeroModel::unsteady || aero == AeroModel::typical_section; }

std::vector<StationAero> station_aero(const BladeModel& model) {
  std::vector<StationAero> a;
  const auto aero = model.options().aero;
  if (!has_aerodynamic_states(aero)) return a;
  const int ns = static_cast<int>(model.stations().size());
  for (int i = 0; i < ns; ++i) {
    if (aero == AeroModel::typical_section && i != model.typical_station()) continue;
    const auto& s = model.stations()[static_cast<std::size_t>(i)];
    StationAero t;
    t.k = (s.x0 + model.e1()) / model.bR();  // U_y0'' = x0 + e1 (4.57)
    t.a21 = -0.01365 * t.k * t.k;
    t.a22 = -0.3455 * t.k;
    t.h1 = 0.006825 * t.k * t.k;  // = -A21/2
    t.h2 = 0.10805 * t.k;         // = -(2162/6910) A22
    t.station = i;
    t.x0 = s.x0;
    a.push_back(t);
  }
  return a;
}

void augmented_blocks(const BladeModel& model, const Eigen::VectorXd& y, const Eigen::VectorXd& yd,
                      const Eigen::VectorXd& ydd, double psi, const Controls& c, const std::vector<double>& H,
                      JacobianMode jacobian, double fd_step, AugmentedBlocks& out) {
  const auto aero = model.options().aero;
  if (!has_aerodynamic_states(aero))
    throw std::invalid_argument("augmented_blocks: the full linearization needs the unsteady or typical-section model");
  const int m = model.modes();
  Evaluation ev;
  ParameterJacobians pj;
  model.evaluate(y, yd, ydd, psi, c, H, true, ev, 0.0, &pj);
  if (jacobian == JacobianMode::fd) finite_difference_jacobians(model, y, yd, ydd, psi, c, H, 0.0, fd_step, ev);
  if (aero == AeroModel::typical_section) {
    // Q_TS is the typical station's downwash: its perturbation enters the loads through R_TS,Q.
    const Eigen::Index ts = model.typical_station();
    const Eigen::VectorXd rq = pj.R_TS.col(1);
    ev.R_y += rq * pj.Q_y.row(ts);
    ev.R_yd += rq * pj.Q_yd.row(ts);
    ev.R_ydd += rq * pj.Q_ydd.row(ts);
    pj.R_H = pj.R_TS.col(0);
    pj.Q_y = pj.Q_y.row(ts).eval();
    pj.Q_yd = pj.Q_yd.row(ts).eval();
    pj.Q_ydd = pj.Q_ydd.row(ts).eval();
  }
  Eigen::PartialPivLU<Eigen::MatrixXd> A(ev.R_ydd);
  out.Kq.resize(m, 2 * m);
  out.Kq.leftCols(m) = -A.solve(ev.R_y);
  out.Kq.rightCols(m) = -A.solve(ev.R_yd);
  out.P = A.solve(pj.R_H);
  out.Gq.resize(pj.Q_y.rows(), 2 * m);
  out.Gq << pj.Q_y, pj.Q_yd;
  out.Qydd = pj.Q_ydd;
}

Eigen::MatrixXd augmented_matrix(const AugmentedBlocks& b, const std::vector<StationAero>& aero) {
  const int m = static_cast<int>(b.Kq.rows()), ns = static_cast<int>(aero.size()), n = 2 * m + 2 * ns;
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(ns, 2 * ns);  // dH = D dX
  for (int s = 0; s < ns; ++s) {
    D(s, 2 * s) = aero[static_cast<std::size_t>(s)].h1;
    D(s, 2 * s + 1) = aero[static_cast<std::size_t>(s)].h2;
  }
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
  A.block(0, m, m, m).setIdentity();
  // dy** = Kq q - P D x
  A.block(m, 0, m, 2 * m) = b.Kq;
  const Eigen::MatrixXd PD = b.P * D;
  A.block(m, 2 * m, m, 2 * ns) = -PD;
  // dQ = (Gq + Qydd Kq) q - Qydd P D x, into the X2 rows
  const Eigen::MatrixXd dQq = b.Gq + b.Qydd * b.Kq, dQx = -b.Qydd * PD;
  for (int s = 0; s < ns; ++s) {
    const int r1 = 2 * m + 2 * s, r2 = r1 + 1;
    A(r1, r2) = 1.0;
    A(r2, r1) = aero[static_cast<std::size_t>(s)].a21;
    A(r2, r2) = aero[static_cast<std::size_t>(s)].a22;
    A.block(r2, 0, 1, 2 * m) += dQq.row(s);
    A.block(r2, 2 * m, 1, 2 * ns) += dQx.row(s);
  }
  return A;
}

void augmented_apply_coupling(const AugmentedBlocks& b, const std::vector<StationAero>& aero, const Eigen::MatrixXd& X,
                              Eigen::MatrixXd& Y) {
  // Called at every stage of the Floquet integration: per-thread workspace (no allocation once the
  // sizes are set), and the station rows read and written column by column (column-major storage).
  const int m = static_cast<int>(b.Kq.rows()), ns = static_cast<int>(aero.size());
  const Eigen::Index c = X.cols();
  thread_local Eigen::MatrixXd dH, ydd, dQ;
  Y.resize(X.rows(), c);
  dH.resize(ns, c);
  for (Eigen::Index j = 0; j < c; ++j) {
    const double* x = X.col(j).data() + 2 * m;
    double* d = dH.col(j).data();
    for (int s = 0; s < ns; ++s) {
      const StationAero& a = aero[static_cast<std::size_t>(s)];
      d[s] = a.h1 * x[2 * s] + a.h2 * x[2 * s + 1];
    }
  }
  Y.topRows(m) = X.middleRows(m, m);
  ydd.noalias() = b.Kq * X.topRows(2 * m);
  ydd.noalias() -= b.P * dH;
  dQ.noalias() = b.Gq * X.topRows(2 * m);
  dQ.noalias() += b.Qydd * ydd;
  Y.middleRows(m, m) = ydd;
  for (Eigen::Index j = 0; j < c; ++j) {
    double* y = Y.col(j).data() + 2 * m;
    const double* q = dQ.col(j).data();
    for (int s = 0; s < ns; ++s) y[2 * s] = 0.0, y[2 * s + 1] = q[s];
  }
}

void augmented_apply(const AugmentedBlocks& b, const std::vector<StationAero>& aero, const Eigen::MatrixXd& X,
                     Eigen::MatrixXd& Y) {
  augmented_apply_coupling(b, aero, X, Y);
  const int m = static_cast<int>(b.Kq.rows()), ns = static_cast<int>(aero.size());
  for (int s = 0; s < ns; ++s) {
    const auto& a = aero[static_cast<std::size_t>(s)];
    const int r1 = 2 * m + 2 * s, r2 = r1 + 1;
    Y.row(r1) = X.row(r2);
    Y.row(r2) += a.a21 * X.row(r1) + a.a22 * X.row(r2);
  }
}

void label_exponents(const Eigen::MatrixXcd& V, int m, int ns, const std::vector<std::string>& labels,
                     const std::vector<double>& station_x, std::vector<AugmentedExponent>& out,
                     const std::vector<bool>* not_structural) {
  const int n = static_cast<int>(V.cols());
  if (n != 2 * m + 2 * ns || static_cast<int>(V.rows()) != n)
    throw std::invalid_argument("label_exponents: eigenvector matrix of the wrong size");
  out.resize(static_cast<std::size_t>(n));
  // Participation factors p(state j, eigenvalue i) = |W_ij V_ji|, W = V^-1 (sum over j of W_ij V_ji = 1).
  const Eigen::MatrixXcd W = V.partialPivLu().inverse();
  Eigen::MatrixXd p(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) p(j, i) = std::abs(W(i, j) * V(j, i));
  // Participation of eigenvalue i in mode k (y_k and y*_k) and in station s (X_1,s and X_2,s).
  Eigen::MatrixXd pm(m, n), ps(std::max(ns, 1), n);
  ps.setZero();
  for (int i = 0; i < n; ++i) {
    const double tot = std::max(p.col(i).sum(), 1e-300);
    for (int k = 0; k < m; ++k) pm(k, i) = (p(k, i) + p(m + k, i)) / tot;
    for (int s = 0; s < ns; ++s) ps(s, i) = (p(2 * m + 2 * s, i) + p(2 * m + 2 * s + 1, i)) / tot;
  }
  // The 2m eigenvalues with the largest structural participation are the structural ones (a
  // conjugate pair as one: both or neither).
  const std::vector<int> partner = conjugate_partners(V);
  std::vector<int> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  auto excluded = [&](int i) { return not_structural && (*not_structural)[static_cast<std::size_t>(i)]; };
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    if (excluded(a) != excluded(b)) return !excluded(a);
    return pm.col(a).sum() > pm.col(b).sum();
  });
  std::vector<bool> structural(static_cast<std::size_t>(n), false);
  int chosen = 0;
  for (int i : order) {
    if (chosen >= 2 * m) break;
    if (excluded(i) || structural[static_cast<std::size_t>(i)]) continue;
    const int p2 = partner[static_cast<std::size_t>(i)];
    if (p2 >= 0 && !excluded(p2)) {
      if (chosen + 2 > 2 * m) continue;
      structural[static_cast<std::size_t>(p2)] = true;
      ++chosen;
    }
    structural[static_cast<std::size_t>(i)] = true;
    ++chosen;
  }
  // Greedy assignment, capacity two per mode (per station): the largest participations first.
  auto assign = [&](const Eigen::MatrixXd& part, bool want_structural, std::vector<int>& owner) {
    owner.assign(static_cast<std::size_t>(n), -1);
    std::vector<int> count(static_cast<std::size_t>(part.rows()), 0);
    std::vector<std::tuple<double, int, int>> cand;
    for (int i = 0; i < n; ++i) {
      if (structural[static_cast<std::size_t>(i)] != want_structural) continue;
      for (int k = 0; k < part.rows(); ++k) cand.emplace_back(part(k, i), i, k);
    }
    std::stable_sort(cand.begin(), cand.end(), [](const auto& a, const auto& b) { return std::get<0>(a) > std::get<0>(b); });
    for (const auto& [v, i, k] : cand) {
      if (owner[static_cast<std::size_t>(i)] >= 0 || count[static_cast<std::size_t>(k)] >= 2) continue;
      owner[static_cast<std::size_t>(i)] = k;
      ++count[static_cast<std::size_t>(k)];
    }
    // Any left (more eigenvalues of this kind than 2 x owners): the largest participation.
    for (int i = 0; i < n; ++i)
      if (structural[static_cast<std::size_t>(i)] == want_structural && owner[static_cast<std::size_t>(i)] < 0) {
        Eigen::Index k = 0;
        part.col(i).maxCoeff(&k);
        owner[static_cast<std::size_t>(i)] = static_cast<int>(k);
      }
  };
  // Structural: one conjugate pair (or real pair) per vacuum mode, by the optimal assignment of
  // largest total participation (branches.hpp); aerodynamic: the greedy above, two per station.
  std::vector<int> om = assign_structural(pm, structural, partner), os;
  if (ns > 0) assign(ps, false, os);
  const std::vector<std::string> names = branch_names(labels);
  for (int i = 0; i < n; ++i) {
    AugmentedExponent& e = out[static_cast<std::size_t>(i)];
    e.structural = structural[static_cast<std::size_t>(i)];
    // Displacement part of the eigenvector, unit norm, largest component real positive (tracking).
    e.shape = V.col(i).head(m);
    if (e.shape.norm() > 0.0) {
      Eigen::Index big = 0;
      e.shape.cwiseAbs().maxCoeff(&big);
      e.shape *= std::conj(e.shape(big)) / (std::abs(e.shape(big)) * e.shape.norm());
    }
    if (e.structural) {
      int k = om[static_cast<std::size_t>(i)];
      if (k < 0) {  // not reached: at most 2m structural eigenvalues, one item per mode
        Eigen::Index kk = 0;
        pm.col(i).maxCoeff(&kk);
        k = static_cast<int>(kk);
      }
      e.mode = k + 1;
      e.dominant = k < static_cast<int>(labels.size()) ? labels[static_cast<std::size_t>(k)] : "";
      e.branch = k < static_cast<int>(names.size()) ? names[static_cast<std::size_t>(k)] : "mode " + std::to_string(k + 1);
      e.participation = pm(k, i);
      e.station = 0;
      e.station_x = 0.0;
    } else {
      const int s = os[static_cast<std::size_t>(i)];
      e.mode = 0;
      e.dominant = "aerodynamic";
      e.branch = "aerodynamic " + std::to_string(s + 1);
      e.station = s + 1;
      e.station_x = s < static_cast<int>(station_x.size()) ? station_x[static_cast<std::size_t>(s)] : 0.0;
      e.participation = ps(s, i);
    }
  }
}

void split_exponents(const std::vector<AugmentedExponent>& all, std::vector<AugmentedExponent>& structural,
                     std::vector<AugmentedExponent>& aerodynamic) {
  structural.clear();
  aerodynamic.clear();
  for (const auto& e : all) (e.structural ? structural : aerodynamic).push_back(e);
  std::stable_sort(structural.begin(), structural.end(), [](const AugmentedExponent& a, const AugmentedExponent& b) {
    if (a.mode != b.mode) return a.mode < b.mode;
    return a.imag > b.imag;
  });
  std::stable_sort(aerodynamic.begin(), aerodynamic.end(), [](const AugmentedExponent& a, const AugmentedExponent& b) {
    if (a.station != b.station) return a.station < b.station;
    if (a.real != b.real) return a.real > b.real;
    return a.imag > b.imag;
  });
}

std::vector<double> aero_x(const std::vector<StationAero>& aero) {
  std::vector<double> x;
  for (const auto& a : aero) x.push_back(a.x0);
  return x;
}

void renumber_stations(const std::vector<StationAero>& aero, std::vector<AugmentedExponent>& all) {
  // label_exponents numbers the aerodynamic stations 1.. in the order of `aero`: the model's.
  for (auto& e : all)
    if (!e.structural && e.station >= 1 && e.station <= static_cast<int>(aero.size()))
      e.station = aero[static_cast<std::size_t>(e.station - 1)].station + 1;
}

AugmentedHover solve_hover_full(const BladeModel& model, const Controls& controls, const HoverOptions& options,
                                const std::vector<std::string>& labels) {
  if (model.options().aero != AeroModel::unsteady)
    throw std::invalid_argument("solve_hover_full: the full linearization needs the unsteady model");
  AugmentedHover out;
  out.hover = solve_hover(model, controls, options, labels, {});
  if (!out.hover.converged) return out;
  out.hover.eigenvalues.clear();
  Controls c = controls;
  c.mu = 0.0;
  const int m = model.modes(), ns = static_cast<int>(model.stations().size());
  const Eigen::VectorXd z = Eigen::VectorXd::Zero(m);  // (unsteady: every station carries states)
  // The equilibrium's H = Q/2 at every station (4.64): H_f = Q_f = 0 with the predictor gain 1/2.
  Evaluation ev;
  model.evaluate(out.hover.y0, z, z, 0.0, c, std::vector<double>(static_cast<std::size_t>(2 * ns), 0.0), false, ev, 0.5);
  std::vector<double> H(static_cast<std::size_t>(ns)), sx;
  for (int s = 0; s < ns; ++s) H[static_cast<std::size_t>(s)] = 0.5 * ev.stations[static_cast<std::size_t>(s)].Q;
  for (const auto& st : model.stations()) sx.push_back(st.x0);
  AugmentedBlocks blocks;
  augmented_blocks(model, out.hover.y0, z, z, 0.0, c, H, options.jacobian, options.fd_step, blocks);
  out.hover.S = augmented_matrix(blocks, station_aero(model));
  Eigen::EigenSolver<Eigen::MatrixXd> es(out.hover.S);
  std::vector<AugmentedExponent> all;
  label_exponents(es.eigenvectors(), m, ns, labels, sx, all);
  for (Eigen::Index j = 0; j < out.hover.S.rows(); ++j) {
    all[static_cast<std::size_t>(j)].real = es.eigenvalues()(j).real();
    all[static_cast<std::size_t>(j)].imag = es.eigenvalues()(j).imag();
  }
  split_exponents(all, out.structural, out.aerodynamic);
  for (const auto& e : out.structural) out.hover.eigenvalues.push_back(e);
  return out;
}

namespace {

struct FloquetData {
  const BladeModel* model = nullptr;
  const Controls* controls = nullptr;
  const FourierSeries* y = nullptr;
  const FourierSeries* H = nullptr;
  const ResponseOptions* opt = nullptr;
  std::vector<StationAero> aero;
  int n = 0;
  long evals = 0, rhs = 0;
  // Trigonometric table of the blocks: entry h (0: mean, 2h-1: cos h psi, 2h: sin h psi).
  int table_n = 0;
  std::vector<AugmentedBlocks> table;
  AugmentedBlocks cur;
  Eigen::MatrixXd X, Y;
  double cur_psi = std::numeric_limits<double>::quiet_NaN();  // azimuth of `cur` (table only)

  void blocks_at(double psi, AugmentedBlocks& b) {
    compute_blocks(psi, b);
    ++evals;
  }
  // The same without the count: safe to call from several threads.
  void compute_blocks(double psi, AugmentedBlocks& b) const {
    Eigen::VectorXd a, ad, add, h;
    y->eval(psi, &a, &ad, &add);
    H->eval(psi, &h, nullptr, nullptr);
    const std::vector<double> Hv(h.data(), h.data() + h.size());
    augmented_blocks(*model, a, ad, add, psi, *controls, Hv, opt->jacobian, opt->fd_step, b);
  }
  // The blocks at psi_j = 2 pi j / N, j = 0 .. N - 1, on `threads` threads.
  std::vector<AugmentedBlocks> blocks_uniform(int N, int threads) {
    std::vector<AugmentedBlocks> bs(static_cast<std::size_t>(N));
    parallel_for(threads, N, [&](int j) { compute_blocks(2 * M_PI * j / N, bs[static_cast<std::size_t>(j)]); });
    evals += N;
    return bs;
  }
  static void axpy(AugmentedBlocks& acc, const AugmentedBlocks& b, double f) {
    acc.Kq += f * b.Kq;
    acc.P += f * b.P;
    acc.Gq += f * b.Gq;
    acc.Qydd += f * b.Qydd;
  }
  static void zero_like(AugmentedBlocks& z, const AugmentedBlocks& b) {
    z.Kq = Eigen::MatrixXd::Zero(b.Kq.rows(), b.Kq.cols());
    z.P = Eigen::MatrixXd::Zero(b.P.rows(), b.P.cols());
    z.Gq = Eigen::MatrixXd::Zero(b.Gq.rows(), b.Gq.cols());
    z.Qydd = Eigen::MatrixXd::Zero(b.Qydd.rows(), b.Qydd.cols());
  }
  void build_table(int N, int threads) {
    table_n = N;
    const int nh = (N - 1) / 2;
    const std::vector<AugmentedBlocks> bs = blocks_uniform(N, threads);
    table.assign(static_cast<std::size_t>(2 * nh + 1), AugmentedBlocks{});
    for (int j = 0; j < N; ++j) {
      const double psi = 2 * M_PI * j / N;
      const AugmentedBlocks& b = bs[static_cast<std::size_t>(j)];
      if (j == 0)
        for (auto& t : table) zero_like(t, b);
      axpy(table[0], b, 1.0 / N);
      for (int h = 1; h <= nh; ++h) {
        axpy(table[static_cast<std::size_t>(2 * h - 1)], b, 2.0 * std::cos(h * psi) / N);
        axpy(table[static_cast<std::size_t>(2 * h)], b, 2.0 * std::sin(h * psi) / N);
      }
    }
  }
  // The table packed column by column (entry h = one column of all block entries) so that an
  // evaluation is one matrix-vector product.
  Eigen::MatrixXd packed;
  void pack_table() {
    const AugmentedBlocks& b = table[0];
    const Eigen::Index len = b.Kq.size() + b.P.size() + b.Gq.size() + b.Qydd.size();
    packed.resize(len, static_cast<Eigen::Index>(table.size()));
    for (std::size_t j = 0; j < table.size(); ++j) {
      const AugmentedBlocks& t = table[j];
      auto col = packed.col(static_cast<Eigen::Index>(j));
      Eigen::Index o = 0;
      for (const Eigen::MatrixXd* M : {&t.Kq, &t.P, &t.Gq, &t.Qydd}) {
        col.segment(o, M->size()) = Eigen::Map<const Eigen::VectorXd>(M->data(), M->size());
        o += M->size();
      }
    }
    cur = table[0];
  }
  void at(double psi) {
    if (table_n == 0) {
      blocks_at(psi, cur);
      return;
    }
    if (psi == cur_psi) return;  // the same azimuth again (the structured integrator's stages)
    cur_psi = psi;
    blocks_into(psi, cur);
  }
  // The tabulated blocks at psi into out. The structured integrator's passes (N, 2N, 4N, ... steps)
  // meet the same azimuths again: an azimuth already interpolated (the same double) is taken from
  // the cache, bit for bit. With `concurrent` (the column blocks of a pass on several threads) the
  // cache is only read, and every azimuth must have been prefetched.
  void blocks_into(double psi, AugmentedBlocks& out) {
    const double* v = nullptr;
    thread_local std::vector<double> scratch;
    if (cache_points) {
      const auto it = cache.find(psi);
      if (it != cache.end()) v = column(it->second);
      else if (concurrent) throw std::logic_error("augmented Floquet: an azimuth the pass did not prepare");
      else {
        const Eigen::Index k = append(1);
        cache.emplace(psi, k);
        interpolate(psi, column(k));
        v = column(k);
      }
    } else {
      scratch.resize(static_cast<std::size_t>(packed.rows()));
      interpolate(psi, scratch.data());
      v = scratch.data();
    }
    unpack(v, out);
  }
  // The tabulated blocks at psi, not cached (any thread).
  void interpolated(double psi, AugmentedBlocks& out) const {
    std::vector<double> v(static_cast<std::size_t>(packed.rows()));
    interpolate(psi, v.data());
    unpack(v.data(), out);
  }
  // The packed entries v (packed.rows() doubles) into the four blocks.
  void unpack(const double* v, AugmentedBlocks& out) const {
    const AugmentedBlocks& t = table[0];
    out.Kq.resize(t.Kq.rows(), t.Kq.cols());
    out.P.resize(t.P.rows(), t.P.cols());
    out.Gq.resize(t.Gq.rows(), t.Gq.cols());
    out.Qydd.resize(t.Qydd.rows(), t.Qydd.cols());
    Eigen::Index o = 0;
    for (Eigen::MatrixXd* M : {&out.Kq, &out.P, &out.Gq, &out.Qydd}) {
      Eigen::Map<Eigen::VectorXd>(M->data(), M->size()) = Eigen::Map<const Eigen::VectorXd>(v + o, M->size());
      o += M->size();
    }
  }
  // The cache filled for every azimuth of `psi` not in it yet, by the local interpolation of the
  // table's trigonometric interpolant on a uniform grid of 4 x table_n azimuths (LocalTrigGrid,
  // floquet_integrator.hpp: 12 instead of table_n = 65 multiply-adds per entry and azimuth, within
  // about 3e-11 of the trigonometric value); the passes of the structured integrators integrate this
  // A(psi), CVODE the trigonometric one.
  LocalTrigGrid grid;
  void prefetch(const std::vector<double>& psi) {
    std::vector<double> miss;
    std::unordered_set<double> seen;
    for (double p : psi)
      if (cache.find(p) == cache.end() && seen.insert(p).second) miss.push_back(p);
    if (miss.empty()) return;
    if (grid.empty()) grid.build(packed);
    const Eigen::Index k0 = append(static_cast<Eigen::Index>(miss.size()));
    for (std::size_t j = 0; j < miss.size(); ++j) {
      grid.eval(miss[j], column(k0 + static_cast<Eigen::Index>(j)));
      cache.emplace(miss[j], k0 + static_cast<Eigen::Index>(j));
    }
  }
  // The packed blocks at psi from the table, into out (packed.rows() entries).
  void interpolate(double psi, double* out) const { LocalTrigGrid::eval_trig(packed, psi, out); }
  // The interpolated blocks are columns of one contiguous store (packed.rows() doubles each), kept per
  // thread across analyses: no allocation per azimuth and no fresh pages per analysis.
  static std::vector<double>& store() {
    thread_local std::vector<double> s;
    return s;
  }
  std::vector<double>* buf = &store();  // the store of the thread that runs the analysis
  double* column(Eigen::Index k) const { return buf->data() + k * packed.rows(); }
  // Room for `count` more columns; the index of the first (not concurrently).
  Eigen::Index append(Eigen::Index count) {
    std::vector<double>& s = *buf;
    const auto need = static_cast<std::size_t>((stored + count) * packed.rows());
    if (s.size() < need) s.resize(std::max(need, 2 * s.size()));
    const Eigen::Index k = stored;
    stored += count;
    return k;
  }
  Eigen::Index stored = 0;
  bool cache_points = false;  // the structured integrator only (CVODE's azimuths do not repeat)
  bool concurrent = false;    // the integrator's column blocks on several threads (cache read only)
  std::unordered_map<double, Eigen::Index> cache;  // azimuth -> column of store()
};

int floquet_rhs(sunrealtype t, N_Vector Z, N_Vector Zd, void* user) {
  auto* d = static_cast<FloquetData*>(user);
  d->at(t);
  ++d->rhs;
  const int n = d->n;
  Eigen::Map<const Eigen::MatrixXd> z(N_VGetArrayPointer(Z), n, n);
  Eigen::Map<Eigen::MatrixXd> zd(N_VGetArrayPointer(Zd), n, n);
  d->X = z;
  augmented_apply(d->cur, d->aero, d->X, d->Y);
  zd = d->Y;
  for (Eigen::Index i = 0; i < zd.size(); ++i)
    if (!std::isfinite(zd.data()[i])) return 1;
  return 0;
}

}  // namespace

namespace {
bool augmented_floquet_once(const BladeModel& model, const Controls& c, const FourierSeries& y, const FourierSeries& H,
                            const ResponseOptions& opt, double rtol, const std::vector<std::string>& labels,
                            AugmentedFloquet& out) {
  const auto t_start = std::chrono::steady_clock::now();
  FloquetData d;
  d.model = &model, d.controls = &c, d.y = &y, d.H = &H, d.opt = &opt;
  d.aero = station_aero(model);
  if (d.aero.empty()) throw std::invalid_argument("augmented_floquet: the model has no aerodynamic states");
  const int m = model.modes(), ns = static_cast<int>(d.aero.size()), n = 2 * m + 2 * ns;
  d.n = n;
  const int threads = std::max(1, opt.threads);
  if (opt.tabulate > 0) d.build_table(opt.tabulate | 1, threads), d.pack_table();
  double tol = std::max(opt.rtol_min, rtol);
  bool ok = true;
  const bool lawson8 = opt.augmented_integrator == ResponseOptions::AugmentedIntegrator::lawson8;
  if (opt.augmented_integrator != ResponseOptions::AugmentedIntegrator::cvode) {
    // Lawson RK4 (structured) or Lawson-DOP853 (lawson8) with the constant 2 x 2 blocks of 4.21 and
    // the psi-averaged structural block exact.
    tol = opt.augmented_tolerance;
    d.cache_points = d.table_n > 0;
    SplitPeriodicSystem S;
    S.n = n;
    // A0's structural block: the psi-average [0 I; mean Kq] (the tabulated mean; or the 16-point average).
    Eigen::MatrixXd As = Eigen::MatrixXd::Zero(2 * m, 2 * m);
    As.topRightCorner(m, m).setIdentity();
    {
      Eigen::MatrixXd Km = Eigen::MatrixXd::Zero(m, 2 * m);
      if (d.table_n > 0) Km = d.table[0].Kq;
      else {
        AugmentedBlocks bb;
        for (int j = 0; j < 16; ++j) d.blocks_at(2 * M_PI * j / 16, bb), Km += bb.Kq / 16.0;
      }
      As.bottomRows(m) = Km;
    }
    if (d.cache_points) S.prepare = [&](const std::vector<double>& psi) { d.prefetch(psi); };
    // Column blocks on several threads (Lawson-DOP853 with the table): apply_N reads the prefetched
    // cache only and keeps its blocks per thread; the exponentials are all formed in prepare_exp.
    S.threads = lawson8 && d.cache_points ? std::max(1, opt.threads) : 1;
    d.concurrent = lawson8_column_blocks(n, S.threads).size() > 2;
    S.apply_N = [&](double psi, const Eigen::MatrixXd& X, Eigen::MatrixXd& Y) {
      if (d.concurrent) {
        thread_local AugmentedBlocks b;
        d.blocks_into(psi, b);
        augmented_apply_coupling(b, d.aero, X, Y);
      } else {
        d.at(psi);
        augmented_apply_coupling(d.cur, d.aero, X, Y);
      }
      Y.topRows(2 * m).noalias() -= As * X.topRows(2 * m);
    };
    // exp(A0 tau) for every tau the integrator uses (Lawson RK4: h/2; Lawson-DOP853: +-c_i h and h, per
    // pass), cached by the exact tau. The station blocks [e00 e01; e10 e11] = exp([0 1; A21 A22] tau) are
    // stored as p = (e00, e11), q = (e01, e10) per station, so a column's aerodynamic part is updated as
    // x_k <- p_k x_k + q_k x_(k xor 1) over contiguous pairs.
    struct ExpA0 {
      double tau = 0.0;
      Eigen::MatrixXd Es;
      std::vector<double> p, q;
      // The fused stage (apply_stage): dH of exp(A0 tau) x per station, g1 x_1 + g2 x_2 (the row
      // (h1, h2) of 4.20 times the station block); and exp(A0 tau) applied to the station input (0, 1):
      // its column (e01, e11), and to the structural input [0; I]: the right half of Es.
      std::vector<double> g1, g2, o1, o2;
      Eigen::MatrixXd Es_right;
    };
    std::vector<ExpA0> exps;
    auto exp_at = [&](double tau) -> const ExpA0* {
      for (const ExpA0& e : exps)
        if (e.tau == tau) return &e;
      return nullptr;
    };
    auto add_exp = [&](double tau) {
      ExpA0 e;
      e.tau = tau;
      e.Es = (As * tau).exp();
      e.p.resize(static_cast<std::size_t>(2 * ns));
      e.q.resize(static_cast<std::size_t>(2 * ns));
      for (int s = 0; s < ns; ++s) {
        const auto& a = d.aero[static_cast<std::size_t>(s)];
        Eigen::Matrix2d A0;
        A0 << 0.0, 1.0, a.a21, a.a22;
        const Eigen::Matrix2d Et = (A0 * tau).exp();
        const auto k = static_cast<std::size_t>(2 * s);
        e.p[k] = Et(0, 0), e.p[k + 1] = Et(1, 1), e.q[k] = Et(0, 1), e.q[k + 1] = Et(1, 0);
        e.g1.push_back(a.h1 * Et(0, 0) + a.h2 * Et(1, 0));
        e.g2.push_back(a.h1 * Et(0, 1) + a.h2 * Et(1, 1));
        e.o1.push_back(Et(0, 1));
        e.o2.push_back(Et(1, 1));
      }
      e.Es_right = e.Es.rightCols(m);
      exps.push_back(std::move(e));
      return &exps.back();
    };
    S.prepare_exp = [&](const std::vector<double>& taus) {
      for (double tau : taus)
        if (!exp_at(tau)) add_exp(tau);
    };
    S.apply_exp_A0 = [&](double tau, Eigen::MatrixXd& X) {
      const ExpA0* ex = exp_at(tau);
      if (!ex) {
        if (d.concurrent) throw std::logic_error("augmented Floquet: an exponential the pass did not prepare");
        ex = add_exp(tau);
      }
      thread_local Eigen::MatrixXd top;
      top = X.topRows(2 * m);
      X.topRows(2 * m).noalias() = ex->Es * top;
      const double* p = ex->p.data();
      const double* q = ex->q.data();
      for (Eigen::Index j = 0; j < X.cols(); ++j) {  // column by column (contiguous)
        double* x = X.col(j).data() + 2 * m;
        for (int k = 0; k < 2 * ns; k += 2) {
          const double x1 = x[k], x2 = x[k + 1];
          x[k] = p[k] * x1 + q[k] * x2;
          x[k + 1] = p[k + 1] * x2 + q[k + 1] * x1;
        }
      }
    };
    // One Lawson-DOP853 stage in one call, K = exp(-A0 tau) N(psi) exp(A0 tau) W, with the exponentials
    // folded into N's sparse input and output. N reads q = [y; y*] and dH (one number per station) and
    // writes y** - Km q (its rows y are zero: A0 holds them) and dQ (into the second state of each
    // station). So: q~ = Es(tau) W_q, dH~ = g1 W_1 + g2 W_2 per station, then N as in
    // augmented_apply_coupling (y** = Kq q~ - P dH~, dQ = Gq q~ + Q_y** y**), and the output through
    // exp(-A0 tau): Es(-tau)'s right half times y** - Km q~, (o1, o2) dQ per station. About 1480
    // instead of 1860 multiply-adds per column and stage (6 modes, 40 stations; the three calls 304 +
    // 1256 + 304).
    S.apply_stage = [&](double psi, double tau, bool back, Eigen::MatrixXd& W, Eigen::MatrixXd& K) {
      // Lawson-DOP853 prepares every tau of a pass before it (prepare_exp): found, never added here.
      const ExpA0* ei = exp_at(tau);
      const ExpA0* eo = back ? exp_at(-tau) : nullptr;
      if (!ei || (back && !eo)) throw std::logic_error("augmented Floquet: an exponential the pass did not prepare");
      const AugmentedBlocks* b = &d.cur;
      if (d.concurrent) {
        thread_local AugmentedBlocks tb;
        d.blocks_into(psi, tb);
        b = &tb;
      } else {
        d.at(psi);
      }
      const Eigen::Index nc = W.cols();
      thread_local Eigen::MatrixXd q, dH, ydd, dQ;
      q.noalias() = ei->Es * W.topRows(2 * m);
      dH.resize(ns, nc);
      for (Eigen::Index j = 0; j < nc; ++j) {
        const double* x = W.col(j).data() + 2 * m;
        double* h = dH.col(j).data();
        for (int st = 0; st < ns; ++st) h[st] = ei->g1[static_cast<std::size_t>(st)] * x[2 * st] + ei->g2[static_cast<std::size_t>(st)] * x[2 * st + 1];
      }
      ydd.noalias() = b->Kq * q;
      ydd.noalias() -= b->P * dH;
      dQ.noalias() = b->Gq * q;
      dQ.noalias() += b->Qydd * ydd;
      ydd.noalias() -= As.bottomRows(m) * q;
      K.resize(n, nc);
      if (back) K.topRows(2 * m).noalias() = eo->Es_right * ydd;
      else K.topRows(m).setZero(), K.middleRows(m, m) = ydd;
      for (Eigen::Index j = 0; j < nc; ++j) {
        double* out_j = K.col(j).data() + 2 * m;
        const double* dq = dQ.col(j).data();
        if (back) {
          for (int st = 0; st < ns; ++st)
            out_j[2 * st] = eo->o1[static_cast<std::size_t>(st)] * dq[st], out_j[2 * st + 1] = eo->o2[static_cast<std::size_t>(st)] * dq[st];
        } else {
          for (int st = 0; st < ns; ++st) out_j[2 * st] = 0.0, out_j[2 * st + 1] = dq[st];
        }
      }
    };
    if (!lawson8) S.apply_stage = nullptr;
    MonodromyOptions mo;
    mo.tolerance = tol;
    if (lawson8) mo.initial_steps = 32, mo.sketch_columns = std::max(0, opt.augmented_sketch);
    MonodromyInfo info;
    out.transition = lawson8 ? monodromy_lawson8(S, mo, &info) : monodromy_lawson4(S, mo, &info);
    out.steps = info.steps;
    out.error_estimate = info.error_estimate;
    d.rhs = info.evaluations;  // the products N X of the passes (apply_N is called once per column block)
    out.column_blocks = lawson8 ? static_cast<int>(lawson8_column_blocks(n, S.threads).size()) - 1 : 1;
    for (Eigen::Index i = 0; i < out.transition.size(); ++i)
      if (!std::isfinite(out.transition.data()[i])) ok = false;
    if (!ok) out.failure = "the structured integration of the augmented transition matrix is not finite";
    else if (!info.converged) {
      ok = false;
      out.failure = "the structured integration of the augmented transition matrix did not reach its error bound (" +
                    sci(info.error_estimate) + " > " + sci(tol) + " at " +
                    std::to_string(info.steps) + " steps)";
    }
  } else {
    SUNContext ctx = nullptr;
    if (SUNContext_Create(nullptr, &ctx) != 0) throw std::runtime_error("SUNContext_Create failed");
    N_Vector Z = N_VNew_Serial(static_cast<sunindextype>(n) * n, ctx);
    Eigen::Map<Eigen::MatrixXd>(N_VGetArrayPointer(Z), n, n).setIdentity();
    void* cv = CVodeCreate(CV_ADAMS, ctx);
    SUNNonlinearSolver nls = SUNNonlinSol_FixedPoint(Z, 0, ctx);
    CVodeInit(cv, floquet_rhs, 0.0, Z);
    CVodeSetUserData(cv, &d);
    CVodeSetNonlinearSolver(cv, nls);
    CVodeSetMaxNumSteps(cv, 200000);
    CVodeSStolerances(cv, tol, tol * 1e-3);
    CVodeSetStopTime(cv, 2 * M_PI);
    sunrealtype t = 0;
    const int flag = CVode(cv, 2 * M_PI, Z, &t, CV_NORMAL);
    ok = flag >= 0;
    if (!ok) out.failure = "CVODE failed (flag " + std::to_string(flag) + ") in the augmented transition matrix";
    else out.transition = Eigen::Map<Eigen::MatrixXd>(N_VGetArrayPointer(Z), n, n);
    CVodeFree(&cv);
    SUNNonlinSolFree(nls);
    N_VDestroy(Z);
    SUNContext_Free(&ctx);
  }
  out.model_evaluations = d.evals;
  out.rhs_evaluations = d.rhs;
  if (!ok) return false;

  // psi-averaged augmented matrix: frequency branches, and the estimate for unresolved multipliers.
  // With several threads the 16 azimuths run concurrently and so do the two eigen-analyses and the two
  // labellings below (each computes what it computes serially; the sum is taken in the serial order).
  const int NB = 16;
  Eigen::MatrixXd Abar = Eigen::MatrixXd::Zero(n, n);
  {
    // With the table: the blocks of the table's series at the 16 azimuths (what the integrated local
    // interpolation follows to 3e-11), at no further model evaluation; else the model there.
    std::vector<AugmentedBlocks> bs;
    if (d.table_n > 0) {
      bs.resize(static_cast<std::size_t>(NB));
      parallel_for(threads, NB, [&](int j) { d.interpolated(2 * M_PI * j / NB, bs[static_cast<std::size_t>(j)]); });
    } else {
      bs = d.blocks_uniform(NB, threads);
    }
    for (int j = 0; j < NB; ++j) Abar += augmented_matrix(bs[static_cast<std::size_t>(j)], d.aero) / NB;
  }
  Eigen::EigenSolver<Eigen::MatrixXd> es, eb;
  parallel_for(std::min(threads, 2), 2, [&](int k) {
    if (k == 0) es.compute(out.transition);
    else eb.compute(Abar);
  });
  const Eigen::VectorXcd L = es.eigenvalues(), lb = eb.eigenvalues();
  const std::vector<double> sx = aero_x(d.aero);
  // A multiplier is known to (integration tolerance) x ||Phi|| absolutely: resolved (relative
  // error below ~1e-4, exponent error below ~2e-5 per rev) only above 1e4 times that. The fast
  // aerodynamic roots of the outer stations (~ -0.3 k per rev, k up to 36: multipliers ~1e-30) are not.
  // The structured integrator measures its error (the Richardson estimate, <= its tolerance); CVODE's
  // is taken as its tolerance.
  const bool structured = opt.augmented_integrator != ResponseOptions::AugmentedIntegrator::cvode;
  const double err = structured ? out.error_estimate : tol;
  const double resolve_floor = 1e4 * std::max(err, 1e3 * std::numeric_limits<double>::epsilon()) *
                       out.transition.cwiseAbs().rowwise().sum().maxCoeff();
  std::vector<bool> unresolved(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) unresolved[static_cast<std::size_t>(j)] = std::abs(L(j)) < resolve_floor;
  std::vector<AugmentedExponent> all, avg;
  parallel_for(std::min(threads, 2), 2, [&](int k) {
    if (k == 0) label_exponents(es.eigenvectors(), m, ns, labels, sx, all, &unresolved);
    else label_exponents(eb.eigenvectors(), m, ns, labels, sx, avg);
  });
  for (int i = 0; i < n; ++i) {
    if (!avg[static_cast<std::size_t>(i)].structural) continue;
    FloquetExponent e = avg[static_cast<std::size_t>(i)];
    e.real = lb(i).real();
    e.imag = lb(i).imag();
    out.averaged.push_back(e);
  }
  // Branch of each resolved multiplier: the closest exp(2 pi lambda) of the averaged system.
  std::vector<bool> used(static_cast<std::size_t>(n), false);
  for (int j = 0; j < n; ++j) {
    if (unresolved[static_cast<std::size_t>(j)]) continue;
    AugmentedExponent& fe = all[static_cast<std::size_t>(j)];
    fe.multiplier_abs = std::abs(L(j));
    fe.multiplier_arg = std::arg(L(j));
    fe.real = std::log(fe.multiplier_abs) / (2 * M_PI);
    int best = -1;
    double bd = 1e300;
    for (int i = 0; i < n; ++i) {
      if (used[static_cast<std::size_t>(i)]) continue;
      const double dd = std::abs(std::exp(2 * M_PI * lb(i)) - L(j));
      if (dd < bd) bd = dd, best = i;
    }
    double imag = fe.multiplier_arg / (2 * M_PI);
    if (best >= 0) {
      used[static_cast<std::size_t>(best)] = true;
      imag += std::round(lb(best).imag() - imag);
    }
    fe.imag = imag;
  }
  // Unresolved multipliers: the remaining averaged-system eigenvalues (most negative first), with
  // their labels; resolved = false.
  std::vector<int> rest;
  for (int i = 0; i < n; ++i)
    if (!used[static_cast<std::size_t>(i)]) rest.push_back(i);
  std::stable_sort(rest.begin(), rest.end(), [&](int a, int b2) { return lb(a).real() < lb(b2).real(); });
  std::size_t r = 0;
  for (int j = 0; j < n; ++j) {
    if (!unresolved[static_cast<std::size_t>(j)]) continue;
    AugmentedExponent& fe = all[static_cast<std::size_t>(j)];
    fe.multiplier_abs = std::abs(L(j));
    fe.multiplier_arg = std::arg(L(j));
    fe.resolved = false;
    if (r < rest.size()) {
      const int i = rest[r++];
      const AugmentedExponent& a = avg[static_cast<std::size_t>(i)];
      fe.real = lb(i).real();
      fe.imag = lb(i).imag();
      fe.structural = false;
      fe.mode = 0;
      fe.dominant = "aerodynamic";
      fe.station = a.structural ? 0 : a.station;
      fe.station_x = a.structural ? 0.0 : a.station_x;
      fe.participation = a.participation;
    }
  }
  renumber_stations(d.aero, all);
  split_exponents(all, out.structural, out.aerodynamic);
  out.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  // A sanity check, never a partial result: every mode keeps its pair of resolved exponents. A
  // strongly non-normal transition matrix (the typical section near Q_TS = 0, where the lift factor
  // H_TS/Q_TS is singular) leaves the smaller multipliers below the integration's resolution.
  if (static_cast<int>(out.structural.size()) != 2 * m) {
    out.failure = "the full-linearization Floquet analysis resolved " + std::to_string(out.structural.size()) + " of the " +
                  std::to_string(2 * m) + " structural exponents (multipliers below the resolution " +
                  sci(resolve_floor) + " of the integration: the transition matrix is too non-normal)";
    out.resolution_limited = true;
    return false;
  }
  return true;
}
}  // namespace

bool augmented_floquet(const BladeModel& model, const Controls& c, const FourierSeries& y, const FourierSeries& H,
                       const ResponseOptions& opt, double rtol, const std::vector<std::string>& labels,
                       AugmentedFloquet& out) {
  // Structured integrator: when structural multipliers fall below the resolution, the error bound
  // is tightened by 1e-3 (at most twice, not below 1e-12) before the analysis is declared lost.
  ResponseOptions o = opt;
  double spent = 0.0;
  for (int attempt = 0;; ++attempt) {
    out = AugmentedFloquet{};
    const bool ok = augmented_floquet_once(model, c, y, H, o, rtol, labels, out);
    spent += out.time_s;
    out.time_s = spent;
    const bool structured = o.augmented_integrator != ResponseOptions::AugmentedIntegrator::cvode;
    if (ok || !out.resolution_limited || !structured || attempt == 2 || o.augmented_tolerance <= 1e-12) return ok;
    o.augmented_tolerance = std::max(1e-12, o.augmented_tolerance * 1e-3);
  }
}

bool full_floquet(const BladeModel& model, const Controls& c, const ResponseOptions& opt,
                  const std::vector<std::string>& labels, ResponseResult& r, AugmentedFloquet& out) {
  if (!r.converged) return false;
  const double rtol = next_rtol(r, opt);  // as the frozen-H Floquet pass of solve_periodic
  // The base values of the aerodynamic states the loads use: per station, or [H_TS, Q_TS].
  const FourierSeries& H = model.options().aero == AeroModel::typical_section ? r.H_TS : r.H;
  if (!augmented_floquet(model, c, r.y, H, opt, rtol, labels, out)) {
    r.converged = false;
    r.failure = out.failure;
    return false;
  }
  place_full_on_branches(out.averaged, out.structural);
  r.transition = out.transition;
  r.floquet.assign(out.structural.begin(), out.structural.end());
  r.time_total_s += out.time_s;
  return true;
}

}  // namespace hhc::response
