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
#include "assimilation_scores.h"
#include "seaice/assimilation/buoy_set_validation.h"
#include "seaice/assimilation/cycled_analysis.h"
#include "seaice/assimilation/ensemble_analysis.h"
#include "seaice/assimilation/gridded_daily.h"
#include "seaice/assimilation/member_runner.h"
#include "seaice/assimilation/observations_output.h"
#include "seaice/assimilation/passive_points.h"
#include "seaice/model/engine/model.h"
#include "seaice/model/engine/simulation.h"
#include "seaice/model/io/atomic_file.h"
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
  if (method != "nudging" && method != "analysis" && method != "letkf") {
    return fail("--method " + method + ": \"nudging\", \"analysis\" or \"letkf\"");
  }
  if (threads < 0) return fail("--threads must be >= 1");
  if (members < 0 || (members > 0 && members < 2)) return fail("--members must be >= 2");
  if (members > 0 && method != "letkf") return fail("--members needs --method letkf");
  if ((method == "analysis" || method == "letkf") && !restart_file.empty()) {
    return fail("--restart with --method " + method +
                ": the analysis's correction fields and their covariance (or ensemble) are not in "
                "a restart file, so the run would not continue as it was");
  }
  if (!free_run.empty()) {
    if (!restart_file.empty()) return fail("a shared free run cannot be continued from --restart");
    if (!fs::is_regular_file(fs::path(free_run) / "summary.json")) {
      return fail("free run " + free_run + ": not a complete run (no summary.json)");
    }
  }
  if (!(max_fix_interval >= 0.0)) return fail("--max-fix-interval-days must be >= 0");
  if (max_fix_interval > 0.0 && max_fix_interval < 86400.0) {
    return fail("--max-fix-interval-days must be at least 1 (a fix interval is a day or longer)");
  }
  if (max_fix_interval > 0.0 && buoys.empty()) {
    return fail("--max-fix-interval-days needs a buoy source (--buoys) to validate against");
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
    return restartTime(options.restart_file);
  } catch (const std::exception& e) {
    throw std::invalid_argument(std::string("--restart: ") + e.what());
  }
}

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
                                   const AssimilateOptions& given,
                                   std::shared_ptr<const ModelInputs> inputs) {
  const auto wall_start = std::chrono::steady_clock::now();
  // Under mpirun the ensemble's members are spread over the ranks, and every rank runs the rest
  // the same way (the free and mean runs call the members' collective runs at the same times);
  // rank 0 writes DIR, every other rank a scratch copy in DIR/.rank-R that it removes at the end.
  AssimilateOptions options = given;
  struct Scratch {
    fs::path path;
    ~Scratch() {
      std::error_code ignored;
      if (!path.empty()) fs::remove_all(path, ignored);
    }
  } scratch;
  if (options.method == "letkf" && options.member_mpi && MpiSession::active() &&
      MpiSession::rank() > 0) {
    scratch.path = fs::path(options.output) / (".rank-" + std::to_string(MpiSession::rank()));
    options.output = scratch.path.string();
    options.quiet = true;
  }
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
  if (!free_restart.empty() && restartTime(free_restart) != start) {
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
  std::shared_ptr<EnsembleAnalysis> ensemble;  // --method letkf (ensemble_analysis.h)
  // The smoother (window_smoother.h): the filter's run goes to DIR/filter, and the product in DIR
  // is a run with the smoothed corrections.
  bool smoother = false;
  if (analysis_method) {
    const CycledAnalysisSettings settings = CycledAnalysisSettings::fromScene(scene);
    smoother = settings.mode == "smoother";
    analysis = std::make_shared<CycledAnalysis>(scene, observations, inputs, settings, start, end,
                                                threads);
  } else if (options.method == "letkf") {
    EnsembleSettings settings = EnsembleSettings::fromScene(scene);
    if (options.members > 0) settings.members = options.members;
    settings.use_mpi = options.member_mpi;
    // The members take every core while the mean run waits for them; the free run runs beside.
    ensemble = std::make_shared<EnsembleAnalysis>(
        scene, observations, inputs, settings, start, end,
        options.member_threads > 0
            ? options.member_threads
            : std::max(1, static_cast<int>(std::thread::hardware_concurrency())));
  } else {
    relaxation = std::make_shared<BuoyNudging>(observations, nudging, &nudged_points);
  }
  // The two runs, built here (so that a bad restart file fails before either starts), each with
  // its passive points started at its first time and followed at every substep.
  const fs::path filter_dir = smoother ? dir / "filter" : dir;
  auto simulation = [&](const fs::path& out, PassivePointTracker& points, bool nudged,
                        bool smoothed = false) {
    SimulationOptions s;
    s.output_dir = out.string();
    s.days = days;
    s.threads = threads;
    s.quiet = options.quiet;
    s.inputs = nudged && analysis   ? analysis->inputs()
               : nudged && ensemble ? ensemble->inputs()
                                    : inputs;
    s.restart_file = nudged ? options.restart_file : free_restart;
    auto run = std::make_unique<Simulation>(scene, s);
    points.start(run->model().time(), run->model().cells());
    if (nudged && relaxation) run->model().setVelocityRelaxation(relaxation);
    if (nudged && analysis && smoothed) {
      run->onStep([&analysis = *analysis](const Model& model) {
        if (analysis.isAnalysisTime(model.time())) analysis.beginSmoothedCycle(model);
      });
      run->onSubstep([&points, &analysis = *analysis](const SubstepView& view) {
        points.observe(view);
        analysis.observe(view);
      });
      return run;
    }
    if (nudged && analysis) {
      run->onStep([&analysis = *analysis](const Model& model) {
        if (analysis.isAnalysisTime(model.time())) analysis.analyse(model);
      });
    }
    if (nudged && ensemble) {
      // The ensemble-mean run takes the analysis mean of the parameters for each cycle.
      run->onStep([&ensemble = *ensemble, simulation = run.get()](const Model& model) {
        if (!ensemble.isAnalysisTime(model.time())) return;
        ensemble.analyse(model);
        simulation->model().setPhysicsParameters(ensemble.meanParameters());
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
  const std::unique_ptr<Simulation> nudged_run = simulation(filter_dir, nudged_points, true);
  const std::unique_ptr<Simulation> free_run =
      own_free_run ? simulation(free_dir, free_points, false) : nullptr;

  spdlog::info("assimilate: {} buoys used, {} withheld; {} run in {}, free run in {}",
               observations.usedCount(), observations.withheldCount(),
               analysis   ? "analysis"
               : ensemble ? "ensemble-mean"
                          : "nudged",
               filter_dir.string(), free_dir.string());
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
    if (ensemble) {
      ensemble->analyse(nudged_run->model());
      nudged_run->model().setPhysicsParameters(ensemble->meanParameters());
    }
    nudged_run->run();
    if (analysis) analysis->finish();
    if (smoother) {
      // Gauss-Newton against the model: each run with the smoothed corrections relinearises the
      // next smoothing; the last run is the product.
      const int outer = analysis->settings().smoother.outer_iterations;
      for (int iteration = 0; iteration < outer; ++iteration) {
        analysis->smooth();
        nudged_points.reset();
        const std::unique_ptr<Simulation> product = simulation(dir, nudged_points, true, true);
        analysis->beginSmoothedCycle(product->model());
        product->run();
        analysis->finishSmoothedRun();
      }
    }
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
  if (analysis) {
    // The correction fields each run used (correction_fields_output.h): the filter's beside its
    // run, and the smoother's product beside its own.
    const std::string plane = projection != nullptr ? projection->crs() : "cartesian";
    writeCorrectionFields((filter_dir / "corrections.nc").string(),
                          analysis->correctionFields(false), plane, scene.info.start_date,
                          scene.info.name);
    if (smoother) {
      writeCorrectionFields((dir / "corrections.nc").string(), analysis->correctionFields(true),
                            plane, scene.info.start_date, scene.info.name);
    }
  }
  if (days >= 1.0) {
    // The analysis also writes its error estimate of the daily velocity (analysis_error_map.h).
    const long start_epoch_day = static_cast<long>(daysFromDateString(scene.info.start_date));
    const VelocityErrorMaps errors =
        analysis ? analysis->errorMaps(start_epoch_day) : VelocityErrorMaps{};
    // The ensemble writes its members' mean and sd of every field beside the mean run's.
    const EnsembleDailyFields members =
        ensemble ? ensemble->memberDailyFields() : EnsembleDailyFields{};
    writeSceneGriddedDaily(dir.string(), scene, analysis ? &errors : nullptr,
                           ensemble ? &members : nullptr);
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
  result.ensemble = ensemble;
  // An analysis that takes fix intervals (cycled_analysis.h (1')) gets baselines from them too.
  const std::vector<ScoredDay> used_intervals =
      analysis || ensemble
          ? usedFixIntervalDays(scene, observations,
                                static_cast<long>(std::floor(start / 86400.0 + 1e-9)), days,
                                free_dir.string(), nudging.model_operator,
                                CycledAnalysisSettings::fromScene(scene), scored)
          : std::vector<ScoredDay>{};
  const nlohmann::ordered_json baselines =
      withheldBaselines(scored, observations, result, used_intervals);

  // The assimilating run's name in the keys: "nudged" or "analysis".
  const std::string assimilated = analysis || ensemble ? "analysis" : "nudged";
  nlohmann::ordered_json j;
  j["method"] = options.method;
  j["mode"] = analysis || ensemble ? (smoother ? "smoother" : "filter") : "nudging";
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
  if (ensemble) j["ensemble"] = ensembleJson(*ensemble);
  if (smoother) {
    // The filter's run on its own buoy-days, beside the smoothed product.
    std::vector<const VelocityPair*> used, withheld;
    const std::vector<ScoredDay> filter_days =
        scoreDays(scene, observations, static_cast<long>(std::floor(start / 86400.0 + 1e-9)), days,
                  filter_dir.string(), free_dir.string(), nudging.model_operator);
    for (const ScoredDay& s : filter_days) {
      (observations.trajectories[s.trajectory].used ? used : withheld).push_back(&s.nudged);
    }
    j["filter"] = {{"run", filter_dir.string()},
                   {"used", toJson(statistics(used))},
                   {"withheld", toJson(statistics(withheld))}};
  }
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
  if (options.max_fix_interval > 0.0) {
    // The withheld buoys at their own fix intervals: `seaice validate` of the product and the free
    // run, the interpolation baselines from the used buoys (buoy_set_validation.h).
    BuoySetValidation v;
    v.runs = {dir.string(), free_dir.string()};
    v.buoys = options.buoys;
    v.exclude = observations.usedIds();
    v.output = (dir / "validation-withheld").string();
    v.from = start;
    v.to = end;
    v.max_fix_interval = options.max_fix_interval;
    const nlohmann::json metrics = validateBuoySet(scene, v);
    j["fix_intervals_withheld"] = {
        {"directory", v.output},
        {"max_interval_days", options.max_fix_interval / 86400.0},
        {"scores", nlohmann::ordered_json::parse(metrics["fix_intervals"].dump())}};
  }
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
