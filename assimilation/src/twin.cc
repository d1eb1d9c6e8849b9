// Identical-twin experiments (twin.h).
#include "seaice/assimilation/twin.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>

#include "seaice/assimilation/member_runner.h"
#include "seaice/model/engine/model.h"
#include "seaice/model/io/atomic_file.h"

namespace seaice {

namespace fs = std::filesystem;

bool TwinSettings::IsValid(std::string* error) const {
  if (ensemble < 0 || ensemble > 1000) {
    if (error) *error = "--ensemble must be in [0, 1000]";
    return false;
  }
  if (ensemble > 0 && estimation.parameters.empty()) {
    // The ensemble reports the spread of the estimated keys; a correction alone has none.
    if (error) *error = "--ensemble needs --params (the spread is reported per parameter)";
    return false;
  }
  // Every estimated key starts somewhere of the user's choosing: one missing from --start would
  // start at its truth, and the estimate would look better than it is.
  for (const auto& key : estimation.parameters) {
    const bool started =
        std::any_of(start.begin(), start.end(), [&](const auto& kv) { return kv.first == key; });
    if (!started) {
      if (error) {
        *error = "--params " + key +
                 " has no value in --start: it would start at its truth; "
                 "give it a start value (--start " +
                 key + "=...)";
      }
      return false;
    }
  }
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
  if (!truth_current.empty()) {
    if (truth_current.size() != 2) {
      if (error) *error = "--truth-current: give U,V (m/s)";
      return false;
    }
    for (double c : truth_current) {
      if (!(std::abs(c) <= kMaxCurrentCoefficient)) {
        if (error) *error = "--truth-current: each component within +-1 m/s";
        return false;
      }
    }
  }
  // The settings' own check wants a key or a correction; the correction's grid is set later.
  TwinSettings check = settings;
  if (current_correction && !check.estimation.current_correction) {
    check.estimation.current_correction.emplace();
  }
  return check.IsValid(error);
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

namespace {

// The basis functions phi_k(x, y) of the correction's grid (current_correction.h, F1).
std::vector<double> basisAt(const CurrentCorrectionGrid& grid, double x, double y) {
  std::vector<double> phi(grid.centres());
  for (int k = 0; k < grid.centres(); ++k) phi[k] = grid.basis(k, x, y);
  return phi;
}

// sqrt(g^T C g) per component: the standard error of the linear functional sum_k g_k c_k of the
// estimated coefficients (g = phi(x, y): the field (F1) at a place; g = a mean of phi: the mean
// field over places), from the coefficients' covariance C_kl = correlation_kl sd_k sd_l (the
// coefficients follow the keys in z; they are linear controls, so their sd in z is in m/s). NaN
// when no covariance was computed.
Eigen::Vector2d functionalStdError(const EstimationResult& e, const std::vector<double>& g) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto& c = *e.current_correction;
  const int centres = c.grid.centres();
  const std::size_t keys = e.parameters.size();
  if (e.correlation.size() != keys + static_cast<std::size_t>(2 * centres)) return {nan, nan};
  Eigen::Vector2d out;
  for (int component = 0; component < 2; ++component) {
    const int offset = component * centres;
    double variance = 0.0;
    for (int k = 0; k < centres; ++k) {
      for (int l = 0; l < centres; ++l) {
        variance += g[k] * g[l] * e.correlation[keys + offset + k][keys + offset + l] *
                    c.std_error[offset + k] * c.std_error[offset + l];
      }
    }
    out[component] = std::sqrt(std::max(0.0, variance));
  }
  return out;
}

// The functional of the field's mean over the points' start positions (the observed area).
std::vector<double> meanOverPoints(const CurrentCorrectionGrid& grid,
                                   const std::vector<EstimationPoint>& points) {
  std::vector<double> g(grid.centres(), 0.0);
  for (const auto& point : points) {
    const auto phi = basisAt(grid, point.start_x, point.start_y);
    for (int k = 0; k < grid.centres(); ++k) g[k] += phi[k] / points.size();
  }
  return g;
}

// The value of the functional g for coefficients c (a then b).
Eigen::Vector2d functionalValue(const std::vector<double>& g, const std::vector<double>& c) {
  const std::size_t centres = g.size();
  Eigen::Vector2d out(0.0, 0.0);
  for (std::size_t k = 0; k < centres; ++k) {
    out.x() += g[k] * c[k];
    out.y() += g[k] * c[centres + k];
  }
  return out;
}

}  // namespace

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
  // A prior is centred on the key's schema default; a twin whose truth is that default gets a
  // prior that pulls the estimate toward the truth, which real data never have.
  if (settings.estimation.use_prior) {
    for (std::size_t j = 0; j < settings.estimation.parameters.size(); ++j) {
      const std::string& key = settings.estimation.parameters[j];
      const double centre = estimableParameter(key).prior_mean;
      if (std::abs(result.truth[j] - centre) <= 1e-12 * std::max(1.0, std::abs(centre))) {
        const std::string warning =
            key + ": the prior is centred on the truth (the key's default, " +
            std::to_string(centre) +
            "): it pulls the estimate toward the truth; set a truth away from the default "
            "(--truth) to test the estimator";
        spdlog::warn("twin: {}", warning);
        result.estimation.uncertainty_warnings.push_back(warning);
      }
    }
  }
  if (result.estimation.current_correction) {
    // The truth and the estimate at the grid's nodes.
    const auto& c = *result.estimation.current_correction;
    const RadialBasisCurrent estimate(c.grid, c.estimate);
    double truth_sum = 0.0, error_sum = 0.0;
    result.current_max_error_in_std_errors = 0.0;
    for (int k = 0; k < c.grid.centres(); ++k) {
      const double x = c.grid.centreX(k), y = c.grid.centreY(k);
      const Eigen::Vector2d sd = functionalStdError(result.estimation, basisAt(c.grid, x, y));
      result.current_std_error.push_back(sd);
      const Eigen::Vector2d truth = settings.truth_current ? settings.truth_current->at(x, y, 0.0)
                                                           : Eigen::Vector2d(0.0, 0.0);
      const Eigen::Vector2d value = estimate.at(x, y, 0.0);
      result.current_truth.push_back(truth);
      result.current_estimate.push_back(value);
      for (int i = 0; i < 2; ++i) {
        const double ratio = std::abs(value[i] - truth[i]) / sd[i];
        if (!std::isfinite(ratio)) {
          result.current_max_error_in_std_errors = std::numeric_limits<double>::quiet_NaN();
        } else if (!std::isnan(result.current_max_error_in_std_errors)) {
          result.current_max_error_in_std_errors =
              std::max(result.current_max_error_in_std_errors, ratio);
        }
      }
      truth_sum += truth.squaredNorm();
      error_sum += (value - truth).squaredNorm();
    }
    const double centres = static_cast<double>(c.grid.centres());
    // The mean over the points' start positions (the observed area), truth against estimate.
    const auto& points = problem.points();
    const std::vector<double> g = meanOverPoints(c.grid, points);
    Eigen::Vector2d truth_mean(0.0, 0.0);
    if (settings.truth_current) {
      for (const auto& point : points) {
        truth_mean += settings.truth_current->at(point.start_x, point.start_y, 0.0) / points.size();
      }
    }
    result.current_mean_truth = truth_mean;
    result.current_mean_estimate = functionalValue(g, c.estimate);
    result.current_mean_std_error = functionalStdError(result.estimation, g);
    result.current_estimated = true;
    result.current_truth_rms = std::sqrt(truth_sum / centres);
    result.current_error_rms = std::sqrt(error_sum / centres);
  }
  if (settings.ensemble > 0) {
    // The same truth, other noise: each member's observations from a fresh truth run (the run is
    // deterministic, the noise is drawn last) with its own seed, estimated from the same start.
    const auto e0 = std::chrono::steady_clock::now();
    std::vector<double> first, first_clustered;
    for (const auto& p : result.estimation.parameters) {
      first.push_back(p.estimate);
      first_clustered.push_back(p.std_error_clustered);
    }
    result.ensemble_estimates.push_back(first);
    result.ensemble_clustered_std_errors.push_back(first_clustered);
    if (result.current_estimated)
      result.ensemble_current_means.push_back(result.current_mean_estimate);
    for (int member = 1; member <= settings.ensemble; ++member) {
      SyntheticBuoySettings buoys = settings.buoys;
      buoys.seed = settings.buoys.seed + static_cast<std::uint64_t>(member);
      const auto truth_inputs = settings.truth_current ? ModelInputs::withCurrentCorrection(
                                                             inputs, settings.truth_current)
                                                       : inputs;
      Model truth(truth_scene, truth_inputs, ModelOptions{.threads = 1});
      const ObservationSet noisy =
          syntheticObservations(truth, settings.estimation.duration, buoys, settings.errors);
      const DisplacementProblem member_problem(start_scene, inputs, noisy, settings.estimation);
      const EstimationResult e = estimateParameters(member_problem, settings.estimation);
      std::vector<double> values, clustered;
      for (const auto& p : e.parameters) {
        values.push_back(p.estimate);
        clustered.push_back(p.std_error_clustered);
      }
      result.ensemble_estimates.push_back(values);
      result.ensemble_clustered_std_errors.push_back(clustered);
      if (e.current_correction) {
        result.ensemble_current_means.push_back(
            functionalValue(meanOverPoints(e.current_correction->grid, member_problem.points()),
                            e.current_correction->estimate));
      }
      spdlog::info("twin: ensemble member {} (seed {}): {} iterations, cost {} -> {}", member,
                   buoys.seed, e.iterations, e.cost_initial, e.cost_final);
    }
    const std::size_t members = result.ensemble_estimates.size();
    for (std::size_t j = 0; j < first.size(); ++j) {
      double sum = 0.0, sum2 = 0.0;
      for (const auto& m : result.ensemble_estimates) sum += m[j];
      const double mean = sum / members;
      for (const auto& m : result.ensemble_estimates) sum2 += (m[j] - mean) * (m[j] - mean);
      result.ensemble_mean.push_back(mean);
      result.ensemble_std.push_back(std::sqrt(sum2 / (members - 1)));
      // The members' clustered standard errors, averaged as variances (NaN if any is missing).
      double variance = 0.0;
      for (const auto& m : result.ensemble_clustered_std_errors) variance += m[j] * m[j];
      result.ensemble_mean_clustered_std_error.push_back(std::sqrt(variance / members));
    }
    const std::size_t current_members = result.ensemble_current_means.size();
    if (current_members >= 2) {
      Eigen::Vector2d mean(0.0, 0.0), sum2(0.0, 0.0);
      for (const auto& m : result.ensemble_current_means) mean += m / current_members;
      for (const auto& m : result.ensemble_current_means) {
        sum2 += (m - mean).cwiseProduct(m - mean);
      }
      result.ensemble_current_mean_std = (sum2 / (current_members - 1)).cwiseSqrt();
    }
    result.ensemble_wall_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - e0).count();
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
    result.nudging_rms_interpolation = a.withheld_rms_interpolation;
    result.nudging_rms_free_plus_innovations = a.withheld_rms_free_plus_innovations;
  }
  return result;
}

nlohmann::json twinJson(const TwinResult& result, const TwinSettings& settings) {
  using nlohmann::json;
  auto finiteOrNull = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  json out = estimationJson(result.estimation);
  json parameters = json::object();
  for (std::size_t j = 0; j < result.estimation.parameters.size(); ++j) {
    const auto& p = result.estimation.parameters[j];
    const double error = p.estimate - result.truth[j];
    json entry = {{"truth", result.truth[j]},
                  {"start", result.start[j]},
                  {"estimate", p.estimate},
                  {"std_error", std::isfinite(p.std_error) ? json(p.std_error) : json(nullptr)},
                  {"std_error_clustered", finiteOrNull(p.std_error_clustered)},
                  {"bootstrap_std_error", finiteOrNull(p.bootstrap_std_error)},
                  {"error", error},
                  {"relative_error", result.truth[j] != 0.0 ? error / result.truth[j] : 0.0},
                  {"lower", p.lower},
                  {"upper", p.upper}};
    entry["error_in_std_errors"] =
        std::isfinite(p.std_error) && p.std_error > 0 ? json(error / p.std_error) : json(nullptr);
    if (!result.ensemble_std.empty()) {
      json members = json::array();
      for (const auto& m : result.ensemble_estimates) members.push_back(m[j]);
      entry["ensemble_mean"] = result.ensemble_mean[j];
      entry["ensemble_std"] = result.ensemble_std[j];
      entry["ensemble_estimates"] = members;
      entry["ensemble_std_over_std_error"] = std::isfinite(p.std_error) && p.std_error > 0
                                                 ? json(result.ensemble_std[j] / p.std_error)
                                                 : json(nullptr);
      // Against the errors clustered by buoy, the members' root-mean-square: near 1 when the
      // clustered errors describe the spread the formal ones miss.
      const double clustered = result.ensemble_mean_clustered_std_error[j];
      entry["ensemble_mean_std_error_clustered"] = finiteOrNull(clustered);
      entry["ensemble_std_over_std_error_clustered"] =
          std::isfinite(clustered) && clustered > 0 ? json(result.ensemble_std[j] / clustered)
                                                    : json(nullptr);
    }
    parameters[p.key] = entry;
  }
  out["parameters"] = parameters;
  if (!result.ensemble_std.empty()) {
    json seeds = json::array();
    for (int m = 0; m <= settings.ensemble; ++m) seeds.push_back(settings.buoys.seed + m);
    out["ensemble"] = {{"realisations", result.ensemble_estimates.size()},
                       {"noise_seeds", seeds},
                       {"wall_seconds", result.ensemble_wall_seconds}};
  }
  out["synthetic_buoys"] = {
      {"trajectories", result.buoys},
      {"fixes", result.observations},
      {"layout", settings.buoys.rgps ? "rgps" : settings.buoys.layout},
      {"interval_s", settings.buoys.rgps ? settings.buoys.rgps_interval : settings.buoys.interval},
      {"noise_m", settings.buoys.noise},
      {"seed", settings.buoys.seed},
      {"position_error_m", settings.errors.position}};
  out["settings"] = {{"days", settings.estimation.duration / 86400.0},
                     {"truth_current", settings.truth_current ? settings.truth_current->name()
                                                              : std::string("none")},
                     {"window_days", settings.estimation.window / 86400.0},
                     {"record_interval_hours", settings.estimation.record_interval / 3600.0},
                     {"model_error_m_per_s", settings.estimation.model_error},
                     {"prior", settings.estimation.use_prior},
                     {"finite_difference_fraction", settings.estimation.finite_difference_fraction},
                     {"rank_tolerance", settings.estimation.rank_tolerance},
                     {"threads", settings.estimation.threads}};
  // The nudging twin: daily-velocity RMS at the withheld synthetic buoys (split 2/2 of the ids)
  // of the start model, free and nudged toward the used half (split 1/2), and the statistical
  // baselines on the same buoy-days.
  if (result.nudged) {
    const auto number = [](double v) {
      return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
    };
    out["nudging"] = {{"rms_free_m_per_s", result.nudging_rms_free},
                      {"rms_nudged_m_per_s", result.nudging_rms_nudged},
                      {"reduction", result.nudging_reduction},
                      {"withheld_buoy_days", result.nudging_withheld_buoy_days},
                      {"used_buoys", result.nudging_used},
                      {"withheld_buoys", result.nudging_withheld},
                      {"baselines",
                       {{"interpolation_rms_m_per_s", number(result.nudging_rms_interpolation)},
                        {"free_plus_interpolated_innovations_rms_m_per_s",
                         number(result.nudging_rms_free_plus_innovations)}}},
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
                       {"v_m_per_s", result.current_estimate[k].y()},
                       {"u_std_error_m_per_s", finiteOrNull(result.current_std_error[k].x())},
                       {"v_std_error_m_per_s", finiteOrNull(result.current_std_error[k].y())}});
    }
    out["current_correction"]["twin"] = {
        {"mean_over_points",
         {{"truth_u_m_per_s", result.current_mean_truth.x()},
          {"truth_v_m_per_s", result.current_mean_truth.y()},
          {"u_m_per_s", result.current_mean_estimate.x()},
          {"v_m_per_s", result.current_mean_estimate.y()},
          {"u_std_error_m_per_s", finiteOrNull(result.current_mean_std_error.x())},
          {"v_std_error_m_per_s", finiteOrNull(result.current_mean_std_error.y())}}},
        {"truth_rms_at_nodes_m_per_s", result.current_truth_rms},
        {"error_rms_at_nodes_m_per_s", result.current_error_rms},
        {"max_error_in_std_errors", finiteOrNull(result.current_max_error_in_std_errors)},
        {"nodes", nodes}};
    if (result.ensemble_current_means.size() >= 2) {
      json members = json::array();
      for (const auto& m : result.ensemble_current_means) members.push_back({m.x(), m.y()});
      out["current_correction"]["twin"]["ensemble"] = {
          {"mean_over_points_m_per_s", members},
          {"u_std_m_per_s", result.ensemble_current_mean_std.x()},
          {"v_std_m_per_s", result.ensemble_current_mean_std.y()}};
    }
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
  try {
    if (options.current_correction) {
      const std::vector<double> domain = {
          scene.number("domain.x_min_km") * 1e3, scene.number("domain.x_max_km") * 1e3,
          scene.number("domain.y_min_km") * 1e3, scene.number("domain.y_max_km") * 1e3};
      options.settings.estimation.current_correction =
          correctionGridFor(currentCorrectionSettings(scene), domain);
      const auto& g = *options.settings.estimation.current_correction;
      spdlog::info(
          "twin: current correction on {} x {} centres, x {:.0f}..{:.0f} km, y "
          "{:.0f}..{:.0f} km, R {:.0f} km",
          g.nx, g.ny, g.x_min / 1e3, g.x_max / 1e3, g.y_min / 1e3, g.y_max / 1e3, g.radius() / 1e3);
    }
  } catch (const std::exception& e) {
    spdlog::error("twin: {}", e.what());
    return 2;
  }
  if (!options.truth_current.empty()) {
    options.settings.truth_current =
        std::make_shared<UniformField>(options.truth_current[0], options.truth_current[1]);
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
