#include "seaice/model/engine/simulation.h"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string_view>
#include <utility>

#include "seaice/model/engine/interval_velocity.h"
#include "seaice/model/engine/model.h"
#include "seaice/model/io/atomic_file.h"
#include "seaice/model/io/restart.h"
#include "seaice/model/io/time_utils.h"
#include "seaice/model/io/trajectory_output.h"

namespace seaice {

namespace fs = std::filesystem;

namespace {

void appendRecord(TrajectoryWriter& writer, const Model& model, IntervalVelocityTracker& tracker) {
  std::vector<double> wu, wv, lon, lat, u_mean, v_mean, interval;
  model.windAtCells(wu, wv);
  tracker.record(model.time(), model.cells(), u_mean, v_mean, interval);
  TrajectoryExtras extras;
  extras.wind_u = wu;
  extras.wind_v = wv;
  extras.u_mean = u_mean;
  extras.v_mean = v_mean;
  extras.mean_velocity_interval = interval;
  if (model.projection() != nullptr) {
    model.lonLatAtCells(lon, lat);
    extras.lon = lon;
    extras.lat = lat;
  }
  writer.append(model.time(), model.cells(), extras);
}

// Progress of a run: on a terminal a line rewritten at most once a second; into a log (stderr not
// a terminal) a line at most once a minute, so that a long run in a batch job says how far it is
// and short runs stay quiet; and, with a progress file, that file rewritten at most every 10 s.
class Progress {
 public:
  Progress(bool quiet, const std::string& start_date, double days, std::string file)
      : enabled_(!quiet),
        tty_(isatty(fileno(stderr)) != 0),
        start_date_(start_date),
        days_(days),
        file_(std::move(file)) {}
  void update(const Model& model, double wall_seconds, double model_days_done, bool force) {
    const double rate = wall_seconds > 0 ? model_days_done / (wall_seconds / 60.0) : 0.0;
    const double minutes_left = rate > 0 ? (days_ - model_days_done) / rate : 0.0;
    const std::string date = formatDateTime(start_date_, model.time());
    const long long substeps = model.counters().substeps_accepted;
    if (enabled_ && tty_ && (force || wall_seconds - last_tty_ >= 1.0)) {
      last_tty_ = wall_seconds;
      std::fprintf(stderr, "\r%s  substeps %lld  cells %zu  %.2f model days/wall min   ",
                   date.c_str(), substeps, model.cells().size(), rate);
      std::fflush(stderr);
    }
    if (enabled_ && !tty_ && !force && wall_seconds - last_log_ >= 60.0) {
      last_log_ = wall_seconds;
      spdlog::info(
          "{}: {:.2f} of {:.2f} days, {} substeps, {} cells, {:.2f} model days/wall min, "
          "about {:.0f} min left",
          date, model_days_done, days_, substeps, model.cells().size(), rate, minutes_left);
    }
    if (!file_.empty() && (force || wall_seconds - last_file_ >= 10.0)) {
      last_file_ = wall_seconds;
      char line[256];
      std::snprintf(line, sizeof line,
                    "%s  %.3f of %.3f days  substeps %lld  cells %zu  wall %.0f s  left %.0f s\n",
                    date.c_str(), model_days_done, days_, substeps, model.cells().size(),
                    wall_seconds, 60.0 * minutes_left);
      writeFileAtomically(file_, std::string_view(line));
    }
  }
  void finish() {
    if (enabled_ && tty_) std::fprintf(stderr, "\n");
  }

 private:
  bool enabled_, tty_;
  std::string start_date_;
  double days_;
  std::string file_;
  double last_tty_ = -1.0, last_file_ = -1e9, last_log_ = 0.0;
};

}  // namespace

double restartTime(const std::string& restart_file) { return readRestart(restart_file).time; }

double runLengthDays(const Scene& scene, double days) {
  const bool given = days >= 0.0;
  if (!given) days = scene.info.duration / 86400.0;
  const double steps = days * 86400.0 / scene.numerics.full_step;
  if (std::abs(steps - std::round(steps)) > 1e-6) {
    std::ostringstream msg;
    msg << (given ? "the run's length (--days) " : "scene.duration_days = ") << days
        << " days is no whole number of full steps (numerics.full_step_days = "
        << scene.numerics.full_step / 86400.0 << "): the model advances a full step at a time, "
        << "so choose a multiple of it";
    throw SceneError(msg.str());
  }
  return days;
}

struct Simulation::Run {
  Scene scene;
  SimulationOptions options;
  std::chrono::steady_clock::time_point wall_start;
  std::unique_ptr<Model> model;
  IntervalVelocityTracker tracker;  // cells.nc's mean velocities over the output interval
  SubstepObserver on_substep;
  std::vector<ModelCallback> on_step, on_output;
  std::vector<RestartCallback> on_restart;
  bool done = false;
};

Simulation::Simulation(const Scene& scene, SimulationOptions options)
    : run_(std::make_unique<Run>()) {
  run_->scene = scene;
  run_->options = std::move(options);
  run_->wall_start = std::chrono::steady_clock::now();
  runLengthDays(scene, run_->options.days);  // refused before the output directory is made
  const fs::path dir(run_->options.output_dir);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec)
    throw std::runtime_error(dir.string() + ": cannot create output directory: " + ec.message());
  fs::remove(dir / "summary.json", ec);

  ModelOptions model_options;
  model_options.threads = run_->options.threads;
  const auto& inputs = run_->options.inputs;
  if (run_->options.restart_file.empty()) {
    run_->model = inputs ? std::make_unique<Model>(scene, inputs, model_options)
                         : std::make_unique<Model>(scene, model_options);
  } else {
    const RestartState restart = readRestart(run_->options.restart_file);
    run_->tracker.restore(restart.output_anchors);
    run_->model = std::make_unique<Model>(scene, restart, model_options);
  }
}

Simulation::~Simulation() = default;

Model& Simulation::model() { return *run_->model; }
void Simulation::onSubstep(SubstepObserver observer) { run_->on_substep = std::move(observer); }
void Simulation::onStep(ModelCallback callback) { run_->on_step.push_back(std::move(callback)); }
void Simulation::onOutput(ModelCallback callback) {
  run_->on_output.push_back(std::move(callback));
}
void Simulation::onRestart(RestartCallback callback) {
  run_->on_restart.push_back(std::move(callback));
}

SimulationResult runSimulation(const Scene& scene, const SimulationOptions& options) {
  return Simulation(scene, options).run();
}

SimulationResult Simulation::run() {
  if (run_->done) throw std::logic_error("Simulation::run: a simulation runs once");
  run_->done = true;
  const Scene& scene = run_->scene;
  const SimulationOptions& options = run_->options;
  const auto wall_start = run_->wall_start;
  const fs::path dir(options.output_dir);
  std::unique_ptr<Model>& model = run_->model;
  IntervalVelocityTracker& tracker = run_->tracker;
  writeFileAtomically(dir / "scene.toml", scene.resolved_toml);

  const double start_time = model->time();
  const double days = runLengthDays(scene, options.days);
  const double end_time = start_time + days * 86400.0;
  const double step = scene.numerics.full_step;
  const double volume_start = model->iceVolume();
  const VolumeBudget budget_start = model->budget();
  const RunCounters counters_start = model->counters();
  const std::size_t cells_start = model->cells().size();
  const std::vector<GateTransport> gates_start = model->gateTransports();

  TrajectoryOutputOptions out;
  out.scene_name = scene.info.name;
  out.start_date = scene.info.start_date + " 00:00:00";
  out.output_interval = scene.output.interval;
  if (model->projection() != nullptr) {
    out.projection = model->projection()->crs();
    out.geographic = true;
  }
  const fs::path cells_path = dir / "cells.nc";
  std::unique_ptr<TrajectoryWriter> writer;
  if (!options.restart_file.empty() && fs::exists(cells_path)) {
    writer = TrajectoryWriter::reopen(cells_path.string());
  } else {
    writer = std::make_unique<TrajectoryWriter>(cells_path.string(), out);
    tracker = IntervalVelocityTracker{};  // a new file: its first record has no previous one
    appendRecord(*writer, *model, tracker);
    for (const auto& callback : run_->on_output) callback(*model);
  }
  // Cells without an anchor (a restart file without them) start their interval now.
  tracker.observe(model->time(), model->cells());
  // Output and restart times are multiples of their intervals from the scene start.
  auto next_multiple = [&](double interval) {
    return interval > 0.0 ? (std::floor(start_time / interval + 1e-9) + 1.0) * interval : INFINITY;
  };
  double next_output = next_multiple(scene.output.interval);
  double next_restart = next_multiple(scene.output.restart_interval);

  spdlog::info("{}: {} cells, {} coastal cells, from {} for {:.2f} days, output in {}",
               scene.info.name, model->cells().size(), model->coast().size(),
               formatDateTime(scene.info.start_date, start_time), days, dir.string());
  Progress progress(options.quiet, scene.info.start_date, days, options.progress_file);
  const double eps = 1e-6 * step;
  while (model->time() < end_time - eps) {
    if (run_->on_substep) {
      model->advanceTo(model->time() + step, run_->on_substep);  // = step(), observed
    } else {
      model->step();
    }
    for (const auto& callback : run_->on_step) callback(*model);
    const double t = model->time();
    tracker.observe(t, model->cells());  // anchors the cells born in this step
    if (t >= next_output - eps) {
      appendRecord(*writer, *model, tracker);
      for (const auto& callback : run_->on_output) callback(*model);
      while (next_output <= t + eps) next_output += scene.output.interval;
    }
    if (t >= next_restart - eps && t < end_time - eps) {
      RestartState r = model->restartState();
      r.next_output_time = next_output;
      r.output_anchors = tracker.anchors(model->cells());
      const std::string path =
          (dir / ("restart_" + fileTimeStamp(scene.info.start_date, t) + ".nc")).string();
      writeRestart(path, r);
      for (const auto& callback : run_->on_restart) callback(*model, path);
      while (next_restart <= t + eps) next_restart += scene.output.restart_interval;
    }
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    progress.update(*model, wall, (t - start_time) / 86400.0, false);
  }
  progress.update(
      *model, std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count(),
      (model->time() - start_time) / 86400.0, true);
  progress.finish();
  RestartState final_state = model->restartState();
  final_state.next_output_time = next_output;
  final_state.output_anchors = tracker.anchors(model->cells());
  const std::string final_path =
      (dir / ("restart_" + fileTimeStamp(scene.info.start_date, model->time()) + ".nc")).string();
  writeRestart(final_path, final_state);
  for (const auto& callback : run_->on_restart) callback(*model, final_path);
  writer->close();

  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  const VolumeBudget& b = model->budget();
  const RunCounters& c = model->counters();
  const double model_days = (model->time() - start_time) / 86400.0;
  nlohmann::ordered_json j;
  j["scene"] = scene.info.name;
  j["start"] = formatDateTime(scene.info.start_date, start_time);
  j["end"] = formatDateTime(scene.info.start_date, model->time());
  j["model_days"] = model_days;
  j["full_steps"] = c.full_steps - counters_start.full_steps;
  j["substeps_accepted"] = c.substeps_accepted - counters_start.substeps_accepted;
  j["substeps_rejected"] = c.substeps_rejected - counters_start.substeps_rejected;
  j["rhs_evaluations"] = c.rhs_evaluations - counters_start.rhs_evaluations;
  j["wall_seconds"] = wall;
  j["threads"] = model->threads();
  j["cells_start"] = cells_start;
  j["cells_end"] = model->cells().size();
  j["coast_cells"] = model->coast().size();
  j["cells_removed"] = c.cells_removed - counters_start.cells_removed;
  j["cells_merged"] = c.cells_merged - counters_start.cells_merged;
  j["cells_created"] = c.cells_created - counters_start.cells_created;
  j["cells_left_domain"] = c.cells_left_domain - counters_start.cells_left_domain;
  // Pushes onto land or through a wall: returned to the water, or removed where that fails (the
  // removed ones' ice is booked as volume_budget.on_land_m3).
  j["cells_pushed_onto_land"] = c.cells_on_land - counters_start.cells_on_land;
  j["ice_volume_start_m3"] = volume_start;
  j["ice_volume_end_m3"] = model->iceVolume();
  nlohmann::ordered_json budget;
  budget["dynamics_m3"] = b.dynamics - budget_start.dynamics;
  budget["thermodynamics_m3"] = b.thermodynamics - budget_start.thermodynamics;
  budget["cells_removed_m3"] = b.cells_removed - budget_start.cells_removed;
  budget["left_domain_m3"] = b.left_domain - budget_start.left_domain;
  budget["on_land_m3"] = b.on_land - budget_start.on_land;
  budget["held_fields_m3"] = b.held - budget_start.held;
  const double booked = b.total() - budget_start.total();
  budget["residual_m3"] = model->iceVolume() - volume_start - booked;
  j["volume_budget"] = budget;
  j["max_speed_m_per_s"] = c.max_speed;
  j["stress_solver"] = scene.numerics.stress_solver;
  j["mevp_subcycles"] = c.mevp_subcycles - counters_start.mevp_subcycles;
  j["mevp_residual_max"] = c.mevp_residual_max;
  j["mevp_alpha_max"] = c.mevp_alpha_max;
  {
    const long long outer = c.substeps_accepted - counters_start.substeps_accepted;
    const double residual_mean =
        scene.numerics.stress_solver == "mevp" && outer > 0
            ? (c.mevp_residual_sum - counters_start.mevp_residual_sum) / static_cast<double>(outer)
            : 0.0;
    j["mevp_residual_mean"] = residual_mean;
    // Every cell's own residual after every outer step of this run: a coast or an ice edge that
    // does not converge cannot hide in the global norm.
    const ResidualHistogram cells = c.mevp_cell_residuals.since(counters_start.mevp_cell_residuals);
    j["mevp_cell_residual_p95"] = cells.quantile(0.95);
    j["mevp_cell_residual_max"] = c.mevp_cell_residual_max;
    const long long unconverged = c.mevp_unconverged_steps - counters_start.mevp_unconverged_steps;
    const long long stagnated = c.mevp_stagnated_steps - counters_start.mevp_stagnated_steps;
    j["mevp_unconverged_steps"] = unconverged;
    j["mevp_stagnated_steps"] = stagnated;
    // Where most of the forces stay unbalanced the velocities are not the VP solution, and a
    // user reading only the output would not know. The usual cause is strong or thick ice at rest:
    // where the whole pack sits at the viscosity cap the iteration needs 4-7 times its adaptive
    // alpha in subcycles (docs/stability.md: 1 000 for alpha 155, 10 000 for alpha 1 400).
    if (residual_mean > kMevpUnconvergedResidual) {
      spdlog::warn(
          "{}: mEVP did not converge: mean residual {:.3f} of the forces (summary.json "
          "mevp_residual_mean); the largest alpha was {:.0f} against numerics.mevp_subcycles = {}. "
          "Raise numerics.mevp_subcycles (where the pack sits at the viscosity cap it needs about "
          "5 times alpha), set numerics.mevp_residual_target (more subcycles where needed), or "
          "use numerics.stress_solver = \"explicit\"",
          scene.info.name, residual_mean, c.mevp_alpha_max, scene.numerics.mevp_subcycles);
    }
    // Outer steps that ended above a residual target, at the maximum or stagnated.
    if (scene.numerics.stress_solver == "mevp" && unconverged > 0) {
      spdlog::warn(
          "{}: {} of {} mEVP outer steps ended above the residual targets "
          "(numerics.mevp_residual_target = {}, numerics.mevp_cell_residual_target = {}; worst "
          "global residual {:.3g}, cells' 95th percentile {:.3g}), {} of them because a block of "
          "subcycles no longer lowered it (numerics.mevp_stagnation_ratio), the others at "
          "numerics.mevp_max_subcycles = {}; the largest alpha was {:.0f} (summary.json "
          "mevp_unconverged_steps)",
          scene.info.name, unconverged, outer, scene.numerics.mevp_residual_target,
          scene.numerics.mevp_cell_residual_target, c.mevp_residual_max, cells.quantile(0.95),
          stagnated, scene.numerics.mevp_max_subcycles, c.mevp_alpha_max);
    }
  }
  nlohmann::ordered_json gates = nlohmann::ordered_json::object();
  // This run's transports, like the counters above (the model's totals run from the scene start).
  for (std::size_t g = 0; g < gates_start.size(); ++g) {
    const GateTransport& total = model->gateTransports()[g];
    gates[total.name] = {{"ice_area_m2", total.area - gates_start[g].area},
                         {"ice_volume_m3", total.volume - gates_start[g].volume}};
  }
  j["gate_transports"] = gates;
  j["rhs_evaluations_per_model_day"] =
      model_days > 0
          ? static_cast<double>(c.rhs_evaluations - counters_start.rhs_evaluations) / model_days
          : 0.0;
  j["substeps_per_model_day"] =
      model_days > 0
          ? static_cast<double>(c.substeps_accepted - counters_start.substeps_accepted) / model_days
          : 0.0;
  writeFileAtomically(dir / "summary.json", j.dump(2) + "\n");

  spdlog::info("{}: done, {:.2f} model days in {:.1f} s, {} cells, {} substeps, {} RHS evaluations",
               scene.info.name, model_days, wall, model->cells().size(),
               c.substeps_accepted - counters_start.substeps_accepted,
               c.rhs_evaluations - counters_start.rhs_evaluations);
  SimulationResult result;
  result.model_days = model_days;
  result.wall_seconds = wall;
  result.summary_path = (dir / "summary.json").string();
  return result;
}

}  // namespace seaice
