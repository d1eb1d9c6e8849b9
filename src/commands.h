#pragma once
// Subcommands of the `seaice` program; each registers itself on the CLI11 app and sets `exit_code`.
#include <CLI/CLI.hpp>
#include <functional>
#include <string>

namespace seaice::cli {

// Runs a command's work and gives the exit code every command gives (README.md):
// 0 when `work` returns; 2, refused, when it throws SceneError (the scene: a key, a value, a file)
// or std::invalid_argument (the options or an input the command will not take); 1, failed, for
// any other std::exception while running. The error is logged with the command's `name`.
int runCommand(const std::string& name, const std::function<void()>& work);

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
