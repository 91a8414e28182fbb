# generated/: committed output of hhc-derive. NEVER edit by hand: change derive/ or templates/
# and run `cmake --build build --target regenerate` (or build/bin/hhc-derive).
# (This CMakeLists.txt is a hand-written build file: hhc-derive writes only *.hpp, *.cpp and manifest.json.)
# Optimization level chosen deliberately: -O2 without -ftree-vectorize-heavy options keeps the
# large straight-line kernels compiling fast while running at full speed (docs/codegen.md).
# Installed as hhc::kernels: the library, and the headers under include/hhc/kernels/generated/, so
# that `#include "generated/kernels.hpp"` reads the same in the build tree and against an install
# (docs/library.md).
set(HHC_KERNELS_INCLUDE_ROOT ${CMAKE_INSTALL_INCLUDEDIR}/hhc/kernels)
file(GLOB HHC_KERNEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
file(GLOB HHC_KERNEL_HEADERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.hpp)
if(HHC_KERNEL_SOURCES)
  add_library(hhc_kernels STATIC ${HHC_KERNEL_SOURCES})
  target_include_directories(hhc_kernels PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
    $<INSTALL_INTERFACE:${HHC_KERNELS_INCLUDE_ROOT}>)
  target_compile_options(hhc_kernels PRIVATE -O2 -fno-var-tracking -w)
  set_target_properties(hhc_kernels PROPERTIES POSITION_INDEPENDENT_CODE ON)
else()
  add_library(hhc_kernels INTERFACE)  # before the first hhc-derive run
  target_include_directories(hhc_kernels INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
    $<INSTALL_INTERFACE:${HHC_KERNELS_INCLUDE_ROOT}>)
endif()
set_target_properties(hhc_kernels PROPERTIES EXPORT_NAME kernels)
add_library(hhc::kernels ALIAS hhc_kernels)

install(TARGETS hhc_kernels EXPORT hhcTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
if(HHC_KERNEL_HEADERS)
  install(FILES ${HHC_KERNEL_HEADERS} DESTINATION ${HHC_KERNELS_INCLUDE_ROOT}/generated)
endif()
