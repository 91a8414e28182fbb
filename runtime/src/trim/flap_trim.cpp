// Flap trim (report section 3.3.2). docs/trim.md, "Flap trim", derives every expression used here.
#include "hhc/trim/flap_trim.hpp"

#include <Eigen/Dense>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "hhc/constants.hpp"
#include "hhc/structure/element.hpp"

namespace hhc::trim {

namespace {


std::vector<double> gauss01(int n, std::vector<double>& w) {
  std::vector<double> x(static_cast<std::size_t>(n));
  w.assign(static_cast<std::size_t>(n), 0.0);
  structure::gauss_legendre01(n, x.data(), w.data());
  return x;
}

// Sorted, de-duplicated union of break points inside [0, 1] (0 and 1 included).
std::vector<double> merge_breaks(std::vector<double> b) {
  b.push_back(0.0);
  b.push_back(1.0);
  std::sort(b.begin(), b.end());
  std::vector<double> out;
  for (double v : b) {
    if (v < 0.0 || v > 1.0) continue;
    if (out.empty() || v - out.back() > 1e-14) out.push_back(v);
  }
  return out;
}

double norm5(const std::array<double, 5>& r) {
  double s = 0.0;
  for (double v : r) s += v * v;
  return std::sqrt(s);
}

}  // namespace

FlapMode first_flap_mode(const structure::ModeSet& modes) {
  for (int i = 0; i < modes.size(); ++i) {
    const auto& md = modes.mode(i);
    if (md.dominant != structure::Motion::flap) continue;
    const double tip = modes.eval(i, 1.0).w;
    if (std::abs(tip) < 1e-12) continue;
    FlapMode f;
    f.frequency_per_rev = md.frequency_per_rev;
    f.breaks.clear();
    for (int e = 0; e <= modes.elements(); ++e) f.breaks.push_back(static_cast<double>(e) / modes.elements());
    f.shape = [modes, i, tip](double x0, double& phi, double& phi_x) {
      const auto s = modes.eval(i, x0);
      phi = s.w / tip;
      phi_x = s.w_x / tip;
    };
    f.source = fmt::format("elastic mode {} ({:.4f}/rev, {} elements), w part, unit tip deflection", md.index,
                           md.frequency_per_rev, modes.elements());
    return f;
  }
  throw std::invalid_argument("flap trim: no flap-dominated mode in the mode set");
}

FlapMode rigid_flap_mode(double nu_beta) {
  FlapMode f;
  f.frequency_per_rev = nu_beta;
  f.breaks = {0.0, 1.0};
  f.shape = [](double x0, double& phi, double& phi_x) {
    phi = x0;
    phi_x = 1.0;
  };
  f.source = fmt::format("rigid blade hinged at the root offset, nu_beta = {:.6f}/rev", nu_beta);
  return f;
}

FlapTrimModel::FlapTrimModel(const Case& c, const Blade& b, FlapMode mode, double mu, const FlapTrimOptions& o)
    : mode_(std::move(mode)), opt_(o), mu_(mu) {
  if (!mode_.shape) throw std::invalid_argument("flap trim: the flap mode has no shape");
  if (o.azimuth_points < 4 || o.radial_points < 1 || o.harmonics < 1 || 2 * o.harmonics + 1 > o.azimuth_points)
    throw std::invalid_argument("flap trim: need azimuth_points > 2 harmonics + 1 and radial_points >= 1");
  sigma_a_2_ = 0.5 * c.rotor.solidity * c.rotor.lift_curve_slope;
  cda_ = c.rotor.cd0 / c.rotor.lift_curve_slope;
  lock_ = c.rotor.lock_number;
  CW_ = c.rotor.weight_coefficient;
  fA_ = c.rotor.fuselage_drag_area;
  h_ = c.rotor.fuselage_offset;
  e1_ = b.root_offset;
  Rbar_ = 1.0 + e1_;  // R / l
  beta_p_ = b.precone;
  twist_ = b.twist;
  const double bl = 0.5 * b.chord_over_R * Rbar_;  // semichord / l
  const double bR = 0.5 * b.chord_over_R;          // semichord / R
  const auto& pr = b.properties;

  std::vector<double> brk = mode_.breaks;
  for (double v : pr.mass.x) brk.push_back(v);
  for (double v : pr.ac_offset.x) brk.push_back(v);
  const std::vector<double> base = merge_breaks(brk);
  std::vector<double> gw;
  const std::vector<double> gx = gauss01(opt_.radial_points, gw);
  // Mass integrals: m piecewise linear, phi piecewise cubic -> degree <= 7 per piece; 6+ points exact.
  std::vector<double> gwm;
  const std::vector<double> gxm = gauss01(std::max(6, opt_.radial_points), gwm);
  for (std::size_t p = 0; p + 1 < base.size(); ++p) {
    const double a = base[p], L = base[p + 1] - a;
    for (std::size_t k = 0; k < gxm.size(); ++k) {
      const double x = a + gxm[k] * L, w = gwm[k] * L;
      double phi = 0, phix = 0;
      mode_.shape(x, phi, phix);
      const double m = pr.mass.at(x);
      Mq_ += w * m * phi * phi;
      Ib_ += w * m * (e1_ + x) * (e1_ + x);
      Pm_ += w * m * (e1_ + x) * phi;
    }
  }

  const int N = opt_.azimuth_points;
  psi_.resize(static_cast<std::size_t>(N));
  nodes_.resize(static_cast<std::size_t>(N));
  for (int j = 0; j < N; ++j) {
    const double psi = 2.0 * kPi * j / N;
    psi_[static_cast<std::size_t>(j)] = psi;
    // Reverse-flow boundary u_T = (e1 + x0)/Rbar + mu sin psi = 0: split the radial integral there
    // so that each piece's integrand is a polynomial (exact Gauss quadrature).
    std::vector<double> pts = base;
    const double xrf = -mu_ * std::sin(psi) * Rbar_ - e1_;
    if (xrf > 0.0 && xrf < 1.0) pts.push_back(xrf);
    pts = merge_breaks(pts);
    auto& nd = nodes_[static_cast<std::size_t>(j)];
    for (std::size_t p = 0; p + 1 < pts.size(); ++p) {
      const double a = pts[p], L = pts[p + 1] - a;
      for (std::size_t k = 0; k < gx.size(); ++k) {
        Node n{};
        n.x0 = a + gx[k] * L;
        n.w = gw[k] * L;
        n.rb = (e1_ + n.x0) / Rbar_;
        mode_.shape(n.x0, n.phi, n.phix);
        n.pr = opt_.pitch_rate_downwash ? bR * (1.0 - pr.ac_offset.at(n.x0) / bl) : 0.0;
        nd.push_back(n);
      }
    }
  }
}

FlapLoads FlapTrimModel::evaluate(const TrimState& s) const {
  const int N = opt_.azimuth_points, H = opt_.harmonics, nb = 2 * H + 1;
  const double mu = mu_, nu2 = mode_.frequency_per_rev * mode_.frequency_per_rev;
  const double G = lock_ * Ib_ / (2.0 * Rbar_ * Rbar_);  // aerodynamic scale of the flap equation
  const bool rf = opt_.reverse_flow;
  auto theta_at = [&](double c, double sn) { return s.theta0 + s.theta1c * c + s.theta1s * sn; };
  // Basis h_k(psi) = [1, cos psi, sin psi, cos 2psi, sin 2psi, ...] and its psi derivatives.
  auto basis = [&](double psi, Eigen::VectorXd& h, Eigen::VectorXd& hd, Eigen::VectorXd& hdd) {
    h.resize(nb), hd.resize(nb), hdd.resize(nb);
    h(0) = 1.0, hd(0) = 0.0, hdd(0) = 0.0;
    for (int k = 1; k <= H; ++k) {
      const double ck = std::cos(k * psi), sk = std::sin(k * psi), kk = static_cast<double>(k);
      h(2 * k - 1) = ck, hd(2 * k - 1) = -kk * sk, hdd(2 * k - 1) = -kk * kk * ck;
      h(2 * k) = sk, hd(2 * k) = kk * ck, hdd(2 * k) = -kk * kk * sk;
    }
  };

  // Section forces over 1/2 rho a c (Omega R)^2 (docs/trim.md): with Q = u_T theta + p theta* - u_P,
  //   f_z = W_q (u_T theta + p theta*) - W_p u_P,   W_q = weight of the lift, W_p = W_q (+ cd0/a U).
  // small_angle: W_q = W_p = |u_T| (reverse flow) or u_T (none), no drag in f_z.
  // otherwise (Eqns 4.31-4.32 / 4.29-4.30, U = sqrt(u_T^2 + u_P^2)): W_q = u_T^2/U (reverse flow) or
  //   u_T |u_T| / U (none), and the profile drag along the resultant adds cd0/a U to W_p.
  // U depends on the flapping; it is iterated to a fixed point (the flap equation is linear for frozen U).
  const bool small = opt_.small_angle;
  auto weights = [&](double uT, double U, double& Wq, double& Wp) {
    if (small) {
      Wq = Wp = rf ? std::abs(uT) : uT;
    } else {
      Wq = (rf ? uT * uT : uT * std::abs(uT)) / U;
      Wp = Wq + cda_ * U;
    }
  };
  std::vector<std::vector<double>> Ustore(static_cast<std::size_t>(N));
  for (int j = 0; j < N; ++j) {
    const double c = std::cos(psi_[static_cast<std::size_t>(j)]);
    const auto& nd = nodes_[static_cast<std::size_t>(j)];
    auto& U = Ustore[static_cast<std::size_t>(j)];
    U.resize(nd.size());
    for (std::size_t k = 0; k < nd.size(); ++k) {
      const double uT = nd[k].rb + mu * std::sin(psi_[static_cast<std::size_t>(j)]);
      const double uP = s.lambda + mu * c * beta_p_;
      U[k] = std::sqrt(uT * uT + uP * uP);
    }
  }
  // 1. Periodic flap equation, Galerkin on the retained harmonics (trapezoidal azimuth rule):
  //    Mq q** + [Mq nu^2 + G mu cos psi int phi phi_x W_p] q + [G/Rbar int phi^2 W_p] q*
  //      = G int phi [W_q (u_T theta + p theta*) - W_p (lambda + mu cos psi beta_p)] - beta_p Pm.
  Eigen::VectorXd h, hd, hdd, q = Eigen::VectorXd::Zero(nb);
  const int max_fixed_point = small ? 1 : 100;
  for (int pass = 0; pass < max_fixed_point; ++pass) {
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(nb, nb);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(nb);
    for (int j = 0; j < N; ++j) {
      const double psi = psi_[static_cast<std::size_t>(j)], c = std::cos(psi), sn = std::sin(psi);
      const double th = theta_at(c, sn), thd = -s.theta1c * sn + s.theta1s * c;
      const auto& nd = nodes_[static_cast<std::size_t>(j)];
      const auto& U = Ustore[static_cast<std::size_t>(j)];
      double Kphi = 0, Cphi = 0, Fphi = 0;
      for (std::size_t k = 0; k < nd.size(); ++k) {
        const Node& n = nd[k];
        const double uT = n.rb + mu * sn;
        double Wq = 0, Wp = 0;
        weights(uT, U[k], Wq, Wp);
        Kphi += n.w * n.phi * n.phix * Wp;
        Cphi += n.w * n.phi * n.phi * Wp;
        Fphi += n.w * n.phi * (Wq * (uT * (th + twist_ * n.x0) + n.pr * thd) - Wp * (s.lambda + mu * c * beta_p_));
      }
      const double kq = Mq_ * nu2 + G * mu * c * Kphi, cq = G * Cphi / Rbar_;
      const double f = G * Fphi - beta_p_ * Pm_;
      basis(psi, h, hd, hdd);
      const Eigen::VectorXd row = Mq_ * hdd + kq * h + cq * hd;
      A += h * row.transpose();
      rhs += f * h;
    }
    const Eigen::VectorXd qn = A.partialPivLu().solve(rhs);
    const double change = (qn - q).cwiseAbs().maxCoeff();
    q = qn;
    if (small) break;
    // Update U from the new flapping.
    for (int j = 0; j < N; ++j) {
      const double psi = psi_[static_cast<std::size_t>(j)], c = std::cos(psi), sn = std::sin(psi);
      basis(psi, h, hd, hdd);
      const double qv = q.dot(h), qd = q.dot(hd);
      const auto& nd = nodes_[static_cast<std::size_t>(j)];
      auto& U = Ustore[static_cast<std::size_t>(j)];
      for (std::size_t k = 0; k < nd.size(); ++k) {
        const double uT = nd[k].rb + mu * sn;
        const double uP = s.lambda + qd * nd[k].phi / Rbar_ + mu * c * (beta_p_ + qv * nd[k].phix);
        U[k] = std::sqrt(uT * uT + uP * uP);
      }
    }
    if (change <= 1e-15 * std::max(1.0, q.cwiseAbs().maxCoeff())) break;
    if (pass + 1 == max_fixed_point) throw std::runtime_error("flap trim: flap response fixed point on U not converged");
  }

  // 2. Loads from the periodic flap response.
  double sumT = 0, sumH = 0, sumMc = 0, sumMs = 0;
  const double inertia_scale = 2.0 / (lock_ * Ib_);  // m0 l^3 over (rho a c R^4 / 2)
  for (int j = 0; j < N; ++j) {
    const double psi = psi_[static_cast<std::size_t>(j)], c = std::cos(psi), sn = std::sin(psi);
    const double th = theta_at(c, sn), thd = -s.theta1c * sn + s.theta1s * c;
    basis(psi, h, hd, hdd);
    const double qv = q.dot(h), qd = q.dot(hd), qdd = q.dot(hdd);
    const auto& nd = nodes_[static_cast<std::size_t>(j)];
    double T = 0, Hf = 0, MF = 0;
    for (std::size_t k = 0; k < nd.size(); ++k) {
      const Node& n = nd[k];
      const double uT = n.rb + mu * sn;
      const double uP = s.lambda + qd * n.phi / Rbar_ + mu * c * (beta_p_ + qv * n.phix);
      const double Q = uT * (th + twist_ * n.x0) - uP + n.pr * thd;
      double fz = 0, fx = 0;  // normal to the blade (up); in plane, opposing rotation
      if (small) {
        const double S = rf ? std::abs(uT) : uT, sg = rf ? (uT < 0.0 ? -1.0 : 1.0) : 1.0;
        fz = S * Q;
        fx = sg * uP * Q + cda_ * S * uT;
      } else {
        const double U = std::sqrt(uT * uT + uP * uP);
        const double L = (rf ? uT : std::abs(uT)) * Q;  // circulatory lift, sign of 4.31 or 4.29
        fz = L * uT / U - cda_ * U * uP;
        fx = L * uP / U + cda_ * U * (rf ? uT : std::abs(uT));
      }
      const double fr = -(beta_p_ + qv * n.phix) * fz;  // radial: the normal force tilted by the slope
      const double dr = n.w / Rbar_;
      T += fz * dr;
      Hf += (fx * sn + fr * c) * dr;
      MF += n.rb * fz * dr;
    }
    // Out-of-plane moment at the hub centre: aerodynamic, flap inertia and the centrifugal force
    // acting on the out-of-plane displacement z = r beta_p + w.
    MF -= inertia_scale * ((qdd + qv) * Pm_ + beta_p_ * Ib_);
    sumT += T;
    sumH += Hf;
    sumMc += MF * c;
    sumMs += MF * sn;
  }
  FlapLoads L;
  L.CT = sigma_a_2_ * sumT / N;
  L.CH = sigma_a_2_ * sumH / N;
  L.CMpitch = -sigma_a_2_ * sumMc / N;
  L.CMroll = sigma_a_2_ * sumMs / N;
  L.flap_harmonics.assign(q.data(), q.data() + nb);
  L.beta0 = q(0), L.beta1c = q(1), L.beta1s = q(2);
  const double a = s.alpha, CDf = 0.5 * mu * mu * fA_;
  L.residuals[0] = L.CT + 2.0 * std::sqrt(mu * mu + s.lambda * s.lambda) * (mu * std::tan(a) - s.lambda);  // 3.18
  L.residuals[1] = L.CMroll;                                                                           // 3.19
  L.residuals[2] = L.CMpitch - CDf * h_ * std::cos(a) + h_ * CW_ * std::sin(a);                         // 3.20
  L.residuals[3] = L.CT * std::cos(a) + L.CH * std::sin(a) - CW_;                                       // 3.21
  L.residuals[4] = L.CT * std::sin(a) - L.CH * std::cos(a) - CDf;                                       // 3.22
  return L;
}

namespace {

std::array<double, 5> pack(const TrimState& s) { return {s.theta0, s.theta1s, s.theta1c, s.lambda, s.alpha}; }
TrimState unpack(const std::array<double, 5>& v) { return TrimState{v[0], v[1], v[2], v[3], v[4]}; }

// Closed-form starting estimate: uniform-inflow articulated-rotor expressions (docs/trim.md).
TrimState estimate(const Case& c, double mu) {
  const double sa = c.rotor.solidity * c.rotor.lift_curve_slope, CW = c.rotor.weight_coefficient;
  const double CDf = 0.5 * mu * mu * c.rotor.fuselage_drag_area;
  const double CH0 = c.rotor.solidity * c.rotor.cd0 * mu / 4.0;
  TrimState s;
  s.alpha = std::atan((CDf + CH0) / std::max(CW, 1e-6));
  s.lambda = std::sqrt(std::max(CW, 1e-6) / 2.0);
  for (int k = 0; k < 50; ++k)
    s.lambda = mu * std::tan(s.alpha) + CW / (2.0 * std::sqrt(mu * mu + s.lambda * s.lambda));
  s.theta0 = (2.0 * CW / sa + s.lambda / 2.0) / (1.0 / 3.0 + mu * mu / 2.0);
  const double beta0 = c.rotor.lock_number * (s.theta0 / 8.0 * (1 + mu * mu) - s.lambda / 6.0);
  s.theta1s = -(8.0 / 3.0 * mu * s.theta0 - 2.0 * mu * s.lambda) / (1.0 + 1.5 * mu * mu);
  s.theta1c = 4.0 / 3.0 * mu * beta0 / (1.0 + 0.5 * mu * mu);
  return s;
}

}  // namespace

FlapTrimResult flap_trim(const Case& c, const Blade& tuned_blade, const FlapMode& mode, double mu,
                         const FlapTrimOptions& o) {
  FlapTrimResult res;
  const FlapTrimModel model(c, tuned_blade, mode, mu, o);
  std::array<double, 5> x = pack(o.use_initial ? o.initial : estimate(c, mu));
  FlapLoads L;
  double norm = std::numeric_limits<double>::infinity();
  int it = 0;
  // A flap response that cannot be computed (FlapTrimModel::evaluate throws std::runtime_error when
  // its fixed point on U does not converge, e.g. an impossible weight coefficient) is a trim that did
  // not converge, reported in res.failure -- never an exception out of the trim (exit 3, not 1).
  try {
    L = model.evaluate(unpack(x));
    norm = norm5(L.residuals);
    res.residual_history.push_back(norm);
    while (norm >= o.tolerance && it < o.max_iterations) {
      ++it;
      // Newton step with a central-difference Jacobian (the residuals are smooth in the trim state:
      // the reverse-flow split depends on mu and psi only).
      Eigen::Matrix<double, 5, 5> J;
      for (int k = 0; k < 5; ++k) {
        std::array<double, 5> xp = x, xm = x;
        xp[static_cast<std::size_t>(k)] += o.fd_step;
        xm[static_cast<std::size_t>(k)] -= o.fd_step;
        const auto rp = model.evaluate(unpack(xp)).residuals, rm = model.evaluate(unpack(xm)).residuals;
        for (int i = 0; i < 5; ++i)
          J(i, k) = (rp[static_cast<std::size_t>(i)] - rm[static_cast<std::size_t>(i)]) / (2.0 * o.fd_step);
      }
      Eigen::Matrix<double, 5, 1> F;
      for (int i = 0; i < 5; ++i) F(i) = L.residuals[static_cast<std::size_t>(i)];
      Eigen::FullPivLU<Eigen::Matrix<double, 5, 5>> lu(J);
      // Central differences of round-off-level residuals are ~1e-13; genuine entries are > 1e-6 of the
      // largest. An articulated rotor with zero hinge offset has no hub moment: 3.19-3.20 then do not
      // depend on the cyclic and the trim is undetermined.
      lu.setThreshold(1e-9);
      if (!lu.isInvertible()) {
        res.failure = fmt::format("trim Jacobian singular at iteration {} (rank {} of 5): the controls do not "
                                  "determine the five equations (e.g. no hub moment with zero hinge offset)",
                                  it, lu.rank());
        break;
      }
      const Eigen::Matrix<double, 5, 1> dx = lu.solve(-F);
      // Backtracking: accept the first step length that reduces the residual norm.
      double t = 1.0;
      bool accepted = false;
      for (int ls = 0; ls < 30; ++ls, t *= 0.5) {
        std::array<double, 5> xt = x;
        for (int k = 0; k < 5; ++k) xt[static_cast<std::size_t>(k)] += t * dx(k);
        FlapLoads Lt = model.evaluate(unpack(xt));
        const double nt = norm5(Lt.residuals);
        if (std::isfinite(nt) && nt < norm) {
          x = xt, L = std::move(Lt), norm = nt, accepted = true;
          break;
        }
      }
      res.residual_history.push_back(norm);
      if (!accepted) {
        res.failure = fmt::format("no descent along the Newton step at iteration {} (residual norm {:.3e})", it, norm);
        break;
      }
    }
  } catch (const std::runtime_error& e) {
    res.failure = fmt::format("{} (trim iteration {})", e.what(), it);
  }
  res.iterations = it;
  res.converged = res.failure.empty() && norm < o.tolerance;
  if (!res.converged && res.failure.empty())
    res.failure = fmt::format("not converged in {} iterations (residual norm {:.3e})", it, norm);
  res.state = unpack(x);
  res.residual_norm = norm;
  res.residuals.assign(L.residuals.begin(), L.residuals.end());
  res.CT = L.CT, res.CH = L.CH, res.CMpitch = L.CMpitch, res.CMroll = L.CMroll;
  res.beta0 = L.beta0, res.beta1c = L.beta1c, res.beta1s = L.beta1s;
  return res;
}

FlapTrimResult flap_trim(const Case& c, const Blade& tuned_blade, const structure::ModeSet& modes, double mu,
                         const FlapTrimOptions& o) {
  return flap_trim(c, tuned_blade, first_flap_mode(modes), mu, o);
}

}  // namespace hhc::trim
