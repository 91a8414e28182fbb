#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>
#include <unistd.h>

#include "hhc/case.hpp"
#include "hhc/cli.hpp"

namespace hhc::cli {

void write_file_atomically(const std::string& path, const std::string& content) {
  const std::string tmp = path + ".tmp." + std::to_string(static_cast<long>(::getpid()));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    // An output path that cannot be written is bad input (exit 2), like a bad case file.
    if (!out) throw InputError(path, "(output file)", "a path in an existing, writable folder (cannot write " + tmp + ")");
    out << content;
    out.close();
    if (!out) {
      std::remove(tmp.c_str());
      throw std::runtime_error("cannot write " + tmp);
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw InputError(path, "(output file)", "a file path that is not a folder (cannot rename " + tmp + " to it)");
  }
}

}  // namespace hhc::cli
