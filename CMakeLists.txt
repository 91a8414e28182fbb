cmake_minimum_required(VERSION 3.25)
project(hhc VERSION 0.1.0 LANGUAGES CXX)

# hhc: aeroelastic simulation of helicopter rotors with higher harmonic control.
# Data flow (docs/architecture.md): derive/ (GiNaC, build-time) -> templates/ -> generated/
# (committed plain C++) -> runtime/ (Eigen, SUNDIALS) ; verify/ (Ceres, GiNaC) checks it all.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(HHC_WERROR "Treat warnings as errors (on in CI)" OFF)
option(HHC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HHC_BUILD_TESTS "Build the tests" ON)
option(HHC_BUILD_BENCH "Build the benchmarks" ON)
option(HHC_BUILD_DERIVE "Build the GiNaC front end (hhc-derive) and hhc-verify" ON)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

# Warnings for the project's own code (not for generated/, which has its own flags).
add_library(hhc_warnings INTERFACE)
target_compile_options(hhc_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
  -Wno-sign-conversion $<$<BOOL:${HHC_WERROR}>:-Werror>)
if(HHC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SUNDIALS 6.4 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 2.1 REQUIRED)
find_package(tomlplusplus 3 REQUIRED)
find_package(fmt 9 REQUIRED)
find_package(Threads REQUIRED)  # std::thread: hhcsim run --jobs (hhc_studies)
if(HHC_BUILD_DERIVE)
  pkg_check_modules(GINAC REQUIRED IMPORTED_TARGET ginac>=1.8)
  find_package(Ceres 2.1 REQUIRED)
endif()

enable_testing()

include(GNUInstallDirs)  # install destinations used by generated/ and runtime/ (docs/library.md)
add_subdirectory(common)
add_subdirectory(generated)
add_subdirectory(runtime)
if(HHC_BUILD_DERIVE)
  add_subdirectory(derive)
  add_subdirectory(verify)
endif()
if(HHC_BUILD_TESTS)
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(HHC_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# Install (docs/library.md): `cmake --install build --prefix P` puts the libraries (hhc::runtime,
# hhc::kernels), the public and generated headers, the executables, the case files and the CMake
# package (find_package(hhc)) under P. The rules for the libraries and headers are in generated/ and
# runtime/; the developer tools and the package are here.
include(CMakePackageConfigHelpers)
foreach(tool hhc-derive hhc-verify)
  if(TARGET ${tool})
    install(TARGETS ${tool} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endforeach()
set(HHC_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/hhc)
set(HHC_INSTALL_CASESDIR ${CMAKE_INSTALL_DATADIR}/hhc/cases)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/cases/ DESTINATION ${HHC_INSTALL_CASESDIR} FILES_MATCHING PATTERN "*.toml")
install(EXPORT hhcTargets NAMESPACE hhc:: FILE hhcTargets.cmake DESTINATION ${HHC_INSTALL_CMAKEDIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/hhcConfig.cmake.in
  ${PROJECT_BINARY_DIR}/hhcConfig.cmake INSTALL_DESTINATION ${HHC_INSTALL_CMAKEDIR}
  PATH_VARS HHC_INSTALL_CASESDIR CMAKE_INSTALL_INCLUDEDIR)
# 0.x: a new minor version may change the API, so only the same major.minor is compatible.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/hhcConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/hhcConfig.cmake ${PROJECT_BINARY_DIR}/hhcConfigVersion.cmake
  DESTINATION ${HHC_INSTALL_CMAKEDIR})
