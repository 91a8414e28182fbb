#include <string>

#include "hhc/case.hpp"
#include "hhc/cli.hpp"
#include "hhc_common/io.hpp"

namespace hhc::cli {

void write_file_atomically(const std::string& path, const std::string& content) {
  try {
    hhc::io::write_file_atomically(path, content);
  } catch (const hhc::io::WriteError& e) {
    // An output path that cannot be used is bad input (exit 2), like a bad case file; a failing
    // device (no space left, I/O error) stays a WriteError (exit 1). Both carry the system's reason.
    if (e.user_path()) throw InputError(path, "(output file)", std::string("a path in an existing, writable folder (") + e.what() + ")");
    throw;
  }
}

}  // namespace hhc::cli
