# The Newton trim with the harmonic-balance sensitivity from the command line (docs/trim.md, "Trim
# algorithms"): selected by --solver harmonic-balance and named in the JSON (trim.algorithm);
# `hhcsim response` checks the trim equations with its own loads (trim.reported_residuals); a trim
# that cannot be reached still exits 3 with converged false; the default solver keeps the
# accelerator + Broyden trim.
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
# 1. hhcsim trim --solver harmonic-balance: exit 0, newton-hb, converged, Newton iterations given.
execute_process(COMMAND ${HHCSIM} trim ${CASE} --mu 0.3 --solver harmonic-balance --json
  RESULT_VARIABLE rc OUTPUT_VARIABLE t ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "trim --solver harmonic-balance failed (${rc}): ${err}")
endif()
string(JSON alg GET "${t}" algorithm)
string(JSON conv GET "${t}" converged)
string(JSON its GET "${t}" newton_iterations)
if(NOT alg STREQUAL "newton-hb" OR NOT conv STREQUAL "ON" OR its LESS 1 OR its GREATER 5)
  message(FATAL_ERROR "trim: algorithm ${alg}, converged ${conv}, Newton iterations ${its}")
endif()
# 2. hhcsim response --solver harmonic-balance (unsteady): the trim equations hold with the reported loads.
execute_process(COMMAND ${HHCSIM} response ${CASE} --mu 0.3 --solver harmonic-balance --json
  RESULT_VARIABLE rc OUTPUT_VARIABLE r ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "response --solver harmonic-balance failed (${rc}): ${err}")
endif()
string(JSON alg GET "${r}" trim algorithm)
string(JSON mx GET "${r}" trim reported_residuals max_abs)
if(NOT alg STREQUAL "newton-hb" OR NOT mx LESS 1e-6)
  message(FATAL_ERROR "response: trim algorithm ${alg}, reported residual ${mx}")
endif()
# 3. The default solver: the accelerator + Broyden trim.
execute_process(COMMAND ${HHCSIM} trim ${CASE} --mu 0.3 --aero quasisteady --json
  RESULT_VARIABLE rc OUTPUT_VARIABLE d ERROR_VARIABLE err)
string(JSON alg GET "${d}" algorithm)
if(NOT rc EQUAL 0 OR NOT alg STREQUAL "quasi-newton")
  message(FATAL_ERROR "default trim: exit ${rc}, algorithm ${alg}: ${err}")
endif()
# 4. A trim that cannot be reached (an impossible weight coefficient): exit 3, converged false.
file(READ ${CASE} text)
string(REPLACE "weight_coefficient = 0.005" "weight_coefficient = 5.0" text "${text}")
file(WRITE ${WORK}/heavy.toml "${text}")
execute_process(COMMAND ${HHCSIM} trim ${WORK}/heavy.toml --mu 0.3 --solver harmonic-balance --json
  RESULT_VARIABLE rc OUTPUT_VARIABLE n ERROR_VARIABLE err)
if(NOT rc EQUAL 3)
  message(FATAL_ERROR "impossible trim (newton-hb): expected exit 3, got ${rc}: ${err}")
endif()
string(JSON conv GET "${n}" converged)
if(NOT conv STREQUAL "OFF")
  message(FATAL_ERROR "impossible trim (newton-hb): converged is ${conv}")
endif()
# 5. Inner responses that cannot converge (one Newton pass each): exit 3, converged false.
execute_process(COMMAND ${HHCSIM} response ${CASE} --mu 0.3 --solver harmonic-balance --max-iterations 1 --json
  RESULT_VARIABLE rc OUTPUT_VARIABLE n ERROR_VARIABLE err)
string(JSON conv GET "${n}" converged)
if(NOT rc EQUAL 3 OR NOT conv STREQUAL "OFF")
  message(FATAL_ERROR "unconvergeable inner responses: expected exit 3 and converged false, got ${rc} / ${conv}")
endif()
