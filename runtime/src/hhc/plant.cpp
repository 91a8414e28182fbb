// HHC on the nonlinear aeroelastic model: plant, open-loop studies, closed loop (chapters VIII-XI).
#include "hhc/hhc/plant.hpp"

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <system_error>
#include <thread>

#include "hhc/constants.hpp"

namespace hhc::hhcloop {

namespace {
// Unwinds a control::Plant callback (identify_by_perturbation, HhcLoop) when a response does not
// converge; never leaves this file: the functions that run the callbacks return it as a result.
struct Failed {
  PlantFailure f;
};

// Z of a converged evaluation, or Failed.
Eigen::VectorXd measure_or_unwind(NonlinearPlant& plant, const Eigen::VectorXd& theta_deg) {
  const PlantEvaluation& e = plant.evaluate(theta_deg);
  if (!e.converged) throw Failed{e.diagnostics};
  return e.Z;
}

// NonlinearPlant::begin_concurrent_floquet ... end_concurrent_floquet as a scope: end() reports;
// leaving the scope without end() (an exception) waits for the analyses and drops their results.
class ConcurrentFloquet {
 public:
  explicit ConcurrentFloquet(NonlinearPlant& plant) : plant_(plant) { plant_.begin_concurrent_floquet(); }
  ~ConcurrentFloquet() {
    if (ended_) return;
    try {
      plant_.end_concurrent_floquet();
    } catch (...) {  // already unwinding
    }
  }
  ConcurrentFloquet(const ConcurrentFloquet&) = delete;
  ConcurrentFloquet& operator=(const ConcurrentFloquet&) = delete;
  std::optional<ConcurrentFailure> end() {
    ended_ = true;
    return plant_.end_concurrent_floquet();
  }

 private:
  NonlinearPlant& plant_;
  bool ended_ = false;
};

// After end_concurrent_floquet: copies[i] is history()[index[i]] taken before its exponents were
// written; the copies at or after a failed evaluation are dropped (the serial run never made them),
// the others receive the exponents and the analysis time. Returns how many are kept.
std::size_t patch_copies(const NonlinearPlant& plant, const std::vector<std::size_t>& index,
                         const std::optional<ConcurrentFailure>& failure, const std::function<PlantEvaluation&(std::size_t)>& copy) {
  std::size_t kept = 0;
  for (; kept < index.size(); ++kept) {
    if (failure && index[kept] >= failure->history_index) break;
    const PlantEvaluation& h = plant.history()[index[kept]];
    PlantEvaluation& c = copy(kept);
    c.floquet = h.floquet;
    c.time_s = h.time_s;
  }
  return kept;
}
}  // namespace

int measurement_size(Objective o) { return o == Objective::shears ? 6 : o == Objective::shears_moments ? 12 : 18; }

std::vector<std::string> measurement_names(Objective o, int n_blades) {
  std::vector<std::string> n;
  if (o == Objective::root_shears) {
    for (const char* l : {"r_ax", "r_cw", "r_vt"})
      for (int h = n_blades - 1; h <= n_blades + 1; ++h)
        for (const char* sc : {"s", "c"}) n.push_back(std::string(l) + "_" + sc + std::to_string(h));
    return n;
  }
  n = {"s_vt_s4", "s_vt_c4", "s_lt_s4", "s_lt_c4", "s_ln_s4", "s_ln_c4"};
  if (o == Objective::shears_moments)
    for (const char* s : {"m_pt_s4", "m_pt_c4", "m_rl_s4", "m_rl_c4", "m_yw_s4", "m_yw_c4"}) n.emplace_back(s);
  return n;
}

Objective parse_objective(const std::string& s) {
  if (s == "shears") return Objective::shears;
  if (s == "shears-moments") return Objective::shears_moments;
  if (s == "root-shears") return Objective::root_shears;
  throw InputError("(command line)", "--objective", "shears | shears-moments | root-shears, got '" + s + "'");
}

Eigen::VectorXd measure_harmonics(const hubloads::HubLoads& loads, Objective o) {
  const int m = measurement_size(o);
  Eigen::VectorXd Z(m);
  if (o == Objective::root_shears) {
    const int nb = loads.blades;
    int r = 0;
    for (int i = 0; i < 3; ++i) {
      const auto& h = loads.root[static_cast<std::size_t>(i)];
      for (int k = nb - 1; k <= nb + 1; ++k) {
        if (k < 1 || static_cast<std::size_t>(k) > h.sin.size())
          throw std::invalid_argument("measure_harmonics: root loads lack harmonic " + std::to_string(k) +
                                      " (raise the hub-load harmonics NHR)");
        Z(r++) = h.sin[static_cast<std::size_t>(k - 1)];
        Z(r++) = h.cos[static_cast<std::size_t>(k - 1)];
      }
    }
    return Z;
  }
  for (int i = 0; i < m / 2; ++i) {
    const auto& h = loads.hub[static_cast<std::size_t>(i)];
    Z(2 * i) = h.nb_sin;
    Z(2 * i + 1) = h.nb_cos;
  }
  return Z;
}

HhcConvention parse_hhc_convention(const std::string& s) {
  if (s == "printed") return HhcConvention::printed;
  if (s == "report") return HhcConvention::report;
  throw InputError("(command line)", "--convention", "printed | report, got '" + s + "'");
}

Eigen::VectorXd to_printed(const Eigen::VectorXd& theta, HhcConvention c) {
  Eigen::VectorXd t = theta;
  if (c == HhcConvention::report)
    for (Eigen::Index k = 1; k < t.size(); k += 2) t(k) = -t(k);  // the cosine harmonics of 6.92
  return t;
}

double BlockParts::rotation() const { return std::hypot(p, q); }
double BlockParts::reflection() const { return std::hypot(r, s); }

BlockParts block_parts(const Eigen::MatrixXd& T, int load, int channel) {
  const Eigen::Matrix2d B = T.block<2, 2>(2 * load, 2 * channel);
  BlockParts b;
  b.p = 0.5 * (B(0, 0) + B(1, 1));
  b.q = 0.5 * (B(0, 1) - B(1, 0));
  b.r = 0.5 * (B(0, 0) - B(1, 1));
  b.s = 0.5 * (B(0, 1) + B(1, 0));
  return b;
}

// ---------------------------------------------------------------------------------------------
// Concurrent Floquet analyses (NonlinearPlant::begin_concurrent_floquet).

// One full-linearization Floquet analysis of a converged response, and what the serial evaluate()
// would have left in the plant had it failed.
struct NonlinearPlant::FloquetJob {
  response::ModalModel modal;    // keeps the model alive
  response::Controls ctl;
  response::ResponseOptions ro;  // the response's options (floquet false), on one thread
  response::ResponseResult r;    // the converged response; full_floquet writes its exponents here
  // The evaluation (history()[history_index]) and the plant's state before it.
  std::size_t history_index = 0;
  Eigen::VectorXd theta_deg;
  response::Controls trim;
  bool had_previous = false;
  response::FourierSeries previous;
  int responses_before = 0;
  // Results, written by the thread that runs it, read after FloquetQueue::drain.
  bool ok = false;
  double time_s = 0.0;
  std::exception_ptr error;

  void run() {
    const auto t0 = std::chrono::steady_clock::now();
    try {
      response::AugmentedFloquet aug;
      ok = response::full_floquet(*modal.model, ctl, ro, modal.labels, r, aug);
    } catch (...) {
      error = std::current_exception();
    }
    time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
};

// A first-in first-out queue of jobs and the worker threads that run them (a job writes only its
// own results, so which thread runs it does not matter).
class NonlinearPlant::FloquetQueue {
 public:
  // threads: the plant's; threads - 1 workers.
  explicit FloquetQueue(int threads) : threads_count_(threads) {
    for (int i = 0; i < threads - 1; ++i) {
      try {
        threads_.emplace_back([this] { work(); });
      } catch (const std::system_error&) {
        break;  // fewer workers; drain() runs the rest
      }
    }
  }
  ~FloquetQueue() {
    {
      std::lock_guard<std::mutex> lock(m_);
      stop_ = true;
    }
    wake_.notify_all();
    for (std::thread& t : threads_) t.join();
  }
  FloquetQueue(const FloquetQueue&) = delete;
  FloquetQueue& operator=(const FloquetQueue&) = delete;

  void push(std::shared_ptr<FloquetJob> job) {
    {
      std::lock_guard<std::mutex> lock(m_);
      queue_.push_back(std::move(job));
    }
    wake_.notify_one();
  }
  // No job queued or running.
  bool idle() {
    std::lock_guard<std::mutex> lock(m_);
    return queue_.empty() && running_ == 0;
  }
  // Runs queued jobs on the calling thread too until none is queued or running.
  void drain() {
    std::unique_lock<std::mutex> lock(m_);
    draining_ = true;  // no more jobs will come
    for (;;) {
      if (!queue_.empty()) {
        run_front(lock);
        continue;
      }
      if (running_ == 0) {
        draining_ = false;
        return;
      }
      done_.wait(lock);
    }
  }

 private:
  void run_front(std::unique_lock<std::mutex>& lock) {
    std::shared_ptr<FloquetJob> job = std::move(queue_.front());
    queue_.pop_front();
    // The last job while nothing else runs or will come: on all the threads (the analysis is
    // bitwise the same for every thread count), the other threads being idle.
    if (draining_ && queue_.empty() && running_ == 0) job->ro.threads = threads_count_;
    ++running_;
    lock.unlock();
    job->run();  // never throws
    lock.lock();
    --running_;
    done_.notify_all();
  }
  void work() {
    std::unique_lock<std::mutex> lock(m_);
    for (;;) {
      wake_.wait(lock, [this] { return stop_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stopped
      run_front(lock);
    }
  }
  std::mutex m_;
  std::condition_variable wake_, done_;
  std::deque<std::shared_ptr<FloquetJob>> queue_;
  int running_ = 0;
  bool stop_ = false;
  bool draining_ = false;
  int threads_count_;
  std::vector<std::thread> threads_;
};

NonlinearPlant::~NonlinearPlant() = default;  // joins the workers (queue_) after their jobs

void NonlinearPlant::begin_concurrent_floquet() { ++concurrent_depth_; }

std::optional<ConcurrentFailure> NonlinearPlant::end_concurrent_floquet() {
  if (concurrent_depth_ == 0) throw std::logic_error("NonlinearPlant::end_concurrent_floquet without begin");
  if (queue_) queue_->drain();
  std::vector<std::shared_ptr<FloquetJob>> jobs;
  jobs.swap(jobs_);
  if (--concurrent_depth_ == 0) queue_.reset();
  // In the serial order: the first analysis that failed ends what the serial run computed.
  for (const auto& j : jobs) {
    if (j->error || !j->ok) {
      history_.resize(j->history_index);
      have_previous_ = j->had_previous;
      previous_ = j->previous;
      // The serial run counted the response when the analysis returned a failure, not when it threw.
      responses_ = j->responses_before + (j->error ? 0 : 1);
      if (j->error) std::rethrow_exception(j->error);
      ConcurrentFailure f;
      f.history_index = j->history_index;
      f.failure = {"periodic response did not converge: " + j->r.failure, {}, j->theta_deg};
      for (const auto& h : j->r.history) f.failure.residual_history.push_back(h.norm);
      failed_ = PlantEvaluation{};
      failed_.theta_deg = j->theta_deg;
      failed_.mu = j->trim.mu;
      failed_.trim = j->trim;
      failed_.response_iterations = j->r.iterations;
      failed_.converged = false;
      failed_.diagnostics = f.failure;
      return f;
    }
    PlantEvaluation& e = history_[j->history_index];
    e.floquet = std::move(j->r.floquet);
    e.time_s += j->time_s;
  }
  return std::nullopt;
}

void NonlinearPlant::clear_history() {
  if (!jobs_.empty())
    throw std::logic_error("NonlinearPlant::clear_history with Floquet analyses pending (end_concurrent_floquet first)");
  history_.clear();
}

bool NonlinearPlant::full_floquet_due() const {
  return opt_.response.floquet && opt_.linearization == response::Linearization::full &&
         response::has_aerodynamic_states(modal_.model->options().aero);
}

// ---------------------------------------------------------------------------------------------

NonlinearPlant::NonlinearPlant(const response::ModelSource& rotor, const response::Controls& trimmed,
                               PlantOptions options)
    : rotor_(&rotor), case_(rotor.rotor_case()), trim_(trimmed), opt_(std::move(options)) {
  trim_.hhc = {};
  trim_.ibc.clear();
  trim_.hhc_frequency = control::default_hhc_frequency(case_.rotor.blades);
  build_models();
}

void NonlinearPlant::build_models() {
  // The hub loads use the stations and acceleration of the equations of motion, as `hhcsim response`
  // and the trim do (docs/hubloads.md: the 16-point rule of 5.45 breaks their equilibrium).
  modal_ = rotor_->model(trim_.theta0, opt_.model);
  have_previous_ = false;
}

void NonlinearPlant::set_trim(const response::Controls& trimmed) {
  trim_ = trimmed;
  trim_.hhc = {};
  trim_.ibc.clear();
  trim_.hhc_frequency = control::default_hhc_frequency(case_.rotor.blades);
  build_models();
}

bool NonlinearPlant::solve(const response::Controls& ctl, const Eigen::VectorXd& theta_deg, response::ResponseResult& r,
                           PlantFailure& failure, FloquetJob* deferred) {
  const response::FourierSeries* init = (opt_.warm_start && have_previous_) ? &previous_ : nullptr;
  const bool full = full_floquet_due();
  response::ResponseOptions ro = opt_.response;
  if (full) ro.floquet = false;  // replaced by the full linearization's below
  if (deferred) {
    deferred->ro = ro;
    deferred->ro.threads = 1;
    if (queue_ && !queue_->idle()) ro.threads = 1;  // the other threads run analyses
  }
  r = response::solve_periodic(*modal_.model, ctl, ro, modal_.labels, init, modal_.weights);
  if (full && !deferred) {  // (nothing when the response did not converge)
    response::AugmentedFloquet aug;
    response::full_floquet(*modal_.model, ctl, ro, modal_.labels, r, aug);
  }
  ++responses_;
  if (!r.converged) {
    failure = {"periodic response did not converge: " + r.failure, {}, theta_deg};
    for (const auto& h : r.history) failure.residual_history.push_back(h.norm);
    return false;
  }
  previous_ = r.y;
  have_previous_ = true;
  return true;
}

Eigen::VectorXd NonlinearPlant::physical_theta_deg(const Eigen::VectorXd& theta_deg) const {
  if (theta_deg.size() != opt_.inputs.size())
    throw std::invalid_argument("NonlinearPlant: theta has " + std::to_string(theta_deg.size()) + " entries, the inputs " +
                                std::to_string(opt_.inputs.size()));
  if (opt_.convention == HhcConvention::printed) return theta_deg;
  return theta_deg.cwiseProduct(opt_.inputs.report_convention_signs());
}

response::Controls NonlinearPlant::controls_at(const Eigen::VectorXd& physical_deg) const {
  response::Controls ctl = trim_;
  opt_.inputs.apply(physical_deg * kDeg, ctl.hhc, ctl.ibc);
  return ctl;
}

const PlantEvaluation& NonlinearPlant::evaluate(const Eigen::VectorXd& theta_deg) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto failed = [&](PlantFailure failure, int iterations) -> const PlantEvaluation& {
    failed_ = PlantEvaluation{};
    failed_.theta_deg = theta_deg;
    failed_.mu = trim_.mu;
    failed_.trim = trim_;
    failed_.response_iterations = iterations;
    failed_.converged = false;
    failed_.diagnostics = std::move(failure);
    failed_.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return failed_;
  };
  const Eigen::VectorXd physical = physical_theta_deg(theta_deg);
  if (opt_.retrim) {
    response::Controls trimmed;
    if (!opt_.retrim(controls_at(physical), trimmed))
      return failed({"re-trim with the commanded pitch inputs did not converge", {}, theta_deg}, 0);
    trimmed.hhc = {};
    trimmed.ibc.clear();
    trimmed.hhc_frequency = trim_.hhc_frequency;
    const bool moved = trimmed.theta0 != trim_.theta0;
    trim_ = trimmed;
    if (moved) build_models();  // modes at the new collective (cold start)
  }
  const response::Controls ctl = controls_at(physical);
  // Inside begin_concurrent_floquet with threads: the full linearization's analysis is queued.
  std::shared_ptr<FloquetJob> job;
  if (concurrent_depth_ > 0 && opt_.concurrent_floquet && opt_.response.threads > 1 && !opt_.retrim && full_floquet_due()) {
    job = std::make_shared<FloquetJob>();
    job->had_previous = have_previous_;
    job->previous = previous_;
    job->responses_before = responses_;
    job->trim = trim_;
  }
  response::ResponseResult r;
  PlantFailure failure;
  if (!solve(ctl, theta_deg, r, failure, job.get())) return failed(std::move(failure), r.iterations);
  PlantEvaluation e;
  e.theta_deg = theta_deg;
  e.loads = hubloads::compute_hub_loads(case_, *modal_.model, ctl, r);
  e.Z = measure_harmonics(e.loads, opt_.objective);
  e.floquet = r.floquet;
  e.response_iterations = r.iterations;
  e.mu = trim_.mu;
  e.trim = trim_;
  e.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (job) {
    job->modal = modal_;
    job->ctl = ctl;
    job->r = std::move(r);
    job->history_index = history_.size();
    job->theta_deg = theta_deg;
    if (!queue_) queue_ = std::make_unique<FloquetQueue>(opt_.response.threads);
    jobs_.push_back(job);
    queue_->push(std::move(job));
  }
  history_.push_back(std::move(e));
  return history_.back();
}

TransferResult NonlinearPlant::transfer_exact(const Eigen::VectorXd& theta_base_deg, double load_step_deg,
                                                          ExactTransferInfo* info, const response::SensitivityOptions& so) {
  if (!(load_step_deg > 0.0)) throw std::invalid_argument("transfer_exact: load step must be > 0");
  if (opt_.retrim) throw std::invalid_argument("transfer_exact: not with re-trim (the trim would move with each input)");
  using Clock = std::chrono::steady_clock;
  auto since = [](Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); };
  const int n = opt_.inputs.size();
  ExactTransferInfo local;
  ExactTransferInfo& inf = info ? *info : local;
  auto t0 = Clock::now();
  // Internally in the printed convention (the sensitivity inputs are those of Eqn 6.88); the
  // columns are converted at the end: T_user = T_printed C with C = dtheta_printed/dtheta_user.
  const Eigen::VectorXd base = physical_theta_deg(theta_base_deg);
  const response::Controls ctl = controls_at(base);
  response::ResponseResult r;
  TransferResult out;
  if (!solve(ctl, theta_base_deg, r, out.diagnostics)) {
    out.converged = false;
    return out;
  }
  out.Z_base = measure_harmonics(hubloads::compute_hub_loads(case_, *modal_.model, ctl, r), opt_.objective);
  inf.response_s = since(t0);
  inf.response_iterations = r.iterations;
  t0 = Clock::now();
  // d theta_G / d theta_k per degree: the HHC inputs of 6.92 as before; any other set from its
  // pitch, which is linear in theta (the unit vector's pitch is the derivative).
  std::vector<response::PitchDerivative> derivs;
  if (opt_.inputs.is_full_hhc()) {
    derivs = response::hhc_input_derivatives(trim_.hhc_frequency, kDeg);
  } else {
    for (int k = 0; k < n; ++k) {
      const Eigen::VectorXd unit = Eigen::VectorXd::Unit(n, k) * kDeg;
      derivs.push_back([inputs = opt_.inputs, unit, w = trim_.hhc_frequency](double psi) { return inputs.pitch(unit, w, psi); });
    }
  }
  const auto s = response::periodic_sensitivity(*modal_.model, ctl, r, derivs, opt_.response, so);
  inf.sensitivity_s = since(t0);
  inf.sensitivity_iterations = s.iterations;
  inf.sensitivity_history = s.history;
  if (!s.converged) {
    out.converged = false;
    out.diagnostics = {"HHC sensitivity did not converge: " + s.failure, s.history, theta_base_deg};
    return out;
  }
  t0 = Clock::now();
  out.T.resize(out.Z_base.size(), n);
  const double h = load_step_deg;
  for (int k = 0; k < n; ++k) {
    response::ResponseResult rp = r, rm = r;
    rp.y.c += h * s.dy[static_cast<std::size_t>(k)].c;
    rm.y.c -= h * s.dy[static_cast<std::size_t>(k)].c;
    Eigen::VectorXd tp = base, tm = base;
    tp(k) += h;
    tm(k) -= h;
    const Eigen::VectorXd Zp = measure_harmonics(hubloads::compute_hub_loads(case_, *modal_.model, controls_at(tp), rp), opt_.objective);
    const Eigen::VectorXd Zm = measure_harmonics(hubloads::compute_hub_loads(case_, *modal_.model, controls_at(tm), rm), opt_.objective);
    out.T.col(k) = (Zp - Zm) / (2.0 * h);
  }
  out.T = out.T * physical_theta_deg(Eigen::VectorXd::Ones(n)).asDiagonal();
  inf.loads_s = since(t0);
  return out;
}

// ---------------------------------------------------------------------------------------------

TransferResult transfer_matrix_exact(NonlinearPlant& plant, const Eigen::VectorXd& theta_base_deg,
                                     double load_step_deg, ExactTransferInfo* info) {
  return plant.transfer_exact(theta_base_deg, load_step_deg, info);
}

TransferResult transfer_matrix_increments(NonlinearPlant& plant, const Eigen::VectorXd& theta_base_deg,
                                          double step_deg, bool increments_floquet) {
  TransferResult out;
  const bool floquet = plant.options().response.floquet;
  int calls = 0;  // identify_by_perturbation evaluates the baseline first
  // With threads, the baseline's Floquet analysis runs beside the increments (each increment starts
  // from the previous converged response, so they run one after the other).
  ConcurrentFloquet concurrent(plant);
  try {
    const auto p = control::identify_by_perturbation(
        [&](const Eigen::VectorXd& th) {
          if (calls++ == 1 && !increments_floquet) plant.set_floquet(false);
          return measure_or_unwind(plant, th);
        },
        theta_base_deg, step_deg);
    out.T = p.T;
    out.Z_base = p.Z_base;
  } catch (const Failed& f) {
    out.converged = false;
    out.diagnostics = f.f;
  }
  plant.set_floquet(floquet);
  if (auto f = concurrent.end()) {  // (the serial run stopped at that evaluation)
    out = TransferResult{};
    out.converged = false;
    out.diagnostics = f->failure;
  }
  return out;
}

TransferResult transfer_matrix_central(NonlinearPlant& plant, const Eigen::VectorXd& theta_base_deg, double h_deg) {
  if (!(h_deg > 0.0)) throw std::invalid_argument("transfer_matrix_central: h must be > 0");
  TransferResult r;
  ConcurrentFloquet concurrent(plant);  // the analyses beside the next responses (threads > 1)
  try {
    r.Z_base = measure_or_unwind(plant, theta_base_deg);
    r.T.resize(r.Z_base.size(), theta_base_deg.size());
    for (Eigen::Index k = 0; k < theta_base_deg.size(); ++k) {
      Eigen::VectorXd tp = theta_base_deg, tm = theta_base_deg;
      tp(k) += h_deg;
      tm(k) -= h_deg;
      const Eigen::VectorXd Zp = measure_or_unwind(plant, tp);
      const Eigen::VectorXd Zm = measure_or_unwind(plant, tm);
      r.T.col(k) = (Zp - Zm) / (2.0 * h_deg);
    }
  } catch (const Failed& f) {
    r.converged = false;
    r.diagnostics = f.f;
  }
  if (auto f = concurrent.end()) {  // (the serial run stopped at that evaluation)
    r.converged = false;
    r.diagnostics = f->failure;
  }
  return r;
}

Eigen::VectorXd channel_input(int channel, double amp_deg, double phase_deg) {
  if (channel < 0 || channel > 2) throw std::invalid_argument("channel_input: channel must be 0, 1 or 2");
  Eigen::VectorXd th = Eigen::VectorXd::Zero(6);
  th(2 * channel) = amp_deg * std::cos(phase_deg * kDeg);       // sine component
  th(2 * channel + 1) = -amp_deg * std::sin(phase_deg * kDeg);  // cosine component
  return th;
}

PhaseSweep phase_sweep(NonlinearPlant& plant, int channel, double amp_deg, const std::vector<double>& phases_deg) {
  PhaseSweep out;
  std::vector<std::size_t> index;  // history() index of each point
  ConcurrentFloquet concurrent(plant);
  for (double ph : phases_deg) {
    const PlantEvaluation& e = plant.evaluate(channel_input(channel, amp_deg, ph));
    if (!e.converged) {
      out.converged = false;
      out.diagnostics = e.diagnostics;
      break;
    }
    out.points.push_back({ph, e});
    index.push_back(plant.history().size() - 1);
  }
  const auto f = concurrent.end();
  out.points.resize(patch_copies(plant, index, f, [&](std::size_t i) -> PlantEvaluation& { return out.points[i].eval; }));
  if (f) {
    out.converged = false;
    out.diagnostics = f->failure;
  }
  return out;
}

AmplitudeSweep amplitude_sweep(NonlinearPlant& plant, int component, const std::vector<double>& amplitudes_deg) {
  if (component < 0 || component > 5) throw std::invalid_argument("amplitude_sweep: component must be 0..5");
  AmplitudeSweep out;
  std::vector<std::size_t> index;  // history() index of each point
  ConcurrentFloquet concurrent(plant);
  for (double a : amplitudes_deg) {
    Eigen::VectorXd th = Eigen::VectorXd::Zero(6);
    th(component) = a;
    const PlantEvaluation& e = plant.evaluate(th);
    if (!e.converged) {
      out.converged = false;
      out.diagnostics = e.diagnostics;
      break;
    }
    out.points.push_back(e);
    index.push_back(plant.history().size() - 1);
  }
  const auto f = concurrent.end();
  out.points.resize(patch_copies(plant, index, f, [&](std::size_t i) -> PlantEvaluation& { return out.points[i]; }));
  if (f) {
    out.converged = false;
    out.diagnostics = f->failure;
  }
  return out;
}

// ---------------------------------------------------------------------------------------------

ControllerKind parse_controller(const std::string& s) {
  if (s == "fixed-gain") return ControllerKind::fixed_gain;
  if (s == "deterministic") return ControllerKind::deterministic;
  if (s == "cautious") return ControllerKind::cautious;
  if (s == "dual") return ControllerKind::dual;
  if (s == "lms") return ControllerKind::lms;
  throw InputError("(command line)", "--controller", "fixed-gain | deterministic | cautious | dual | lms, got '" + s + "'");
}

const char* to_string(ControllerKind k) {
  switch (k) {
    case ControllerKind::fixed_gain: return "fixed-gain";
    case ControllerKind::deterministic: return "deterministic";
    case ControllerKind::cautious: return "cautious";
    case ControllerKind::dual: return "dual";
    case ControllerKind::lms: return "lms";
  }
  return "?";
}

ControlSetup make_control(const ClosedLoopOptions& o, const Eigen::VectorXd& Z0, const Eigen::MatrixXd& T0) {
  const int m = static_cast<int>(T0.rows()), n = static_cast<int>(T0.cols());
  const control::Weights w = control::Weights::vibration_only(m, n);  // section 9.3
  ControlSetup s;
  switch (o.controller) {
    case ControllerKind::fixed_gain:
      // Section 9.2: no identification, T frozen at the baseline.
      s.identifier = std::make_unique<control::NoIdentification>(control::Estimate::known(control::Model::kLocal, Z0, T0));
      s.controller = std::make_unique<control::FixedGainController>(T0, w);
      break;
    case ControllerKind::lms:
      s.identifier = std::make_unique<control::LmsIdentifier>(control::pseudo_inverse(T0),
                                                               control::LmsOptions{o.lms_Ks, {}, false, 1e-12});
      s.controller = std::make_unique<control::LmsInverseController>(1.0);
      break;
    default: {
      // Controller 1 (local, Kalman case 1: T identified) or 4 (global, case 4: Z0 and T).
      const control::KalmanCase kc =
          o.mode == control::Model::kLocal ? control::KalmanCase::kLocalT : control::KalmanCase::kGlobalZ0T;
      s.identifier = std::make_unique<control::KalmanIdentifier>(kc, control::CovarianceForm::kPerRow, o.noise, Z0, T0);
      control::MinVarianceOptions mo;
      mo.model = o.mode;
      mo.caution = o.controller == ControllerKind::deterministic ? control::Caution::kDeterministic
                   : o.controller == ControllerKind::cautious    ? control::Caution::kCautious
                                                                 : control::Caution::kDual;
      mo.lambda = o.lambda;
      mo.R = o.noise.V;
      mo.weights = w;
      s.controller = std::make_unique<control::MinVarianceController>(mo);
    }
  }
  if (o.relaxation != 1.0) s.controller = std::make_unique<control::RelaxedController>(std::move(s.controller), o.relaxation);
  return s;
}

namespace {

control::LoopOptions loop_options(const ClosedLoopOptions& o, int m, int n) {
  control::LoopOptions lo;
  lo.cost_weights = control::Weights::vibration_only(m, n);
  if (o.max_amplitude_deg > 0.0)
    lo.limit = control::AmplitudeLimit{o.max_amplitude_deg, control::AmplitudeLimit::Mode::kScaleChannel};
  return lo;
}

// A plant callback that answers the first call at `cached_theta` from a known evaluation (the
// baseline already computed for the increments, history()[cached_index]) and records every
// evaluation in order, with its index in the plant's history().
struct RecordingPlant {
  NonlinearPlant* plant;
  std::vector<PlantEvaluation>* out;
  std::vector<std::size_t>* index;
  const PlantEvaluation* cached = nullptr;
  std::size_t cached_index = 0;
  Eigen::VectorXd operator()(const Eigen::VectorXd& theta) {
    if (cached && theta == cached->theta_deg) {
      out->push_back(*cached);
      index->push_back(cached_index);
      cached = nullptr;
      return out->back().Z;
    }
    cached = nullptr;
    const PlantEvaluation& e = plant->evaluate(theta);
    if (!e.converged) throw Failed{e.diagnostics};
    out->push_back(e);
    index->push_back(plant->history().size() - 1);
    return out->back().Z;
  }
};

}  // namespace

double report_noise_scale(const Eigen::MatrixXd& T, response::AeroModel aero) {
  if (T.rows() < 6 || T.cols() != 6 || !T.allFinite())
    throw std::invalid_argument("report_noise_scale: T must be finite with at least 6 rows and 6 columns");
  constexpr double kTable81 = 0.7131245790742178;  // ||Table 8.1||_F, quasisteady
  constexpr double kTable82 = 0.674172975139274;   // ||Table 8.2||_F, unsteady
  const double k = T.topRows(6).norm() / (aero == response::AeroModel::quasisteady ? kTable81 : kTable82);
  if (!(k > 0.0)) throw std::invalid_argument("report_noise_scale: T is zero");
  return k * k;
}

ClosedLoopResult run_closed_loop(NonlinearPlant& plant, const ClosedLoopOptions& o, const Eigen::MatrixXd* T_initial) {
  ClosedLoopResult res;
  plant.clear_history();
  const int n = plant.options().inputs.size();
  if (o.max_amplitude_deg > 0.0 && !plant.options().inputs.is_full_hhc())
    throw std::invalid_argument("run_closed_loop: the amplitude limit applies to the six HHC inputs of 6.92 only");
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
  PlantEvaluation baseline;
  const auto fail = [&res](const PlantFailure& f) {
    res.converged = false;
    res.diagnostics = f;
    return std::move(res);
  };
  // With threads, each iterate's Floquet analysis (reported, never fed back: the next command
  // depends on Z alone and the next response starts from this one's y) runs beside the next
  // responses; the copies in res.evaluations receive the exponents at the end.
  ConcurrentFloquet concurrent(plant);
  if (T_initial) {
    res.T_initial = *T_initial;
    baseline = plant.evaluate(zero);
    if (!baseline.converged) return fail(baseline.diagnostics);
    res.Z_baseline = baseline.Z;
  } else {
    // The increments' exponents are not reported (the baseline's are: it is evaluation 0).
    const auto p = transfer_matrix_increments(plant, zero, 1.0 / 3.0, false);
    if (!p.converged) return fail(p.diagnostics);
    res.T_initial = p.T;
    res.Z_baseline = p.Z_base;
    baseline = plant.history()[0];
    res.increments.assign(plant.history().begin() + 1, plant.history().end());
  }
  ClosedLoopOptions oo = o;
  if (o.noise_in_report_units) {
    res.noise_scale = report_noise_scale(res.T_initial, plant.options().model.aero);
    oo.noise = o.noise.scaled(res.noise_scale);
  }
  res.T_hat = res.T_initial;
  if (o.t_hat_rotation_deg != 0.0 || o.t_hat_gain != 1.0)
    res.T_hat = control::rotate_transfer_inputs(res.T_initial, o.t_hat_rotation_deg * kDeg, o.t_hat_gain);
  res.setup = make_control(oo, res.Z_baseline, res.T_hat);
  control::HhcLoop loop(*res.setup.identifier, *res.setup.controller,
                        loop_options(o, static_cast<int>(res.T_initial.rows()), n));
  std::vector<std::size_t> index;
  RecordingPlant rp{&plant, &res.evaluations, &index, &baseline, 0};  // the baseline is history()[0]
  std::optional<PlantFailure> loop_failure;
  try {
    res.records = loop.run(std::ref(rp), zero, o.iterations);
  } catch (const Failed& f) {
    loop_failure = f.f;
  }
  const auto f = concurrent.end();
  if (f && T_initial && f->history_index == 0) {  // the baseline: the serial run stopped before the loop
    ClosedLoopResult early;
    early.T_initial = *T_initial;
    early.converged = false;
    early.diagnostics = f->failure;
    return early;
  }
  res.evaluations.resize(patch_copies(plant, index, f, [&](std::size_t i) -> PlantEvaluation& { return res.evaluations[i]; }));
  if (f) {  // an iterate: the serial loop stopped there (res.setup has run further: not meaningful)
    res.records.clear();
    return fail(f->failure);
  }
  if (loop_failure) return fail(*loop_failure);
  return res;
}

ContinuedLoop continue_loop(NonlinearPlant& plant, ControlSetup& setup, const Eigen::VectorXd& theta_deg,
                            int iterations, std::vector<PlantEvaluation>* evaluations) {
  std::vector<PlantEvaluation> local;
  std::vector<PlantEvaluation>* out = evaluations ? evaluations : &local;
  ClosedLoopOptions dummy;
  control::HhcLoop loop(*setup.identifier, *setup.controller,
                        loop_options(dummy, measurement_size(plant.options().objective), plant.options().inputs.size()));
  const std::size_t start = out->size();
  std::vector<std::size_t> index;
  RecordingPlant rp{&plant, out, &index, nullptr, 0};
  ContinuedLoop c;
  ConcurrentFloquet concurrent(plant);  // as in run_closed_loop
  try {
    c.records = loop.run(std::ref(rp), theta_deg, iterations);
  } catch (const Failed& f) {
    c.converged = false;
    c.diagnostics = f.f;
  }
  const auto f = concurrent.end();
  out->resize(start + patch_copies(plant, index, f, [&](std::size_t i) -> PlantEvaluation& { return (*out)[start + i]; }));
  if (f) {
    c.records.clear();
    c.converged = false;
    c.diagnostics = f->failure;
  }
  return c;
}

}  // namespace hhc::hhcloop
