// Identical-twin experiments (twin.h).
#include "seaice/assimilation/twin.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "seaice/assimilation/member_runner.h"
#include "seaice/model/engine/model.h"
#include "seaice/model/io/atomic_file.h"

namespace seaice {

namespace fs = std::filesystem;

bool TwinSettings::IsValid(std::string* error) const {
  if (!estimation.IsValid(error)) return false;
  if (!buoys.IsValid(error)) return false;
  return errors.IsValid(error);
}

bool TwinOptions::IsValid(std::string* error) const {
  if (scene_path.empty()) {
    if (error) *error = "no scene file";
    return false;
  }
  if (output.empty()) {
    if (error) *error = "no output directory (--output)";
    return false;
  }
  return settings.IsValid(error);
}

SceneOverrides parseKeyValueList(const std::string& text) {
  SceneOverrides out;
  std::stringstream stream(text);
  std::string item;
  while (std::getline(stream, item, ',')) {
    if (item.empty()) continue;
    const auto eq = item.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw std::invalid_argument("'" + item + "' is not KEY=VALUE");
    }
    out.emplace_back(item.substr(0, eq), item.substr(eq + 1));
  }
  return out;
}

TwinResult runTwinExperiment(const Scene& scene, const TwinSettings& settings) {
  std::string error;
  if (!settings.IsValid(&error)) throw std::invalid_argument("twin settings: " + error);
  // Every estimated key must be estimable before anything runs.
  for (const auto& key : settings.estimation.parameters) {
    try {
      estimableParameter(key);
    } catch (const SceneError& e) {
      throw std::invalid_argument(e.what());
    }
  }
  const Scene truth_scene = withOverrides(scene, settings.truth);
  const Scene start_scene = withOverrides(truth_scene, settings.start);
  const auto inputs = ModelInputs::load(truth_scene);
  TwinResult result;
  for (const auto& key : settings.estimation.parameters) {
    result.truth.push_back(truth_scene.number(key));
    result.start.push_back(start_scene.number(key));
  }
  const auto t0 = std::chrono::steady_clock::now();
  ObservationSet observations;
  {
    const auto truth_inputs =
        settings.truth_current ? ModelInputs::withCurrentCorrection(inputs, settings.truth_current)
                               : inputs;
    Model truth(truth_scene, truth_inputs, ModelOptions{.threads = 1});
    observations =
        syntheticObservations(truth, settings.estimation.duration, settings.buoys, settings.errors);
  }
  result.truth_wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  result.buoys = observations.trajectories.size();
  for (const auto& t : observations.trajectories) result.observations += t.size();
  const DisplacementProblem problem(start_scene, inputs, observations, settings.estimation);
  result.estimation = estimateParameters(problem, settings.estimation);
  if (result.estimation.current_correction) {
    // The truth and the estimate at the grid's nodes.
    const auto& c = *result.estimation.current_correction;
    const RadialBasisCurrent estimate(c.grid, c.estimate);
    double truth_sum = 0.0, error_sum = 0.0;
    for (int k = 0; k < c.grid.centres(); ++k) {
      const double x = c.grid.centreX(k), y = c.grid.centreY(k);
      const Eigen::Vector2d truth = settings.truth_current ? settings.truth_current->at(x, y, 0.0)
                                                           : Eigen::Vector2d(0.0, 0.0);
      const Eigen::Vector2d value = estimate.at(x, y, 0.0);
      result.current_truth.push_back(truth);
      result.current_estimate.push_back(value);
      truth_sum += truth.squaredNorm();
      error_sum += (value - truth).squaredNorm();
    }
    const double centres = static_cast<double>(c.grid.centres());
    result.current_estimated = true;
    result.current_truth_rms = std::sqrt(truth_sum / centres);
    result.current_error_rms = std::sqrt(error_sum / centres);
  }
  // Rank 0 alone under MPI: the nudging runs no members and writes one run directory.
  if (!settings.nudging_output.empty() && MpiSession::rank() == 0) {
    // Nudging the wrong (start) model toward half the truth's buoys, scored at the other half:
    // the sequential counterpart of the estimation, on the same synthetic observations.
    AssimilateOptions nudging;
    nudging.output = settings.nudging_output;
    nudging.days = settings.estimation.duration / 86400.0;
    nudging.threads = 1;
    nudging.selection.split_part = 1;
    nudging.selection.split_parts = 2;
    ObservationSet split = observations;
    applySelection(split, nudging.selection);
    const AssimilationResult a = runAssimilation(start_scene, split, nudging, inputs);
    result.nudged = true;
    result.nudging_rms_free = a.free_withheld.rms;
    result.nudging_rms_nudged = a.nudged_withheld.rms;
    result.nudging_reduction = a.reduction_withheld;
    result.nudging_withheld_buoy_days = a.nudged_withheld.count;
    result.nudging_used = a.used;
    result.nudging_withheld = a.withheld;
  }
  return result;
}

nlohmann::json twinJson(const TwinResult& result, const TwinSettings& settings) {
  using nlohmann::json;
  json out = estimationJson(result.estimation);
  json parameters = json::object();
  for (std::size_t j = 0; j < result.estimation.parameters.size(); ++j) {
    const auto& p = result.estimation.parameters[j];
    const double error = p.estimate - result.truth[j];
    json entry = {{"truth", result.truth[j]},
                  {"start", result.start[j]},
                  {"estimate", p.estimate},
                  {"std_error", std::isfinite(p.std_error) ? json(p.std_error) : json(nullptr)},
                  {"error", error},
                  {"relative_error", result.truth[j] != 0.0 ? error / result.truth[j] : 0.0},
                  {"lower", p.lower},
                  {"upper", p.upper}};
    entry["error_in_std_errors"] =
        std::isfinite(p.std_error) && p.std_error > 0 ? json(error / p.std_error) : json(nullptr);
    parameters[p.key] = entry;
  }
  out["parameters"] = parameters;
  out["synthetic_buoys"] = {
      {"trajectories", result.buoys},
      {"fixes", result.observations},
      {"layout", settings.buoys.rgps ? "rgps" : settings.buoys.layout},
      {"interval_s", settings.buoys.rgps ? settings.buoys.rgps_interval : settings.buoys.interval},
      {"noise_m", settings.buoys.noise},
      {"seed", settings.buoys.seed},
      {"position_error_m", settings.errors.position}};
  out["settings"] = {{"days", settings.estimation.duration / 86400.0},
                     {"window_days", settings.estimation.window / 86400.0},
                     {"record_interval_hours", settings.estimation.record_interval / 3600.0},
                     {"model_error_m_per_s", settings.estimation.model_error},
                     {"prior", settings.estimation.use_prior},
                     {"finite_difference_fraction", settings.estimation.finite_difference_fraction},
                     {"rank_tolerance", settings.estimation.rank_tolerance},
                     {"threads", settings.estimation.threads}};
  // The nudging twin: daily-velocity RMS at the withheld synthetic buoys (split 2/2 of the ids)
  // of the start model, free and nudged toward the used half (split 1/2).
  if (result.nudged) {
    out["nudging"] = {{"rms_free_m_per_s", result.nudging_rms_free},
                      {"rms_nudged_m_per_s", result.nudging_rms_nudged},
                      {"reduction", result.nudging_reduction},
                      {"withheld_buoy_days", result.nudging_withheld_buoy_days},
                      {"used_buoys", result.nudging_used},
                      {"withheld_buoys", result.nudging_withheld},
                      {"run_directory", settings.nudging_output}};
  } else {
    out["nudging"] = {{"rms_free_m_per_s", nullptr}, {"rms_nudged_m_per_s", nullptr}};
  }
  if (result.current_estimated) {
    const auto& grid = result.estimation.current_correction->grid;
    json nodes = json::array();
    for (std::size_t k = 0; k < result.current_truth.size(); ++k) {
      const int index = static_cast<int>(k);
      nodes.push_back({{"x_m", grid.centreX(index)},
                       {"y_m", grid.centreY(index)},
                       {"truth_u_m_per_s", result.current_truth[k].x()},
                       {"truth_v_m_per_s", result.current_truth[k].y()},
                       {"u_m_per_s", result.current_estimate[k].x()},
                       {"v_m_per_s", result.current_estimate[k].y()}});
    }
    out["current_correction"]["twin"] = {{"truth_rms_at_nodes_m_per_s", result.current_truth_rms},
                                         {"error_rms_at_nodes_m_per_s", result.current_error_rms},
                                         {"nodes", nodes}};
  }
  out["truth_wall_seconds"] = result.truth_wall_seconds;
  return out;
}

int runTwin(const TwinOptions& given) {
  TwinOptions options = given;
  std::string error;
  Scene scene;
  try {
    scene = loadScene(options.scene_path, options.overrides);
  } catch (const std::exception& e) {
    spdlog::error("twin: {}", e.what());
    return 2;
  }
  options.settings.estimation.duration =
      options.days >= 0.0 ? options.days * 86400.0 : scene.info.duration;
  if (!options.IsValid(&error)) {
    spdlog::error("twin: {}", error);
    return 2;
  }
  if (options.settings.nudging_output.empty()) {
    options.settings.nudging_output = (fs::path(options.output) / "nudging").string();
  }
  TwinResult result;
  try {
    result = runTwinExperiment(scene, options.settings);
  } catch (const std::invalid_argument& e) {
    spdlog::error("twin: {}", e.what());
    return 2;
  } catch (const SceneError& e) {
    spdlog::error("twin: {}", e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::error("twin: {}", e.what());
    return 1;
  }
  if (MpiSession::rank() != 0) return 0;
  try {
    fs::create_directories(options.output);
    const nlohmann::json out = twinJson(result, options.settings);
    const fs::path path = fs::path(options.output) / "twin.json";
    writeFileAtomically(path, out.dump(2) + "\n");
    for (const auto& p : result.estimation.parameters) {
      spdlog::info("twin: {} truth {} start {} estimate {} +- {}", p.key,
                   out["parameters"][p.key]["truth"].get<double>(), p.initial, p.estimate,
                   p.std_error);
    }
    spdlog::info("twin: {} iterations, {} model runs, {:.1f} s; {}", result.estimation.iterations,
                 result.estimation.model_runs, result.estimation.wall_seconds, path.string());
  } catch (const std::exception& e) {
    spdlog::error("twin: {}", e.what());
    return 1;
  }
  return 0;
}

}  // namespace seaice
