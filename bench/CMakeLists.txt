# bench/: Google Benchmark programs. Ratios are measured side by side in one run; never asserted in tests.
# scripts/perf.sh builds the target `hhc_bench` (every bench_*.cpp), runs them all and writes
# docs/performance.md.
file(GLOB HHC_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
add_custom_target(hhc_bench)
foreach(src ${HHC_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE hhc_runtime benchmark::benchmark hhc_warnings)
  if(name MATCHES "^bench_kernels" AND TARGET hhc_derive_lib)
    target_link_libraries(${name} PRIVATE hhc_derive_lib)
  endif()
  add_dependencies(hhc_bench ${name})
endforeach()
