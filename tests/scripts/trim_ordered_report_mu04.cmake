# The report's ordered aerodynamic loads at mu 0.4 (docs/ordering.md 6.4, docs/trim.md): the trim of
# the reported model converges from momentum theory (the reduced model's Powell trim that failed
# here before the trim converged the reported model, issue 14, needed continuation in mu). Exit 0,
# converged, and the trim of docs/ordering.md 6.4 (theta0 15.390 deg, alpha 12.501 deg, within
# 0.01 deg: the trim tolerance of 1e-6 on the residuals moves them by ~1e-5 deg; 0.01 deg still
# tells this trim from the reduced model's, 0.1 deg away).
execute_process(COMMAND ${HHCSIM} response ${CASE} --mu 0.4 --loads ordered-report --aero quasisteady --json
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "expected exit 0, got ${rc}: ${err}")
endif()
string(JSON conv GET "${out}" converged)
string(JSON tconv GET "${out}" trim converged)
string(JSON th0 GET "${out}" trim theta0_deg)
string(JSON al GET "${out}" trim alpha_deg)
foreach(c "${conv}" "${tconv}")
  if(NOT c STREQUAL "ON" AND NOT c STREQUAL "true")
    message(FATAL_ERROR "not converged: response ${conv}, trim ${tconv}")
  endif()
endforeach()
include(${CMAKE_CURRENT_LIST_DIR}/trim_values.cmake)
expect_trim_values("${th0}" 15.390 "${al}" 12.501)
message(STATUS "ordered-report mu 0.4 trimmed from momentum theory: theta0 ${th0}, alpha ${al}")
