// Threads inside one analysis (hhc/parallel.hpp, ResponseOptions::threads, HubLoadOptions::threads;
// docs/performance.md "Threads inside one analysis"): the partition of an index range, the exception
// rule of parallel_ranges, and that the periodic solvers, their Floquet analyses and the hub loads
// give bitwise the results of one thread with two and three threads (each azimuth's evaluation
// writes its own slot; every sum over the azimuths runs afterwards in the serial order).
// Timings are never asserted here.
#include <gtest/gtest.h>

#include <atomic>
#include <cstring>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "hhc/constants.hpp"
#include "hhc/hubloads/hubloads.hpp"
#include "hhc/parallel.hpp"
#include "hhc/response/harmonic_balance.hpp"
#include "response_test_util.hpp"

using namespace hhc;
using namespace hhc::response;

namespace {

// ---------------------------------------------------------------------------------------------
// hhc::partition, parallel_ranges, parallel_for

TEST(Partition, RangesCoverTheCountAlignedAndNonEmpty) {
  for (int count = 1; count <= 130; ++count)
    for (int parts = 1; parts <= 6; ++parts)
      for (int align = 1; align <= 5; ++align) {
        const std::vector<int> b = partition(count, parts, align);
        SCOPED_TRACE("count " + std::to_string(count) + " parts " + std::to_string(parts) + " align " +
                     std::to_string(align));
        ASSERT_GE(b.size(), 2u);
        EXPECT_EQ(b.front(), 0);
        EXPECT_EQ(b.back(), count);
        EXPECT_LE(static_cast<int>(b.size()) - 1, parts);
        for (std::size_t p = 0; p + 1 < b.size(); ++p) {
          EXPECT_LT(b[p], b[p + 1]) << "empty range " << p;           // never an empty range
          EXPECT_EQ(b[p] % align, 0) << "range " << p << " unaligned";  // every range starts aligned
          if (p + 2 < b.size()) {
            EXPECT_EQ((b[p + 1] - b[p]) % align, 0) << "range " << p;  // all but the last
          }
        }
        EXPECT_EQ(partition(count, parts, align), b);  // deterministic
      }
}

TEST(Partition, FixedValues) {
  // Depends only on (count, parts, align): these are the ranges on any machine.
  EXPECT_EQ(partition(65, 2), (std::vector<int>{0, 32, 65}));
  EXPECT_EQ(partition(16, 2), (std::vector<int>{0, 8, 16}));
  EXPECT_EQ(partition(144, 3), (std::vector<int>{0, 48, 96, 144}));
  EXPECT_EQ(partition(10, 3, 4), (std::vector<int>{0, 4, 8, 10}));
  EXPECT_EQ(partition(3, 8), (std::vector<int>{0, 1, 2, 3}));  // fewer ranges than asked
  EXPECT_EQ(partition(5, 1), (std::vector<int>{0, 5}));
  EXPECT_EQ(partition(5, 0), (std::vector<int>{0, 5}));        // at least one range
}

TEST(ParallelRanges, EveryIndexOnceOnSeveralThreads) {
  for (int threads = 1; threads <= 4; ++threads) {
    const int count = 37;
    std::vector<int> hits(static_cast<std::size_t>(count), 0);
    std::mutex mu;
    std::set<std::thread::id> ids;
    std::vector<std::pair<int, int>> ranges;
    parallel_ranges(threads, count, [&](int begin, int end) {
      for (int i = begin; i < end; ++i) ++hits[static_cast<std::size_t>(i)];
      std::lock_guard<std::mutex> lock(mu);
      ids.insert(std::this_thread::get_id());
      ranges.emplace_back(begin, end);
    });
    for (int i = 0; i < count; ++i) EXPECT_EQ(hits[static_cast<std::size_t>(i)], 1) << "index " << i;
    const std::vector<int> b = partition(count, threads);
    EXPECT_EQ(ranges.size(), b.size() - 1);
    EXPECT_EQ(ids.size(), b.size() - 1) << "each range on its own thread";
    EXPECT_TRUE(ids.count(std::this_thread::get_id())) << "the first range runs on the calling thread";
  }
  std::atomic<int> sum{0};
  parallel_for(3, 100, [&](int i) { sum += i; });
  EXPECT_EQ(sum.load(), 4950);
  int calls = 0;
  parallel_ranges(2, 0, [&](int, int) { ++calls; });
  EXPECT_EQ(calls, 0);
}

TEST(ParallelRanges, RethrowsTheLowestRangesException) {
  const int count = 30, threads = 3;
  const std::vector<int> b = partition(count, threads);
  ASSERT_EQ(b.size(), 4u);
  auto message = [&](const std::function<bool(int)>& throws) -> std::string {
    std::atomic<int> finished{0};
    try {
      parallel_ranges(threads, count, [&](int begin, int) {
        if (throws(begin)) throw std::runtime_error("range at " + std::to_string(begin));
        ++finished;
      });
    } catch (const std::runtime_error& e) {
      return e.what() + std::string(", finished ") + std::to_string(finished.load());
    }
    return "no exception";
  };
  const std::string r1 = "range at " + std::to_string(b[1]);
  // Ranges 1 and 2 throw: the one a serial loop meets first is range 1; range 0 still finishes.
  EXPECT_EQ(message([&](int begin) { return begin > 0; }), r1 + ", finished 1");
  // Only the last range throws.
  EXPECT_EQ(message([&](int begin) { return begin == b[2]; }), "range at " + std::to_string(b[2]) + ", finished 2");
  // Every range throws: range 0's.
  EXPECT_EQ(message([](int) { return true; }), "range at 0, finished 0");
  EXPECT_EQ(message([](int) { return false; }), "no exception");
  // parallel_for: the exception of the lowest index's range.
  try {
    parallel_for(2, 10, [](int i) {
      if (i == 3 || i == 7) throw std::out_of_range(std::to_string(i));
    });
    ADD_FAILURE() << "no exception";
  } catch (const std::out_of_range& e) {
    EXPECT_STREQ(e.what(), "3");
  }
}

// ---------------------------------------------------------------------------------------------
// Bitwise equality of the threaded analyses

bool same_bits(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         (a.size() == 0 || std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0);
}
bool same_bits(const Eigen::VectorXcd& a, const Eigen::VectorXcd& b) {
  return a.size() == b.size() &&
         (a.size() == 0 || std::memcmp(a.data(), b.data(), sizeof(std::complex<double>) * static_cast<std::size_t>(a.size())) == 0);
}
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }
bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), sizeof(double) * a.size()) == 0);
}

template <class Exponent>
void expect_same_exponents(const std::vector<Exponent>& a, const std::vector<Exponent>& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_TRUE(same_bits(a[i].real, b[i].real) && same_bits(a[i].imag, b[i].imag)) << what << " exponent " << i;
    EXPECT_TRUE(same_bits(a[i].multiplier_abs, b[i].multiplier_abs) && same_bits(a[i].multiplier_arg, b[i].multiplier_arg))
        << what << " multiplier " << i;
    EXPECT_EQ(a[i].mode, b[i].mode) << what << " " << i;
    EXPECT_EQ(a[i].branch, b[i].branch) << what << " " << i;
    EXPECT_TRUE(same_bits(a[i].shape, b[i].shape)) << what << " shape " << i;
  }
}

void expect_same_response(const ResponseResult& a, const ResponseResult& b, const std::string& what) {
  EXPECT_EQ(a.converged, b.converged) << what;
  EXPECT_EQ(a.iterations, b.iterations) << what;
  EXPECT_EQ(a.failure, b.failure) << what;
  ASSERT_EQ(a.history.size(), b.history.size()) << what;
  for (std::size_t k = 0; k < a.history.size(); ++k)
    EXPECT_TRUE(same_bits(a.history[k].norm, b.history[k].norm) && same_bits(a.history[k].residual, b.history[k].residual) &&
                same_bits(a.history[k].rtol, b.history[k].rtol))
        << what << " iteration " << k;
  EXPECT_TRUE(same_bits(a.y.c, b.y.c)) << what << ": harmonics";
  EXPECT_TRUE(same_bits(a.H.c, b.H.c)) << what << ": H";
  EXPECT_TRUE(same_bits(a.Q.c, b.Q.c)) << what << ": Q";
  EXPECT_TRUE(same_bits(a.H_TS.c, b.H_TS.c)) << what << ": H_TS";
  EXPECT_TRUE(same_bits(a.transition, b.transition)) << what << ": transition matrix";
  EXPECT_EQ(a.rhs_evaluations, b.rhs_evaluations) << what;
  EXPECT_EQ(a.model_evaluations, b.model_evaluations) << what;
  EXPECT_EQ(a.floquet_steps, b.floquet_steps) << what;
  expect_same_exponents(a.floquet, b.floquet, what + ": Floquet");
}

void expect_same_harmonics(const hubloads::Harmonics& a, const hubloads::Harmonics& b, const std::string& what) {
  EXPECT_TRUE(same_bits(a.mean, b.mean) && same_bits(a.cos, b.cos) && same_bits(a.sin, b.sin) &&
              same_bits(a.nb_cos, b.nb_cos) && same_bits(a.nb_sin, b.nb_sin) &&
              same_bits(a.peak_to_peak, b.peak_to_peak) && same_bits(a.peak_to_peak_total, b.peak_to_peak_total) &&
              same_bits(a.max_abs, b.max_abs))
      << what;
}

void expect_same_loads(const hubloads::HubLoads& a, const hubloads::HubLoads& b, const std::string& what) {
  for (int i = 0; i < 6; ++i) {
    const auto k = static_cast<std::size_t>(i);
    expect_same_harmonics(a.hub[k], b.hub[k], what + ": hub " + hubloads::hub_name(i));
    expect_same_harmonics(a.root[k], b.root[k], what + ": root " + hubloads::root_name(i));
    EXPECT_TRUE(same_bits(a.hub_history[k], b.hub_history[k]) && same_bits(a.root_history[k], b.root_history[k]))
        << what << ": histories " << i;
  }
  EXPECT_TRUE(same_bits(a.CT, b.CT) && same_bits(a.CP, b.CP) && same_bits(a.CH, b.CH) &&
              same_bits(a.CM_pitch, b.CM_pitch) && same_bits(a.CM_roll, b.CM_roll))
      << what << ": coefficients";
}

Controls forward_controls(double mu) {
  Controls c;
  c.mu = mu, c.theta0 = 8 * kDeg, c.theta1s = -5 * kDeg * mu / 0.3, c.theta1c = 1.5 * kDeg * mu / 0.3, c.lambda = 0.02;
  return c;
}

struct Point {
  const char* case_name;
  AeroModel aero;
  double mu;
};

std::string name_of(const Point& p, PeriodicSolver solver) {
  return std::string(p.case_name) + " " + to_string(p.aero) + " mu " + std::to_string(p.mu) + " " + to_string(solver);
}

// The response (with its Floquet analysis) and the hub loads of one point on 1, 2 and 3 threads.
void check_point(const Point& p, PeriodicSolver solver) {
  const std::string what = name_of(p, solver);
  auto s = test_util::setup_from_file(std::string(HHC_SOURCE_DIR) + "/cases/" + p.case_name + ".toml", 8 * kDeg);
  ModelOptions mo;
  mo.aero = p.aero;
  const auto mm = s.rotor->model(8 * kDeg, mo);
  Controls c = forward_controls(p.mu);
  c.hhc_frequency = s.c.rotor.blades;
  ResponseOptions ro;
  ro.solver = solver;
  ro.threads = 1;
  const ResponseResult r1 = solve_periodic(*mm.model, c, ro, mm.labels, nullptr, mm.weights);
  ASSERT_TRUE(r1.converged) << what << ": " << r1.failure;
  ASSERT_FALSE(r1.floquet.empty()) << what;
  hubloads::HubLoadOptions ho;
  ho.threads = 1;
  const hubloads::HubLoads h1 = hubloads::compute_hub_loads(s.c, *mm.model, c, r1, ho);
  const hubloads::HubLoads h0 = hubloads::compute_hub_loads(s.c, *mm.model, c, r1);  // the default: serial
  expect_same_loads(h0, h1, what + ", default options");
  for (int threads : {2, 3}) {
    const std::string w = what + ", " + std::to_string(threads) + " threads";
    ro.threads = threads;
    const long w0 = worker_ranges_run();
    const ResponseResult rt = solve_periodic(*mm.model, c, ro, mm.labels, nullptr, mm.weights);
    EXPECT_GT(worker_ranges_run(), w0) << w << ": no range ran on a thread of its own";
    expect_same_response(r1, rt, w);
    ho.threads = threads;
    const long w1 = worker_ranges_run();
    expect_same_loads(h1, hubloads::compute_hub_loads(s.c, *mm.model, c, rt, ho), w + ", hub loads");
    EXPECT_GT(worker_ranges_run(), w1) << w << ": the hub loads ran on one thread";
    // The report's 16-point hub quadrature (another model, Fourier-series acceleration).
    analysis::ResponseSolution s1, st;
    s1.controls = st.controls = c;
    s1.modal = st.modal = mm;
    s1.result = r1;
    st.result = rt;
    hubloads::HubLoadOptions h16 = ho;
    h16.threads = 1;
    const auto a16 = s.rotor->hub_loads(s1, analysis::HubQuadrature::report16, h16);
    h16.threads = threads;
    expect_same_loads(a16, s.rotor->hub_loads(st, analysis::HubQuadrature::report16, h16), w + ", report16 hub loads");
  }
}

const Point kSoft03Unsteady{"soft_inplane", AeroModel::unsteady, 0.3};
const Point kSoft03Quasisteady{"soft_inplane", AeroModel::quasisteady, 0.3};
const Point kSoft03TypicalSection{"soft_inplane", AeroModel::typical_section, 0.3};
const Point kOh6aUnsteady{"oh6a", AeroModel::unsteady, 0.2};
const Point kStiffQuasisteady{"stiff_inplane", AeroModel::quasisteady, 0.35};

TEST(ThreadsBitwise, QuasilinearizationSoftInplaneUnsteady) { check_point(kSoft03Unsteady, PeriodicSolver::quasilinearization); }
TEST(ThreadsBitwise, QuasilinearizationSoftInplaneQuasisteady) { check_point(kSoft03Quasisteady, PeriodicSolver::quasilinearization); }
TEST(ThreadsBitwise, QuasilinearizationSoftInplaneTypicalSection) { check_point(kSoft03TypicalSection, PeriodicSolver::quasilinearization); }
TEST(ThreadsBitwise, QuasilinearizationOh6aUnsteady) { check_point(kOh6aUnsteady, PeriodicSolver::quasilinearization); }
TEST(ThreadsBitwise, QuasilinearizationStiffInplaneQuasisteady) { check_point(kStiffQuasisteady, PeriodicSolver::quasilinearization); }
TEST(ThreadsBitwise, HarmonicBalanceSoftInplaneUnsteady) { check_point(kSoft03Unsteady, PeriodicSolver::harmonic_balance); }
TEST(ThreadsBitwise, HarmonicBalanceSoftInplaneQuasisteady) { check_point(kSoft03Quasisteady, PeriodicSolver::harmonic_balance); }
TEST(ThreadsBitwise, HarmonicBalanceSoftInplaneTypicalSection) { check_point(kSoft03TypicalSection, PeriodicSolver::harmonic_balance); }
TEST(ThreadsBitwise, HarmonicBalanceOh6aUnsteady) { check_point(kOh6aUnsteady, PeriodicSolver::harmonic_balance); }
TEST(ThreadsBitwise, HarmonicBalanceStiffInplaneQuasisteady) { check_point(kStiffQuasisteady, PeriodicSolver::harmonic_balance); }

// The frozen-H Floquet analysis alone and the harmonic-balance equations of the trim's sensitivity
// (HarmonicBalanceEquations: residual and Jacobian).
TEST(ThreadsBitwise, FrozenFloquetAndHarmonicBalanceEquations) {
  auto s = test_util::setup_from_file(std::string(HHC_SOURCE_DIR) + "/cases/soft_inplane.toml", 8 * kDeg);
  ModelOptions mo;
  mo.aero = AeroModel::unsteady;
  const auto mm = s.rotor->model(8 * kDeg, mo);
  const Controls c = forward_controls(0.3);
  ResponseOptions ro;
  ro.solver = PeriodicSolver::harmonic_balance;
  ro.floquet = false;
  const ResponseResult r = solve_periodic(*mm.model, c, ro, mm.labels);
  ASSERT_TRUE(r.converged) << r.failure;
  ro.threads = 1;
  FrozenFloquet f1;
  ASSERT_TRUE(frozen_floquet(*mm.model, c, r.y, &r.H, &r.H_TS, ro, mm.labels, f1)) << f1.failure;
  HarmonicBalanceEquations e1(*mm.model, ro.harmonics, 0, 1);
  Eigen::MatrixXd J1;
  const Eigen::MatrixXd R1 = e1.residual(r.y.c, c, &J1);
  ASSERT_GT(J1.cwiseAbs().maxCoeff(), 0.0);
  for (int threads : {2, 3}) {
    ro.threads = threads;
    FrozenFloquet ft;
    ASSERT_TRUE(frozen_floquet(*mm.model, c, r.y, &r.H, &r.H_TS, ro, mm.labels, ft)) << ft.failure;
    EXPECT_TRUE(same_bits(f1.transition, ft.transition)) << threads << " threads";
    EXPECT_EQ(f1.steps, ft.steps);
    EXPECT_EQ(f1.linearizations, ft.linearizations);
    expect_same_exponents(f1.floquet, ft.floquet, "frozen_floquet, " + std::to_string(threads) + " threads");
    HarmonicBalanceEquations et(*mm.model, ro.harmonics, 0, threads);
    Eigen::MatrixXd Jt;
    const Eigen::MatrixXd Rt = et.residual(r.y.c, c, &Jt);
    EXPECT_TRUE(same_bits(R1, Rt)) << threads << " threads";
    EXPECT_TRUE(same_bits(J1, Jt)) << threads << " threads";
    EXPECT_EQ(e1.model_evaluations(), et.model_evaluations());
  }
}

// RotorAnalysis: the response with the full linearization (the default of hhcsim) and its hub
// loads, which take the response's thread count (HubLoadOptions::threads 0).
TEST(ThreadsBitwise, RotorAnalysisResponseAndHubLoads) {
  auto s = test_util::setup_from_file(std::string(HHC_SOURCE_DIR) + "/cases/soft_inplane.toml", 8 * kDeg);
  ModelOptions mo;
  mo.aero = AeroModel::unsteady;
  const Controls c = forward_controls(0.3);
  ResponseOptions ro;
  ro.threads = 1;
  const auto a = s.rotor->response(c, mo, ro, nullptr, Linearization::full);
  ASSERT_TRUE(a.result.converged) << a.result.failure;
  EXPECT_EQ(a.threads, 1);
  const auto ha = s.rotor->hub_loads(a);
  ro.threads = 2;
  const auto b = s.rotor->response(c, mo, ro, nullptr, Linearization::full);
  EXPECT_EQ(b.threads, 2);
  expect_same_response(a.result, b.result, "full linearization, 2 threads");
  EXPECT_TRUE(same_bits(a.augmented.transition, b.augmented.transition));
  expect_same_exponents(a.augmented.structural, b.augmented.structural, "augmented structural");
  expect_same_loads(ha, s.rotor->hub_loads(b), "RotorAnalysis::hub_loads, the response's 2 threads");
}

}  // namespace
