#pragma once
// Output files appear whole or not at all: every writer writes PATH.tmp and renames it to PATH when
// done (rename within one directory is atomic on POSIX), so a run that fails or is killed leaves
// no file that looks complete (docs/output.md). These are the only places that do it.
#include <filesystem>
#include <functional>
#include <string_view>

namespace seaice {

// The temporary name PATH is written under before it is renamed into place: PATH.tmp.
std::filesystem::path temporaryPath(const std::filesystem::path& path);

// Renames `temporary` to `path`, replacing any old file. On failure removes `temporary` and throws
// std::runtime_error naming both.
void moveIntoPlace(const std::filesystem::path& temporary, const std::filesystem::path& path);

// Calls write(temporaryPath(path)), then moves the temporary into place. If `write` throws, the
// temporary is removed and the exception propagates; `path` is left as it was.
void writeFileAtomically(const std::filesystem::path& path,
                         const std::function<void(const std::filesystem::path& temporary)>& write);

// Writes `text` to `path` through its temporary. Throws std::runtime_error naming the temporary
// when it cannot be opened or written.
void writeFileAtomically(const std::filesystem::path& path, std::string_view text);

}  // namespace seaice
