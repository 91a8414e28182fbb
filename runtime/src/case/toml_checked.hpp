// Internal: the one way hhc includes toml++ (the case reader and the case fuzzer).
//
// Debian's toml++ 3.3.0 is a shared library (libtomlplusplus.so, built with NDEBUG), used through
// the CMake target tomlplusplus::tomlplusplus, which defines TOML_HEADER_ONLY=0. A translation unit
// that includes toml++ without that target compiles the library header-only instead, and its inline
// copies of the parser then replace the shared library's in the whole executable (an ODR violation):
// in a build without NDEBUG that copy asserts a precondition that bad input breaks (a table header
// such as `[[[1]]]`, tomlplusplus pull request 301) and the process aborts, where the shared library
// returns a parse error. This happened to the case fuzzer in the sanitizer build. Hence: link every
// target that includes this header with tomlplusplus::tomlplusplus; header-only is a compile error.
#pragma once

#if !defined(TOML_HEADER_ONLY) || TOML_HEADER_ONLY
#error "toml++ must be used as Debian's shared library: link this target with tomlplusplus::tomlplusplus"
#endif
#include <toml++/toml.h>
