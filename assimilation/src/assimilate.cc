// `seaice assimilate` (assimilate.h): nudged and free runs, their observation counterparts, the
// daily gridded fields and the innovation statistics.
#include "seaice/assimilation/assimilate.h"

#include <spdlog/spdlog.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <thread>

#include "analysis_report.h"
#include "seaice/assimilation/cycled_analysis.h"
#include "seaice/assimilation/gridded_daily.h"
#include "seaice/assimilation/observations_output.h"
#include "seaice/assimilation/passive_points.h"
#include "seaice/model/engine/model.h"
#include "seaice/model/engine/simulation.h"
#include "seaice/model/io/atomic_file.h"
#include "seaice/model/io/restart.h"
#include "seaice/model/io/time_utils.h"
#include "seaice/observations/interpolation_baseline.h"
#include "seaice/observations/model_run.h"
#include "seaice/observations/positions.h"
#include "seaice/observations/statistics.h"
#include "seaice/observations/time.h"

namespace seaice {

namespace fs = std::filesystem;

bool AssimilateOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (output.empty()) return fail("no output directory given");
  if (method != "nudging" && method != "analysis") {
    return fail("--method " + method + ": \"nudging\" or \"analysis\"");
  }
  if (threads < 0) return fail("--threads must be >= 1");
  if (method == "analysis" && !restart_file.empty()) {
    return fail(
        "--restart with --method analysis: the analysis's correction fields and their covariance "
        "are not in a restart file, so the run would not continue as it was");
  }
  if (!free_run.empty()) {
    if (!restart_file.empty()) return fail("a shared free run cannot be continued from --restart");
    if (!fs::is_regular_file(fs::path(free_run) / "summary.json")) {
      return fail("free run " + free_run + ": not a complete run (no summary.json)");
    }
  }
  if (!free_restart_file.empty() && restart_file.empty()) {
    return fail("--free-restart needs --restart");
  }
  for (const auto& [flag, file] :
       {std::pair<const char*, const std::string&>{"--restart", restart_file},
        {"--free-restart", free_restart_file}}) {
    if (!file.empty() && !fs::is_regular_file(file)) {
      return fail(std::string(flag) + " " + file + ": no such restart file");
    }
  }
  return selection.IsValid(error);
}

double assimilationStartTime(const AssimilateOptions& options) {
  if (options.restart_file.empty()) return 0.0;
  try {
    return readRestart(options.restart_file).time;
  } catch (const std::exception& e) {
    throw std::invalid_argument(std::string("--restart: ") + e.what());
  }
}

namespace {

// RMS over the used (or withheld) trajectories of the distance between the last observed position
// in the run and the passive point's model position then (m; 0 when none).
double finalPositionRms(const ObservationSet& observations,
                        const std::vector<ModelCounterpart>& model, bool used) {
  double sum = 0.0;
  long count = 0;
  for (std::size_t k = 0; k < model.size(); ++k) {
    const ObservedTrajectory& t = observations.trajectories[k];
    if (t.used != used) continue;
    for (std::size_t j = t.size(); j-- > 0;) {
      if (std::isfinite(model[k].x[j]) && std::isfinite(model[k].y[j])) {
        const double dx = model[k].x[j] - t.x[j], dy = model[k].y[j] - t.y[j];
        sum += dx * dx + dy * dy;
        ++count;
        break;
      }
    }
  }
  return count > 0 ? std::sqrt(sum / count) : 0.0;
}

// One buoy-day scored in both runs.
struct ScoredDay {
  std::size_t trajectory = 0;
  long model_day = 0;  // days since the scene start
  VelocityPair free, nudged;
};

// The observed daily velocities (positions.h's definition: displacement from 00 to 24 UTC over
// one day, at the 12 UTC position, positions bridged over gaps up to 12 h) of every trajectory on
// every day of the run, with the free and nudged models' daily velocity there (model_run.h), where
// both runs cover the buoy. ObservationSet is already on the model plane and clock, which the
// lon/lat Trajectory of positions.h is not (and synthetic buoys on an idealized plane have no
// lon/lat at all), so positions.h's rule (dailyVelocityOf) is applied to the trajectories'
// own positions (interpolatedPosition, through ObservedTrajectory::positionAt).
std::vector<ScoredDay> scoreDays(const Scene& scene, const ObservationSet& observations,
                                 long first_day, double days, const std::string& nudged_dir,
                                 const std::string& free_dir,
                                 const ObservationOperatorSettings& operator_settings) {
  const ModelRun nudged_run = ModelRun::read(nudged_dir, ModelVelocityKind::kDisplacement);
  const ModelRun free_run = ModelRun::read(free_dir, ModelVelocityKind::kDisplacement);
  const ModelVelocityOperator nudged_op(nudged_run, operator_settings);
  const ModelVelocityOperator free_op(free_run, operator_settings);
  const long first_epoch_day = static_cast<long>(daysFromDateString(scene.info.start_date));
  const double max_gap = 12.0 * 3600.0;  // s, FixedTimeSettings' default
  std::vector<ScoredDay> out;
  const long whole_days = static_cast<long>(std::floor(days + 1e-9));
  for (std::size_t k = 0; k < observations.trajectories.size(); ++k) {
    const ObservedTrajectory& t = observations.trajectories[k];
    for (long d = first_day; d < first_day + whole_days; ++d) {
      double xm, ym, buoy_u, buoy_v;
      const auto position = [&](double time, double& x, double& y) {
        return t.positionAt(time, max_gap, x, y);
      };
      if (!dailyVelocityOf(position, d * 86400.0, xm, ym, buoy_u, buoy_v)) continue;
      const long epoch_day = first_epoch_day + d;
      const ModelSample f = free_op.at(epoch_day, xm, ym);
      const ModelSample n = nudged_op.at(epoch_day, xm, ym);
      if (!f.valid || !n.valid) continue;
      VelocityPair pair;
      pair.id = t.id;
      pair.day = epoch_day;
      pair.time = epoch_day * 86400.0 + 43200.0;
      pair.x = xm;
      pair.y = ym;
      pair.buoy_u = buoy_u;
      pair.buoy_v = buoy_v;
      ScoredDay s{k, d, pair, pair};
      s.free.model_u = f.u;
      s.free.model_v = f.v;
      s.nudged.model_u = n.u;
      s.nudged.model_v = n.v;
      out.push_back(std::move(s));
    }
  }
  return out;
}

// The statistical baselines at the withheld buoy-days, from the used ones
// (interpolation_baseline.h), into `result` and as assimilation.json's "baselines" (null when
// nothing is withheld or no day has two used buoys).
nlohmann::ordered_json withheldBaselines(const std::vector<ScoredDay>& scored,
                                         const ObservationSet& observations,
                                         AssimilationResult& result) {
  std::vector<BuoyDayVelocity> used, withheld;
  for (const ScoredDay& s : scored) {
    const VelocityPair& p = s.free;
    (observations.trajectories[s.trajectory].used ? used : withheld)
        .push_back({p.id, p.day, p.x, p.y, p.buoy_u, p.buoy_v, p.model_u, p.model_v});
  }
  if (withheld.empty()) return nullptr;
  nlohmann::ordered_json out;
  // Per calendar month (YYYY-MM): the squared errors of both baselines and the buoy-days.
  std::map<std::string, std::array<double, 3>> monthly;
  const auto monthOf = [](long epoch_day) {
    const auto civil = civilFromUnix(static_cast<double>(epoch_day) * 86400.0);
    char text[8];
    std::snprintf(text, sizeof text, "%04d-%02d", civil.year % 10000, civil.month % 100);
    return std::string(text);
  };
  try {
    for (const auto quantity :
         {InterpolatedQuantity::kVelocity, InterpolatedQuantity::kInnovation}) {
      const InterpolationFit fit = fitInterpolation(used, quantity);
      std::size_t without = 0;
      const auto predicted = interpolateAt(withheld, used, quantity, fit, &without);
      const bool velocity = quantity == InterpolatedQuantity::kVelocity;
      double sum2 = 0.0;  // m^2/s^2
      for (std::size_t i = 0; i < withheld.size(); ++i) {
        const double e2 = std::pow(withheld[i].u - predicted[i][0], 2) +
                          std::pow(withheld[i].v - predicted[i][1], 2);
        sum2 += e2;
        auto& month = monthly[monthOf(withheld[i].day)];
        month[velocity ? 0 : 1] += e2;
        if (velocity) month[2] += 1.0;
      }
      const double rms = std::sqrt(sum2 / static_cast<double>(withheld.size()));
      (velocity ? result.withheld_rms_interpolation : result.withheld_rms_free_plus_innovations) =
          rms;
      out[velocity ? "interpolation" : "free_plus_interpolated_innovations"] = {
          {"withheld_rms_m_per_s", rms},
          {"buoy_days", withheld.size()},
          {"length_m", fit.length},
          {"noise_ratio", fit.noise_ratio},
          {"rms_cross_validation_m_per_s", fit.rms_cross_validation},
          {"n_without_analysis", without}};
    }
  } catch (const std::invalid_argument& e) {
    spdlog::warn("assimilate: no interpolation baselines: {}", e.what());
    return nullptr;
  }
  out["monthly"] = nlohmann::ordered_json::array();
  for (const auto& [month, sums] : monthly) {
    out["monthly"].push_back(
        {{"month", month},
         {"buoy_days", static_cast<long>(sums[2])},
         {"interpolation_rms_m_per_s", std::sqrt(sums[0] / sums[2])},
         {"free_plus_interpolated_innovations_rms_m_per_s", std::sqrt(sums[1] / sums[2])}});
  }
  out["method"] =
      "optimal interpolation of the used buoys' daily velocities, and of the free run's "
      "innovations "
      "at them added to the free run; L and the noise ratio fitted by leave-one-buoy-out "
      "cross-validation on the used buoys (docs/validation-methods.md)";
  return out;
}

InnovationStatistics statistics(const std::vector<const VelocityPair*>& pairs) {
  InnovationStatistics s;
  double su = 0.0, sv = 0.0, s2 = 0.0;
  for (const VelocityPair* p : pairs) {
    const double du = p->buoy_u - p->model_u, dv = p->buoy_v - p->model_v;
    su += du;
    sv += dv;
    s2 += du * du + dv * dv;
  }
  s.count = static_cast<long>(pairs.size());
  if (s.count > 0) {
    s.mean_u = su / s.count;
    s.mean_v = sv / s.count;
    s.rms = std::sqrt(s2 / s.count);
  }
  return s;
}

nlohmann::ordered_json toJson(const InnovationStatistics& s) {
  nlohmann::ordered_json j;
  j["count"] = s.count;
  j["mean_u_m_per_s"] = s.mean_u;
  j["mean_v_m_per_s"] = s.mean_v;
  j["rms_m_per_s"] = s.rms;
  return j;
}

nlohmann::ordered_json skillJson(const std::vector<const VelocityPair*>& pairs) {
  std::vector<VelocityPair> copy;
  copy.reserve(pairs.size());
  for (const VelocityPair* p : pairs) copy.push_back(*p);
  const SkillMetrics m = computeSkill(copy, SkillSettings{});
  nlohmann::ordered_json j;
  auto number = [](double v) { return std::isfinite(v) ? nlohmann::ordered_json(v) : nullptr; };
  j["n_observations"] = m.n_observations;
  j["rms_vector_difference_m_per_s"] = number(m.rms_vector_difference);
  j["speed_bias_fraction"] = number(m.speed_bias_fraction);
  j["angle_bias_deg"] = number(m.angle_bias_deg);
  j["vector_correlation"] = number(m.vector_correlation);
  j["mean_buoy_speed_m_per_s"] = number(m.mean_buoy_speed);
  j["mean_model_speed_m_per_s"] = number(m.mean_model_speed);
  return j;
}

}  // namespace

ObservationSet loadAssimilationObservations(const Scene& scene, const ModelInputs& inputs,
                                            const AssimilateOptions& options) {
  if (inputs.projection() == nullptr) {
    throw std::runtime_error(scene.source_path +
                             ": `seaice assimilate --buoys` needs a "
                             "map-projected scene (domain.type = \"coastline\"); idealized planes "
                             "take synthetic buoys (runAssimilation with an ObservationSet)");
  }
  const NudgingSettings nudging = NudgingSettings::fromScene(scene);
  ObservationLoadOptions load;
  load.buoys = options.buoys;
  // Half a velocity window either side, so the observed velocity (1) exists from the start.
  const double start = assimilationStartTime(options);
  load.begin = start - 0.5 * nudging.velocity_window - nudging.max_gap;
  load.end = start + runLengthDays(scene, options.days) * 86400.0 + 0.5 * nudging.velocity_window +
             nudging.max_gap;
  load.selection = options.selection;
  load.errors.position = nudging.position_error;
  return loadObservations(load, scene, *inputs.projection());
}

AssimilationResult runAssimilation(const Scene& scene, const AssimilateOptions& options,
                                   std::shared_ptr<const ModelInputs> inputs) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  if (options.buoys.empty()) throw std::invalid_argument("no buoy source given (--buoys)");
  if (!fs::exists(options.buoys)) {
    throw std::runtime_error(options.buoys + ": no such buoy file or directory");
  }
  if (!inputs) inputs = ModelInputs::load(scene);
  const ObservationSet observations = loadAssimilationObservations(scene, *inputs, options);
  return runAssimilation(scene, observations, options, inputs);
}

AssimilationResult runAssimilation(const Scene& scene, const ObservationSet& observations,
                                   const AssimilateOptions& options,
                                   std::shared_ptr<const ModelInputs> inputs) {
  const auto wall_start = std::chrono::steady_clock::now();
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  const NudgingSettings nudging = NudgingSettings::fromScene(scene);
  if (!nudging.IsValid(&error)) throw std::invalid_argument(error);
  if (observations.usedCount() == 0) {
    throw std::invalid_argument("no buoy is used for the nudging (all excluded or withheld)");
  }
  const double days = runLengthDays(scene, options.days);
  const double start = assimilationStartTime(options);  // s
  const double end = start + days * 86400.0;            // s
  const bool analysis_method = options.method == "analysis";
  if (!options.restart_file.empty() && nudging.position_relaxation) {
    throw std::invalid_argument(
        "--restart with assimilation.position_relaxation = true: the passive points the position "
        "relaxation follows are not in a restart file, so the run would not continue as it was");
  }
  // The free run's restart: given, the namesake under free/ beside the nudged one, or the same.
  std::string free_restart = options.free_restart_file;
  if (!options.restart_file.empty() && free_restart.empty()) {
    const fs::path beside = fs::path(options.restart_file).parent_path() / "free" /
                            fs::path(options.restart_file).filename();
    free_restart = fs::is_regular_file(beside) ? beside.string() : options.restart_file;
  }
  if (!free_restart.empty() && readRestart(free_restart).time != start) {
    throw std::invalid_argument("--free-restart " + free_restart +
                                " is not at the time of --restart " + options.restart_file);
  }
  if (!inputs) inputs = ModelInputs::load(scene);

  // The free run: run here into DIR/free, or one given (options.free_run) scored as it is.
  const bool own_free_run = options.free_run.empty();
  const fs::path dir(options.output);
  const fs::path free_dir = own_free_run ? dir / "free" : fs::path(options.free_run);
  std::error_code ec;
  fs::create_directories(own_free_run ? free_dir : dir, ec);
  if (ec) throw std::runtime_error(dir.string() + ": cannot create: " + ec.message());
  fs::remove(dir / "assimilation.json", ec);  // never a complete-looking stale directory

  PassivePointTracker nudged_points =
      observationTracker(observations, nudging.model_operator, end, start);
  PassivePointTracker free_points =
      observationTracker(observations, nudging.model_operator, end, start);
  int threads = options.threads;
  if (threads == 0)
    threads = std::max(1, static_cast<int>(std::thread::hardware_concurrency()) / 2);
  // The method: a velocity relaxation of the assimilating run, or the cycled analysis of forcing
  // corrections that runs a forecast at the start of every cycle (cycled_analysis.h).
  std::shared_ptr<BuoyNudging> relaxation;
  std::shared_ptr<CycledAnalysis> analysis;
  if (analysis_method) {
    analysis = std::make_shared<CycledAnalysis>(
        scene, observations, inputs, CycledAnalysisSettings::fromScene(scene), start, end, threads);
  } else {
    relaxation = std::make_shared<BuoyNudging>(observations, nudging, &nudged_points);
  }
  // The two runs, built here (so that a bad restart file fails before either starts), each with
  // its passive points started at its first time and followed at every substep.
  auto simulation = [&](const fs::path& out, PassivePointTracker& points, bool nudged) {
    SimulationOptions s;
    s.output_dir = out.string();
    s.days = days;
    s.threads = threads;
    s.quiet = options.quiet;
    s.inputs = nudged && analysis ? analysis->inputs() : inputs;
    s.restart_file = nudged ? options.restart_file : free_restart;
    auto run = std::make_unique<Simulation>(scene, s);
    points.start(run->model().time(), run->model().cells());
    if (nudged && relaxation) run->model().setVelocityRelaxation(relaxation);
    if (nudged && analysis) {
      run->onStep([&analysis = *analysis](const Model& model) {
        if (analysis.isAnalysisTime(model.time())) analysis.analyse(model);
      });
    }
    if (nudged && analysis) {
      run->onSubstep([&points, &analysis = *analysis](const SubstepView& view) {
        points.observe(view);
        analysis.observe(view);
      });
    } else {
      run->onSubstep(points.observer());
    }
    return run;
  };
  const std::unique_ptr<Simulation> nudged_run = simulation(dir, nudged_points, true);
  const std::unique_ptr<Simulation> free_run =
      own_free_run ? simulation(free_dir, free_points, false) : nullptr;

  spdlog::info("assimilate: {} buoys used, {} withheld; nudged run in {}, free run in {}",
               observations.usedCount(), observations.withheldCount(), dir.string(),
               free_dir.string());
  const auto model_start = std::chrono::steady_clock::now();
  std::exception_ptr free_failure;
  std::thread free_thread([&] {
    if (!free_run) return;
    try {
      free_run->run();
    } catch (...) {
      free_failure = std::current_exception();
    }
  });
  std::exception_ptr nudged_failure;
  try {
    if (analysis) analysis->analyse(nudged_run->model());  // the first cycle's
    nudged_run->run();
    if (analysis) analysis->finish();
  } catch (...) {
    nudged_failure = std::current_exception();
  }
  free_thread.join();
  if (nudged_failure) std::rethrow_exception(nudged_failure);
  if (free_failure) std::rethrow_exception(free_failure);
  const double model_wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - model_start).count();

  const MapProjection* projection = inputs->projection();
  const std::vector<ModelCounterpart> nudged_positions =
      modelCounterparts(observations, nudged_points);
  const std::vector<ModelCounterpart> free_positions =
      own_free_run ? modelCounterparts(observations, free_points) : std::vector<ModelCounterpart>{};
  writeObservationsNetcdf((dir / "observations.nc").string(), observations, nudged_positions, scene,
                          projection);
  if (own_free_run) {
    writeObservationsNetcdf((free_dir / "observations.nc").string(), observations, free_positions,
                            scene, projection);
  }
  if (days >= 1.0) {
    writeSceneGriddedDaily(dir.string(), scene);
    if (own_free_run) writeSceneGriddedDaily(free_dir.string(), scene);
  }

  // Innovation statistics, per day and over the run, at the used and the withheld buoys.
  const std::vector<ScoredDay> scored =
      scoreDays(scene, observations, static_cast<long>(std::floor(start / 86400.0 + 1e-9)), days,
                dir.string(), free_dir.string(), nudging.model_operator);
  struct Groups {
    std::vector<const VelocityPair*> free_used, free_withheld, nudged_used, nudged_withheld;
  };
  Groups all;
  std::map<long, Groups> per_day;
  for (const ScoredDay& s : scored) {
    const bool used = observations.trajectories[s.trajectory].used;
    Groups& day = per_day[s.model_day];
    for (Groups* g : {&all, &day}) {
      (used ? g->free_used : g->free_withheld).push_back(&s.free);
      (used ? g->nudged_used : g->nudged_withheld).push_back(&s.nudged);
    }
  }
  AssimilationResult result;
  result.free_used = statistics(all.free_used);
  result.free_withheld = statistics(all.free_withheld);
  result.nudged_used = statistics(all.nudged_used);
  result.nudged_withheld = statistics(all.nudged_withheld);
  result.reduction_withheld = result.free_withheld.rms > 0.0
                                  ? 1.0 - result.nudged_withheld.rms / result.free_withheld.rms
                                  : 0.0;
  // A shared free run carried no passive points of these observations: no final positions.
  const double unknown = std::numeric_limits<double>::quiet_NaN();
  result.position_rms_free_used =
      own_free_run ? finalPositionRms(observations, free_positions, true) : unknown;
  result.position_rms_free_withheld =
      own_free_run ? finalPositionRms(observations, free_positions, false) : unknown;
  result.position_rms_nudged_used = finalPositionRms(observations, nudged_positions, true);
  result.position_rms_nudged_withheld = finalPositionRms(observations, nudged_positions, false);
  result.used = observations.usedCount();
  result.withheld = observations.withheldCount();
  result.model_wall_seconds = model_wall;
  result.analysis = analysis;
  const nlohmann::ordered_json baselines = withheldBaselines(scored, observations, result);

  // The assimilating run's name in the keys: "nudged" or "analysis".
  const std::string assimilated = analysis ? "analysis" : "nudged";
  nlohmann::ordered_json j;
  j["method"] = options.method;
  j["mode"] = analysis ? "filter" : "nudging";
  j["scene"] = scene.info.name;
  j["scene_file"] = scene.source_path;
  j["buoys"] = options.buoys;
  j["start"] = formatDateTime(scene.info.start_date, start);
  j["end"] = formatDateTime(scene.info.start_date, end);
  j["model_days"] = days;
  j["restart"] =
      options.restart_file.empty()
          ? nlohmann::ordered_json(nullptr)
          : nlohmann::ordered_json{{assimilated, options.restart_file}, {"free", free_restart}};
  j[assimilated + "_run"] = dir.string();
  j["free_run"] = free_dir.string();
  nlohmann::ordered_json settings;
  for (const auto& [key, value] : scene.values) {
    if (key.rfind("assimilation.", 0) != 0) continue;
    std::visit([&](const auto& v) { settings[key] = v; }, value);
  }
  j["settings"] = settings;
  nlohmann::ordered_json obs;
  obs["used_count"] = observations.usedCount();
  obs["withheld_count"] = observations.withheldCount();
  obs["split"] = options.selection.split_parts > 0
                     ? std::string(options.selection.withhold_part ? "all but " : "") +
                           std::to_string(options.selection.split_part) + "/" +
                           std::to_string(options.selection.split_parts)
                     : "";
  obs["excluded"] = options.selection.exclude;
  obs["used"] = observations.usedIds();
  obs["withheld"] = observations.withheldIds();
  obs["position_error_m"] = observations.errors.position;
  j["observations"] = obs;
  nlohmann::ordered_json summary;
  summary["free"] = {{"used", toJson(result.free_used)},
                     {"withheld", toJson(result.free_withheld)}};
  summary[assimilated] = {{"used", toJson(result.nudged_used)},
                          {"withheld", toJson(result.nudged_withheld)}};
  j["innovations"] = summary;
  j["withheld_rms_free_m_per_s"] = result.free_withheld.rms;
  j["withheld_rms_" + assimilated + "_m_per_s"] = result.nudged_withheld.rms;
  j["withheld_rms_reduction"] = result.reduction_withheld;
  j["final_position_rms_m"] = {
      {"free",
       {{"used", result.position_rms_free_used}, {"withheld", result.position_rms_free_withheld}}},
      {assimilated,
       {{"used", result.position_rms_nudged_used},
        {"withheld", result.position_rms_nudged_withheld}}}};
  nlohmann::ordered_json skill;
  skill["free"] = {{"used", skillJson(all.free_used)}, {"withheld", skillJson(all.free_withheld)}};
  skill[assimilated] = {{"used", skillJson(all.nudged_used)},
                        {"withheld", skillJson(all.nudged_withheld)}};
  j["skill"] = skill;
  j["baselines"] = baselines;
  if (analysis) j["analysis"] = cycledAnalysisJson(*analysis);
  nlohmann::ordered_json daily = nlohmann::ordered_json::array();
  for (const auto& [d, g] : per_day) {
    nlohmann::ordered_json day;
    day["day"] = formatDateTime(scene.info.start_date, d * 86400.0).substr(0, 10);
    day["free"] = {{"used", toJson(statistics(g.free_used))},
                   {"withheld", toJson(statistics(g.free_withheld))}};
    day[assimilated] = {{"used", toJson(statistics(g.nudged_used))},
                        {"withheld", toJson(statistics(g.nudged_withheld))}};
    daily.push_back(day);
  }
  j["daily"] = daily;
  result.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  j["wall_seconds"] = {
      {"total", result.wall_seconds}, {"model_runs", model_wall}, {"threads_per_model", threads}};
  writeFileAtomically(dir / "assimilation.json", j.dump(2) + "\n");
  spdlog::info(
      "assimilate: daily-velocity RMS at the {} withheld buoys {:.4f} m/s free, {:.4f} m/s "
      "{} ({:+.1f}%), at the {} used {:.4f} -> {:.4f} m/s; the used buoys interpolated "
      "{:.4f}, free + interpolated innovations {:.4f} m/s; {:.1f} s",
      result.withheld, result.free_withheld.rms, result.nudged_withheld.rms, assimilated,
      -100.0 * result.reduction_withheld, result.used, result.free_used.rms, result.nudged_used.rms,
      result.withheld_rms_interpolation, result.withheld_rms_free_plus_innovations,
      result.wall_seconds);
  return result;
}

}  // namespace seaice
