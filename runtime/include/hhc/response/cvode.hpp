// The one owner of a SUNDIALS CVODE integration (every CVODE use of runtime/ goes through it).
//
// AdamsIntegrator owns the SUNContext, the serial N_Vector of the state, the CVODE memory and the
// fixed-point nonlinear solver, and frees them in its destructor (also when an exception leaves the
// integration). It integrates z' = f(t, z) with CVODE's Adams-Moulton method and fixed-point
// iteration: the transition-matrix and sensitivity integrations of response/ are not stiff, so no
// matrix and no linear solver are created (docs/response.md section 4). Every setup call's return
// code is checked: a failure throws CvodeError naming the function and CVODE's flag
// (CVodeGetReturnFlagName). A failed time step is not an exception but a CvodeStep with the flag,
// so that the caller reports a non-converged result. SUNDIALS types stay out of this header.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>

namespace hhc::response {

// The name of a CVODE return flag ("CV_CONV_FAILURE"), from CVodeGetReturnFlagName.
std::string cvode_flag_name(int flag);

// A CVODE setup call that failed (out of memory, an illegal input): the function and CVODE's flag.
class CvodeError : public std::runtime_error {
 public:
  CvodeError(const std::string& function, int flag);
  const std::string& function() const { return function_; }
  int flag() const { return flag_; }
  const std::string& flag_name() const { return flag_name_; }

 private:
  std::string function_;
  int flag_;
  std::string flag_name_;
};

// The outcome of one CVode call: ok() when CVODE reached tout (flag >= 0), else CVODE's flag.
struct CvodeStep {
  int flag = 0;
  std::string flag_name;  // e.g. "CV_TOO_MUCH_WORK"
  bool ok() const { return flag >= 0; }
  std::string describe() const { return flag_name + " (flag " + std::to_string(flag) + ")"; }
};

class AdamsIntegrator {
 public:
  // f(t, z, zdot, user), z and zdot of length size(): return 0 on success, > 0 for a recoverable
  // failure (CVODE retries with a smaller step), < 0 for an unrecoverable one. An exception thrown
  // by f stops the integration (f returns an unrecoverable failure to CVODE) and advance() rethrows it.
  using Rhs = int (*)(double t, const double* z, double* zdot, void* user);

  // SUNContext_Create, N_VNew_Serial(size), CVodeCreate(CV_ADAMS), SUNNonlinSol_FixedPoint(m = 0).
  AdamsIntegrator(long size, Rhs f, void* user);
  ~AdamsIntegrator();
  AdamsIntegrator(const AdamsIntegrator&) = delete;
  AdamsIntegrator& operator=(const AdamsIntegrator&) = delete;

  long size() const;
  // The state vector's storage (length size()): set it before init() / reinit(), read it after advance().
  double* state();
  // CVodeInit(f, t0, state), CVodeSetUserData, CVodeSetNonlinearSolver, CVodeSetMaxNumSteps(max_steps).
  void init(double t0, long max_steps);
  // CVodeReInit(t0, state): restart from the current contents of state().
  void reinit(double t0);
  // CVodeSStolerances(rtol, atol).
  void set_tolerances(double rtol, double atol);
  // CVode(tout, state, &t, CV_NORMAL); *t receives the time reached.
  CvodeStep advance(double tout, double* t);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hhc::response
