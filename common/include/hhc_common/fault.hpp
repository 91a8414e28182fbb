// Deterministic fault injection for the tests (docs/robustness.md, "Fault injection"). Off unless
// the environment variable HHC_TEST_FAULT is set, to one of
//   write:N          the Nth checked write (1-based; each file write and the final stdout flush count)
//                    fails as if the device were full (ENOSPC);
//   signal:POINT     SIGTERM is raised the first time the named point is reached;
//   signal:POINT:N   ... the Nth time it is reached;
//   jacobian:KERNEL  hhc-verify jacobians perturbs the largest entry of KERNEL's analytic Jacobian by
//                    a relative 1e-4 (a wrong derivative the check must catch).
// Points: "write" (a temporary file is half written), "regenerate" (hhc-derive has written its
// first temporary file into the output folder), "plot" (hhcsim run's plotter child is running),
// "study" (hhcsim run between two studies, after some result files are written).
// No timing is involved: the same variable always fails the same operation. Thread-safe (the counts
// are shared; with hhcsim run --jobs the "study" point and the writes stay on the main thread).
#pragma once

namespace hhc::fault {

// True if this checked write is the one HHC_TEST_FAULT=write:N names (counts every call).
bool fail_this_write();

// Raise SIGTERM here if HHC_TEST_FAULT=signal:POINT[:N] names this point (and this is the Nth visit).
void point(const char* name);

// The text after "KIND:" when HHC_TEST_FAULT starts with it (e.g. argument("jacobian") -> kernel
// name), else an empty string.
const char* argument(const char* kind);

}  // namespace hhc::fault
