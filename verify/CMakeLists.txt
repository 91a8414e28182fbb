# verify/: hhc-verify, the checks users run after a model change (docs/architecture.md, Data flow):
# generated Jacobians vs Ceres numerical differentiation, generated kernels vs GiNaC at 30+ digits,
# derived velocities vs the printed 4.44-4.47, and the formulations compared end to end (the
# runtime's trim, response and hub loads). Links GiNaC (through hhc_derive_lib), Ceres and the
# runtime's studies module (hhc_studies: the formulations comparison it shares with hhcsim run,
# RotorAnalysis and the modules below them).
file(GLOB HHC_VERIFY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM HHC_VERIFY_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/eval.cpp)
# The eval JSON reader as a library of its own (kernels and JSON only, no GiNaC or Ceres), so that
# tests/test_verify_eval_fuzz.cpp fuzzes it in-process.
add_library(hhc_verify_eval STATIC eval.cpp)
target_include_directories(hhc_verify_eval PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hhc_verify_eval PUBLIC hhc_kernels nlohmann_json::nlohmann_json PRIVATE hhc_warnings)
if(HHC_VERIFY_SOURCES)
  add_executable(hhc-verify ${HHC_VERIFY_SOURCES})
  target_link_libraries(hhc-verify PRIVATE hhc_verify_eval hhc_derive_lib hhc_common hhc_kernels hhc_studies Ceres::ceres CLI11::CLI11
    nlohmann_json::nlohmann_json hhc_warnings)
endif()
