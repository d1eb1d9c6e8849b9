#pragma once
// Test helper of the CLI suites: runs a shell command (the `seaice` program, a plotting script,
// mpirun) and returns its exit code and its output, stdout and stderr together.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace seaice::testing {

struct ShellResult {
  int exit_code;       // -1 when the command did not exit normally
  std::string output;  // stdout and stderr, interleaved as written
};

inline ShellResult shell(const std::string& command) {
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  std::string output;
  std::array<char, 512> buffer;
  while (fgets(buffer.data(), buffer.size(), pipe) != nullptr) output += buffer.data();
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
}

// The project's `seaice` program with `args`.
inline ShellResult seaice(const std::string& args) {
  return shell(std::string(SEAICE_BINARY) + " " + args);
}

// The `seaice` program with `args` on `ranks` MPI ranks (FindMPI's mpirun). CI runs as root;
// OpenMPI refuses that without the two ALLOW settings. --oversubscribe: the CI machine may have
// fewer slots than ranks.
inline ShellResult seaiceOnRanks(int ranks, const std::string& args) {
  return shell("OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 " +
               std::string(SEAICE_MPIEXEC) + " -np " + std::to_string(ranks) + " --oversubscribe " +
               std::string(SEAICE_BINARY) + " " + args);
}

}  // namespace seaice::testing
