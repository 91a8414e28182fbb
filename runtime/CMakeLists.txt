# runtime/: the simulator library (hhc_runtime) and the hhcsim executable.
# May depend on Eigen, SUNDIALS, toml++, nlohmann-json, fmt, CLI11 and generated/ (hhc_kernels);
# never on GiNaC (docs/architecture.md: users build and run the simulator without the symbolic tool).
file(GLOB_RECURSE HHC_RUNTIME_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(hhc_runtime STATIC ${HHC_RUNTIME_SOURCES})
target_include_directories(hhc_runtime PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(hhc_runtime PUBLIC cxx_std_17)
target_link_libraries(hhc_runtime PUBLIC hhc_kernels Eigen3::Eigen nlohmann_json::nlohmann_json
  tomlplusplus::tomlplusplus fmt::fmt SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared
  SUNDIALS::sunlinsoldense_shared SUNDIALS::sunmatrixdense_shared SUNDIALS::sunnonlinsolfixedpoint_shared
  PRIVATE $<BUILD_INTERFACE:hhc_warnings>)
# The source tree's path is for the build tree's tests and benchmarks only, never for an install.
target_compile_definitions(hhc_runtime PUBLIC $<BUILD_INTERFACE:HHC_SOURCE_DIR="${PROJECT_SOURCE_DIR}">)
# common/'s header-only bounded file reader (hhc_common/read.hpp): compile-time only, not installed.
target_include_directories(hhc_runtime PRIVATE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/common/include>)
set_target_properties(hhc_runtime PROPERTIES EXPORT_NAME runtime)
add_library(hhc::runtime ALIAS hhc_runtime)

file(GLOB HHCSIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app/*.cpp)
if(HHCSIM_SOURCES)
  add_executable(hhcsim ${HHCSIM_SOURCES})
  target_link_libraries(hhcsim PRIVATE hhc_runtime hhc_common CLI11::CLI11 hhc_warnings)
endif()

# Install (docs/library.md): hhc::runtime and the public headers include/hhc/**; hhc/cli.hpp
# declares hhcsim's subcommands (runtime/app/), which are not in the library, so it stays out.
install(TARGETS hhc_runtime EXPORT hhcTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/hhc DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.hpp" PATTERN "cli.hpp" EXCLUDE)
if(TARGET hhcsim)
  install(TARGETS hhcsim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
