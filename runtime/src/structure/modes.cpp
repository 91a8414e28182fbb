#include "hhc/structure/modes.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <stdexcept>

namespace hhc::structure {

ModeSet::ModeSet(int elements, std::vector<Mode> modes, Eigen::MatrixXd mass, Eigen::MatrixXd stiffness,
                 Eigen::MatrixXd damping)
    : elements_(elements), modes_(std::move(modes)) {
  const int n = static_cast<int>(mass.rows());
  Eigen::MatrixXd Phi(n, size());
  for (int i = 0; i < size(); ++i) Phi.col(i) = modes_[static_cast<std::size_t>(i)].dofs;
  Mm_ = Phi.transpose() * mass * Phi;
  Km_ = Phi.transpose() * stiffness * Phi;
  Cm_ = Phi.transpose() * damping * Phi;
}

void ModeSet::add_modal_damping_ratios(const std::vector<double>& zeta) {
  for (int i = 0; i < size() && i < static_cast<int>(zeta.size()); ++i) {
    const double omega = std::abs(modes_[static_cast<std::size_t>(i)].frequency_per_rev);
    Cm_(i, i) += 2.0 * zeta[static_cast<std::size_t>(i)] * omega * Mm_(i, i);
  }
}

namespace {
std::array<int, kElementDofs> local_dofs(int elements, int e) {
  const int a = 5 * e, b = 5 * (e + 1), mid = 5 * (elements + 1) + e;
  return {a, a + 1, b, b + 1, a + 2, a + 3, b + 2, b + 3, a + 4, mid, b + 4};
}
}  // namespace

ModalShape ModeSet::eval(int i, double x0) const {
  if (x0 < -1e-12 || x0 > 1.0 + 1e-12) throw std::out_of_range("ModeSet::eval: x0/l outside [0, 1]");
  x0 = std::clamp(x0, 0.0, 1.0);
  const double h = 1.0 / elements_;
  const int e = std::min(static_cast<int>(x0 / h), elements_ - 1);
  const double xi = (x0 - e * h) / h;
  const ShapeRows s = shape_rows(xi, h);
  const auto dofs = local_dofs(elements_, e);
  Eigen::Matrix<double, kElementDofs, 1> a;
  const Eigen::VectorXd& q = mode(i).dofs;
  for (int k = 0; k < kElementDofs; ++k) a(k) = q(dofs[k]);
  ModalShape r;
  r.v = s.v.dot(a);
  r.v_x = s.v_x.dot(a);
  r.v_xx = s.v_xx.dot(a);
  r.w = s.w.dot(a);
  r.w_x = s.w_x.dot(a);
  r.w_xx = s.w_xx.dot(a);
  r.phi = s.phi.dot(a);
  r.phi_x = s.phi_x.dot(a);
  return r;
}

Eigen::MatrixXd ModeSet::element_transformation(int e) const {
  const auto dofs = local_dofs(elements_, e);
  Eigen::MatrixXd Q(kElementDofs, size());
  for (int j = 0; j < size(); ++j)
    for (int k = 0; k < kElementDofs; ++k) Q(k, j) = mode(j).dofs(dofs[k]);
  return Q;
}

namespace {

// The lowest eigenpairs of K x = lambda M x (M positive definite, K positive semidefinite for a blade
// in the accepted range). The direct problem loses the low eigenvalues when K holds stiff directions
// (a symmetric solver's absolute error is eps times the largest eigenvalue: with a torsion stiffness
// of 1e10 the lag mode came out at -0.74/rev). The shifted inverse problem M x = mu (K + s M) x,
// lambda = 1/mu - s, s = 1 (1/rev^2), has the low modes as its largest mu, accurate to eps relative
// (docs/structure.md, "Accuracy of the eigenproblem").
struct Eigenpairs {
  Eigen::VectorXd lambda;  // ascending
  Eigen::MatrixXd vectors;
};

constexpr double kShift = 1.0;
// Residual bound ||K x - lambda M x|| / ((|lambda| + s) ||M x||) of an accepted eigenpair: an
// eigenvalue wrong by a relative d leaves a residual of about d, while round-off in forming K x is
// eps times the stiffness ratio of the blade (inside the 1000 /rev cap). 1e-6 rejects a
// frequency wrong beyond the sixth digit and accepts every blade of the accepted range
// (tests/test_structure_range.cpp sweeps it).
constexpr double kResidualBound = 1e-6;
// A negative eigenvalue is physical when the propeller moment outweighs the torsion stiffness
// (k_m3 > k_m2 with a soft GJ: static torsional divergence); it is reported as a negative
// frequency -sqrt(-lambda), as before, once its residual is checked.

// Above the accepted range (a frequency over the 1000 /rev cap of docs/cases.md, "Limits", i.e.
// lambda > 1e6 /rev^2) a pair is a discretization mode of no physical meaning (a case of 40 modes
// on a blade with a stiff section reaches 1e12 /rev^2) whose eigenvalue carries round-off of
// relative order eps ||K|| / |lambda| in either solve: it is accepted when finite and not checked
// against the bound of the physical range (found by the case fuzzer, OH-6A with 33+ modes).
constexpr double kCheckedLambda = 1e6;

// The residual check of eigenpair (lam, x); "" if accepted, else why not.
std::string rejected(const Eigen::MatrixXd& K, const Eigen::MatrixXd& M, double lam, const Eigen::VectorXd& x) {
  const Eigen::VectorXd Mx = M * x;
  const double r = (K * x - lam * Mx).norm();
  if (std::abs(lam) > kCheckedLambda && std::isfinite(lam) && std::isfinite(r)) return "";
  const double residual = r / ((std::abs(lam) + kShift) * Mx.norm());
  if (residual <= kResidualBound) return "";
  return fmt::format("eigenvalue {:.6g} /rev^2, relative residual {:.3g} (bound {:g})", lam, residual, kResidualBound);
}

// Direct solve K x = lambda M x first (the results of the cases are those of this solve); if any of
// the `count` lowest pairs fails the residual check, the shifted inverse problem (accurate for the
// low modes whatever the stiff directions); if that fails too, an error: never a wrong frequency.
Eigenpairs lowest_eigenpairs(const Eigen::MatrixXd& K, const Eigen::MatrixXd& M, int count, const char* what) {
  const int n = static_cast<int>(K.rows());
  Eigenpairs e;
  e.lambda.resize(count);
  e.vectors.resize(n, count);
  std::string why;
  Eigen::VectorXd direct_lambda;  // the direct solve's eigenvalues and vectors: accurate for the high
  Eigen::MatrixXd direct_vectors; // pairs, where the inverse one loses 1/mu to round-off
  for (int attempt = 0; attempt < 2; ++attempt) {
    const bool inverse = attempt == 1;
    Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> solver;
    if (inverse) {
      const Eigen::MatrixXd B = K + kShift * M;
      solver.compute(M, B);
    } else {
      solver.compute(K, M);
    }
    if (solver.info() != Eigen::Success) {
      why = inverse ? "K + M is not positive definite (the blade is statically unstable or its matrices are not finite)"
                    : "the direct solve failed";
      continue;
    }
    why.clear();
    if (!inverse) {
      direct_lambda = solver.eigenvalues();
      direct_vectors = solver.eigenvectors();
    }
    for (int j = 0; j < count && why.empty(); ++j) {
      const int col = inverse ? n - 1 - j : j;
      const double mu = solver.eigenvalues()(col);
      double lam = inverse ? (mu > 0.0 ? 1.0 / mu - kShift : -std::numeric_limits<double>::infinity()) : mu;
      Eigen::VectorXd x = solver.eigenvectors().col(col);
      // Above the accepted range the inverse solve cannot resolve a pair (mu near 0): the direct
      // solve's pair j is taken when it lies above the range too.
      if (inverse && !(std::abs(lam) <= kCheckedLambda) && direct_lambda.size() > j &&
          std::abs(direct_lambda(j)) > kCheckedLambda && std::isfinite(direct_lambda(j))) {
        lam = direct_lambda(j);
        x = direct_vectors.col(j);
      }
      const std::string r = rejected(K, M, lam, x);
      if (!r.empty()) {
        why = fmt::format("pair {}: {}", j + 1, r);
        break;
      }
      e.lambda(j) = lam;
      e.vectors.col(j) = x;
    }
    if (why.empty()) return e;
  }
  throw std::runtime_error(fmt::format("{}: the structural eigenproblem was lost ({}); the stiffnesses are outside the "
                                       "accepted range (docs/cases.md, \"Limits\")",
                                       what, why));
}

}  // namespace

ModeSet compute_modes(const Blade& blade, int elements, int count, double collective) {
  FiniteElementModel model(blade, elements, collective);
  const Eigen::MatrixXd M = model.reduce(model.mass());
  const Eigen::MatrixXd K = model.reduce(model.stiffness());
  const int nfree = static_cast<int>(M.rows());
  if (count > nfree) {
    throw std::invalid_argument(fmt::format("{} modes requested, only {} free degrees of freedom", count, nfree));
  }
  const Eigenpairs solver = lowest_eigenpairs(K, M, count, "coupled modes");
  const auto& free = model.free_dofs();
  const int n = model.total_dofs();
  const int tip = 5 * elements;  // node E: v, v_x, w, w_x, phi at 5E..5E+4
  std::vector<Mode> modes;
  for (int j = 0; j < count; ++j) {
    Mode md;
    md.index = j + 1;
    md.eigenvalue = solver.lambda(j);
    md.frequency_per_rev = md.eigenvalue >= 0.0 ? std::sqrt(md.eigenvalue) : -std::sqrt(-md.eigenvalue);
    Eigen::VectorXd q = Eigen::VectorXd::Zero(n);
    for (int k = 0; k < nfree; ++k) q(free[static_cast<std::size_t>(k)]) = solver.vectors(k, j);
    // Section 3.1: divide by the maximum tip displacement in flap, lag or torsion.
    const double tips[3] = {q(tip), q(tip + 2), q(tip + 4)};
    int big = 0;
    for (int k = 1; k < 3; ++k)
      if (std::abs(tips[k]) > std::abs(tips[big])) big = k;
    q /= tips[big];
    static const char* names[3] = {"lag_tip", "flap_tip", "torsion_tip"};
    md.normalized_by = names[big];
    const Eigen::VectorXd Mq = model.mass() * q;
    md.generalized_mass = q.dot(Mq);
    md.generalized_stiffness = q.dot(model.stiffness() * q);
    md.energy_fraction = {0.0, 0.0, 0.0};
    for (int k = 0; k < n; ++k) {
      md.energy_fraction[static_cast<std::size_t>(motion_of(model.kind(k)))] += q(k) * Mq(k) / md.generalized_mass;
    }
    const auto it = std::max_element(md.energy_fraction.begin(), md.energy_fraction.end());
    md.dominant = static_cast<Motion>(it - md.energy_fraction.begin());
    md.dofs = std::move(q);
    modes.push_back(std::move(md));
  }
  ModeSet set(elements, std::move(modes), model.mass(), model.stiffness(), model.damping());
  set.add_modal_damping_ratios(blade.modal_damping_ratio);  // [blade.damping] modes
  return set;
}

double uncoupled_fundamental(const Blade& blade, int elements, Motion motion) {
  ModelOptions opt;
  opt.uncoupled = true;
  FiniteElementModel model(blade, elements, 0.0, opt);
  std::vector<int> sel;
  for (int d : model.free_dofs())
    if (motion_of(model.kind(d)) == motion) sel.push_back(d);
  const int n = static_cast<int>(sel.size());
  Eigen::MatrixXd M(n, n), K(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      M(i, j) = model.mass()(sel[i], sel[j]);
      K(i, j) = model.stiffness()(sel[i], sel[j]);
    }
  const double lam = lowest_eigenpairs(K, M, 1, "uncoupled fundamental").lambda(0);
  return lam >= 0.0 ? std::sqrt(lam) : -std::sqrt(-lam);
}

UncoupledFundamentals uncoupled_fundamentals(const Blade& blade, int elements) {
  return {uncoupled_fundamental(blade, elements, Motion::lag), uncoupled_fundamental(blade, elements, Motion::flap),
          uncoupled_fundamental(blade, elements, Motion::torsion)};
}

namespace {

// The parameter p > 0 a target adjusts, with its uniform-stiffness or spring setter.
void set_parameter(Blade& b, Motion m, TuneBy by, double p) {
  BladeProperties& bp = b.properties;
  switch (by) {
    case TuneBy::stiffness:
      (m == Motion::lag ? bp.lag_stiffness : m == Motion::flap ? bp.flap_stiffness : bp.torsion_stiffness) =
          Distribution::uniform(p);
      break;
    case TuneBy::hinge_spring: (m == Motion::lag ? b.root.lag_hinge : b.root.flap_hinge).spring = p; break;
    case TuneBy::pitch_spring: b.root.pitch_spring = p; break;
  }
}

// Solve nu(p) = target for p, nu increasing in p; bisection on log p (robust, ~50 cheap evaluations).
// Lowest coupled mode dominated by `m` at the collective.
double coupled_fundamental(const Blade& b, int elements, Motion m, double collective) {
  FiniteElementModel model(b, elements, collective);
  const int count = static_cast<int>(model.free_dofs().size());
  const ModeSet modes = compute_modes(b, elements, count, collective);
  for (const auto& md : modes.modes())
    if (md.dominant == m) return md.frequency_per_rev;
  throw std::runtime_error(std::string("no mode dominated by ") + to_string(m));
}

double solve_target(Blade& b, int elements, Motion m, const FrequencyTarget& t, const std::string& file,
                    const std::string& key, bool coupled, double collective) {
  auto f = [&](double p) {
    set_parameter(b, m, t.by, p);
    return (coupled ? coupled_fundamental(b, elements, m, collective) : uncoupled_fundamental(b, elements, m)) - t.per_rev;
  };
  double lo = t.by == TuneBy::stiffness ? 1e-8 : 0.0, hi = 1e-3;
  double flo = f(lo);
  if (flo > 0.0) {
    throw InputError(file, key, fmt::format("a target above {:.6g} /rev, the uncoupled {} fundamental with the adjusted "
                                            "parameter at its lower limit {:.3g}", flo + t.per_rev, to_string(m), lo));
  }
  double fhi = f(hi);
  while (fhi < 0.0) {
    lo = hi;
    hi *= 4.0;
    if (hi > 1e12) {
      throw InputError(file, key, fmt::format("a reachable target: the uncoupled {} fundamental stays below it even "
                                              "with the adjusted parameter at 1e12", to_string(m)));
    }
    fhi = f(hi);
  }
  for (int it = 0; it < 200 && (hi - lo) > 1e-14 * hi; ++it) {
    const double mid = lo > 0.0 ? std::sqrt(lo * hi) : 0.5 * hi;
    (f(mid) < 0.0 ? lo : hi) = mid;
  }
  const double p = 0.5 * (lo + hi);
  set_parameter(b, m, t.by, p);
  return p;
}

}  // namespace

void check_accepted_range(const Case& c, const Blade& blade) {
  const UncoupledFundamentals u = uncoupled_fundamentals(blade, c.discretization.elements);
  const struct {
    double f;
    const std::optional<FrequencyTarget>& t;
    const char* name;
  } items[3] = {{u.lag, c.targets.lag, "lag"}, {u.flap, c.targets.flap, "flap"}, {u.torsion, c.targets.torsion, "torsion"}};
  for (const auto& it : items) {
    if (it.f <= kMaxUncoupledFundamental) continue;
    const std::string key = it.t ? std::string("blade.frequency_targets.") + it.name
                                 : std::string("blade.properties.") + it.name + "_stiffness";
    throw InputError(c.file, key,
                     fmt::format("a blade whose uncoupled rotating {} fundamental is at most {:g} /rev (docs/cases.md, "
                                 "\"Limits\": stiffer is rigid for the response and makes the eigenproblem and the "
                                 "periodic integration stiff); this one gives {:.6g} /rev",
                                 it.name, kMaxUncoupledFundamental, it.f));
  }
}

Blade apply_frequency_targets(const Case& c, std::vector<std::string>* notes) {
  Blade b = c.blade;
  if (c.targets.tuned_at_root_offset) b.root_offset = *c.targets.tuned_at_root_offset;
  if (c.targets.tuned_with_root_type) b.root.type = *c.targets.tuned_with_root_type;
  const int E = c.discretization.elements;
  const struct {
    const std::optional<FrequencyTarget>& t;
    Motion m;
    const char* key;
  } items[3] = {{c.targets.lag, Motion::lag, "blade.frequency_targets.lag"},
                {c.targets.flap, Motion::flap, "blade.frequency_targets.flap"},
                {c.targets.torsion, Motion::torsion, "blade.frequency_targets.torsion"}};
  for (const auto& it : items) {
    if (!it.t) continue;
    const double p = solve_target(b, E, it.m, *it.t, c.file, it.key, c.targets.coupled, c.collective);
    if (notes) {
      const char* what = it.t->by == TuneBy::stiffness ? "stiffness" : it.t->by == TuneBy::hinge_spring ? "hinge spring" : "pitch spring";
      notes->push_back(fmt::format("{} {} solved for {} {:.6g} /rev: {:.10g}", to_string(it.m), what,
                                   c.targets.coupled ? "coupled" : "uncoupled", it.t->per_rev, p));
    }
  }
  // The tuned quantities go onto the blade as specified (its own offset and root type).
  Blade out = c.blade;
  out.properties = b.properties;
  out.root.lag_hinge.spring = b.root.lag_hinge.spring;
  out.root.flap_hinge.spring = b.root.flap_hinge.spring;
  out.root.pitch_spring = b.root.pitch_spring;
  check_accepted_range(c, out);
  return out;
}

}  // namespace hhc::structure
