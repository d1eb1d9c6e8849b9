#pragma once
// Subcommands of the `seaice` program; each registers itself on the CLI11 app and sets `exit_code`.
#include <CLI/CLI.hpp>

namespace seaice::cli {

void addRunCommand(CLI::App& app, int& exit_code);
void addSceneKeysCommand(CLI::App& app, int& exit_code);
#ifdef SEAICE_HAVE_OBSERVATIONS
void addValidateCommand(CLI::App& app, int& exit_code);
void addClimatologyCommand(CLI::App& app, int& exit_code);
#endif
#ifdef SEAICE_HAVE_ASSIMILATION
void addAssimilateCommand(CLI::App& app, int& exit_code);
void addForecastCommand(CLI::App& app, int& exit_code);    // forecast_command.cc
void addReanalysisCommand(CLI::App& app, int& exit_code);  // reanalysis_command.cc
void addSweepCommand(CLI::App& app, int& exit_code);
#endif
#ifdef SEAICE_HAVE_ASSIMILATION
void addEstimateCommand(CLI::App& app, int& exit_code);      // estimate_command.cc
void addTwinCommand(CLI::App& app, int& exit_code);          // estimate_command.cc
void addEnsembleTwinCommand(CLI::App& app, int& exit_code);  // ensemble_twin_command.cc
#endif

}  // namespace seaice::cli
