// `seaice estimate` (estimation.h, runEstimate): buoys, the estimation, the validation of the runs
// with the initial and the estimated parameters on the used and the withheld buoys, estimate.json.
// No Ceres here (estimation_solve.cc and estimation_uncertainty.cc hold it).
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>

#include "seaice/assimilation/buoy_set_validation.h"
#include "seaice/assimilation/estimation.h"
#include "seaice/assimilation/gridded_daily.h"
#include "seaice/assimilation/member_runner.h"
#include "seaice/assimilation/observations_output.h"
#include "seaice/model/engine/model.h"
#include "seaice/model/engine/model_inputs.h"
#include "seaice/model/engine/simulation.h"
#include "seaice/model/io/atomic_file.h"
#include "seaice/model/io/text.h"
#include "seaice/model/io/time_utils.h"
#include "seaice/observations/time.h"
#include "seaice/observations/trajectory.h"
#include "seaice/observations/validate.h"

namespace seaice {

namespace fs = std::filesystem;

namespace {

// The validation (buoy_set_validation.h) of the initial and estimated runs on one set of buoys:
// `exclude` holds every buoy id of the source outside the set. Returns metrics.json's run entries
// and its interpolation baselines (from the buoys outside the set; the "model" of the innovations
// is the initial run).
nlohmann::json validateRuns(const EstimateOptions& options, const Scene& scene,
                            const std::vector<std::string>& runs,
                            const std::vector<std::string>& exclude, const std::string& name) {
  BuoySetValidation v;
  v.runs = runs;
  v.buoys = options.buoys;
  v.exclude = exclude;
  v.output = (fs::path(options.output) / ("validation-" + name)).string();
  v.from = 0.0;
  v.to = options.settings.duration;
  nlohmann::json metrics;
  try {
    metrics = validateBuoySet(scene, v);
  } catch (const std::runtime_error& e) {
    return {{"error", e.what()}};
  }
  nlohmann::json out = {{"n_observations", metrics["n_observations"]},
                        {"n_buoys", metrics["n_buoys"]},
                        {"directory", v.output},
                        {"initial", metrics["runs"][0]},
                        {"estimated", metrics["runs"][1]},
                        {"baselines",
                         {{"interpolation", metrics["baselines"]["interpolation"]},
                          {"initial_plus_interpolated_innovations",
                           metrics["baselines"]["model_plus_interpolated_innovations"]}}}};
  const auto& a = metrics["runs"][0]["rms_vector_difference_m_per_s"];
  const auto& b = metrics["runs"][1]["rms_vector_difference_m_per_s"];
  if (a.is_number() && b.is_number() && a.get<double>() > 0) {
    out["rms_reduction_fraction"] = 1.0 - b.get<double>() / a.get<double>();
  }
  return out;
}

// The correction's grid: the scene's extent, or the box of the used buoys' positions in [0, D].
CurrentCorrectionGrid correctionGrid(const CurrentCorrectionSettings& correction,
                                     const EstimateOptions& options,
                                     const ObservationSet& observations) {
  if (!correction.extent.empty()) return correctionGridFor(correction, {});
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> box = {inf, -inf, inf, -inf};
  for (const auto& t : observations.trajectories) {
    if (!t.used) continue;
    for (std::size_t k = 0; k < t.size(); ++k) {
      if (t.time[k] < 0.0 || t.time[k] > options.settings.duration) continue;
      box[0] = std::min(box[0], t.x[k]);
      box[1] = std::max(box[1], t.x[k]);
      box[2] = std::min(box[2], t.y[k]);
      box[3] = std::max(box[3], t.y[k]);
    }
  }
  if (!(box[1] >= box[0])) throw std::invalid_argument("no used buoy position in the run");
  return correctionGridFor(correction, box);
}

// Longitude, latitude and the east/north components of the correction at every node.
void addNodeLonLat(nlohmann::json& out, const ModelInputs& inputs) {
  const MapProjection* projection = inputs.projection();
  if (projection == nullptr) return;
  for (auto& node : out["current_correction"]["nodes"]) {
    const LonLat ll =
        projection->inverse(Point2(node["x_m"].get<double>(), node["y_m"].get<double>()));
    const Eigen::Vector2d en = projection->gridToEastNorth(
        Eigen::Vector2d(node["u_m_per_s"].get<double>(), node["v_m_per_s"].get<double>()),
        ll.lon_deg, ll.lat_deg);
    node["lon_deg"] = ll.lon_deg;
    node["lat_deg"] = ll.lat_deg;
    node["east_m_per_s"] = en.x();
    node["north_m_per_s"] = en.y();
  }
}

// A run of the scene over [0, D] on `inputs` into `directory` (the `seaice run` contract) with
// every observed trajectory carried as a passive point: then DIR/observations.nc and
// DIR/gridded_daily.nc (as `seaice assimilate` writes them).
void runWithObservations(const Scene& scene, std::shared_ptr<const ModelInputs> inputs,
                         const ObservationSet& observations, const EstimateOptions& options,
                         const std::string& directory) {
  PassivePointTracker points =
      observationTracker(observations, options.settings.point_operator, options.settings.duration);
  SimulationOptions sim;
  sim.days = options.settings.duration / 86400.0;
  sim.threads = options.settings.threads;
  sim.quiet = true;
  sim.output_dir = directory;
  sim.inputs = std::move(inputs);
  Simulation run(scene, sim);
  points.start(run.model().time(), run.model().cells());
  run.onSubstep(points.observer());
  run.run();
  writeObservationsNetcdf((fs::path(directory) / "observations.nc").string(), observations,
                          modelCounterparts(observations, points), scene, sim.inputs->projection());
  if (sim.days >= 1.0) writeSceneGriddedDaily(directory, scene);
}

}  // namespace

bool EstimateOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (scene_path.empty()) return fail("no scene file");
  if (buoys.empty()) return fail("no buoys (--buoys)");
  if (output.empty()) return fail("no output directory (--output)");
  // The settings' own check wants a key or a correction; the correction's grid is set later.
  EstimationSettings check = settings;
  if (current_correction && !check.current_correction) check.current_correction.emplace();
  if (!check.IsValid(error)) return false;
  if (!selection.IsValid(error)) return false;
  return errors.IsValid(error);
}

int runEstimate(const EstimateOptions& given) {
  EstimateOptions options = given;
  std::string error;
  Scene scene;
  CurrentCorrectionSettings correction;
  try {
    scene = loadScene(options.scene_path, options.overrides);
    correction = currentCorrectionSettings(scene);
  } catch (const std::exception& e) {
    spdlog::error("estimate: {}", e.what());
    return 2;
  }
  if (options.days >= 0.0) options.settings.duration = options.days * 86400.0;
  if (options.days < 0.0) options.settings.duration = scene.info.duration;
  if (!options.IsValid(&error)) {
    spdlog::error("estimate: {}", error);
    return 2;
  }
  const bool root = MpiSession::rank() == 0;
  const auto wall_start = std::chrono::steady_clock::now();
  // Bad input first, before anything runs: the scene, the parameters, the buoys.
  std::shared_ptr<const ModelInputs> inputs;
  ObservationSet observations;
  std::unique_ptr<DisplacementProblem> problem;
  try {
    for (const auto& key : options.settings.parameters) estimableParameter(key);
    inputs = ModelInputs::load(scene);
    if (inputs->projection() == nullptr) {
      throw std::invalid_argument("scene '" + options.scene_path +
                                  "' is not map-projected (domain.type = \"coastline\"): real "
                                  "buoys need a map projection; use `seaice twin` on a box");
    }
    ObservationLoadOptions load;
    load.buoys = options.buoys;
    load.begin = 0.0;
    load.end = options.settings.duration;
    load.selection = options.selection;
    load.errors = options.errors;
    observations = loadObservations(load, scene, *inputs->projection());
    if (observations.usedCount() == 0) {
      throw std::invalid_argument("no used buoys in " + options.buoys +
                                  " between the scene start and day " +
                                  exactNumberText(options.settings.duration / 86400) + " (" +
                                  std::to_string(observations.withheldCount()) + " withheld)");
    }
    spdlog::info("estimate: {} buoys used, {} withheld", observations.usedCount(),
                 observations.withheldCount());
    if (options.current_correction) {
      options.settings.current_correction = correctionGrid(correction, options, observations);
      const auto& g = *options.settings.current_correction;
      spdlog::info(
          "estimate: current correction on {} x {} centres {:.0f} km apart ({} "
          "coefficients), x {:.0f}..{:.0f} km, y {:.0f}..{:.0f} km",
          g.nx, g.ny, correction.spacing / 1e3, g.coefficients(), g.x_min / 1e3, g.x_max / 1e3,
          g.y_min / 1e3, g.y_max / 1e3);
    }
    problem = std::make_unique<DisplacementProblem>(scene, inputs, observations, options.settings);
  } catch (const std::invalid_argument& e) {
    spdlog::error("estimate: {}", e.what());
    return 2;
  } catch (const SceneError& e) {
    spdlog::error("estimate: {}", e.what());
    return 2;
  } catch (const std::exception& e) {
    // No buoy readable, no point in the ice: the input does not allow an estimate.
    spdlog::error("estimate: {}", e.what());
    return 2;
  }
  try {
    std::string names;
    for (const auto& key : options.settings.parameters) names += (names.empty() ? "" : ", ") + key;
    if (options.current_correction) {
      names += (names.empty() ? "" : ", ") +
               std::to_string(options.settings.current_correction->coefficients()) +
               " current-correction coefficients";
    }
    spdlog::info("estimate: {} points, {} residuals, parameters {}", problem->points().size(),
                 problem->residualCount(), names);
    const EstimationResult result = estimateParameters(*problem, options.settings);
    for (const auto& p : result.parameters) {
      spdlog::info("estimate: {} {} -> {} +- {}", p.key, p.initial, p.estimate, p.std_error);
    }
    spdlog::info("estimate: cost {} -> {}, {} iterations, {} model runs, {:.1f} s",
                 result.cost_initial, result.cost_final, result.iterations, result.model_runs,
                 result.wall_seconds);
    if (!root) return 0;
    fs::create_directories(options.output);
    nlohmann::json out = estimationJson(result);
    if (result.current_correction) addNodeLonLat(out, *inputs);
    out["settings"] = {{"scene", options.scene_path},
                       {"buoys", options.buoys},
                       {"days", options.settings.duration / 86400.0},
                       {"window_days", options.settings.window / 86400.0},
                       {"record_interval_hours", options.settings.record_interval / 3600.0},
                       {"position_error_m", options.errors.position},
                       {"model_error_m_per_s", options.settings.model_error},
                       {"prior", options.settings.use_prior},
                       {"finite_difference_fraction", options.settings.finite_difference_fraction},
                       {"rank_tolerance", options.settings.rank_tolerance},
                       {"threads", options.settings.threads},
                       {"mpi_ranks", MpiSession::size()},
                       {"split_part", options.selection.split_part},
                       {"split_parts", options.selection.split_parts},
                       {"exclude_buoys", options.selection.exclude},
                       {"current_correction", options.current_correction}};
    if (options.current_correction) {
      out["settings"]["correction_spacing_km"] = correction.spacing / 1e3;
      out["settings"]["correction_extent_m"] = correction.extent;
      out["settings"]["correction_width_factor"] = correction.prior.width_factor;
      out["settings"]["correction_sd_m_per_s"] = correction.prior.sigma_amplitude;
      out["settings"]["correction_difference_sd_m_per_s"] = correction.prior.sigma_difference;
    }
    out["buoys_used"] = observations.usedIds();
    out["buoys_withheld"] = observations.withheldIds();
    if (options.validate) {
      const auto t0 = std::chrono::steady_clock::now();
      // The runs with the initial and the estimated parameters over the same D days.
      SceneOverrides estimated;
      for (const auto& p : result.parameters)
        estimated.emplace_back(p.key, exactNumberText(p.estimate));
      const std::string initial_dir = (fs::path(options.output) / "initial").string();
      const std::string estimated_dir = (fs::path(options.output) / "estimated").string();
      const std::vector<double> no_correction;
      runWithObservations(scene, problem->inputsWith(no_correction), observations, options,
                          initial_dir);
      runWithObservations(
          withOverrides(scene, estimated),
          problem->inputsWith(result.current_correction ? result.current_correction->estimate
                                                        : no_correction),
          observations, options, estimated_dir);
      // Every buoy id in the source, so that each validation sees exactly its set.
      const auto used = observations.usedIds();
      const std::vector<std::string> not_used = idsOutside(options.buoys, used);
      out["validation"] = {
          {"used", validateRuns(options, scene, {initial_dir, estimated_dir}, not_used, "used")},
          {"withheld",
           validateRuns(options, scene, {initial_dir, estimated_dir}, used, "withheld")}};
      out["validation_wall_seconds"] =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      for (const char* set : {"used", "withheld"}) {
        if (out["validation"][set].contains("rms_reduction_fraction")) {
          spdlog::info("estimate: RMS at the {} buoys {} -> {} m/s ({:.1f}% lower)", set,
                       out["validation"][set]["initial"]["rms_vector_difference_m_per_s"].dump(),
                       out["validation"][set]["estimated"]["rms_vector_difference_m_per_s"].dump(),
                       100.0 * out["validation"][set]["rms_reduction_fraction"].get<double>());
        }
      }
    }
    out["wall_seconds"] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    writeFileAtomically(fs::path(options.output) / "estimate.json", out.dump(2) + "\n");
    spdlog::info("estimate: {}", (fs::path(options.output) / "estimate.json").string());
  } catch (const std::exception& e) {
    spdlog::error("estimate: {}", e.what());
    return 1;
  }
  return 0;
}

}  // namespace seaice
