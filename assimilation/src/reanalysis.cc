// The cross-validated season product (reanalysis.h).
#include "seaice/assimilation/reanalysis.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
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
#include "seaice/assimilation/member_runner.h"
#include "seaice/assimilation/region_blocks.h"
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
  if (mode != "filter" && mode != "smoother")
    return fail("--mode " + mode + ": filter or smoother");
  if (method != "analysis" && method != "letkf") {
    return fail("--method " + method + ": analysis or letkf");
  }
  if (method == "letkf" && mode == "smoother") return fail("--method letkf has no smoother");
  if (members < 0 || members == 1 || (members > 0 && method != "letkf")) {
    return fail("--members must be >= 2, with --method letkf");
  }
  if (folds < 0 || folds == 1 || folds > 20) return fail("--folds must be 0 or 2..20");
  if (threads < 0) return fail("--threads must be >= 1");
  if (region_folds < 0 || region_folds == 1 || region_folds > 20) {
    return fail("--region-folds must be 0 or 2..20");
  }
  if (region_folds > 0) {
    RegionBlocks blocks{region_block_size, region_folds};
    std::string why;
    if (!blocks.IsValid(&why)) return fail("--region-block-km: " + why);
  }
  if (selection.split_parts > 0) return fail("a --split is what the folds make; give --folds");
  if (!(max_fix_interval >= 0.0) || (max_fix_interval > 0.0 && max_fix_interval < 86400.0)) {
    return fail("--max-fix-interval-days must be 0 (off) or at least 1");
  }
  if (max_fix_interval > 0.0 && folds == 0) {
    return fail("--max-fix-interval-days scores the folds' withheld buoys: give --folds");
  }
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

nlohmann::ordered_json orNull(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

// One cross-validation run's score, and where it is.
struct ScoredRun {
  int fold = 0;
  const AssimilationResult* result = nullptr;
  std::string directory;
};

// A set of cross-validation runs (the folds by id, or the region folds) pooled: every withheld
// buoy-day once, by the run that did not use it; in all, per run and per month (from each run's
// assimilation.json), against the free run and the two statistical baselines.
struct PooledScores {
  std::vector<FoldScore> runs;
  FoldScore pooled;
  std::map<std::string, MonthSums> months;
  nlohmann::ordered_json runs_json = nlohmann::ordered_json::array();
  nlohmann::ordered_json monthly_json = nlohmann::ordered_json::array();
};

PooledScores poolScores(const std::vector<ScoredRun>& runs) {
  PooledScores out;
  double pooled_interpolation = 0.0, pooled_free_plus_oi = 0.0, withheld = 0.0, free = 0.0;
  long pooled_baseline_days = 0;
  for (const ScoredRun& run : runs) {
    const AssimilationResult& a = *run.result;
    FoldScore f;
    f.fold = run.fold;
    f.used = a.used;
    f.withheld = a.withheld;
    f.buoy_days = a.nudged_withheld.count;
    f.rms_withheld = a.nudged_withheld.rms;
    f.rms_free = a.free_withheld.rms;
    f.rms_interpolation = a.withheld_rms_interpolation;
    f.rms_free_plus_oi = a.withheld_rms_free_plus_innovations;
    out.runs.push_back(f);
    out.pooled.buoy_days += f.buoy_days;
    withheld += f.rms_withheld * f.rms_withheld * f.buoy_days;
    free += f.rms_free * f.rms_free * f.buoy_days;
    if (std::isfinite(f.rms_interpolation) && std::isfinite(f.rms_free_plus_oi)) {
      pooled_interpolation += f.rms_interpolation * f.rms_interpolation * f.buoy_days;
      pooled_free_plus_oi += f.rms_free_plus_oi * f.rms_free_plus_oi * f.buoy_days;
      pooled_baseline_days += f.buoy_days;
    }
    out.runs_json.push_back({{"fold", f.fold},
                             {"used", f.used},
                             {"withheld", f.withheld},
                             {"buoy_days", f.buoy_days},
                             {"rms_withheld_m_per_s", f.rms_withheld},
                             {"rms_free_m_per_s", f.rms_free},
                             {"rms_interpolation_m_per_s", orNull(f.rms_interpolation)},
                             {"rms_free_plus_oi_m_per_s", orNull(f.rms_free_plus_oi)},
                             {"run_directory", run.directory}});
    const nlohmann::json fold_json = readJson(fs::path(run.directory) / "assimilation.json");
    for (const auto& day : fold_json["daily"]) {
      const auto& w = day["analysis"]["withheld"];
      const long n = w["count"].get<long>();
      if (n == 0) continue;
      MonthSums& m = out.months[day["day"].get<std::string>().substr(0, 7)];
      m.n += n;
      m.analysis += std::pow(w["rms_m_per_s"].get<double>(), 2) * n;
      m.free += std::pow(day["free"]["withheld"]["rms_m_per_s"].get<double>(), 2) * n;
    }
    if (fold_json["baselines"].is_object()) {
      for (const auto& month : fold_json["baselines"]["monthly"]) {
        MonthSums& m = out.months[month["month"].get<std::string>()];
        const long n = month["buoy_days"].get<long>();
        m.interpolation += std::pow(month["interpolation_rms_m_per_s"].get<double>(), 2) * n;
        m.free_plus_oi +=
            std::pow(month["free_plus_interpolated_innovations_rms_m_per_s"].get<double>(), 2) * n;
        m.n_baselines += n;
      }
    }
  }
  const long n = out.pooled.buoy_days;
  out.pooled.rms_withheld = n > 0 ? std::sqrt(withheld / n) : NAN;
  out.pooled.rms_free = n > 0 ? std::sqrt(free / n) : NAN;
  if (pooled_baseline_days > 0) {
    out.pooled.rms_interpolation = std::sqrt(pooled_interpolation / pooled_baseline_days);
    out.pooled.rms_free_plus_oi = std::sqrt(pooled_free_plus_oi / pooled_baseline_days);
  }
  for (const auto& [month, m] : out.months) {
    if (m.n == 0) continue;
    const double oi = m.n_baselines > 0 ? std::sqrt(m.interpolation / m.n_baselines) : NAN;
    const double fo = m.n_baselines > 0 ? std::sqrt(m.free_plus_oi / m.n_baselines) : NAN;
    out.monthly_json.push_back({{"month", month},
                                {"buoy_days", m.n},
                                {"rms_withheld_m_per_s", std::sqrt(m.analysis / m.n)},
                                {"rms_free_m_per_s", std::sqrt(m.free / m.n)},
                                {"rms_interpolation_m_per_s", orNull(oi)},
                                {"rms_free_plus_oi_m_per_s", orNull(fo)}});
  }
  return out;
}

nlohmann::ordered_json pooledJson(const FoldScore& p) {
  return {{"buoy_days", p.buoy_days},
          {"rms_withheld_m_per_s", orNull(p.rms_withheld)},
          {"rms_free_m_per_s", orNull(p.rms_free)},
          {"rms_interpolation_m_per_s", orNull(p.rms_interpolation)},
          {"rms_free_plus_oi_m_per_s", orNull(p.rms_free_plus_oi)}};
}

// The markdown tables of a pooled set: per run, all, and per month.
void writeTables(std::ostream& md, const PooledScores& scores, const std::string& run_name) {
  md << "| " << run_name
     << " | used | withheld | buoy-days | analysis | free run | interpolation | free run + "
        "interpolated innovations |\n|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const FoldScore& f : scores.runs) {
    md << "| " << f.fold << " | " << f.used << " | " << f.withheld << " | " << f.buoy_days
       << " | **" << number(f.rms_withheld) << "** | " << number(f.rms_free) << " | "
       << number(f.rms_interpolation) << " | " << number(f.rms_free_plus_oi) << " |\n";
  }
  const FoldScore& p = scores.pooled;
  md << "| all | | | " << p.buoy_days << " | **" << number(p.rms_withheld) << "** | "
     << number(p.rms_free) << " | " << number(p.rms_interpolation) << " | "
     << number(p.rms_free_plus_oi) << " |\n\n"
     << "Per month, pooled:\n\n"
     << "| month | buoy-days | analysis | free run | interpolation | free run + interpolated "
        "innovations | analysis / better baseline | analysis / free run |\n"
        "|---|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& m : scores.monthly_json) {
    const double an = m["rms_withheld_m_per_s"].get<double>();
    const double fr = m["rms_free_m_per_s"].get<double>();
    const double oi = m["rms_interpolation_m_per_s"].is_number()
                          ? m["rms_interpolation_m_per_s"].get<double>()
                          : NAN;
    const double fo = m["rms_free_plus_oi_m_per_s"].is_number()
                          ? m["rms_free_plus_oi_m_per_s"].get<double>()
                          : NAN;
    md << "| " << m["month"].get<std::string>() << " | " << m["buoy_days"].get<long>() << " | **"
       << number(an) << "** | " << number(fr) << " | " << number(oi) << " | " << number(fo) << " | "
       << number(an / std::min(oi, fo)) << " | " << number(an / fr) << " |\n";
  }
  md << "\n";
}

// The folds' withheld buoys at their fix intervals (each fold's assimilation.json
// "fix_intervals_withheld", one validation per fold), pooled: the RMS over every fold's intervals
// from each fold's count and RMS, for the analysis, the free run and the two baselines.
nlohmann::ordered_json pooledFixIntervals(const std::vector<ScoredRun>& folds,
                                          double max_interval) {
  struct Sum {
    double squares = 0.0;  // (m/s)^2
    long count = 0;
  };
  const char* const rows[] = {"analysis", "free", "interpolation",
                              "free_plus_interpolated_innovations"};
  std::map<std::string, Sum> sums;
  nlohmann::ordered_json per_fold = nlohmann::ordered_json::array();
  long intervals = 0;
  for (const ScoredRun& run : folds) {
    const nlohmann::json fold = readJson(fs::path(run.directory) / "assimilation.json");
    const nlohmann::json& scores = fold["fix_intervals_withheld"]["scores"];
    if (!scores.is_object()) continue;  // the fold's buoys have no fix interval
    const nlohmann::json* skills[] = {&scores["runs"][0], &scores["runs"][1],
                                      &scores["baselines"]["interpolation"],
                                      &scores["baselines"]["model_plus_interpolated_innovations"]};
    nlohmann::ordered_json entry = {{"fold", run.fold}, {"intervals", scores["n_intervals"]}};
    intervals += scores["n_intervals"].get<long>();
    for (int r = 0; r < 4; ++r) {
      const nlohmann::json& skill = *skills[r];
      const bool scored = skill.is_object() && skill["rms_vector_difference_m_per_s"].is_number();
      entry[std::string(rows[r]) + "_rms_m_per_s"] =
          scored ? skill["rms_vector_difference_m_per_s"] : nlohmann::json(nullptr);
      if (!scored) continue;
      const double rms = skill["rms_vector_difference_m_per_s"].get<double>();
      const long n = skill["n_observations"].get<long>();
      sums[rows[r]].squares += n * rms * rms;
      sums[rows[r]].count += n;
    }
    per_fold.push_back(entry);
  }
  nlohmann::ordered_json pooled = {{"max_interval_days", max_interval / 86400.0},
                                   {"intervals", intervals}};
  for (const char* row : rows) {
    const Sum& sum = sums[row];
    pooled[std::string(row) + "_rms_m_per_s"] =
        sum.count > 0 ? nlohmann::ordered_json(std::sqrt(sum.squares / sum.count))
                      : nlohmann::ordered_json(nullptr);
  }
  pooled["folds"] = per_fold;
  return pooled;
}

std::string fixIntervalSection(const nlohmann::ordered_json& fix) {
  auto cell = [](const nlohmann::ordered_json& v) {
    return v.is_number() ? number(v.get<double>()) : std::string("n/a");
  };
  std::ostringstream md;
  md << "## Withheld buoys at their fix intervals\n\n"
     << "Mean velocity over each fix interval of 1 to " << fix["max_interval_days"].dump()
     << " days (RGPS-style points, outages; docs/validation-methods.md, \"Fix intervals\") at the "
        "folds' withheld buoys, pooled over the folds ("
     << fix["intervals"].get<long>() << " intervals), RMS (m/s):\n\n"
     << "| analysis | free run | interpolation | free run + interpolated innovations |\n"
     << "|---:|---:|---:|---:|\n"
     << "| " << cell(fix["analysis_rms_m_per_s"]) << " | " << cell(fix["free_rms_m_per_s"]) << " | "
     << cell(fix["interpolation_rms_m_per_s"]) << " | "
     << cell(fix["free_plus_interpolated_innovations_rms_m_per_s"]) << " |\n\n";
  return md.str();
}

// The report's figures (experiments/scripts/reanalysis_figures.py, from reanalysis.json and the
// product's gridded_daily.nc and corrections.nc), or a line saying why there are none.
std::string figuresSection(const fs::path& dir) {
  const std::string python = "/usr/bin/python3";
  const std::string script =
      std::string(SEAICE_SOURCE_DIR) + "/experiments/scripts/reanalysis_figures.py";
  const std::string command =
      "'" + python + "' '" + script + "' '" + dir.string() + "' >/dev/null 2>&1";
  if (!fs::exists(python) || !fs::exists(script) || std::system(command.c_str()) != 0) {
    return "\nNo figures: " + python + " with matplotlib and netCDF4 is needed for them.\n";
  }
  std::string out =
      "\n## Figures\n\n![Monthly RMS at the withheld buoys](reanalysis_monthly.png)\n";
  if (fs::exists(dir / "reanalysis_maps.png")) {
    out +=
        "\n![The product: mean speed, error estimate and current "
        "correction](reanalysis_maps.png)\n";
  }
  return out;
}

}  // namespace

ReanalysisResult runReanalysis(const Scene& scene_file, const ReanalysisOptions& options) {
  const auto wall_start = std::chrono::steady_clock::now();
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  // The mode is the analysis's (cycled_analysis.h, assimilation.analysis_mode).
  const Scene scene =
      withOverrides(scene_file, {{"assimilation.analysis_mode", "\"" + options.mode + "\""}});
  if (options.buoys.empty()) throw std::invalid_argument("no buoy source given (--buoys)");
  if (!fs::exists(options.buoys)) {
    throw std::runtime_error(options.buoys + ": no such buoy file or directory");
  }
  const fs::path dir(options.output);
  std::error_code ec;
  fs::create_directories(dir / "folds", ec);
  if (!ec && options.region_folds > 0) fs::create_directories(dir / "regions", ec);
  if (ec) throw std::runtime_error(dir.string() + ": cannot create: " + ec.message());
  fs::remove(dir / "reanalysis.json", ec);

  const auto inputs = ModelInputs::load(scene);
  AssimilateOptions base;
  base.buoys = options.buoys;
  base.days = options.days;
  base.method = options.method;
  base.members = options.members;
  base.selection = options.selection;
  base.threads = 1;
  base.quiet = true;
  const ObservationSet all = loadAssimilationObservations(scene, *inputs, base);

  // The jobs: the product, the folds 1..K (by id), the region folds 1..R (by 500 km blocks).
  enum class Kind { kProduct, kFold, kRegion };
  struct Job {
    Kind kind = Kind::kProduct;
    int fold = 0;
    AssimilateOptions options;
    ObservationSet observations;
  };
  std::vector<Job> jobs;
  {
    Job product{Kind::kProduct, 0, base, all};
    product.options.output = dir.string();
    applySelection(product.observations, product.options.selection);
    jobs.push_back(std::move(product));
  }
  for (int k = 1; k <= options.folds; ++k) {
    Job job{Kind::kFold, k, base, all};
    job.options.output = (dir / "folds" / std::to_string(k)).string();
    job.options.selection.split_part = k;
    job.options.selection.split_parts = options.folds;
    job.options.selection.withhold_part = true;
    // Its withheld buoys at their fix intervals too (the region folds withhold buoy-days, not
    // buoys, which a validation by buoy cannot select).
    job.options.max_fix_interval = options.max_fix_interval;
    applySelection(job.observations, job.options.selection);
    jobs.push_back(std::move(job));
  }
  const RegionBlocks blocks{options.region_block_size, std::max(2, options.region_folds)};
  for (int r = 1; r <= options.region_folds; ++r) {
    Job job{Kind::kRegion, r, base, {}};
    job.options.output = (dir / "regions" / std::to_string(r)).string();
    ObservationSet selected = all;
    applySelection(selected, base.selection);
    // The scoring's bridging of fixes (12 h, positions.h) decides a day's 12 UTC position.
    job.observations = withholdRegion(selected, blocks, r - 1, 12.0 * 3600.0);
    jobs.push_back(std::move(job));
  }
  int threads = options.threads;
  if (threads == 0) threads = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  // Each analysis is one model on one thread (the free run shared); an ensemble's members take the
  // threads instead, one analysis at a time.
  const int at_once = options.method == "letkf" ? 1 : threads;
  for (Job& job : jobs) {
    job.options.member_threads = threads;
    job.options.member_mpi = false;  // the jobs run on worker threads, which do not talk to MPI
  }
  // The jobs go through the member runner (member_runner.h): under mpirun job j runs on rank
  // j % size, within a rank `at_once` at a time on threads, and every rank receives every job's
  // scores. Each job writes its own directory (a file system all ranks share); rank 0 writes
  // DIR/reanalysis.json and report.md.
  const MemberRunner runner(MemberRunnerOptions{.threads = at_once, .use_mpi = true});
  const bool writer = MpiSession::rank() == 0;
  // The free run is the same for every job: run once into DIR/free (the product's), first (on
  // rank 0; the others wait for it), and scored by all.
  {
    const std::vector<MemberResult> free_run = runner.run(1, [&](std::size_t) {
      SimulationOptions free;
      free.output_dir = (dir / "free").string();
      free.days = options.days;
      free.threads = threads;
      free.quiet = true;
      free.inputs = inputs;
      runSimulation(scene, free);
      writeSceneGriddedDaily(free.output_dir, scene);
      return std::string();
    });
    if (!free_run[0].ok) throw std::runtime_error("reanalysis: the free run: " + free_run[0].error);
  }
  for (Job& job : jobs) job.options.free_run = (dir / "free").string();
  const auto nameOf = [&](const Job& job) {
    return job.kind == Kind::kProduct ? std::string("the product")
           : job.kind == Kind::kFold  ? "fold " + std::to_string(job.fold)
                                      : "region fold " + std::to_string(job.fold);
  };
  // A job's scores that the pooling needs (poolScores), as numbers; an exception on this rank is
  // kept as it was thrown (a refusal stays a refusal), one on another rank arrives as its text.
  std::vector<std::exception_ptr> failures(jobs.size());
  std::mutex log;
  const std::vector<MemberResult> done = runner.run(jobs.size(), [&](std::size_t j) {
    try {
      const AssimilationResult r =
          runAssimilation(scene, jobs[j].observations, jobs[j].options, inputs);
      if (!options.quiet) {
        const std::lock_guard<std::mutex> lock(log);
        spdlog::info("reanalysis: {} done", nameOf(jobs[j]));
      }
      return packDoubles({static_cast<double>(r.used), static_cast<double>(r.withheld),
                          static_cast<double>(r.nudged_withheld.count), r.nudged_withheld.rms,
                          r.free_withheld.rms, r.withheld_rms_interpolation,
                          r.withheld_rms_free_plus_innovations});
    } catch (...) {
      failures[j] = std::current_exception();
      throw;
    }
  });
  std::vector<AssimilationResult> results(jobs.size());
  for (std::size_t j = 0; j < jobs.size(); ++j) {
    if (failures[j]) std::rethrow_exception(failures[j]);
    if (!done[j].ok) {
      throw std::runtime_error("reanalysis: " + nameOf(jobs[j]) + ": " + done[j].error);
    }
    const std::vector<double> v = unpackDoubles(done[j].payload);
    if (v.size() != 7) throw std::runtime_error("reanalysis: bad result of " + nameOf(jobs[j]));
    AssimilationResult& r = results[j];
    r.used = static_cast<std::size_t>(v[0]);
    r.withheld = static_cast<std::size_t>(v[1]);
    r.nudged_withheld.count = static_cast<long>(v[2]);
    r.nudged_withheld.rms = v[3];
    r.free_withheld.rms = v[4];
    r.withheld_rms_interpolation = v[5];
    r.withheld_rms_free_plus_innovations = v[6];
  }

  // The scores, pooled over the folds (and over the region folds) and per month.
  std::vector<ScoredRun> fold_runs, region_runs;
  for (std::size_t j = 1; j < jobs.size(); ++j) {
    (jobs[j].kind == Kind::kFold ? fold_runs : region_runs)
        .push_back({jobs[j].fold, &results[j], jobs[j].options.output});
  }
  const PooledScores folds = poolScores(fold_runs);
  const PooledScores regions = poolScores(region_runs);
  ReanalysisResult result;
  result.folds = folds.runs;
  result.pooled = folds.pooled;
  result.regions = regions.runs;
  result.region_pooled = regions.pooled;
  result.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();

  std::ostringstream md;
  md << "# Reanalysis: " << scene.info.name << "\n\n"
     << (options.method == "letkf" ? "The ensemble filter (ensemble-mean run"
                                   : "The cycled analysis (mode " + options.mode)
     << ") with every buoy in `" << dir.string() << "`; " << options.folds
     << " more, each withholding one fold of the buoys (split by id), "
     << "in `folds/`";
  if (options.region_folds > 0) {
    md << ", and " << options.region_folds << " withholding the buoy-days in one group of "
       << number(options.region_block_size / 1e3) << " km blocks (leave-region-out), in `regions/`";
  }
  md << ". Daily-velocity RMS (m/s) at the withheld buoy-days; the baselines from the "
        "used buoys alone on the same buoy-days (docs/validation-methods.md). "
     << "Wall time " << number(result.wall_seconds) << " s, " << at_once << " runs at a time"
     << (MpiSession::size() > 1 ? " on each of " + std::to_string(MpiSession::size()) + " MPI ranks"
                                : std::string())
     << ".\n\n## Folds by buoy id\n\n";
  writeTables(md, folds, "fold");
  if (options.region_folds > 0) {
    md << "## Leave-region-out\n\n";
    writeTables(md, regions, "region fold");
  }
  nlohmann::ordered_json j;
  j["scene"] = scene.info.name;
  j["scene_file"] = scene.source_path;
  j["buoys"] = options.buoys;
  j["mode"] = options.mode;
  j["method"] = options.method;
  j["product"] = dir.string();
  j["folds_count"] = options.folds;
  j["excluded"] = options.selection.exclude;
  j["folds"] = folds.runs_json;
  j["pooled"] = pooledJson(folds.pooled);
  j["monthly"] = folds.monthly_json;
  j["region_folds_count"] = options.region_folds;
  j["region_block_km"] = options.region_block_size / 1e3;
  j["regions"] = regions.runs_json;
  j["region_pooled"] = pooledJson(regions.pooled);
  j["region_monthly"] = regions.monthly_json;
  if (options.max_fix_interval > 0.0) {
    const nlohmann::ordered_json fix = pooledFixIntervals(fold_runs, options.max_fix_interval);
    j["fix_intervals"] = fix;
    md << fixIntervalSection(fix);
  }
  j["wall_seconds"] = result.wall_seconds;
  j["runs_at_once"] = at_once;  // per MPI rank
  j["ranks"] = MpiSession::size();
  if (!writer) return result;
  writeFileAtomically(dir / "reanalysis.json", j.dump(2) + "\n");
  if (options.figure) md << figuresSection(dir);
  writeFileAtomically(dir / "report.md", md.str());
  spdlog::info(
      "reanalysis: {} folds, withheld RMS {:.4f} m/s (free {:.4f}, interpolation {:.4f}, "
      "free + interpolated innovations {:.4f}); {} region folds, {:.4f} m/s (free {:.4f}, "
      "interpolation {:.4f}, free + interpolated innovations {:.4f}); {:.0f} s",
      options.folds, result.pooled.rms_withheld, result.pooled.rms_free,
      result.pooled.rms_interpolation, result.pooled.rms_free_plus_oi, options.region_folds,
      result.region_pooled.rms_withheld, result.region_pooled.rms_free,
      result.region_pooled.rms_interpolation, result.region_pooled.rms_free_plus_oi,
      result.wall_seconds);
  return result;
}

}  // namespace seaice
