#include "seaice/model/io/atomic_file.h"

#include <fstream>
#include <stdexcept>
#include <string>
#include <system_error>

namespace seaice {

namespace fs = std::filesystem;

fs::path temporaryPath(const fs::path& path) { return path.string() + ".tmp"; }

void moveIntoPlace(const fs::path& temporary, const fs::path& path) {
  std::error_code error;
  fs::rename(temporary, path, error);
  if (error) {
    std::error_code ignored;
    fs::remove(temporary, ignored);
    throw std::runtime_error("renaming " + temporary.string() + " to " + path.string() + ": " +
                             error.message());
  }
}

void writeFileAtomically(const fs::path& path,
                         const std::function<void(const fs::path& temporary)>& write) {
  const fs::path temporary = temporaryPath(path);
  try {
    write(temporary);
  } catch (...) {
    std::error_code ignored;
    fs::remove(temporary, ignored);
    throw;
  }
  moveIntoPlace(temporary, path);
}

void writeFileAtomically(const fs::path& path, std::string_view text) {
  writeFileAtomically(path, [&](const fs::path& temporary) {
    std::ofstream out(temporary, std::ios::binary);
    if (!out) throw std::runtime_error(temporary.string() + ": cannot write");
    out << text;
    out.close();
    if (!out) throw std::runtime_error(temporary.string() + ": write failed");
  });
}

}  // namespace seaice
