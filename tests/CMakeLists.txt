# tests/: unit and regression tests (ctest). One gtest executable per test_*.cpp file.
# Tests read nothing outside the repository: report numbers they check are transcribed in the test with their source.
include(GoogleTest)
file(GLOB_RECURSE HHC_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${HHC_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  if(name MATCHES "^test_derive" AND NOT TARGET hhc_derive_lib)
    continue()  # built with -DHHC_BUILD_DERIVE=OFF: no GiNaC front end to test
  endif()
  if(name MATCHES "^test_verify" AND NOT TARGET hhc_verify_eval)
    continue()  # built with -DHHC_BUILD_DERIVE=OFF: no hhc-verify
  endif()
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE hhc_runtime GTest::gtest GTest::gtest_main hhc_warnings)
  if(name MATCHES "^test_derive" AND TARGET hhc_derive_lib)
    target_link_libraries(${name} PRIVATE hhc_derive_lib)
  endif()
  if(name STREQUAL "test_fuzz_case")
    # It builds TOML itself: the shared toml++ like the case reader (runtime/src/case/toml_checked.hpp).
    target_link_libraries(${name} PRIVATE tomlplusplus::tomlplusplus)
  endif()
  if(name MATCHES "^test_verify")
    target_link_libraries(${name} PRIVATE hhc_verify_eval)
  endif()
  target_compile_definitions(${name} PRIVATE HHC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    HHC_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit")
endforeach()

# Command-line and pipeline tests (scripts in tests/cli/*.cmake or *.sh) are added by each area.
file(GLOB HHC_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cmake)
foreach(t ${HHC_CLI_TESTS})
  include(${t})
endforeach()
