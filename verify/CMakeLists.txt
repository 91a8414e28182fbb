# verify/: hhc-verify, the checks users run after a model change (docs/architecture.md, Data flow):
# generated Jacobians vs Ceres numerical differentiation, generated kernels vs GiNaC at 30+ digits,
# derived velocities vs the printed 4.44-4.47. Links GiNaC (through hhc_derive_lib) and Ceres.
file(GLOB HHC_VERIFY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(HHC_VERIFY_SOURCES)
  add_executable(hhc-verify ${HHC_VERIFY_SOURCES})
  target_link_libraries(hhc-verify PRIVATE hhc_derive_lib hhc_common hhc_kernels Ceres::ceres CLI11::CLI11
    nlohmann_json::nlohmann_json hhc_warnings)
endif()
