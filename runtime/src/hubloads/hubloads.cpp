#include "hhc/hubloads/hubloads.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "hhc/constants.hpp"
#include "hhc/parallel.hpp"
#include "hhc/response/unsteady.hpp"

namespace hhc::hubloads {

namespace {

// cos(n psi_j), sin(n psi_j) of the N samples psi_j = 2 pi j / N, n = 1..nh (row j, column n - 1):
// the same values analyze() computed per history before, now once for the twelve histories.
struct TrigTable {
  int N = 0, nh = 0;
  std::vector<double> c, s;
  TrigTable(int N_, int nh_) : N(N_), nh(nh_), c(static_cast<std::size_t>(N_) * nh_), s(c.size()) {
    for (int j = 0; j < N; ++j) {
      const double psi = 2 * kPi * j / N;
      for (int n = 1; n <= nh; ++n) {
        c[static_cast<std::size_t>(j * nh + n - 1)] = std::cos(n * psi);
        s[static_cast<std::size_t>(j * nh + n - 1)] = std::sin(n * psi);
      }
    }
  }
};

Harmonics analyze(const std::vector<double>& f, int nb, const TrigTable& t) {
  const int N = static_cast<int>(f.size()), nh = t.nh;
  if (N != t.N) throw std::logic_error("hubloads::analyze: history and table sizes differ");
  Harmonics h;
  h.cos.assign(static_cast<std::size_t>(nh), 0.0);
  h.sin.assign(static_cast<std::size_t>(nh), 0.0);
  // Trapezoidal rule over the period (5.56), exact for the band-limited samples.
  for (int j = 0; j < N; ++j) {
    h.mean += f[static_cast<std::size_t>(j)] / N;
    for (int n = 1; n <= nh; ++n) {
      const std::size_t jn = static_cast<std::size_t>(j * nh + n - 1);
      h.cos[static_cast<std::size_t>(n - 1)] += 2.0 * f[static_cast<std::size_t>(j)] * t.c[jn] / N;
      h.sin[static_cast<std::size_t>(n - 1)] += 2.0 * f[static_cast<std::size_t>(j)] * t.s[jn] / N;
    }
  }
  if (nb >= 1 && nb <= nh) {
    h.nb_cos = h.cos[static_cast<std::size_t>(nb - 1)];
    h.nb_sin = h.sin[static_cast<std::size_t>(nb - 1)];
  }
  h.peak_to_peak = 2.0 * std::hypot(h.nb_cos, h.nb_sin);
  const auto [mn, mx] = std::minmax_element(f.begin(), f.end());
  h.peak_to_peak_total = *mx - *mn;
  h.max_abs = std::max(std::fabs(*mx), std::fabs(*mn));
  return h;
}

}  // namespace

response::FourierSeries hub_station_h(const response::BladeModel& m, const response::Controls& c,
                                      const response::ResponseResult& r, int threads) {
  if (m.options().aero != response::AeroModel::unsteady) return {};
  // The downwash at the hub model's stations from the converged response (Q does not depend on H),
  // then the augmented-state filter of Eqns 4.56-4.66 at each station.
  const int nh = r.y.harmonics(), N = std::max(48, 4 * nh + 4);
  const int ns = static_cast<int>(m.stations().size());
  Eigen::MatrixXd samples(ns, N);
  // Independent evaluations, each azimuth into its own column (on `threads` threads).
  parallel_ranges(threads, N, [&](int begin, int end) {
    response::Evaluation ev;
    Eigen::VectorXd y, yd, ydd;
    for (int j = begin; j < end; ++j) {
      const double psi = 2 * kPi * j / N;
      r.y.eval(psi, &y, &yd, &ydd);
      m.evaluate_downwash(y, yd, ydd, psi, c, {}, ev);  // Q only: bitwise that of the residual evaluation
      for (int s = 0; s < ns; ++s) samples(s, j) = ev.stations[static_cast<std::size_t>(s)].Q;
    }
  });
  Eigen::VectorXd k(ns);
  for (int s = 0; s < ns; ++s) k(s) = (m.stations()[static_cast<std::size_t>(s)].x0 + m.e1()) / m.bR();
  return response::h_from_q(response::fourier_fit(samples, nh), k);
}

// Moments about the root offset (e1, 0, 0) from those about the center of rotation:
// q_root = q_center - (e1 i) x F = (q_x, q_y + e1 F_z, q_z - e1 F_y).
static std::array<double, 6> about_offset(std::array<double, 6> L, double e1) {
  L[4] += e1 * L[2];
  L[5] -= e1 * L[1];
  return L;
}

namespace {

// What one azimuth of the root loads needs, reused over the azimuths of compute_hub_loads (no
// allocation per azimuth once sized; the arithmetic is that of a fresh one).
struct RootScratch {
  Eigen::VectorXd y, yd, ydd, ydd_eom, h;
  std::vector<double> H;
  response::Evaluation ev;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu;
};

void station_values(const response::FourierSeries& s, double psi, Eigen::VectorXd& v, std::vector<double>& out) {
  if (s.rows() == 0) {
    out.clear();
    return;
  }
  s.eval(psi, &v, nullptr, nullptr);
  out.assign(v.data(), v.data() + v.size());
}

std::array<double, 6> root_loads(const response::BladeModel& m, const response::Controls& c,
                                 const response::ResponseResult& r, const response::FourierSeries& Hhub, double psi,
                                 bool about_root_offset, RootScratch& w) {
  r.y.eval(psi, &w.y, &w.yd, &w.ydd);
  const bool ts = m.options().aero == response::AeroModel::typical_section;
  station_values(ts ? r.H_TS : Hhub, psi, w.h, w.H);
  response::Evaluation& ev = w.ev;
  // The acceleration consistent with the equations of motion of this model: R is linear in y**, so
  // y** = y**_F - R_y**^-1 R(y, y*, y**_F) exactly (y**_F from the Fourier series). The projected
  // generalized forces then vanish at every azimuth, so the integrated root loads are in exact
  // equilibrium with the modal equations (e.g. no flap moment through a free flap hinge).
  if (eom_stations(m)) {
    m.evaluate_acceleration_jacobian(w.y, w.yd, w.ydd, psi, c, w.H, ev);  // R and R_y** only (bitwise those of the full Jacobians)
    w.lu.compute(ev.R_ydd);
    w.ydd_eom = w.ydd - w.lu.solve(ev.R);
    m.evaluate(w.y, w.yd, w.ydd_eom, psi, c, w.H, false, ev);
  } else {
    m.evaluate(w.y, w.yd, w.ydd, psi, c, w.H, false, ev);  // another quadrature: its residual is not zero
  }
  const auto& st = m.stations();
  const double cb = std::cos(m.beta_p()), sb = std::sin(m.beta_p()), e1 = m.e1();
  std::array<double, 6> out{};
  for (std::size_t n = 0; n < st.size(); ++n) {
    const auto& sl = ev.stations[n];
    const double x0 = st[n].x0, wgt = st[n].weight;
    // 5.37, 5.38: to the unconed rotating frame.
    const double PR[3] = {sl.P[0] * cb - sl.P[2] * sb, sl.P[1], sl.P[0] * sb + sl.P[2] * cb};
    const double qR1[3] = {sl.q[0] * cb - sl.q[2] * sb, sl.q[1], sl.q[0] * sb + sl.q[2] * cb};
    // 5.40: position of the elastic axis from the center of rotation.
    const double Rc[3] = {e1 + x0 * cb - sl.w * sb, sl.v, x0 * sb + sl.w * cb};
    // 5.42-5.44: q^R = R_c x P^R + q^R1.
    const double qR[3] = {Rc[1] * PR[2] - Rc[2] * PR[1] + qR1[0], Rc[2] * PR[0] - Rc[0] * PR[2] + qR1[1],
                          Rc[0] * PR[1] - Rc[1] * PR[0] + qR1[2]};
    for (int i = 0; i < 3; ++i) {
      out[static_cast<std::size_t>(i)] += wgt * PR[i];  // 5.45
      out[static_cast<std::size_t>(3 + i)] += wgt * qR[i];
    }
  }
  return about_root_offset ? about_offset(out, e1) : out;
}

}  // namespace

std::array<double, 6> blade_root_loads(const response::BladeModel& m, const response::Controls& c,
                                       const response::ResponseResult& r, const response::FourierSeries& Hhub,
                                       double psi, bool about_root_offset) {
  RootScratch w;
  return root_loads(m, c, r, Hhub, psi, about_root_offset, w);
}

HubLoads compute_hub_loads(const Case& c, const response::BladeModel& m, const response::Controls& ctl,
                           const response::ResponseResult& r, const HubLoadOptions& o) {
  const int nb = c.rotor.blades;
  int N = o.azimuth_points > 0 ? o.azimuth_points : 36 * nb;
  N = ((N + nb - 1) / nb) * nb;
  const int threads = std::max(o.threads, 1);
  const response::FourierSeries Hhub = hub_station_h(m, ctl, r, threads);
  // One blade's root loads about the center of rotation and about the root offset, rotating frame:
  // independent azimuths, each into its own slot (on `threads` threads); the blade sums and the
  // harmonic analysis below run afterwards in the serial order.
  std::vector<std::array<double, 6>> B(static_cast<std::size_t>(N)), Broot(static_cast<std::size_t>(N));
  parallel_ranges(threads, N, [&](int begin, int end) {
    RootScratch w;
    for (int j = begin; j < end; ++j) {
      const double psi = 2 * kPi * j / N;
      B[static_cast<std::size_t>(j)] = root_loads(m, ctl, r, Hhub, psi, false, w);
      Broot[static_cast<std::size_t>(j)] = about_offset(B[static_cast<std::size_t>(j)], m.e1());
    }
  });
  // 5.46-5.53 per blade, 5.54: sum over the blades at psi_i = psi + 2 pi (i - 1) / N_b.
  std::array<std::vector<double>, 6> hub;
  for (auto& h : hub) h.assign(static_cast<std::size_t>(N), 0.0);
  for (int j = 0; j < N; ++j)
    for (int b = 0; b < nb; ++b) {
      const int k = (j + b * N / nb) % N;
      const double psi = 2 * kPi * k / N;
      const auto& L = B[static_cast<std::size_t>(k)];
      const double s = std::sin(psi), co = std::cos(psi);
      hub[0][static_cast<std::size_t>(j)] += L[2];                   // 5.46 vertical
      hub[1][static_cast<std::size_t>(j)] += L[0] * s + L[1] * co;   // 5.47 lateral
      hub[2][static_cast<std::size_t>(j)] += L[0] * co - L[1] * s;   // 5.48 longitudinal
      hub[3][static_cast<std::size_t>(j)] += L[3] * s + L[4] * co;   // 5.49 pitching
      hub[4][static_cast<std::size_t>(j)] += L[3] * co - L[4] * s;   // 5.52 rolling
      hub[5][static_cast<std::size_t>(j)] += L[5];                   // 5.53 yawing
    }
  HubLoads out;
  out.blades = nb;
  const double Ib = m.Ib();
  const TrigTable trig(N, std::max(o.harmonics, 0));
  for (int i = 0; i < 6; ++i) {
    std::vector<double> f = hub[static_cast<std::size_t>(i)];
    for (auto& x : f) x /= Ib;  // 5.59
    out.hub[static_cast<std::size_t>(i)] = analyze(f, nb, trig);
    std::vector<double> g(static_cast<std::size_t>(N));
    for (int j = 0; j < N; ++j) g[static_cast<std::size_t>(j)] = Broot[static_cast<std::size_t>(j)][static_cast<std::size_t>(i)] / Ib;
    out.root[static_cast<std::size_t>(i)] = analyze(g, nb, trig);
    out.hub_history[static_cast<std::size_t>(i)] = std::move(f);
    out.root_history[static_cast<std::size_t>(i)] = std::move(g);
  }
  out.psi.resize(static_cast<std::size_t>(N));
  for (int j = 0; j < N; ++j) out.psi[static_cast<std::size_t>(j)] = 2 * M_PI * j / N;
  // 5.57-5.58 for a general lift-curve slope: C = S a (c/R) Rbar / (pi gamma I_b) for forces
  // (nondimensional by m0 Omega^2 l^2), C = M a (c/R) / (pi gamma I_b) for moments (m0 Omega^2 l^3).
  const double fF = c.rotor.lift_curve_slope * c.blade.chord_over_R * m.Rbar() / (kPi * c.rotor.lock_number);
  const double fM = c.rotor.lift_curve_slope * c.blade.chord_over_R / (kPi * c.rotor.lock_number);
  out.CT = fF * out.hub[0].mean;  // the hub means are already divided by I_b
  out.CH = fF * out.hub[2].mean;
  out.CP = -fM * out.hub[5].mean;
  out.CM_pitch = fM * out.hub[3].mean;
  out.CM_roll = fM * out.hub[4].mean;
  return out;
}

}  // namespace hhc::hubloads
