#include "hhc/response/cvode.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <cstdlib>
#include <exception>

namespace hhc::response {

std::string cvode_flag_name(int flag) {
  char* name = CVodeGetReturnFlagName(flag);  // malloc'ed by CVODE
  if (name == nullptr) return "flag " + std::to_string(flag);
  std::string s(name);
  std::free(name);
  return s;
}

CvodeError::CvodeError(const std::string& function, int flag)
    : std::runtime_error("CVODE: " + function + " failed: " + cvode_flag_name(flag) + " (flag " +
                         std::to_string(flag) + ")"),
      function_(function),
      flag_(flag),
      flag_name_(cvode_flag_name(flag)) {}

struct AdamsIntegrator::Impl {
  long n = 0;
  Rhs f = nullptr;
  void* user = nullptr;
  SUNContext ctx = nullptr;
  N_Vector z = nullptr;
  void* cvode = nullptr;
  SUNNonlinearSolver nls = nullptr;
  std::exception_ptr error;  // an exception thrown by f, rethrown by advance()

  // CVODE's right-hand side: the user's f on the vectors' storage.
  static int rhs(sunrealtype t, N_Vector Z, N_Vector Zd, void* self) {
    auto* im = static_cast<Impl*>(self);
    try {
      return im->f(t, N_VGetArrayPointer(Z), N_VGetArrayPointer(Zd), im->user);
    } catch (...) {
      im->error = std::current_exception();
      return -1;  // unrecoverable: CVode returns CV_RHSFUNC_FAIL
    }
  }

  ~Impl() {
    if (cvode) CVodeFree(&cvode);
    if (nls) SUNNonlinSolFree(nls);
    if (z) N_VDestroy(z);
    if (ctx) SUNContext_Free(&ctx);
  }
};

namespace {
void check(int flag, const char* function) {
  if (flag != CV_SUCCESS) throw CvodeError(function, flag);
}
}  // namespace

AdamsIntegrator::AdamsIntegrator(long size, Rhs f, void* user) : impl_(std::make_unique<Impl>()) {
  Impl& im = *impl_;
  im.n = size;
  im.f = f;
  im.user = user;
  if (SUNContext_Create(nullptr, &im.ctx) != 0) throw CvodeError("SUNContext_Create", CV_MEM_FAIL);
  im.z = N_VNew_Serial(static_cast<sunindextype>(size), im.ctx);
  if (im.z == nullptr) throw CvodeError("N_VNew_Serial", CV_MEM_FAIL);
  im.cvode = CVodeCreate(CV_ADAMS, im.ctx);
  if (im.cvode == nullptr) throw CvodeError("CVodeCreate", CV_MEM_FAIL);
  im.nls = SUNNonlinSol_FixedPoint(im.z, 0, im.ctx);
  if (im.nls == nullptr) throw CvodeError("SUNNonlinSol_FixedPoint", CV_MEM_FAIL);
}

AdamsIntegrator::~AdamsIntegrator() = default;

long AdamsIntegrator::size() const { return impl_->n; }

double* AdamsIntegrator::state() { return N_VGetArrayPointer(impl_->z); }

void AdamsIntegrator::init(double t0, long max_steps) {
  Impl& im = *impl_;
  check(CVodeInit(im.cvode, &Impl::rhs, t0, im.z), "CVodeInit");
  check(CVodeSetUserData(im.cvode, &im), "CVodeSetUserData");
  check(CVodeSetNonlinearSolver(im.cvode, im.nls), "CVodeSetNonlinearSolver");
  check(CVodeSetMaxNumSteps(im.cvode, max_steps), "CVodeSetMaxNumSteps");
}

void AdamsIntegrator::reinit(double t0) { check(CVodeReInit(impl_->cvode, t0, impl_->z), "CVodeReInit"); }

void AdamsIntegrator::set_tolerances(double rtol, double atol) {
  check(CVodeSStolerances(impl_->cvode, rtol, atol), "CVodeSStolerances");
}

CvodeStep AdamsIntegrator::advance(double tout, double* t) {
  Impl& im = *impl_;
  sunrealtype reached = 0;
  CvodeStep s;
  s.flag = CVode(im.cvode, tout, im.z, &reached, CV_NORMAL);
  if (t) *t = reached;
  if (im.error) {
    std::exception_ptr e = im.error;
    im.error = nullptr;
    std::rethrow_exception(e);
  }
  if (s.flag < 0) s.flag_name = cvode_flag_name(s.flag);
  return s;
}

}  // namespace hhc::response
