# Continuation in mu of the full trim (docs/trim.md "Continuation in mu", docs/ordering.md 6.4): the
# report's ordered aerodynamic loads with implicit inertia loads (aero-ordered-report), quasisteady,
# soft-in-plane rotor, mu 0.4: the trim from momentum theory finds no descent; continuation trims
# mu 0.25, 0.3, 0.35, 0.4. Exit 0, both points converged, continuation_mu listed for the second
# only (the implicit trim converges from momentum theory: unchanged), and its trim of
# docs/ordering.md 6.4 (theta0 15.127 deg, alpha 12.127 deg, within 0.01 deg: the trim tolerance of
# 1e-6 on the residuals moves them by ~1e-5 deg).
execute_process(COMMAND ${VERIFY} formulations ${CASE} --mu 0.4 --aero quasisteady
  --formulations implicit aero-ordered-report --json
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "expected exit 0, got ${rc}: ${err}")
endif()
string(JSON f0 GET "${out}" points 0 formulation)
string(JSON f1 GET "${out}" points 1 formulation)
string(JSON c1 GET "${out}" points 1 converged)
if(NOT f0 STREQUAL "implicit" OR NOT f1 STREQUAL "aero-ordered-report" OR NOT c1 STREQUAL "ON")
  message(FATAL_ERROR "points: ${f0}, ${f1} (converged ${c1})")
endif()
string(JSON none ERROR_VARIABLE no_cont GET "${out}" points 0 trim continuation_mu)
if(NOT no_cont)
  message(FATAL_ERROR "the implicit trim converges from momentum theory, yet continuation_mu is ${none}")
endif()
string(JSON cmu GET "${out}" points 1 trim continuation_mu)
string(JSON n LENGTH "${out}" points 1 trim continuation_mu)
string(JSON last GET "${out}" points 1 trim continuation_mu 3)
# The last is mu itself (0.4, printed by CMake to 17 digits).
if(NOT n EQUAL 4 OR NOT last MATCHES "^0\\.4(0000000000000*[0-9]?)?$")
  message(FATAL_ERROR "continuation_mu ${cmu}: expected [0.25, 0.3, 0.35, 0.4]")
endif()
string(JSON th0 GET "${out}" points 1 trim theta0_deg)
string(JSON al GET "${out}" points 1 trim alpha_deg)
include(${CMAKE_CURRENT_LIST_DIR}/trim_values.cmake)
expect_trim_values("${th0}" 15.127 "${al}" 12.127)
message(STATUS "aero-ordered-report mu 0.4 trimmed by continuation in mu ${cmu}: theta0 ${th0}, alpha ${al}")
