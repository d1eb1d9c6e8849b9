// The `seaice` command-line program. Thin: parses arguments and calls the libraries.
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
  // OpenMP threads that spin while waiting make runs many times slower on a shared or
  // oversubscribed machine (measured: docs/performance.md); wait passively unless told otherwise.
  // libgomp reads its environment when it is loaded, before main, so the program re-executes
  // itself once with the setting in place.
  if (std::getenv("OMP_WAIT_POLICY") == nullptr) {
    setenv("OMP_WAIT_POLICY", "passive", 1);
    execv("/proc/self/exe", argv);  // returns only on failure: then carry on as we are
  }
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
  seaice::cli::addSweepCommand(app, exit_code);
#endif
#ifdef SEAICE_HAVE_ASSIMILATION
  seaice::cli::addEstimateCommand(app, exit_code);
  seaice::cli::addTwinCommand(app, exit_code);
#endif
  CLI11_PARSE(app, argc, argv);
  return exit_code;
}
