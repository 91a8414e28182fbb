# common/: checked output, signal cleanup, shell-free child processes and the test fault hook,
# shared by the three executables (hhcsim, hhc-derive, hhc-verify). POSIX + the C++ library only.
# Linked into the executables (not into the installed libraries), so it is not installed.
file(GLOB HHC_COMMON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(hhc_common STATIC ${HHC_COMMON_SOURCES})
target_include_directories(hhc_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(hhc_common PUBLIC cxx_std_17)
target_link_libraries(hhc_common PRIVATE hhc_warnings)
