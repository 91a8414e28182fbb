# derive/: the GiNaC front end. Library hhc_derive_lib (registry, frames, kinematics, loads,
# staged Jacobians, IR + CSE, emitter) and the build-time tool hhc-derive.
file(GLOB HHC_DERIVE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(hhc_derive_lib STATIC ${HHC_DERIVE_SOURCES})
target_include_directories(hhc_derive_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hhc_derive_lib PUBLIC PkgConfig::GINAC nlohmann_json::nlohmann_json fmt::fmt
  PRIVATE hhc_warnings)
target_compile_definitions(hhc_derive_lib PUBLIC HHC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(hhc-derive ${CMAKE_CURRENT_SOURCE_DIR}/app/hhc_derive.cpp)
target_link_libraries(hhc-derive PRIVATE hhc_derive_lib hhc_common CLI11::CLI11 hhc_warnings)

# Regenerate generated/ (not part of the default build: otherwise the staleness check passes vacuously).
add_custom_target(regenerate
  COMMAND $<TARGET_FILE:hhc-derive> --out ${PROJECT_SOURCE_DIR}/generated
  DEPENDS hhc-derive
  COMMENT "hhc-derive: regenerating generated/ from derive/ and templates/"
  VERBATIM)
