// hhc-verify ordering: ordered kernels against implicit ones under the ordering scaling
// (docs/architecture.md, Validation ladder, rung 4; docs/ordering.md).
//
// Every input x is scaled by s^order(x) (theta_G by s^1/2, theta_G** by s^-1/2, lambda, bR, x_A by
// s, ...). Then implicit(s) - ordered(s) must vanish like s^(L + 2) for the consistent variant
// (L: leading order of the output; Eqn 4.2 drops relative O(eps^2)) and like s^(L + k) for the
// report variant, k being the order the report's own steps drop (computed symbolically from the
// difference by the ordering engine: 1 where the small-angle reduction 4.50-4.52 bites). The
// exponent is fitted by least squares over s in [1e-3, 1e-1]; a measured exponent more than 0.1
// below the predicted one fails.
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>

#include "checks.hpp"
#include "generated/kernels.hpp"
#include "hhc_derive/model.hpp"
#include "hhc_derive/ordering.hpp"
#include "hhc_derive/registry.hpp"
#include "sampling.hpp"

namespace hhc::verify {

namespace {

struct Variant {
  std::string ordered, implicit;
  bool report;
};

// Least-squares fit of log d = log a + p log s + b s^(1/2): the exponent p of the leading
// difference, with the next half order (relative s^1/2, the step of the ordering) as a nuisance
// term b. Without it, at s = 0.1 (s^1/2 = 0.32) a next-order term of opposite sign bends the plain
// log-log slope down by up to half an order although the leading exponent is right.
double fit_exponent(const std::vector<double>& logs, const std::vector<double>& logd) {
  double A[3][3] = {{0}}, r[3] = {0};
  for (std::size_t i = 0; i < logs.size(); ++i) {
    const double f[3] = {1.0, logs[i], std::exp(0.5 * logs[i])};
    for (int a = 0; a < 3; ++a) {
      r[a] += f[a] * logd[i];
      for (int b = 0; b < 3; ++b) A[a][b] += f[a] * f[b];
    }
  }
  // Gaussian elimination with partial pivoting (3 x 3).
  for (int c = 0; c < 3; ++c) {
    int piv = c;
    for (int k = c + 1; k < 3; ++k)
      if (std::fabs(A[k][c]) > std::fabs(A[piv][c])) piv = k;
    for (int b = 0; b < 3; ++b) std::swap(A[c][b], A[piv][b]);
    std::swap(r[c], r[piv]);
    for (int k = c + 1; k < 3; ++k) {
      const double m = A[k][c] / A[c][c];
      for (int b = c; b < 3; ++b) A[k][b] -= m * A[c][b];
      r[k] -= m * r[c];
    }
  }
  double x[3];
  for (int c = 2; c >= 0; --c) {
    double acc = r[c];
    for (int b = c + 1; b < 3; ++b) acc -= A[c][b] * x[b];
    x[c] = acc / A[c][c];
  }
  return x[1];
}

}  // namespace

std::vector<Check> check_ordering(const Options& o) {
  // The exponent margin of the brief: an exponent 0.1 below the prediction is a failure. The fit
  // over two decades of s sees the next order (s^1/2 further) as a slope bias of at most ~0.05 at
  // the sample sizes below, so 0.1 separates "one half-order missing" (0.5) from that bias.
  const double margin = o.tolerance > 0 ? o.tolerance : 0.1;
  const int samples = std::min(o.samples, 12);
  const auto programs = hhc::derive::all_programs();
  std::map<std::string, const hhc::derive::Program*> by_name;
  for (const auto& p : programs) by_name[p.name] = &p;
  std::vector<Variant> variants;
  for (const auto& p : programs) {
    const std::string& n = p.name;
    if (n.size() > 15 && n.substr(n.size() - 15) == "_ordered_report")
      variants.push_back({n, n.substr(0, n.size() - 15), true});
    else if (n.size() > 8 && n.substr(n.size() - 8) == "_ordered")
      variants.push_back({n, n.substr(0, n.size() - 8), false});
  }
  const auto& reg = hhc::derive::Registry::instance();
  const auto* kin = hhc::kernels::find_kernel("kinematics");
  std::vector<Check> out;
  for (const auto& v : variants) {
    if (!o.only.empty() && o.only != v.ordered && o.only != v.implicit) continue;
    Check c;
    c.name = "ordering:" + v.ordered;
    const auto* ko = hhc::kernels::find_kernel(v.ordered);
    const auto* ki = hhc::kernels::find_kernel(v.implicit);
    if (!ko || !ki || !kin) {
      c.extra["error"] = "kernel not in generated/ (stale: regenerate)";
      out.push_back(c);
      continue;
    }
    // Predicted exponents from the derivation: leading order L of each output, and for the report
    // variant the order of what its steps drop: implicit - report = (implicit - consistent) +
    // (consistent - report), the first O(eps^(L+2)), so the order is min(L + 2, order of
    // consistent - report), a difference of two polynomials (cheap). The sign factors are those of
    // forward flow with s_rf = sign(U_y'') (4.29), as sampled below.
    const auto& po = *by_name.at(v.ordered);
    const auto& pc = *by_name.at(v.report ? v.implicit + "_ordered" : v.ordered);
    const hhc::derive::OrderingEngine engine;
    GiNaC::exmap forward;
    for (const auto& st : pc.stages) forward[st.sym] = 1;
    if (reg.has("s_rf")) forward[reg("s_rf")] = 1;
    std::vector<GiNaC::ex> outs, diffs;
    for (std::size_t i = 0; i < po.outputs.size(); ++i) {
      outs.push_back(po.outputs[i].expr);
      diffs.push_back((pc.outputs[i].expr - po.outputs[i].expr).subs(forward));
    }
    const auto lead = engine.truncate_all(outs, po.stages);
    const auto dord = v.report ? engine.truncate_all(diffs) : std::vector<hhc::derive::Truncation>(outs.size());

    const int n_out = ko->n_out;
    std::vector<double> measured(static_cast<std::size_t>(n_out), INFINITY);
    std::vector<int> fitted(static_cast<std::size_t>(n_out), 0);
    double worst_rel = 0.0;
    Sampler sampler(*ki, o.seed + 104729u);
    const int iUy = 2;  // kinematics out[2] = U_y''
    const int n_s = 17;
    int used = 0;
    for (int tries = 0; used < samples && tries < 50 * samples; ++tries) {
      Sample smp = sampler.next();
      auto scaled = [&](double s, const std::vector<double>& base) {
        std::vector<double> x = base;
        for (int i = 0; i < ki->n_in; ++i) {
          const double ord = reg.info(ki->in_names[i]).order.to_double();
          x[static_cast<std::size_t>(i)] *= std::pow(s, ord);
        }
        return x;
      };
      // The expansion is about the leading part of U_y'' (x0 + e1 + mu R sin psi at order 1): keep
      // it away from zero (|U_y''| >= 0.2 at s = 1e-3) so that two decades of s are asymptotic.
      const int ix = index_of(*ki, "x0");
      if (ix >= 0 && index_of(*ki, "mu") >= 0) {
        const auto x = scaled(1e-3, smp.in);
        std::vector<double> kin_in(static_cast<std::size_t>(kin->n_in), 0.0), kout(static_cast<std::size_t>(kin->n_out));
        for (int i = 0; i < kin->n_in; ++i) {
          const int j = index_of(*ki, kin->in_names[i]);
          if (j >= 0) kin_in[static_cast<std::size_t>(i)] = x[static_cast<std::size_t>(j)];
        }
        kin->fn(kin_in.data(), kout.data(), nullptr);
        const double uy = kout[iUy];
        if (std::fabs(uy) < 0.2) continue;
        // The report's 4.50-4.52 drop the direction factor: they are 4.29 (s_rf = sign U_y'').
        const int isrf = index_of(*ki, "s_rf");
        if (v.report && isrf >= 0) smp.in[static_cast<std::size_t>(isrf)] = uy > 0 ? 1.0 : -1.0;
      }
      ++used;
      std::vector<std::vector<double>> logd(static_cast<std::size_t>(n_out)), logs(static_cast<std::size_t>(n_out));
      // The fit stops at the first change of sign of the difference: there the next order cancels
      // the leading one (a pre-asymptotic crossing, log|d| dips), and the points beyond it say
      // nothing about the leading exponent.
      std::vector<int> sign0(static_cast<std::size_t>(n_out), 0);
      std::vector<bool> crossed(static_cast<std::size_t>(n_out), false);
      for (int k = 0; k < n_s; ++k) {
        const double s = std::pow(10.0, -3.0 + 2.0 * k / (n_s - 1));
        const auto x = scaled(s, smp.in);
        std::vector<double> yi(static_cast<std::size_t>(n_out)), yo(static_cast<std::size_t>(n_out));
        ki->fn(x.data(), yi.data(), nullptr);
        ko->fn(x.data(), yo.data(), nullptr);
        for (int i = 0; i < n_out; ++i) {
          const double sd = yi[static_cast<std::size_t>(i)] - yo[static_cast<std::size_t>(i)];
          const double d = std::fabs(sd);
          const double mag = std::max(std::fabs(yi[static_cast<std::size_t>(i)]), std::fabs(yo[static_cast<std::size_t>(i)]));
          // Double-precision floor: below 1e4 ulps of the output the difference is rounding, not
          // truncation (the kernels sum O(1) products into an output that is O(s^L)).
          if (d <= 1e4 * DBL_EPSILON * mag || d == 0.0) continue;
          const int sg = sd > 0 ? 1 : -1;
          if (sign0[static_cast<std::size_t>(i)] == 0) sign0[static_cast<std::size_t>(i)] = sg;
          if (sg != sign0[static_cast<std::size_t>(i)]) crossed[static_cast<std::size_t>(i)] = true;
          if (crossed[static_cast<std::size_t>(i)]) continue;
          logd[static_cast<std::size_t>(i)].push_back(std::log(d));
          logs[static_cast<std::size_t>(i)].push_back(std::log(s));
          if (k == n_s - 1 && mag > 0) worst_rel = std::max(worst_rel, d / mag);
        }
      }
      for (int i = 0; i < n_out; ++i) {
        const auto& ld = logd[static_cast<std::size_t>(i)];
        if (ld.size() < 6) continue;  // the difference is at the rounding floor: nothing to fit
        const double slope = fit_exponent(logs[static_cast<std::size_t>(i)], ld);
        if (std::getenv("HHC_ORDERING_DEBUG")) {  // debugging aid: the fitted log10 d(s) per sample
          std::fprintf(stderr, "%s %s sample %d slope %.3f:", v.ordered.c_str(), ko->out_names[i], used, slope);
          for (std::size_t q = 0; q < ld.size(); ++q) std::fprintf(stderr, " %.2f", ld[q] / std::log(10.0));
          std::fprintf(stderr, "\n");
        }
        measured[static_cast<std::size_t>(i)] = std::min(measured[static_cast<std::size_t>(i)], slope);
        ++fitted[static_cast<std::size_t>(i)];
      }
    }
    bool ok = used > 0;
    nlohmann::ordered_json comps = nlohmann::ordered_json::array();
    double worst_deficit = 0.0;
    for (int i = 0; i < n_out; ++i) {
      const auto& L = lead[static_cast<std::size_t>(i)];
      const auto& D = dord[static_cast<std::size_t>(i)];
      nlohmann::ordered_json e;
      e["output"] = ko->out_names[i];
      if (L.zero) {
        e["leading_order"] = "zero";
      } else {
        e["leading_order"] = L.leading.to_double();
      }
      double predicted;
      if (!v.report) {
        predicted = L.zero ? INFINITY : L.leading.to_double() + 2.0;
      } else {
        predicted = L.zero ? INFINITY : L.leading.to_double() + 2.0;
        if (!D.zero) predicted = std::min(predicted, D.leading.to_double());
        e["consistent_minus_report_order"] = D.zero ? nlohmann::ordered_json("zero") : nlohmann::ordered_json(D.leading.to_double());
      }
      e["predicted_exponent"] = std::isfinite(predicted) ? nlohmann::ordered_json(predicted) : nlohmann::ordered_json("inf");
      const double m = measured[static_cast<std::size_t>(i)];
      e["measured_exponent"] = std::isfinite(m) ? nlohmann::ordered_json(m) : nlohmann::ordered_json("at rounding floor");
      e["samples_fitted"] = fitted[static_cast<std::size_t>(i)];
      bool pass = true;
      if (std::isfinite(m)) {
        pass = m >= predicted - margin;
        if (std::isfinite(predicted)) worst_deficit = std::max(worst_deficit, predicted - m);
      } else if (std::isfinite(predicted) && predicted < 6.0) {
        // A finite predicted exponent below s^6 must be visible above the floor.
        pass = false;
      }
      e["passed"] = pass;
      ok = ok && pass;
      comps.push_back(e);
    }
    c.passed = ok;
    c.max_relative_error = worst_rel;
    c.extra["variant"] = v.report ? "report" : "consistent";
    c.extra["implicit"] = v.implicit;
    c.extra["samples"] = used;
    c.extra["exponent_margin"] = margin;
    c.extra["worst_exponent_deficit"] = worst_deficit;
    c.extra["max_relative_difference_at_s_0.1"] = worst_rel;
    c.extra["components"] = comps;
    out.push_back(c);
  }
  return out;
}

}  // namespace hhc::verify
