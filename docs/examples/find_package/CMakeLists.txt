# A program that uses an installed hhc (docs/library.md):
#   cmake -S docs/examples/find_package -B build-example -DCMAKE_PREFIX_PATH=<hhc prefix>
#   cmake --build build-example && build-example/hhc_modes_example <prefix>/share/hhc/cases/soft_inplane.toml
cmake_minimum_required(VERSION 3.16)
project(hhc_modes_example LANGUAGES CXX)

find_package(hhc 0.1 REQUIRED)

add_executable(hhc_modes_example main.cpp)
target_link_libraries(hhc_modes_example PRIVATE hhc::runtime)
