// The `seaice` command-line program. Thin: parses arguments and calls the libraries.
#include <malloc.h>
#include <unistd.h>
#include <CLI/CLI.hpp>

#include <cstdlib>
#include <iostream>

#include "commands.h"
#include "forcing_command.h"
#ifdef SEAICE_HAVE_ASSIMILATION
#include "seaice/assimilation/member_runner.h"
#endif

int main(int argc, char** argv) {
  // How OpenMP threads wait between parallel loops (docs/performance.md, "Threads waiting"):
  // libgomp's default spins for about 300 000 iterations, which makes runs many times slower on a
  // shared or oversubscribed machine; waiting passively (sleeping at once) costs a wake-up at each
  // of the mEVP subcycle's loops, which made two threads slower than one on a quiet 2-core
  // machine. A short spin of 1 000 iterations covers the microseconds between back-to-back loops
  // and sleeps otherwise: measured 1.6x faster than passive on a quiet machine and 1.2x slower
  // beside a busy core. Unless the user sets either, the program re-executes itself once with it
  // (libgomp reads its environment when it is loaded, before main).
  if (std::getenv("OMP_WAIT_POLICY") == nullptr && std::getenv("GOMP_SPINCOUNT") == nullptr) {
    setenv("GOMP_SPINCOUNT", "1000", 1);
    execv("/proc/self/exe", argv);  // returns only on failure: then carry on as we are
  }
  // Large blocks from the heap, kept once freed (docs/performance.md, "Memory allocation"): glibc
  // serves a block above its mmap threshold (dynamic, at most 32 MiB) by mmap and unmaps it when
  // freed, and returns the top of the heap to the system above its trim threshold, so the cycled
  // analysis's covariance matrices (2n x 2n complex: 26 MiB on the season's grid), made and freed
  // a dozen times a cycle, were faulted in page by page every time. Measured: a 20-day analysis
  // of July 2024 in 15.7 s instead of 22.6 s, the same peak memory and bit-identical output.
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
#ifdef SEAICE_HAVE_ASSIMILATION
  // MPI only when started by mpirun (sweeps, estimation members across ranks); finalised on exit.
  seaice::MpiSession mpi(&argc, &argv);
#endif
  CLI::App app{"seaice: Lagrangian SPH sea-ice model (Lindsay and Stern 2003) and assimilation"};
  app.require_subcommand(1);
  int exit_code = 0;
  app.add_subcommand("version", "print the version")->callback([] {
    std::cout << "seaice 0.1.0\n";
  });
  seaice::cli::addRunCommand(app, exit_code);
  seaice::cli::addSceneKeysCommand(app, exit_code);
#ifdef SEAICE_HAVE_OBSERVATIONS
  // The SLP analysis behind `forcing slp` lives in the observations library (IABP reader and QC).
  seaice::cli::addForcingCommand(app, exit_code);
  seaice::cli::addValidateCommand(app, exit_code);
  seaice::cli::addClimatologyCommand(app, exit_code);
#endif
#ifdef SEAICE_HAVE_ASSIMILATION
  seaice::cli::addAssimilateCommand(app, exit_code);
  seaice::cli::addForecastCommand(app, exit_code);
  seaice::cli::addReanalysisCommand(app, exit_code);
  seaice::cli::addSweepCommand(app, exit_code);
#endif
#ifdef SEAICE_HAVE_ASSIMILATION
  seaice::cli::addEstimateCommand(app, exit_code);
  seaice::cli::addTwinCommand(app, exit_code);
  seaice::cli::addEnsembleTwinCommand(app, exit_code);
#endif
  CLI11_PARSE(app, argc, argv);
  return exit_code;
}
