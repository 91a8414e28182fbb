# hhcsim solver failures (docs/contracts.md: exit 3, `converged: false`, a `diagnostics` object, never
# the result keys) and a converged but unstable periodic solution (exit 0, `stable: false`, a warning).
# Gaps filled here; already covered elsewhere: response --max-iterations 2 --json and the full trim of
# an impossible weight (response_cli.cmake), hhc --tolerance 1e-30 (hhc_cli.cmake), the flap trim's
# singular Jacobian in the library (test_trim_flap.cpp), singular T in the controllers
# (test_control_controllers.cpp, test_failures.cpp).
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
set(SOFT ${CASES}/soft_inplane.toml)
set(CTRL --theta0-deg 8 --theta1s-deg -5 --theta1c-deg 1.5 --lambda 0.02)

# Runs hhcsim; sets rc, out, err in the caller.
macro(sim)
  execute_process(COMMAND ${HHCSIM} ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
endmacro()
# A non-converged outcome: exit 3, JSON converged false, diagnostics.failure matching `failure_re`,
# none of the result keys at the top level, stderr matching `stderr_re`.
function(expect_not_converged label failure_re stderr_re)
  if(NOT rc EQUAL 3)
    message(FATAL_ERROR "${label}: expected exit 3, got ${rc}: ${err}")
  endif()
  string(JSON conv ERROR_VARIABLE e GET "${out}" converged)
  if(e OR NOT conv STREQUAL "OFF")
    message(FATAL_ERROR "${label}: stdout JSON must hold converged false (${e}): ${out}")
  endif()
  string(JSON fail ERROR_VARIABLE e GET "${out}" diagnostics failure)
  if(e OR NOT fail MATCHES "${failure_re}")
    message(FATAL_ERROR "${label}: diagnostics.failure '${fail}' does not match '${failure_re}' ${e}")
  endif()
  string(JSON lab ERROR_VARIABLE e GET "${out}" diagnostics last_iterate label)
  if(e OR NOT lab MATCHES "NOT")
    message(FATAL_ERROR "${label}: diagnostics.last_iterate must be labelled as not a solution: ${lab} ${e}")
  endif()
  foreach(key ${ARGN})
    string(JSON v ERROR_VARIABLE e GET "${out}" ${key})
    if(NOT e)
      message(FATAL_ERROR "${label}: result key '${key}' present although not converged")
    endif()
  endforeach()
  if(NOT err MATCHES "${stderr_re}")
    message(FATAL_ERROR "${label}: stderr does not say what failed ('${stderr_re}'): ${err}")
  endif()
endfunction()

# (a) Periodic response that cannot converge: an impossible tolerance (1e-30, far below round-off)
#     within 4 iterations, text mode (no --json): no "response: ... converged" line, no Floquet table.
sim(response ${SOFT} --mu 0.3 ${CTRL} --aero quasisteady --tolerance 1e-30 --max-iterations 4)
expect_not_converged("response, impossible tolerance" "no convergence in 4 iterations" "did not converge: no convergence"
  floquet hub_loads CT CP iterations generalized_coordinates stable)
if(out MATCHES "response: mu" OR out MATCHES "converged \\(" OR out MATCHES "mode [0-9] \\(")
  message(FATAL_ERROR "non-converged response printed a result as if converged: ${out}")
endif()
string(JSON nh LENGTH "${out}" diagnostics residual_history)
if(NOT nh EQUAL 4)
  message(FATAL_ERROR "diagnostics.residual_history has ${nh} entries, expected 4")
endif()

# (b) A converged but UNSTABLE periodic solution: the stiff-in-plane blade at mu = 0.4 with
#     quasisteady aerodynamics (flap trim) has its second lag mode (8.67/rev) at real part +0.096
#     (docs/validation.md, "Stability, quasisteady vs unsteady"). Exit 0, converged true, stable false,
#     floquet_max_real > 0, a warning on stderr, "UNSTABLE" in the text output.
sim(response ${CASES}/stiff_inplane.toml --mu 0.4 --aero quasisteady --trim flap --json)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "unstable response: expected exit 0 (converged), got ${rc}: ${err}")
endif()
string(JSON conv GET "${out}" converged)
string(JSON stable ERROR_VARIABLE e GET "${out}" stable)
string(JSON mr ERROR_VARIABLE e2 GET "${out}" floquet_max_real)
if(NOT conv STREQUAL "ON" OR e OR e2 OR NOT stable STREQUAL "OFF" OR NOT mr GREATER 0.05)
  message(FATAL_ERROR "unstable response: converged ${conv}, stable '${stable}' ${e}, floquet_max_real '${mr}' ${e2}")
endif()
string(JSON nf LENGTH "${out}" floquet)
set(found OFF)
math(EXPR last "${nf} - 1")
foreach(k RANGE ${last})
  string(JSON re GET "${out}" floquet ${k} real)
  string(JSON dom GET "${out}" floquet ${k} dominant)
  if(re GREATER 0.05 AND dom STREQUAL "lag")
    set(found ON)
  endif()
endforeach()
if(NOT found)
  message(FATAL_ERROR "unstable response: no lag exponent with real part > 0.05 in floquet[]")
endif()
if(NOT err MATCHES "converged but UNSTABLE")
  message(FATAL_ERROR "unstable response: no warning on stderr: ${err}")
endif()
sim(response ${CASES}/stiff_inplane.toml --mu 0.4 --aero quasisteady --trim flap)
if(NOT rc EQUAL 0 OR NOT out MATCHES "UNSTABLE: largest Floquet real part \\+0\\.")
  message(FATAL_ERROR "unstable response, text mode: exit ${rc}, no UNSTABLE line: ${out}")
endif()
# ... and a stable one says stable (soft-in-plane, the given controls, quasisteady).
sim(response ${SOFT} --mu 0.3 ${CTRL} --aero quasisteady --json)
string(JSON stable ERROR_VARIABLE e GET "${out}" stable)
string(JSON mr ERROR_VARIABLE e2 GET "${out}" floquet_max_real)
if(NOT rc EQUAL 0 OR e OR NOT stable STREQUAL "ON" OR e2 OR NOT mr LESS 0 OR err MATCHES "UNSTABLE")
  message(FATAL_ERROR "stable response: exit ${rc}, stable '${stable}' ${e}, floquet_max_real '${mr}': ${err}")
endif()

# (c) Singular and impossible trims.
# Articulated blade with zero hinge offset: no hub moment, so the flap trim's moment equations do not
# depend on the cyclic and its Jacobian is singular (rank 4 of 5).
file(READ ${CASES}/articulated_offset5.toml text)
string(REGEX REPLACE "\nroot_offset = 0\\.05[^\n]*" "\nroot_offset = 0.0" text "${text}")
if(NOT text MATCHES "\nroot_offset = 0\\.0\n")
  message(FATAL_ERROR "could not set root_offset = 0 in articulated_offset5.toml")
endif()
file(WRITE ${WORK}/articulated_zero_offset.toml "${text}")
sim(trim ${WORK}/articulated_zero_offset.toml --mu 0.3 --method flap --json)
expect_not_converged("flap trim, zero hinge offset" "trim Jacobian singular.*rank 4 of 5" "trim did not converge: trim Jacobian singular"
  theta0_deg theta1s_deg theta1c_deg lambda alpha_deg residual_norm)
# Impossible weight coefficient (5, a thousand times the report's 0.005) with the flap trim: the flap
# response's fixed point diverges. Regression: this used to be exit 1 ("error: flap trim: ...").
file(READ ${SOFT} text)
string(REPLACE "weight_coefficient = 0.005" "weight_coefficient = 5.0" text "${text}")
file(WRITE ${WORK}/heavy.toml "${text}")
sim(trim ${WORK}/heavy.toml --mu 0.3 --method flap --json)
expect_not_converged("flap trim, impossible weight" "fixed point on U not converged" "trim did not converge"
  theta0_deg theta1s_deg theta1c_deg lambda alpha_deg residual_norm)
# The same through `hhcsim response` (trim first): diagnostics at stage trim, no response computed.
sim(response ${WORK}/heavy.toml --mu 0.3 --trim flap --aero quasisteady --json)
expect_not_converged("response after an impossible flap trim" "fixed point" "trim did not converge"
  floquet hub_loads CT controls stable)
string(JSON stage GET "${out}" diagnostics stage)
if(NOT stage STREQUAL "trim")
  message(FATAL_ERROR "response after an impossible trim: diagnostics.stage is '${stage}', expected trim")
endif()
message(STATUS "failures_cli: non-convergence, instability, singular and impossible trims all reported")
