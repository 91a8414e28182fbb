#include "hhc/response/sensitivity.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "hhc/constants.hpp"
#include "hhc/response/cvode.hpp"
#include "hhc/response/unsteady.hpp"

namespace hhc::response {

namespace {

using Clock = std::chrono::steady_clock;
using Idx = Eigen::Index;
inline std::size_t sz(int i) { return static_cast<std::size_t>(i); }

std::vector<double> values_at(const FourierSeries& s, double psi) {
  if (s.rows() == 0) return {};
  Eigen::VectorXd v;
  s.eval(psi, &v, nullptr, nullptr);
  return std::vector<double>(v.data(), v.data() + v.size());
}

// The linearization about the converged y at one azimuth, with the parameter Jacobians.
struct Node {
  double psi = 0.0;
  Eigen::MatrixXd B;          // n x n
  Eigen::MatrixXd AinvRth;    // A^-1 R_theta, m x 3
  Eigen::MatrixXd AinvRH;     // A^-1 R_H, m x stations (unsteady)
  Eigen::MatrixXd Q_y, Q_yd, Q_ydd, Q_theta;  // (unsteady)
};

struct Ode {
  int n = 0, k = 0;
  int table_n = 0;
  std::vector<Eigen::MatrixXd> table;  // trigonometric coefficients of [B G], n x (n + k)
  Eigen::MatrixXd Bf;
  void eval(double psi) {
    Bf = table[0];
    const int nh = (table_n - 1) / 2;
    for (int h = 1; h <= nh; ++h)
      Bf += table[sz(2 * h - 1)] * std::cos(h * psi) + table[sz(2 * h)] * std::sin(h * psi);
  }
};

// Z = [Phi (n x n), P (n x k)]: Phi* = B Phi, P* = B P + G.
int rhs(double t, const double* Z, double* Zd, void* user) {
  auto* d = static_cast<Ode*>(user);
  d->eval(t);
  const int n = d->n, k = d->k;
  Eigen::Map<const Eigen::MatrixXd> z(Z, n, n + k);
  Eigen::Map<Eigen::MatrixXd> zd(Zd, n, n + k);
  zd.noalias() = d->Bf.leftCols(n) * z;
  zd.rightCols(k) += d->Bf.rightCols(k);
  for (Idx i = 0; i < zd.size(); ++i)
    if (!std::isfinite(zd.data()[i])) return 1;
  return 0;
}

}  // namespace

std::vector<PitchDerivative> hhc_input_derivatives(double omega, double unit) {
  std::vector<PitchDerivative> out;
  for (int c = 0; c < 6; ++c) {
    control::SineCosineInput in;
    double* comp[6] = {&in.theta_0s, &in.theta_0c, &in.theta_cs, &in.theta_cc, &in.theta_ss, &in.theta_sc};
    *comp[c] = unit;
    // theta_HH (6.88) is linear in each component: its derivative is theta_HH for a unit component.
    out.push_back([in, omega](double psi) { return control::evaluate(in, omega, psi); });
  }
  return out;
}

SensitivityResult periodic_sensitivity(const BladeModel& model, const Controls& controls, const ResponseResult& conv,
                                       const std::vector<PitchDerivative>& inputs, const ResponseOptions& ro,
                                       const SensitivityOptions& so) {
  const auto t0 = Clock::now();
  if (model.options().aero == AeroModel::typical_section)
    throw std::invalid_argument("periodic_sensitivity: the typical-section model is not supported");
  const int m = model.modes(), n = 2 * m, k = static_cast<int>(inputs.size());
  const int nh = conv.y.harmonics(), N = std::max(ro.azimuth_samples, 2 * nh + 2);
  const int NT = ro.tabulate > 0 ? (ro.tabulate | 1) : 65;
  const bool unsteady = model.options().aero == AeroModel::unsteady;
  const int ns = static_cast<int>(model.stations().size());
  const double kappa = unsteady ? so.h_predictor : 0.0;
  SensitivityResult res;
  if (k == 0) {
    res.converged = true;
    return res;
  }
  // Base augmented states from the converged y itself (Q does not depend on H): H0 = h(Q(y)).
  FourierSeries HQ;
  Eigen::VectorXd kst(ns);
  for (int s = 0; s < ns; ++s) kst(s) = (model.stations()[sz(s)].x0 + model.e1()) / model.bR();
  if (unsteady) {
    Eigen::MatrixXd samples(ns, N);
    Evaluation ev;
    Eigen::VectorXd a, ad, add;
    for (int j = 0; j < N; ++j) {
      const double psi = 2 * kPi * j / N;
      conv.y.eval(psi, &a, &ad, &add);
      model.evaluate_downwash(a, ad, add, psi, controls, {}, ev);  // Q alone: bitwise the residual evaluation's
      for (int s = 0; s < ns; ++s) samples(s, j) = ev.stations[sz(s)].Q;
    }
    const FourierSeries Q0 = fourier_fit(samples, nh), H0 = h_from_q(Q0, kst);
    HQ.c.resize(2 * ns, Q0.c.cols());
    HQ.c << H0.c, Q0.c;
  }
  auto node_at = [&](double psi) {
    Node nd;
    nd.psi = psi;
    Eigen::VectorXd y, yd, ydd;
    conv.y.eval(psi, &y, &yd, &ydd);
    Evaluation ev;
    ParameterJacobians pj;
    model.evaluate(y, yd, ydd, psi, controls, values_at(HQ, psi), true, ev, kappa, &pj);
    Eigen::PartialPivLU<Eigen::MatrixXd> A(ev.R_ydd);
    nd.B.setZero(n, n);
    nd.B.topRightCorner(m, m).setIdentity();
    nd.B.bottomLeftCorner(m, m) = -A.solve(ev.R_y);
    nd.B.bottomRightCorner(m, m) = -A.solve(ev.R_yd);
    nd.AinvRth = A.solve(pj.R_theta);
    if (unsteady) {
      nd.AinvRH = A.solve(pj.R_H);
      nd.Q_y = pj.Q_y, nd.Q_yd = pj.Q_yd, nd.Q_ydd = pj.Q_ydd, nd.Q_theta = pj.Q_theta;
    }
    return nd;
  };
  std::vector<Node> tnodes, snodes;
  for (int j = 0; j < NT; ++j) tnodes.push_back(node_at(2 * kPi * j / NT));
  if (unsteady)
    for (int j = 0; j < N; ++j) snodes.push_back(node_at(2 * kPi * j / N));

  auto sdot = [&](int i, double psi) {
    const control::PitchValue p = inputs[sz(i)](psi);
    return Eigen::Vector3d(p.theta, p.dtheta, p.ddtheta);
  };

  Ode ode;
  ode.n = n;
  ode.k = k;
  AdamsIntegrator cv(static_cast<long>(n) * (n + k), rhs, &ode);
  auto reset_Z = [&]() {
    Eigen::Map<Eigen::MatrixXd> z(cv.state(), n, n + k);
    z.setZero();
    z.leftCols(n).setIdentity();
  };
  reset_Z();
  cv.init(0.0, 200000);
  cv.set_tolerances(so.rtol, so.rtol * 1e-3);

  std::vector<FourierSeries> dH(sz(k), FourierSeries::zero(ns, nh)), dQf(sz(k), FourierSeries::zero(ns, nh));
  res.dy.assign(sz(k), FourierSeries::zero(m, nh));
  const int max_it = unsteady ? std::max(1, so.max_iterations) : 1;
  for (int it = 1; it <= max_it; ++it) {
    // Table of [B G] over one period.
    ode.table_n = NT;
    const int th = (NT - 1) / 2;
    ode.table.assign(sz(2 * th + 1), Eigen::MatrixXd::Zero(n, n + k));
    Eigen::MatrixXd Bf(n, n + k);
    for (const Node& nd : tnodes) {
      Bf.setZero();
      Bf.leftCols(n) = nd.B;
      for (int i = 0; i < k; ++i) {
        Eigen::VectorXd dR = nd.AinvRth * sdot(i, nd.psi);  // A^-1 dR/dp
        if (unsteady) {
          Eigen::VectorXd h, q;
          dH[sz(i)].eval(nd.psi, &h, nullptr, nullptr);
          dQf[sz(i)].eval(nd.psi, &q, nullptr, nullptr);
          dR += nd.AinvRH * (h - kappa * q);
        }
        Bf.block(m, n + i, m, 1) = -dR;
      }
      ode.table[0] += Bf / NT;
      for (int h = 1; h <= th; ++h) {
        ode.table[sz(2 * h - 1)] += Bf * (2.0 * std::cos(h * nd.psi) / NT);
        ode.table[sz(2 * h)] += Bf * (2.0 * std::sin(h * nd.psi) / NT);
      }
    }
    reset_Z();
    cv.reinit(0.0);
    std::vector<Eigen::MatrixXd> Zs(sz(N));
    bool ok = true;
    for (int j = 0; j <= N && ok; ++j) {
      if (j > 0) {
        double t = 0;
        const CvodeStep step = cv.advance(2 * kPi * j / N, &t);
        if (!step.ok()) {
          res.failure = "CVODE failed (" + step.describe() + ")";
          ok = false;
        }
      }
      if (ok && j < N) Zs[sz(j)] = Eigen::Map<Eigen::MatrixXd>(cv.state(), n, n + k);
    }
    if (!ok) break;
    Eigen::Map<Eigen::MatrixXd> zT(cv.state(), n, n + k);
    Eigen::FullPivLU<Eigen::MatrixXd> lu(Eigen::MatrixXd::Identity(n, n) - zT.leftCols(n));
    if (lu.rank() < n) {
      res.failure = "periodicity condition singular: a Floquet multiplier equals 1";
      break;
    }
    const Eigen::MatrixXd dq0 = lu.solve(zT.rightCols(k));
    res.iterations = it;
    double change = 0.0;
    for (int i = 0; i < k; ++i) {
      Eigen::MatrixXd samples(m, N);
      for (int j = 0; j < N; ++j) {
        const Eigen::MatrixXd& zj = Zs[sz(j)];
        samples.col(j) = (zj.leftCols(n) * dq0.col(i) + zj.col(n + i)).head(m);
      }
      FourierSeries dyi = fourier_fit(samples, nh);
      const double nrm = dyi.c.norm();
      change = std::max(change, (dyi.c - res.dy[sz(i)].c).norm() / (nrm > 0.0 ? nrm : 1.0));
      res.dy[sz(i)] = std::move(dyi);
    }
    if (!unsteady) {
      res.converged = true;
      break;
    }
    res.history.push_back(change);
    if (!std::isfinite(change)) {
      res.failure = "sensitivity is not finite";
      break;
    }
    if (change < so.tolerance) {
      res.converged = true;
      break;
    }
    // dQ of the new iterate (analytic downwash Jacobians), then dH = h(dQ) per station.
    for (int i = 0; i < k; ++i) {
      Eigen::MatrixXd samples(ns, N);
      Eigen::VectorXd a, ad, add;
      for (int j = 0; j < N; ++j) {
        const Node& nd = snodes[sz(j)];
        res.dy[sz(i)].eval(nd.psi, &a, &ad, &add);
        samples.col(j) = nd.Q_y * a + nd.Q_yd * ad + nd.Q_ydd * add + nd.Q_theta * sdot(i, nd.psi);
      }
      dQf[sz(i)] = fourier_fit(samples, nh);
      dH[sz(i)] = h_from_q(dQf[sz(i)], kst);
    }
  }
  if (!res.converged && res.failure.empty())
    res.failure = "sensitivity fixed point on dH did not converge in " + std::to_string(max_it) + " iterations";
  if (unsteady) res.dH = dH;
  res.time_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return res;
}

}  // namespace hhc::response
