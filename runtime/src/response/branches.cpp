// Identification and tracking of the structural exponents: hhc/response/branches.hpp.
#include "hhc/response/branches.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <map>
#include <numeric>
#include <stdexcept>

namespace hhc::response {

std::vector<int> min_cost_assignment(const Eigen::MatrixXd& cost) {
  const int r = static_cast<int>(cost.rows()), c = static_cast<int>(cost.cols());
  if (r > c) throw std::invalid_argument("min_cost_assignment: more rows than columns");
  if (!cost.allFinite()) throw std::invalid_argument("min_cost_assignment: a cost is not finite");
  if (r == 0) return {};
  // Kuhn-Munkres with row and column potentials (1-based work arrays; column 0 is the virtual start).
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(static_cast<std::size_t>(r + 1), 0.0), v(static_cast<std::size_t>(c + 1), 0.0);
  std::vector<int> p(static_cast<std::size_t>(c + 1), 0), way(static_cast<std::size_t>(c + 1), 0);
  for (int i = 1; i <= r; ++i) {
    p[0] = i;
    int j0 = 0;
    std::vector<double> minv(static_cast<std::size_t>(c + 1), inf);
    std::vector<bool> used(static_cast<std::size_t>(c + 1), false);
    do {
      used[static_cast<std::size_t>(j0)] = true;
      const int i0 = p[static_cast<std::size_t>(j0)];
      double delta = inf;
      int j1 = 0;
      for (int j = 1; j <= c; ++j) {
        if (used[static_cast<std::size_t>(j)]) continue;
        const double cur = cost(i0 - 1, j - 1) - u[static_cast<std::size_t>(i0)] - v[static_cast<std::size_t>(j)];
        if (cur < minv[static_cast<std::size_t>(j)]) {
          minv[static_cast<std::size_t>(j)] = cur;
          way[static_cast<std::size_t>(j)] = j0;
        }
        if (minv[static_cast<std::size_t>(j)] < delta) {
          delta = minv[static_cast<std::size_t>(j)];
          j1 = j;
        }
      }
      for (int j = 0; j <= c; ++j) {
        if (used[static_cast<std::size_t>(j)]) {
          u[static_cast<std::size_t>(p[static_cast<std::size_t>(j)])] += delta;
          v[static_cast<std::size_t>(j)] -= delta;
        } else {
          minv[static_cast<std::size_t>(j)] -= delta;
        }
      }
      j0 = j1;
    } while (p[static_cast<std::size_t>(j0)] != 0);
    do {
      const int j1 = way[static_cast<std::size_t>(j0)];
      p[static_cast<std::size_t>(j0)] = p[static_cast<std::size_t>(j1)];
      j0 = j1;
    } while (j0 != 0);
  }
  std::vector<int> col(static_cast<std::size_t>(r), -1);
  for (int j = 1; j <= c; ++j)
    if (p[static_cast<std::size_t>(j)] > 0) col[static_cast<std::size_t>(p[static_cast<std::size_t>(j)] - 1)] = j - 1;
  return col;
}

std::vector<std::string> branch_names(const std::vector<std::string>& labels) {
  std::map<std::string, int> count;
  std::vector<std::string> out;
  for (std::size_t k = 0; k < labels.size(); ++k) {
    if (labels[k].empty()) {
      out.push_back("mode " + std::to_string(k + 1));
      continue;
    }
    out.push_back(labels[k] + " " + std::to_string(++count[labels[k]]));
  }
  return out;
}

double mac(const Eigen::VectorXcd& a, const Eigen::VectorXcd& b) {
  const double na = a.squaredNorm(), nb = b.squaredNorm();
  if (!(na > 0.0) || !(nb > 0.0)) return 0.0;
  return std::norm(a.dot(b)) / (na * nb);  // Eigen's dot conjugates the first argument
}

std::vector<int> conjugate_partners(const Eigen::MatrixXcd& V) {
  const int n = static_cast<int>(V.cols());
  std::vector<int> partner(static_cast<std::size_t>(n), -1);
  std::vector<bool> complex(static_cast<std::size_t>(n), false);
  for (int i = 0; i < n; ++i) complex[static_cast<std::size_t>(i)] = V.col(i).imag().norm() > 1e-12 * V.col(i).norm();
  for (int i = 0; i < n; ++i) {
    if (!complex[static_cast<std::size_t>(i)] || partner[static_cast<std::size_t>(i)] >= 0) continue;
    const Eigen::VectorXcd ci = V.col(i).conjugate();
    int best = -1;
    double bm = 1.0 - 1e-6;  // an exact conjugate has MAC 1 to round-off
    for (int j = 0; j < n; ++j) {
      if (j == i || !complex[static_cast<std::size_t>(j)] || partner[static_cast<std::size_t>(j)] >= 0) continue;
      const double x = mac(ci, V.col(j));
      if (x > bm) bm = x, best = j;
    }
    if (best >= 0) {
      partner[static_cast<std::size_t>(i)] = best;
      partner[static_cast<std::size_t>(best)] = i;
    }
  }
  return partner;
}

std::vector<int> assign_structural(const Eigen::MatrixXd& pm, const std::vector<bool>& structural,
                                   const std::vector<int>& partner) {
  const int m = static_cast<int>(pm.rows()), n = static_cast<int>(pm.cols());
  if (static_cast<int>(structural.size()) != n || static_cast<int>(partner.size()) != n)
    throw std::invalid_argument("assign_structural: sizes differ");
  std::vector<int> owner(static_cast<std::size_t>(n), -1);
  if (m == 0) return owner;
  // Items: conjugate pairs, then the real (or unpaired) eigenvalues paired in the order of their
  // most participating mode (an overdamped or frequency-locked mode gives two reals dominated by it).
  std::vector<std::vector<int>> items;
  std::vector<int> singles;
  for (int i = 0; i < n; ++i) {
    if (!structural[static_cast<std::size_t>(i)]) continue;
    const int p = partner[static_cast<std::size_t>(i)];
    if (p >= 0 && structural[static_cast<std::size_t>(p)]) {
      if (p > i) items.push_back({i, p});
    } else {
      singles.push_back(i);
    }
  }
  std::vector<Eigen::Index> top(static_cast<std::size_t>(n), 0);
  for (int i : singles) pm.col(i).maxCoeff(&top[static_cast<std::size_t>(i)]);
  std::stable_sort(singles.begin(), singles.end(), [&](int a, int b) {
    if (top[static_cast<std::size_t>(a)] != top[static_cast<std::size_t>(b)])
      return top[static_cast<std::size_t>(a)] < top[static_cast<std::size_t>(b)];
    return pm(top[static_cast<std::size_t>(a)], a) > pm(top[static_cast<std::size_t>(b)], b);
  });
  for (std::size_t s = 0; s < singles.size(); s += 2) {
    if (s + 1 < singles.size()) items.push_back({singles[s], singles[s + 1]});
    else items.push_back({singles[s]});
  }
  // Square problem: items x modes, padded with zero-cost dummies (an item on a dummy mode is left
  // without a mode; only when there are more items than modes).
  const int ni = static_cast<int>(items.size()), N = std::max(ni, m);
  Eigen::MatrixXd cost = Eigen::MatrixXd::Zero(N, N);
  for (int a = 0; a < ni; ++a)
    for (int k = 0; k < m; ++k) {
      double part = 0.0;
      for (int i : items[static_cast<std::size_t>(a)]) part += pm(k, i);
      cost(a, k) = -part / static_cast<double>(items[static_cast<std::size_t>(a)].size());
    }
  const std::vector<int> col = min_cost_assignment(cost);
  for (int a = 0; a < ni; ++a) {
    const int k = col[static_cast<std::size_t>(a)];
    if (k >= m) continue;
    for (int i : items[static_cast<std::size_t>(a)]) owner[static_cast<std::size_t>(i)] = k;
  }
  return owner;
}

void place_on_branches(const std::vector<FloquetExponent*>& floquet, const std::vector<FloquetExponent>& averaged) {
  std::map<int, std::vector<FloquetExponent*>> members;
  std::map<int, std::vector<double>> refs;
  for (auto* e : floquet)
    if (e && e->mode > 0) members[e->mode].push_back(e);
  for (const auto& a : averaged)
    if (a.mode > 0) refs[a.mode].push_back(a.imag);
  auto base = [](const FloquetExponent* e) { return e->multiplier_arg / (2 * M_PI); };
  auto nearest = [](double x, double ref) { return x + std::round(ref - x); };
  for (auto& [k, mem] : members) {
    const auto it = refs.find(k);
    if (it == refs.end() || mem.size() != 2 || it->second.size() != 2) continue;
    const std::vector<double>& r = it->second;
    const double b0 = base(mem[0]), b1 = base(mem[1]);
    const double d_straight = std::abs(nearest(b0, r[0]) - r[0]) + std::abs(nearest(b1, r[1]) - r[1]);
    const double d_swapped = std::abs(nearest(b0, r[1]) - r[1]) + std::abs(nearest(b1, r[0]) - r[0]);
    bool swap = d_swapped < d_straight;
    if (std::abs(d_swapped - d_straight) <= 1e-12) {
      // Tie (real multipliers, or exact symmetry): the larger multiplier takes the larger imag.
      const bool first_larger = mem[0]->multiplier_abs >= mem[1]->multiplier_abs;
      swap = first_larger != (r[0] >= r[1]);
    }
    mem[0]->imag = nearest(b0, swap ? r[1] : r[0]);
    mem[1]->imag = nearest(b1, swap ? r[0] : r[1]);
  }
}

void place_on_branches(std::vector<FloquetExponent>& floquet, const std::vector<FloquetExponent>& averaged) {
  std::vector<FloquetExponent*> p;
  for (auto& e : floquet) p.push_back(&e);
  place_on_branches(p, averaged);
}

void place_full_on_branches(const std::vector<FloquetExponent>& averaged, std::vector<AugmentedExponent>& structural) {
  std::vector<FloquetExponent*> p;
  for (auto& e : structural)
    if (e.resolved) p.push_back(&e);
  place_on_branches(p, averaged);
  std::stable_sort(structural.begin(), structural.end(), [](const AugmentedExponent& x, const AugmentedExponent& z) {
    if (x.mode != z.mode) return x.mode < z.mode;
    return x.imag > z.imag;
  });
}

std::vector<FloquetExponent> branch_representatives(const std::vector<FloquetExponent>& exponents) {
  std::map<int, FloquetExponent> rep;
  for (const auto& e : exponents) {
    if (e.mode <= 0) continue;
    auto it = rep.find(e.mode);
    if (it == rep.end()) {
      rep.emplace(e.mode, e);
      continue;
    }
    FloquetExponent& r = it->second;
    // The member with the larger real part (a frequency-locked pair of real multipliers: the less
    // damped); of a conjugate pair (equal real parts) the one with the larger imaginary part.
    const double tie = 1e-9 * (1.0 + std::abs(e.real));
    if (e.real > r.real + tie || (std::abs(e.real - r.real) <= tie && e.imag > r.imag)) r = e;
  }
  std::vector<FloquetExponent> out;
  for (auto& [k, e] : rep) {
    e.imag = std::abs(e.imag);
    out.push_back(e);
  }
  return out;
}

std::vector<std::vector<TrackedPoint>> track_branches(const std::vector<SweepStep>& steps, const TrackOptions& options) {
  struct Branch {
    std::string name;
    FloquetExponent last;
    bool seen = false;
  };
  std::vector<Branch> branches;
  std::vector<std::vector<TrackedPoint>> out(steps.size());
  auto unique_name = [&](std::string name) {
    if (name.empty()) name = "branch";
    auto taken = [&](const std::string& s) {
      return std::any_of(branches.begin(), branches.end(), [&](const Branch& b) { return b.name == s; });
    };
    if (!taken(name)) return name;
    std::string s = name + " (new)";
    for (int k = 2; taken(s); ++k) s = name + " (new " + std::to_string(k) + ")";
    return s;
  };
  auto lambda = [](const FloquetExponent& e) { return std::complex<double>(e.real, e.imag); };
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const std::vector<FloquetExponent> cur = branch_representatives(steps[k].exponents);
    if (cur.empty()) continue;
    const int nc = static_cast<int>(cur.size()), nb = static_cast<int>(branches.size());
    std::vector<int> of_cur(static_cast<std::size_t>(nc), -1);  // branch index of each current point
    std::vector<double> macs(static_cast<std::size_t>(nc), 1.0);
    if (nb > 0) {
      // Rows: the smaller side; the cost is symmetric in its two arguments.
      const bool rows_cur = nc <= nb;
      const int nr = rows_cur ? nc : nb, ncol = rows_cur ? nb : nc;
      Eigen::MatrixXd cost(nr, ncol), M(nc, nb);
      for (int i = 0; i < nc; ++i)
        for (int b = 0; b < nb; ++b) {
          const FloquetExponent& e = cur[static_cast<std::size_t>(i)];
          const FloquetExponent& l = branches[static_cast<std::size_t>(b)].last;
          M(i, b) = mac(l.shape, e.shape);
          const double c = (1.0 - M(i, b)) + options.proximity * std::abs(lambda(e) - lambda(l));
          if (rows_cur) cost(i, b) = c;
          else cost(b, i) = c;
        }
      const std::vector<int> col = min_cost_assignment(cost);
      for (int r = 0; r < nr; ++r) {
        const int i = rows_cur ? r : col[static_cast<std::size_t>(r)], b = rows_cur ? col[static_cast<std::size_t>(r)] : r;
        of_cur[static_cast<std::size_t>(i)] = b;
        macs[static_cast<std::size_t>(i)] = M(i, b);
      }
    }
    for (int i = 0; i < nc; ++i)
      if (of_cur[static_cast<std::size_t>(i)] < 0) {
        branches.push_back({unique_name(cur[static_cast<std::size_t>(i)].branch), cur[static_cast<std::size_t>(i)], false});
        of_cur[static_cast<std::size_t>(i)] = static_cast<int>(branches.size()) - 1;
      }
    // Output in the order of the branches.
    std::vector<int> at(branches.size(), -1);
    for (int i = 0; i < nc; ++i) at[static_cast<std::size_t>(of_cur[static_cast<std::size_t>(i)])] = i;
    for (std::size_t b = 0; b < branches.size(); ++b) {
      const int i = at[b];
      if (i < 0) continue;
      const FloquetExponent& e = cur[static_cast<std::size_t>(i)];
      out[k].push_back({steps[k].parameter, branches[b].name, e.branch, e, branches[b].seen ? macs[static_cast<std::size_t>(i)] : 1.0});
      branches[b].last = e;
      branches[b].seen = true;
    }
  }
  return out;
}

}  // namespace hhc::response
