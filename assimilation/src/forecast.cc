// Forecasts from the cycled analysis (forecast.h).
#include "seaice/assimilation/forecast.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "analysis_report.h"
#include "seaice/assimilation/cycled_analysis.h"
#include "seaice/assimilation/passive_points.h"
#include "seaice/model/engine/model.h"
#include "seaice/model/engine/simulation.h"
#include "seaice/model/inputs/motion_climatology.h"
#include "seaice/model/io/atomic_file.h"
#include "seaice/model/io/time_utils.h"
#include "seaice/observations/climatology_baseline.h"

namespace seaice {

namespace fs = std::filesystem;

bool ForecastOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (output.empty()) return fail("no output directory given");
  if (lead_days < 1 || lead_days > 30) return fail("--lead-days must be 1..30");
  if (threads < 0) return fail("--threads must be >= 1");
  if (days >= 0.0 && (days < 2.0 || std::abs(days - std::round(days)) > 1e-9)) {
    return fail("--days must be a whole number of days >= 2 (forecasts start on the second)");
  }
  return selection.IsValid(error);
}

namespace {

// Squared-error sums of one lead.
struct LeadSums {
  long n = 0;
  double forecast = 0.0, persistence = 0.0, free = 0.0, climatology = 0.0;  // m^2/s^2
};

double rmsOf(double sum, long n) { return n > 0 ? std::sqrt(sum / n) : 0.0; }

}  // namespace

ForecastResult runForecasts(const Scene& scene, const ForecastOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  if (options.buoys.empty()) throw std::invalid_argument("no buoy source given (--buoys)");
  if (!fs::exists(options.buoys)) {
    throw std::runtime_error(options.buoys + ": no such buoy file or directory");
  }
  const auto inputs = ModelInputs::load(scene);
  if (inputs->projection() == nullptr) {
    throw std::runtime_error(scene.source_path +
                             ": `seaice forecast --buoys` needs a map-projected scene");
  }
  const CycledAnalysisSettings settings = CycledAnalysisSettings::fromScene(scene);
  ObservationLoadOptions load;
  load.buoys = options.buoys;
  const double days = runLengthDays(scene, options.days);
  load.begin = -settings.cycle - settings.max_gap;
  load.end = (days + options.lead_days) * 86400.0 + settings.max_gap;
  load.selection = options.selection;
  load.errors.position = settings.position_error;
  const ObservationSet observations = loadObservations(load, scene, *inputs->projection());
  return runForecasts(scene, observations, options, inputs);
}

ForecastResult runForecasts(const Scene& scene, const ObservationSet& observations,
                            const ForecastOptions& options,
                            std::shared_ptr<const ModelInputs> inputs) {
  const auto wall_start = std::chrono::steady_clock::now();
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  if (observations.usedCount() == 0) throw std::invalid_argument("no buoy is used (all withheld)");
  if (!inputs) inputs = ModelInputs::load(scene);
  const double days = runLengthDays(scene, options.days);
  if (days < 2.0) throw std::invalid_argument("forecasts need at least 2 days of analysis");
  const CycledAnalysisSettings settings = CycledAnalysisSettings::fromScene(scene);
  const double cycle = settings.cycle;  // s
  const int cycles = static_cast<int>(std::lround(days * 86400.0 / cycle));
  int threads = options.threads;
  if (threads == 0) {
    threads = std::max(1, static_cast<int>(std::thread::hardware_concurrency()) / 2);
  }
  const fs::path dir(options.output);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir.string() + ": cannot create: " + ec.message());
  fs::remove(dir / "forecast.json", ec);

  CycledAnalysis analysis(scene, observations, inputs, settings, 0.0, cycles * cycle, threads);
  const ModelOptions model_options{.threads = threads};
  Model analysis_model(scene, analysis.inputs(), model_options);
  Model free_model(scene, inputs, model_options);
  Model forecast_model(scene, analysis.inputs(), model_options);
  Model free_forecast(scene, inputs, model_options);
  std::unique_ptr<MotionClimatology> climatology;
  const MapProjection* projection = inputs->projection();
  if (projection != nullptr && fs::exists(MotionClimatology::defaultDirectory() +
                                          "/icemotion.grid.monthlyclim.01.n.v3.bin")) {
    climatology = std::make_unique<MotionClimatology>(MotionClimatology::defaultDirectory());
  }
  const bool scored_withheld = observations.withheldCount() > 0;
  const double epoch = static_cast<double>(daysFromDateString(scene.info.start_date)) * 86400.0;
  std::vector<LeadSums> sums(options.lead_days);

  // The forecasts issued at t (the analysis model and the free run both at t).
  const auto issue = [&](double t) {
    std::vector<std::size_t> scored;
    PassivePointTracker analysed(settings.model_operator), free(settings.model_operator);
    std::vector<double> times;
    for (int n = 1; n <= options.lead_days; ++n) times.push_back(t + n * cycle);
    for (std::size_t k = 0; k < observations.trajectories.size(); ++k) {
      const ObservedTrajectory& o = observations.trajectories[k];
      double x, y;
      if (o.used == scored_withheld || !o.positionAt(t, settings.max_gap, x, y)) continue;
      scored.push_back(k);
      analysed.add({o.id, t, x, y, times});
      free.add({o.id, t, x, y, times});
    }
    if (scored.empty()) return;
    forecast_model.restore(analysis_model.state());
    free_forecast.restore(free_model.state());
    analysed.start(t, forecast_model.cells());
    free.start(t, free_forecast.cells());
    for (int n = 1; n <= options.lead_days; ++n) {
      analysis.setForecastCorrections(n);
      forecast_model.advanceTo(t + n * cycle, analysed.observer());
      free_forecast.advanceTo(t + n * cycle, free.observer());
    }
    for (std::size_t q = 0; q < scored.size(); ++q) {
      const ObservedTrajectory& o = observations.trajectories[scored[q]];
      double px0, py0, pxb, pyb;  // the last observed day's ends, t - T and t
      if (!o.positionAt(t - cycle, settings.max_gap, pxb, pyb) ||
          !o.positionAt(t, settings.max_gap, px0, py0)) {
        continue;
      }
      const double persistence_u = (px0 - pxb) / cycle, persistence_v = (py0 - pyb) / cycle;
      const auto& fa = analysed.recorded(q);
      const auto& ff = free.recorded(q);
      double ax = px0, ay = py0, fx = px0, fy = py0, ox = px0, oy = py0;  // the day's start
      for (int n = 1; n <= options.lead_days; ++n) {
        double x1, y1;
        const bool observed = o.positionAt(t + n * cycle, settings.max_gap, x1, y1);
        const bool modelled = static_cast<int>(fa.size()) >= n &&
                              static_cast<int>(ff.size()) >= n && fa[n - 1].valid &&
                              ff[n - 1].valid;
        if (!observed || !modelled) break;  // later leads start from this day's end
        const double u = (x1 - ox) / cycle, v = (y1 - oy) / cycle;
        const double fu = (fa[n - 1].x - ax) / cycle, fv = (fa[n - 1].y - ay) / cycle;
        const double gu = (ff[n - 1].x - fx) / cycle, gv = (ff[n - 1].y - fy) / cycle;
        LeadSums& s = sums[n - 1];
        s.forecast += (u - fu) * (u - fu) + (v - fv) * (v - fv);
        s.free += (u - gu) * (u - gu) + (v - gv) * (v - gv);
        s.persistence += std::pow(u - persistence_u, 2) + std::pow(v - persistence_v, 2);
        if (climatology) {
          DailyVelocity day;
          day.time = epoch + t + (n - 0.5) * cycle;
          day.x = 0.5 * (ox + x1);
          day.y = 0.5 * (oy + y1);
          const LonLat ll = projection->inverse({day.x, day.y});
          day.longitude = ll.lon_deg;
          day.latitude = ll.lat_deg;
          const ClimatologyPrediction c = climatologyVelocity(day, *climatology, *projection);
          s.climatology += std::pow(u - c.u, 2) + std::pow(v - c.v, 2);
        }
        ++s.n;
        ax = fa[n - 1].x;
        ay = fa[n - 1].y;
        fx = ff[n - 1].x;
        fy = ff[n - 1].y;
        ox = x1;
        oy = y1;
      }
    }
  };

  for (int k = 0; k < cycles; ++k) {
    const double t = k * cycle;
    if (k > 0) issue(t);
    analysis.analyse(analysis_model);
    analysis_model.advanceTo(t + cycle, [&](const SubstepView& view) { analysis.observe(view); });
    free_model.advanceTo(t + cycle);
    if (!options.quiet) {
      spdlog::info("forecast: {} analysed, forecasts of {} days issued",
                   formatDateTime(scene.info.start_date, t).substr(0, 10), options.lead_days);
    }
  }
  analysis.finish();

  ForecastResult result;
  result.scored_withheld = scored_withheld;
  result.used = observations.usedCount();
  result.withheld = observations.withheldCount();
  nlohmann::ordered_json leads = nlohmann::ordered_json::array();
  for (int n = 1; n <= options.lead_days; ++n) {
    const LeadSums& s = sums[n - 1];
    LeadScore score;
    score.lead_days = n;
    score.buoy_days = s.n;
    score.rms_forecast = rmsOf(s.forecast, s.n);
    score.rms_persistence = rmsOf(s.persistence, s.n);
    score.rms_free = rmsOf(s.free, s.n);
    if (climatology) score.rms_climatology = rmsOf(s.climatology, s.n);
    result.leads.push_back(score);
    leads.push_back(
        {{"lead_days", n},
         {"buoy_days", s.n},
         {"rms_forecast_m_per_s", score.rms_forecast},
         {"rms_persistence_m_per_s", score.rms_persistence},
         {"rms_free_m_per_s", score.rms_free},
         {"rms_climatology_m_per_s", climatology ? nlohmann::ordered_json(score.rms_climatology)
                                                 : nlohmann::ordered_json(nullptr)}});
  }
  result.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();

  // report.md, the figure, then forecast.json last.
  std::ostringstream md;
  md << "# Forecasts from the cycled analysis\n\n"
     << "Scene `" << scene.source_path << "` from " << scene.info.start_date << ", " << days
     << " days of analysis (`--method analysis`, mode filter), forecasts of 1 to "
     << options.lead_days << " days issued at every analysis time after the first, scored at the "
     << (scored_withheld ? "withheld" : "used (none withheld)")
     << " buoys: " << observations.usedCount() << " used, " << observations.withheldCount()
     << " withheld. Daily-velocity RMS (m/s) of observed minus predicted displacement per day "
        "(forecast.h).\n\n"
     << "| lead (days) | buoy-days | forecast | persistence | free run | climatology |\n"
     << "|---:|---:|---:|---:|---:|---:|\n";
  for (const LeadScore& s : result.leads) {
    md << "| " << s.lead_days << " | " << s.buoy_days << " | " << std::fixed;
    md.precision(4);
    md << s.rms_forecast << " | " << s.rms_persistence << " | " << s.rms_free << " | ";
    if (std::isfinite(s.rms_climatology)) {
      md << s.rms_climatology;
    } else {
      md << "n/a";
    }
    md << " |\n";
    md.unsetf(std::ios::fixed);
  }
  nlohmann::ordered_json j;
  j["scene"] = scene.info.name;
  j["scene_file"] = scene.source_path;
  j["buoys"] = options.buoys;
  j["analysis_days"] = days;
  j["lead_days"] = options.lead_days;
  j["mode"] = "filter";
  j["scored_at"] = scored_withheld ? "withheld" : "used";
  j["observations"] = {{"used_count", observations.usedCount()},
                       {"withheld_count", observations.withheldCount()},
                       {"used", observations.usedIds()},
                       {"withheld", observations.withheldIds()}};
  j["leads"] = leads;
  j["analysis"] = cycledAnalysisJson(analysis);
  j["wall_seconds"] = result.wall_seconds;
  if (options.figure) {
    const fs::path data = dir / "forecast_rms.json.tmp";
    writeFileAtomically(data, nlohmann::ordered_json{{"leads", leads}}.dump() + "\n");
    const std::string script =
        std::string(SEAICE_SOURCE_DIR) + "/experiments/scripts/forecast_figure.py";
    const std::string command = "/usr/bin/python3 '" + script + "' '" + data.string() + "' '" +
                                (dir / "forecast_rms.png").string() + "' >/dev/null 2>&1";
    if (fs::exists("/usr/bin/python3") && fs::exists(script) && std::system(command.c_str()) == 0) {
      md << "\n![RMS against lead time](forecast_rms.png)\n";
    } else {
      md << "\nNo figure: /usr/bin/python3 with matplotlib is needed for forecast_rms.png.\n";
    }
    fs::remove(data, ec);
  }
  writeFileAtomically(dir / "report.md", md.str());
  writeFileAtomically(dir / "forecast.json", j.dump(2) + "\n");
  for (const LeadScore& s : result.leads) {
    spdlog::info(
        "forecast: lead {} d, {} buoy-days: RMS {:.4f} m/s; persistence {:.4f}, free run "
        "{:.4f}, climatology {:.4f}",
        s.lead_days, s.buoy_days, s.rms_forecast, s.rms_persistence, s.rms_free, s.rms_climatology);
  }
  return result;
}

}  // namespace seaice
