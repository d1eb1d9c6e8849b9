// The cross-validated season product (reanalysis.h).
#include "seaice/assimilation/reanalysis.h"

#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "seaice/assimilation/assimilate.h"
#include "seaice/assimilation/gridded_daily.h"
#include "seaice/assimilation/synthetic_buoys.h"
#include "seaice/model/engine/simulation.h"
#include "seaice/model/io/atomic_file.h"

namespace seaice {

namespace fs = std::filesystem;

bool ReanalysisOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (output.empty()) return fail("no output directory given");
  if (mode == "smoother") {
    return fail("--mode smoother: not built yet; the filter (--mode filter) is the product");
  }
  if (mode != "filter") return fail("--mode " + mode + ": filter or smoother");
  if (folds < 0 || folds == 1 || folds > 20) return fail("--folds must be 0 or 2..20");
  if (threads < 0) return fail("--threads must be >= 1");
  if (selection.split_parts > 0) return fail("a --split is what the folds make; give --folds");
  return selection.IsValid(error);
}

namespace {

// Sums of squares per month (YYYY-MM) of the pooled withheld scores.
struct MonthSums {
  long n = 0;
  double analysis = 0.0, free = 0.0, interpolation = 0.0, free_plus_oi = 0.0;  // m^2/s^2
  long n_baselines = 0;
};

nlohmann::json readJson(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path.string() + ": cannot read");
  return nlohmann::json::parse(in);
}

std::string number(double v) {
  if (!std::isfinite(v)) return "n/a";
  std::ostringstream s;
  s.precision(4);
  s << std::fixed << v;
  return s.str();
}

}  // namespace

ReanalysisResult runReanalysis(const Scene& scene, const ReanalysisOptions& options) {
  const auto wall_start = std::chrono::steady_clock::now();
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  if (options.buoys.empty()) throw std::invalid_argument("no buoy source given (--buoys)");
  if (!fs::exists(options.buoys)) {
    throw std::runtime_error(options.buoys + ": no such buoy file or directory");
  }
  const fs::path dir(options.output);
  std::error_code ec;
  fs::create_directories(dir / "folds", ec);
  if (ec) throw std::runtime_error(dir.string() + ": cannot create: " + ec.message());
  fs::remove(dir / "reanalysis.json", ec);

  const auto inputs = ModelInputs::load(scene);
  AssimilateOptions base;
  base.buoys = options.buoys;
  base.days = options.days;
  base.method = "analysis";
  base.selection = options.selection;
  base.threads = 1;
  base.quiet = true;
  const ObservationSet all = loadAssimilationObservations(scene, *inputs, base);

  // The jobs: the product (0) and the folds 1..K.
  struct Job {
    int fold = 0;
    AssimilateOptions options;
    ObservationSet observations;
  };
  std::vector<Job> jobs;
  for (int k = 0; k <= options.folds; ++k) {
    Job job{k, base, all};
    if (k == 0) {
      job.options.output = dir.string();
    } else {
      job.options.output = (dir / "folds" / std::to_string(k)).string();
      job.options.selection.split_part = k;
      job.options.selection.split_parts = options.folds;
      job.options.selection.withhold_part = true;
    }
    applySelection(job.observations, job.options.selection);
    jobs.push_back(std::move(job));
  }
  int threads = options.threads;
  if (threads == 0) threads = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const int at_once = threads;  // each analysis is one model on one thread (the free run shared)
  // The free run is the same for every job: run once into DIR/free (the product's), first, and
  // scored by all.
  {
    SimulationOptions free;
    free.output_dir = (dir / "free").string();
    free.days = options.days;
    free.threads = threads;
    free.quiet = true;
    free.inputs = inputs;
    runSimulation(scene, free);
    writeSceneGriddedDaily(free.output_dir, scene);
  }
  for (Job& job : jobs) job.options.free_run = (dir / "free").string();
  std::vector<AssimilationResult> results(jobs.size());
  std::vector<std::exception_ptr> failures(jobs.size());
  std::atomic<std::size_t> next{0};
  std::mutex log;
  const auto worker = [&] {
    for (std::size_t j = next++; j < jobs.size(); j = next++) {
      try {
        results[j] = runAssimilation(scene, jobs[j].observations, jobs[j].options, inputs);
        if (!options.quiet) {
          const std::lock_guard<std::mutex> lock(log);
          spdlog::info("reanalysis: {} done", j == 0 ? std::string("the product")
                                                     : "fold " + std::to_string(jobs[j].fold));
        }
      } catch (...) {
        failures[j] = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < at_once; ++t) pool.emplace_back(worker);
  for (std::thread& t : pool) t.join();
  for (const std::exception_ptr& f : failures) {
    if (f) std::rethrow_exception(f);
  }

  // The folds' scores, pooled over the folds and per month.
  ReanalysisResult result;
  std::map<std::string, MonthSums> months;
  double pooled_interpolation = 0.0, pooled_free_plus_oi = 0.0;
  long pooled_baseline_days = 0;
  nlohmann::ordered_json folds = nlohmann::ordered_json::array();
  for (std::size_t j = 1; j < jobs.size(); ++j) {
    const AssimilationResult& a = results[j];
    FoldScore f;
    f.fold = jobs[j].fold;
    f.used = a.used;
    f.withheld = a.withheld;
    f.buoy_days = a.nudged_withheld.count;
    f.rms_withheld = a.nudged_withheld.rms;
    f.rms_free = a.free_withheld.rms;
    f.rms_interpolation = a.withheld_rms_interpolation;
    f.rms_free_plus_oi = a.withheld_rms_free_plus_innovations;
    result.folds.push_back(f);
    result.pooled.buoy_days += f.buoy_days;
    result.pooled.rms_withheld += f.rms_withheld * f.rms_withheld * f.buoy_days;
    result.pooled.rms_free += f.rms_free * f.rms_free * f.buoy_days;
    if (std::isfinite(f.rms_interpolation) && std::isfinite(f.rms_free_plus_oi)) {
      pooled_interpolation += f.rms_interpolation * f.rms_interpolation * f.buoy_days;
      pooled_free_plus_oi += f.rms_free_plus_oi * f.rms_free_plus_oi * f.buoy_days;
      pooled_baseline_days += f.buoy_days;
    }
    folds.push_back({{"fold", f.fold},
                     {"used", f.used},
                     {"withheld", f.withheld},
                     {"buoy_days", f.buoy_days},
                     {"rms_withheld_m_per_s", f.rms_withheld},
                     {"rms_free_m_per_s", f.rms_free},
                     {"rms_interpolation_m_per_s", std::isfinite(f.rms_interpolation)
                                                       ? nlohmann::ordered_json(f.rms_interpolation)
                                                       : nlohmann::ordered_json(nullptr)},
                     {"rms_free_plus_oi_m_per_s", std::isfinite(f.rms_free_plus_oi)
                                                      ? nlohmann::ordered_json(f.rms_free_plus_oi)
                                                      : nlohmann::ordered_json(nullptr)},
                     {"run_directory", jobs[j].options.output}});
    const nlohmann::json fold_json =
        readJson(fs::path(jobs[j].options.output) / "assimilation.json");
    for (const auto& day : fold_json["daily"]) {
      const auto& w = day["analysis"]["withheld"];
      const long n = w["count"].get<long>();
      if (n == 0) continue;
      MonthSums& m = months[day["day"].get<std::string>().substr(0, 7)];
      m.n += n;
      m.analysis += std::pow(w["rms_m_per_s"].get<double>(), 2) * n;
      m.free += std::pow(day["free"]["withheld"]["rms_m_per_s"].get<double>(), 2) * n;
    }
    if (fold_json["baselines"].is_object()) {
      for (const auto& month : fold_json["baselines"]["monthly"]) {
        MonthSums& m = months[month["month"].get<std::string>()];
        const long n = month["buoy_days"].get<long>();
        m.interpolation += std::pow(month["interpolation_rms_m_per_s"].get<double>(), 2) * n;
        m.free_plus_oi +=
            std::pow(month["free_plus_interpolated_innovations_rms_m_per_s"].get<double>(), 2) * n;
        m.n_baselines += n;
      }
    }
  }
  const long pooled_n = result.pooled.buoy_days;
  if (pooled_n > 0) {
    result.pooled.rms_withheld = std::sqrt(result.pooled.rms_withheld / pooled_n);
    result.pooled.rms_free = std::sqrt(result.pooled.rms_free / pooled_n);
  }
  if (pooled_baseline_days > 0) {
    result.pooled.rms_interpolation = std::sqrt(pooled_interpolation / pooled_baseline_days);
    result.pooled.rms_free_plus_oi = std::sqrt(pooled_free_plus_oi / pooled_baseline_days);
  }
  result.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();

  std::ostringstream md;
  md << "# Reanalysis: " << scene.info.name << "\n\n"
     << "The cycled analysis (mode " << options.mode << ") with every buoy in `" << dir.string()
     << "`; " << options.folds << " more, each withholding one fold of the buoys (split by id), "
     << "in `folds/`. Daily-velocity RMS (m/s) at the withheld buoys; the baselines from the "
        "used buoys alone on the same buoy-days (docs/validation-methods.md). "
     << "Wall time " << number(result.wall_seconds) << " s, " << at_once << " runs at a time.\n\n"
     << "| fold | used | withheld | buoy-days | analysis | free run | interpolation | free run + "
        "interpolated innovations |\n|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const FoldScore& f : result.folds) {
    md << "| " << f.fold << " | " << f.used << " | " << f.withheld << " | " << f.buoy_days
       << " | **" << number(f.rms_withheld) << "** | " << number(f.rms_free) << " | "
       << number(f.rms_interpolation) << " | " << number(f.rms_free_plus_oi) << " |\n";
  }
  md << "| all | | | " << pooled_n << " | **" << number(result.pooled.rms_withheld) << "** | "
     << number(result.pooled.rms_free) << " | " << number(result.pooled.rms_interpolation) << " | "
     << number(result.pooled.rms_free_plus_oi) << " |\n\n"
     << "Per month, pooled over the folds:\n\n"
     << "| month | buoy-days | analysis | free run | interpolation | free run + interpolated "
        "innovations | analysis / better baseline |\n|---|---:|---:|---:|---:|---:|---:|\n";
  nlohmann::ordered_json monthly = nlohmann::ordered_json::array();
  for (const auto& [month, m] : months) {
    if (m.n == 0) continue;
    const double an = std::sqrt(m.analysis / m.n), fr = std::sqrt(m.free / m.n);
    const double oi = m.n_baselines > 0 ? std::sqrt(m.interpolation / m.n_baselines) : NAN;
    const double fo = m.n_baselines > 0 ? std::sqrt(m.free_plus_oi / m.n_baselines) : NAN;
    md << "| " << month << " | " << m.n << " | **" << number(an) << "** | " << number(fr) << " | "
       << number(oi) << " | " << number(fo) << " | " << number(an / std::min(oi, fo)) << " |\n";
    monthly.push_back({{"month", month},
                       {"buoy_days", m.n},
                       {"rms_withheld_m_per_s", an},
                       {"rms_free_m_per_s", fr},
                       {"rms_interpolation_m_per_s",
                        std::isfinite(oi) ? nlohmann::ordered_json(oi) : nlohmann::ordered_json()},
                       {"rms_free_plus_oi_m_per_s", std::isfinite(fo) ? nlohmann::ordered_json(fo)
                                                                      : nlohmann::ordered_json()}});
  }
  nlohmann::ordered_json j;
  j["scene"] = scene.info.name;
  j["scene_file"] = scene.source_path;
  j["buoys"] = options.buoys;
  j["mode"] = options.mode;
  j["method"] = "analysis";
  j["product"] = dir.string();
  j["folds_count"] = options.folds;
  j["excluded"] = options.selection.exclude;
  j["folds"] = folds;
  const auto pooledNumber = [](double v) {
    return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
  };
  j["pooled"] = {{"buoy_days", pooled_n},
                 {"rms_withheld_m_per_s", pooledNumber(result.pooled.rms_withheld)},
                 {"rms_free_m_per_s", pooledNumber(result.pooled.rms_free)},
                 {"rms_interpolation_m_per_s", pooledNumber(result.pooled.rms_interpolation)},
                 {"rms_free_plus_oi_m_per_s", pooledNumber(result.pooled.rms_free_plus_oi)}};
  j["monthly"] = monthly;
  j["wall_seconds"] = result.wall_seconds;
  j["runs_at_once"] = at_once;
  writeFileAtomically(dir / "report.md", md.str());
  writeFileAtomically(dir / "reanalysis.json", j.dump(2) + "\n");
  spdlog::info(
      "reanalysis: {} folds, withheld RMS {:.4f} m/s (free {:.4f}, interpolation {:.4f}, "
      "free + interpolated innovations {:.4f}); {:.0f} s",
      options.folds, result.pooled.rms_withheld, result.pooled.rms_free,
      result.pooled.rms_interpolation, result.pooled.rms_free_plus_oi, result.wall_seconds);
  return result;
}

}  // namespace seaice
