# runtime/: the simulator library, one static library per module, and the hhcsim executable.
# May depend on Eigen, SUNDIALS, toml++, nlohmann-json, fmt, CLI11 and generated/ (hhc_kernels);
# never on GiNaC (users build and run the simulator without the symbolic tool).
#
# Module targets (docs/architecture.md "Module targets"): each module is a target hhc_<module>
# built from src/<module>/ whose public headers are include/hhc/<module>/ (hhc/case.hpp and
# hhc/constants.hpp for the two bottom modules). The ladder, each line depending on the lines above:
#   hhc_base                                  hhc/constants.hpp, hhc/parallel.hpp (header only)
#   hhc_case (base)          hhc_control (base)
#   hhc_structure (case)
#   hhc_response (structure, control, hhc_kernels)
#   hhc_hubloads (response)
#   hhc_trim (hubloads)      hhc_hhc (hubloads)
#   hhc_analysis (trim, hhc)
#   hhc_studies (analysis)
#   hhcsim (studies)
# A module's include path holds its own headers and, through its dependencies, theirs, and nothing
# else: each module's include root is a folder of the build tree with one symbolic link,
# hhc/<module> -> include/hhc/<module>. An #include of a module above (or beside) it does not
# compile; ctest `layering` proves it for every pair. hhc_runtime (hhc::runtime) is the
# INTERFACE target linking every module: for the tests, the benchmarks and installed users.
set(HHC_MODULE_INCLUDE ${CMAKE_BINARY_DIR}/module-include)
set(HHC_MODULES "")

# hhc_module(NAME [HEADERS file...] [DEPENDS module...] [LIBS target...] [PRIVATE_LIBS target...])
# HEADERS: header files directly under include/hhc/ (default: the folder include/hhc/NAME).
function(hhc_module name)
  cmake_parse_arguments(M "" "" "HEADERS;DEPENDS;LIBS;PRIVATE_LIBS" ${ARGN})
  set(root ${HHC_MODULE_INCLUDE}/${name})
  file(REMOVE_RECURSE ${root})
  file(MAKE_DIRECTORY ${root}/hhc)
  if(M_HEADERS)
    foreach(h ${M_HEADERS})
      file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/include/hhc/${h} ${root}/hhc/${h} SYMBOLIC)
    endforeach()
  elseif(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/hhc/${name})
    file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/include/hhc/${name} ${root}/hhc/${name} SYMBOLIC)
  endif()
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${name}/*.cpp)
  set(deps "")
  foreach(d ${M_DEPENDS})
    list(APPEND deps hhc_${d})
  endforeach()
  if(sources)
    add_library(hhc_${name} STATIC ${sources})
    target_include_directories(hhc_${name} PUBLIC $<BUILD_INTERFACE:${root}>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    target_compile_features(hhc_${name} PUBLIC cxx_std_17)
    target_link_libraries(hhc_${name} PUBLIC ${deps} ${M_LIBS} PRIVATE ${M_PRIVATE_LIBS}
      $<BUILD_INTERFACE:hhc_warnings>)
  else()  # header only, or a module whose sources do not exist yet
    add_library(hhc_${name} INTERFACE)
    target_include_directories(hhc_${name} INTERFACE $<BUILD_INTERFACE:${root}>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    target_compile_features(hhc_${name} INTERFACE cxx_std_17)
    target_link_libraries(hhc_${name} INTERFACE ${deps} ${M_LIBS} ${M_PRIVATE_LIBS})
  endif()
  set_target_properties(hhc_${name} PROPERTIES EXPORT_NAME ${name})
  add_library(hhc::${name} ALIAS hhc_${name})
  set(HHC_MODULES ${HHC_MODULES} ${name} PARENT_SCOPE)
  string(REPLACE ";" "," deps_csv "${M_DEPENDS}")
  set_property(GLOBAL APPEND PROPERTY HHC_MODULE_DEPENDS "${name}:${deps_csv}")
endfunction()

set(HHC_SUNDIALS SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared SUNDIALS::sunnonlinsolfixedpoint_shared)
hhc_module(base HEADERS constants.hpp parallel.hpp LIBS Threads::Threads)
hhc_module(case HEADERS case.hpp DEPENDS base PRIVATE_LIBS tomlplusplus::tomlplusplus fmt::fmt)
hhc_module(control DEPENDS base LIBS Eigen3::Eigen)
hhc_module(structure DEPENDS case LIBS Eigen3::Eigen PRIVATE_LIBS fmt::fmt)
hhc_module(response DEPENDS structure control LIBS hhc_kernels PRIVATE_LIBS ${HHC_SUNDIALS})
hhc_module(hubloads DEPENDS response)
hhc_module(trim DEPENDS hubloads PRIVATE_LIBS fmt::fmt)
hhc_module(hhc DEPENDS hubloads)
hhc_module(analysis DEPENDS trim hhc)
hhc_module(studies DEPENDS analysis LIBS Threads::Threads)

# The umbrella: every module (tests, benchmarks, hhcsim and docs/examples/find_package link this).
# What links it sits above every module, so it may see every public header: the whole include/
# folder comes first on its path (in the build tree; an install has one include folder anyway).
add_library(hhc_runtime INTERFACE)
target_include_directories(hhc_runtime INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
foreach(m ${HHC_MODULES})
  target_link_libraries(hhc_runtime INTERFACE hhc_${m})
endforeach()
target_link_libraries(hhc_runtime INTERFACE nlohmann_json::nlohmann_json)
# The source tree's path is for the build tree's tests and benchmarks only, never for an install.
target_compile_definitions(hhc_runtime INTERFACE $<BUILD_INTERFACE:HHC_SOURCE_DIR="${PROJECT_SOURCE_DIR}">)
# common/'s header-only bounded file reader (hhc_common/read.hpp) for the case reader: compile-time only,
# not installed.
target_include_directories(hhc_case PRIVATE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/common/include>)
set_target_properties(hhc_runtime PROPERTIES EXPORT_NAME runtime)
add_library(hhc::runtime ALIAS hhc_runtime)

# hhcsim (runtime/app/) is the top of the ladder: it links every module, and hhc/cli.hpp.
file(GLOB HHCSIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app/*.cpp)
if(HHCSIM_SOURCES)
  add_executable(hhcsim ${HHCSIM_SOURCES})
  target_link_libraries(hhcsim PRIVATE hhc_runtime hhc_common fmt::fmt CLI11::CLI11 hhc_warnings)
  # The plotter of `hhcsim run`, started by argument vector from a path the build knows: the source
  # tree's script (build tree) or its installed copy; no search relative to the executable.
  target_compile_definitions(hhcsim PRIVATE HHC_PLOT_RUN_SOURCE="${PROJECT_SOURCE_DIR}/scripts/plot_run.py"
    HHC_PLOT_RUN_INSTALLED="${CMAKE_INSTALL_FULL_DATADIR}/hhc/scripts/plot_run.py")
endif()

# Install (docs/library.md): every module target, hhc::runtime and the public headers include/hhc/**;
# hhc/cli.hpp declares hhcsim's subcommands (runtime/app/), which are not in the library, so it stays out.
foreach(m ${HHC_MODULES})
  install(TARGETS hhc_${m} EXPORT hhcTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
endforeach()
install(TARGETS hhc_runtime EXPORT hhcTargets)
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/hhc DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.hpp" PATTERN "cli.hpp" EXCLUDE)
if(TARGET hhcsim)
  install(TARGETS hhcsim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(FILES ${PROJECT_SOURCE_DIR}/scripts/plot_run.py DESTINATION ${CMAKE_INSTALL_DATADIR}/hhc/scripts)
endif()
