#include "seaice/observations/validate.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>

#include "seaice/model/geometry/projection.h"
#include "seaice/model/io/atomic_file.h"
#include "seaice/observations/climatology_baseline.h"
#include "seaice/observations/time.h"
#include "validate_deformation.h"
#include "validate_fix_intervals.h"
#include "validate_interpolation.h"
#include "validate_qc.h"
#include "validate_tables.h"

namespace seaice {

namespace fs = std::filesystem;
using nlohmann::json;

bool ValidateOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (runs.empty()) return fail("validate: at least one --run directory is needed");
  for (const auto& run : runs) {
    if (!fs::exists(fs::path(run) / "cells.nc"))
      return fail("validate: " + run + "/cells.nc not found");
  }
  if (!free_drift_run.empty() && !fs::exists(fs::path(free_drift_run) / "cells.nc")) {
    return fail("validate: free-drift run " + free_drift_run + "/cells.nc not found");
  }
  if (buoys.empty()) return fail("validate: --buoys is needed");
  if (!fs::exists(buoys)) return fail("validate: buoys " + buoys + " not found");
  if (output.empty()) return fail("validate: --output is needed");
  try {
    if (!from.empty()) parseIsoTime(from);
    if (!to.empty()) parseIsoTime(to);
    if (!from.empty() && !to.empty() && parseIsoTime(to) < parseIsoTime(from)) {
      return fail("validate: --to " + to + " is before --from " + from);
    }
  } catch (const std::exception& e) {
    return fail(std::string("validate: --from/--to: ") + e.what());
  }
  std::string inner;
  if (!selection.IsValid(&inner)) return fail("validate: " + inner);
  if (!model_operator.IsValid(&inner) || !qc.IsValid(&inner) || !fixed_times.IsValid(&inner) ||
      !skill.IsValid(&inner) || !csv_mapping.IsValid(&inner)) {
    return fail("validate: " + inner);
  }
  if (std::fmod(12.0 * 3600.0, fixed_times.interval) != 0.0) {
    return fail("validate: fixed-time interval must divide 12 h (00 and 12 UTC positions needed)");
  }
  if (time_series_buoys < 0) return fail("validate: time_series_buoys must be >= 0");
  if (!fixIntervalSettings().IsValid(&inner)) return fail("validate: " + inner);
  return true;
}

namespace {

struct Observation {
  DailyVelocity buoy;
  std::vector<ModelSample> runs;  // one per --run
  std::optional<ModelSample> free_drift;
};

std::vector<VelocityPair> pairsFrom(
    const std::vector<Observation>& observations,
    const std::function<std::pair<double, double>(const Observation&)>& model) {
  std::vector<VelocityPair> pairs;
  pairs.reserve(observations.size());
  for (const auto& o : observations) {
    VelocityPair p;
    p.id = o.buoy.id;
    p.time = o.buoy.time;
    p.day = o.buoy.day;
    p.x = o.buoy.x;
    p.y = o.buoy.y;
    p.longitude = o.buoy.longitude;
    p.latitude = o.buoy.latitude;
    p.buoy_u = o.buoy.u;
    p.buoy_v = o.buoy.v;
    std::tie(p.model_u, p.model_v) = model(o);
    pairs.push_back(p);
  }
  return pairs;
}

std::string breakdownTable(const std::map<std::string, SkillMetrics>& groups) {
  std::string out =
      "| group | n | speed bias | angle bias (deg) | weighted angle bias (deg) | vector phase "
      "(deg) | RMS (m/s) | vector correlation | median R^2 | bins |\n"
      "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& [key, s] : groups) {
    out += "| " + key + " | " + std::to_string(s.n_observations) + " | " +
           tableCell(s.speed_bias_fraction, 3) + " | " + tableCell(s.angle_bias_deg, 1) + " | " +
           tableCell(s.angle_bias_speed_weighted_deg, 1) + " | " +
           tableCell(s.angle_bias_vector_deg, 1) + " | " + tableCell(s.rms_vector_difference, 3) +
           " | " + tableCell(s.vector_correlation, 3) + " | " + tableCell(s.median_binned_r2, 3) +
           " | " + std::to_string(s.n_bins) + " |\n";
  }
  return out;
}

json breakdownJson(const std::map<std::string, SkillMetrics>& groups) {
  json out = json::object();
  for (const auto& [key, s] : groups) out[key] = skillMetricsJson(s);
  return out;
}

std::string modelVelocityDescription(ModelVelocityKind kind) {
  return kind == ModelVelocityKind::kDisplacement
             ? "each cell's displacement from 00 UTC of the day to 00 UTC of the next over one "
               "day, from cells.nc u_mean/v_mean"
             : "the time mean from 00 UTC of the day to 00 UTC of the next of the instantaneous "
               "cells.nc u/v, trapezoidal over the output records";
}

bool pythonHasMatplotlib(const std::string& python) {
  const std::string command = "'" + python + "' -c 'import matplotlib' >/dev/null 2>&1";
  return std::system(command.c_str()) == 0;
}

}  // namespace

int runValidation(const ValidateOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) {
    spdlog::error("{}", error);
    return 2;
  }
  try {
    runValidationOrThrow(options);
    return 0;
  } catch (const std::exception& e) {
    spdlog::error("validate: {}", e.what());
    return 1;
  }
}

void runValidationOrThrow(const ValidateOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  {
    const fs::path out_dir(options.output);
    fs::create_directories(out_dir);

    // Buoys, exclusions, QC.
    std::vector<ReadIssue> issues;
    std::vector<Trajectory> buoys =
        readTrajectorySource(options.buoys, options.csv_mapping, &issues);
    // Excluded by request, or outside the split part: left out before the QC, named in
    // metrics.json (qc.excluded_by_request).
    std::vector<std::string> excluded_found;
    std::vector<Trajectory> others;  // outside the selection: the interpolation baselines' buoys
    std::erase_if(buoys, [&](const Trajectory& t) {
      if (options.selection.uses(t.id)) return false;
      excluded_found.push_back(t.id);
      others.push_back(t);
      return true;
    });
    if (!others.empty()) qualityControl(others, options.qc);
    QcReport qc = qualityControl(buoys, options.qc);
    qc.read_issues = issues;
    qc.excluded = excluded_found;
    for (const auto& w : qc.warnings) spdlog::warn("{}", w);
    for (const auto& issue : issues) {
      spdlog::warn("{}:{}: {}", issue.file, issue.line, issue.message);
    }

    // Runs.
    std::vector<ModelRun> runs;
    for (const auto& dir : options.runs)
      runs.push_back(ModelRun::read(dir, options.model_velocity));
    std::optional<ModelRun> free_drift;
    if (!options.free_drift_run.empty())
      free_drift = ModelRun::read(options.free_drift_run, options.model_velocity);
    for (const ModelRun* run : [&] {
           std::vector<const ModelRun*> all;
           for (const auto& r : runs) all.push_back(&r);
           if (free_drift) all.push_back(&*free_drift);
           return all;
         }()) {
      if (run->projection() != options.projection) {
        throw std::runtime_error(run->directory() + "/cells.nc: projection '" + run->projection() +
                                 "' is not the validation plane '" + options.projection + "'");
      }
    }
    const MapProjection projection(options.projection);
    std::vector<std::unique_ptr<ModelVelocityOperator>> operators;
    for (const auto& run : runs) {
      operators.push_back(std::make_unique<ModelVelocityOperator>(run, options.model_operator));
    }
    std::unique_ptr<ModelVelocityOperator> free_operator;
    if (free_drift)
      free_operator = std::make_unique<ModelVelocityOperator>(*free_drift, options.model_operator);

    // Buoy-days and model samples.
    const double from = options.from.empty() ? -1e300 : parseIsoTime(options.from);
    const double to = options.to.empty() ? 1e300 : parseIsoTime(options.to) + kSecondsPerDay;
    std::vector<Observation> observations;
    std::map<std::string, json> validation_drops;
    bool any_wind = false;
    for (const auto& t : buoys) {
      const auto fixed = positionsAtFixedTimes(t, projection, options.fixed_times);
      const auto daily = dailyVelocities(fixed, projection);
      long outside = 0, uncovered = 0, kept = 0;
      for (const auto& d : daily) {
        const double day_start = static_cast<double>(d.day) * kSecondsPerDay;
        if (day_start < from || day_start >= to) {
          ++outside;
          continue;
        }
        Observation o;
        o.buoy = d;
        bool covered = true;
        for (const auto& op : operators) {
          o.runs.push_back(op->at(d.day, d.x, d.y));
          covered = covered && o.runs.back().valid;
        }
        if (free_operator) {
          o.free_drift = free_operator->at(d.day, d.x, d.y);
          covered = covered && o.free_drift->valid;
        }
        if (!covered) {
          ++uncovered;
          continue;
        }
        any_wind = any_wind || (std::isfinite(o.runs[0].wind_u) && std::isfinite(o.runs[0].wind_v));
        observations.push_back(std::move(o));
        ++kept;
      }
      validation_drops[t.id] = {{"daily_velocities", daily.size()},
                                {"outside_dates", outside},
                                {"not_covered_by_every_run", uncovered},
                                {"used", kept}};
    }
    // The linear-geostrophic baseline needs the wind; keep the observations where it is finite
    // when the run has wind at all, so that all rows score the same observations.
    long no_wind = 0;
    if (any_wind) {
      const std::size_t before = observations.size();
      std::erase_if(observations, [](const Observation& o) {
        return !(std::isfinite(o.runs[0].wind_u) && std::isfinite(o.runs[0].wind_v));
      });
      no_wind = static_cast<long>(before - observations.size());
    }
    std::set<std::string> used_buoys;
    for (const auto& o : observations) used_buoys.insert(o.buoy.id);
    if (observations.empty() && options.max_fix_interval <= 0.0) {
      spdlog::warn(
          "validate: no buoy-day has a daily velocity (fixes within 12 h of 00 and 24 "
          "UTC); observations days apart (RGPS) need --max-fix-interval-days");
    }

    // Statistics.
    std::vector<std::vector<VelocityPair>> run_pairs;
    for (std::size_t r = 0; r < runs.size(); ++r) {
      run_pairs.push_back(pairsFrom(observations, [r](const Observation& o) {
        return std::make_pair(o.runs[r].u, o.runs[r].v);
      }));
    }
    const auto zero_pairs =
        pairsFrom(observations, [](const Observation&) { return std::make_pair(0.0, 0.0); });
    std::optional<std::vector<VelocityPair>> free_pairs, geo_pairs;
    if (free_drift) {
      free_pairs = pairsFrom(observations, [](const Observation& o) {
        return std::make_pair(o.free_drift->u, o.free_drift->v);
      });
    }
    if (any_wind) {
      geo_pairs = linearGeostrophicModel(pairsFrom(observations,
                                                   [](const Observation& o) {
                                                     return std::make_pair(o.runs[0].wind_u,
                                                                           o.runs[0].wind_v);
                                                   }),
                                         options.skill);
    }
    // Buoy climatology (NSIDC-0116) at each buoy-day; zero where it has no value, so that it
    // scores the same observations.
    std::optional<std::vector<VelocityPair>> climatology_pairs;
    long climatology_unavailable = 0;
    std::optional<MotionClimatology> climatology;
    if (!options.climatology_directory.empty() &&
        fs::exists(options.climatology_directory + "/icemotion.grid.monthlyclim.01.n.v3.bin")) {
      climatology.emplace(options.climatology_directory);
      climatology_pairs = pairsFrom(observations, [&](const Observation& o) {
        const ClimatologyPrediction p = climatologyVelocity(o.buoy, *climatology, projection);
        if (!p.available) ++climatology_unavailable;
        return std::make_pair(p.u, p.v);
      });
    } else if (!options.climatology_directory.empty()) {
      spdlog::warn("NSIDC-0116 climatology not found in {}: no climatology baseline",
                   options.climatology_directory);
    }
    std::vector<SkillMetrics> run_skill;
    for (const auto& pairs : run_pairs) run_skill.push_back(computeSkill(pairs, options.skill));
    const SkillMetrics zero_skill = computeSkill(zero_pairs, options.skill);
    std::optional<SkillMetrics> free_skill, geo_skill;
    if (free_pairs) free_skill = computeSkill(*free_pairs, options.skill);
    if (geo_pairs) geo_skill = computeSkill(*geo_pairs, options.skill);
    std::optional<SkillMetrics> climatology_skill;
    if (climatology_pairs) climatology_skill = computeSkill(*climatology_pairs, options.skill);
    // Optimal interpolation of the other buoys (or each buoy from the rest), on the same
    // buoy-days; none when no day has two of them.
    // Their analysis holds the fix intervals' days too (of the buoys it interpolates).
    std::optional<BaselineAnalysis> analysis;
    std::optional<InterpolationBaselines> interpolation;
    std::optional<SkillMetrics> interpolation_skill, innovation_skill;
    try {
      analysis = baselineAnalysis(
          run_pairs[0], others, *operators[0], projection, options.fixed_times, from, to,
          fixIntervalBuoyDays(others.empty() ? buoys : others, options.fixIntervalSettings(),
                              projection, *operators[0], from, to));
      interpolation = interpolationBaselines(run_pairs[0], *analysis);
      interpolation_skill = computeSkill(interpolation->velocity_pairs, options.skill);
      innovation_skill = computeSkill(interpolation->innovation_pairs, options.skill);
    } catch (const std::invalid_argument& e) {
      spdlog::warn("validate: no interpolation baselines: {}", e.what());
    }

    // metrics.json
    json metrics;
    metrics["model_velocity"] = toString(options.model_velocity);
    metrics["model_velocity_description"] = modelVelocityDescription(options.model_velocity);
    metrics["angle_bias_in_paper_tables"] = "angle_bias_deg (unweighted mean)";
    metrics["n_observations"] = observations.size();
    metrics["n_buoys"] = used_buoys.size();
    metrics["model"] = skillMetricsJson(run_skill[0]);
    metrics["model"]["run"] = options.runs[0];
    metrics["baselines"] = {
        {"free_drift", free_skill ? skillMetricsJson(*free_skill) : json(nullptr)},
        {"linear_geostrophic", geo_skill ? skillMetricsJson(*geo_skill) : json(nullptr)},
        {"zero", skillMetricsJson(zero_skill)},
        {"climatology", climatology_skill ? skillMetricsJson(*climatology_skill) : json(nullptr)}};
    if (climatology_skill) {
      metrics["baselines"]["climatology"]["source"] = "NSIDC-0116 v3 monthly climatology";
      metrics["baselines"]["climatology"]["n_without_value"] = climatology_unavailable;
    }
    metrics["baselines"]["interpolation"] = nullptr;
    metrics["baselines"]["model_plus_interpolated_innovations"] = nullptr;
    if (interpolation) {
      metrics["baselines"]["interpolation"] = skillMetricsJson(*interpolation_skill);
      metrics["baselines"]["interpolation"].update(interpolationFitJson(*interpolation, false));
      auto& innovations = metrics["baselines"]["model_plus_interpolated_innovations"];
      innovations = skillMetricsJson(*innovation_skill);
      innovations.update(interpolationFitJson(*interpolation, true));
    }
    json run_list = json::array();
    for (std::size_t r = 0; r < runs.size(); ++r) {
      json entry = skillMetricsJson(run_skill[r]);
      entry["run"] = options.runs[r];
      run_list.push_back(entry);
    }
    metrics["runs"] = run_list;
    metrics["breakdown"] = {{"month", breakdownJson(skillByMonth(run_pairs[0], options.skill))},
                            {"season", breakdownJson(skillBySeason(run_pairs[0], options.skill))},
                            {"region", breakdownJson(skillByRegion(run_pairs[0], options.skill))}};
    metrics["settings"] = {{"interpolation_length_m", options.model_operator.interpolation_length},
                           {"kernel", options.model_operator.kernel},
                           {"model_velocity", toString(options.model_velocity)},
                           {"coverage_radius_m", options.model_operator.coverage_radius},
                           {"bin_size_m", options.skill.bin_size},
                           {"min_bin_count", options.skill.min_bin_count},
                           {"angle_min_speed_m_per_s", options.skill.angle_min_speed},
                           {"from", options.from},
                           {"to", options.to},
                           {"projection", options.projection}};
    metrics["deformation"] = deformationJson(run_pairs, options.runs, options.triangles);
    FixIntervalScores fix_intervals;
    if (options.max_fix_interval > 0.0) {
      FixIntervalScoring scoring;
      scoring.settings = options.fixIntervalSettings();
      scoring.from = from;
      scoring.to = to;
      for (const auto& op : operators) scoring.runs.push_back(op.get());
      scoring.run_names = options.runs;
      scoring.free_drift = free_operator.get();
      scoring.free_drift_name = options.free_drift_run;
      scoring.climatology = climatology ? &*climatology : nullptr;
      scoring.interpolation = analysis ? &*analysis : nullptr;
      scoring.projection = &projection;
      scoring.skill = options.skill;
      scoring.triangles = options.triangles;
      fix_intervals = scoreFixIntervals(buoys, scoring);
    }
    metrics["fix_intervals"] = fix_intervals.json;  // null without fix intervals

    const json qc_json = qcJson(qc, options.qc, validation_drops, no_wind);

    // pairs.csv for the figures (and for anyone who wants to redo the statistics).
    std::ostringstream csv;
    csv.precision(10);
    csv << "buoy_id,time,day,x,y,lon,lat,buoy_u,buoy_v";
    for (std::size_t r = 0; r < runs.size(); ++r) csv << ",run" << r << "_u,run" << r << "_v";
    csv << ",free_drift_u,free_drift_v,linear_geostrophic_u,linear_geostrophic_v\n";
    for (std::size_t i = 0; i < observations.size(); ++i) {
      const auto& b = observations[i].buoy;
      csv << b.id << ',' << formatIsoTime(b.time) << ',' << b.day << ',' << b.x << ',' << b.y << ','
          << b.longitude << ',' << b.latitude << ',' << b.u << ',' << b.v;
      for (std::size_t r = 0; r < runs.size(); ++r) {
        csv << ',' << run_pairs[r][i].model_u << ',' << run_pairs[r][i].model_v;
      }
      if (free_pairs) {
        csv << ',' << (*free_pairs)[i].model_u << ',' << (*free_pairs)[i].model_v;
      } else {
        csv << ",,";
      }
      if (geo_pairs) {
        csv << ',' << (*geo_pairs)[i].model_u << ',' << (*geo_pairs)[i].model_v;
      } else {
        csv << ",,";
      }
      csv << '\n';
    }
    std::ostringstream bins_csv;
    bins_csv.precision(10);
    bins_csv << "ix,iy,year,month,count,x_centre,y_centre,rms_vector_difference,r2\n";
    for (const auto& b : binSummaries(run_pairs[0], options.skill)) {
      bins_csv << b.key.ix << ',' << b.key.iy << ',' << b.key.year << ',' << b.key.month << ','
               << b.count << ',' << b.x_centre << ',' << b.y_centre << ','
               << b.rms_vector_difference << ','
               << (std::isfinite(b.r2) ? std::to_string(b.r2) : "") << '\n';
    }
    writeFileAtomically(out_dir / "pairs.csv", csv.str());
    writeFileAtomically(out_dir / "deformation.csv",
                        deformationCsv(run_pairs[0], options.triangles));
    writeFileAtomically(out_dir / "bins.csv", bins_csv.str());
    if (!fix_intervals.csv.empty())
      writeFileAtomically(out_dir / "fix_intervals.csv", fix_intervals.csv);

    // Figures.
    std::string figures_note;
    bool figures_made = false;
    if (options.figures) {
      const std::string script =
          options.figure_script.empty()
              ? std::string(SEAICE_SOURCE_DIR) + "/experiments/scripts/validation_figures.py"
              : options.figure_script;
      if (!fs::exists(options.python) || !pythonHasMatplotlib(options.python)) {
        figures_note = options.python + " has no matplotlib: figures skipped";
        spdlog::warn("{}", figures_note);
      } else if (!fs::exists(script)) {
        figures_note = "figure script " + script + " not found: figures skipped";
        spdlog::warn("{}", figures_note);
      } else {
        const std::string command = "'" + options.python + "' '" + script + "' --output '" +
                                    out_dir.string() + "' --time-series-buoys " +
                                    std::to_string(options.time_series_buoys) + " --projection '" +
                                    options.projection + "' --bin-size-km " +
                                    std::to_string(options.skill.bin_size / 1000.0);
        if (std::system(command.c_str()) == 0) {
          figures_made = true;
        } else {
          figures_note = "figure script failed: figures skipped (" + command + ")";
          spdlog::warn("{}", figures_note);
        }
      }
    } else {
      figures_note = "figures not requested";
    }

    // report.md
    std::ostringstream md;
    md << "# Buoy validation\n\n"
       << "Buoys: `" << options.buoys << "`; " << observations.size() << " buoy-days from "
       << used_buoys.size() << " buoys";
    if (!options.from.empty() || !options.to.empty()) {
      md << ", days " << (options.from.empty() ? "(start)" : options.from) << " to "
         << (options.to.empty() ? "(end)" : options.to);
    }
    md << ".\n\n**Model velocity: " << toString(options.model_velocity) << "** ("
       << modelVelocityDescription(options.model_velocity)
       << "), interpolated to the buoy's 12 UTC position by SPH (" << options.model_operator.kernel
       << " kernel, length " << options.model_operator.interpolation_length / 1000.0
       << " km). Buoy velocity: its displacement from 00 UTC to 00 UTC of the next day over one "
          "day, the same interval. Every row below is scored on the same buoy-days. Angle biases "
          "(positive: the model turned counter-clockwise of the buoy): the unweighted mean of the "
          "daily angle differences (the paper's \"mean angle bias\" of Tables 2 and 3), the mean "
          "weighted by buoy speed, and the phase of the complex vector correlation "
          "arg(sum conj(buoy) model). Definitions: docs/validation-methods.md.\n\n";
    md << "## Model against buoys (layout of the paper's Tables 2 and 3)\n\n" << kSkillTableHeader;
    for (std::size_t r = 0; r < runs.size(); ++r)
      md << skillTableRow("`" + options.runs[r] + "`", run_skill[r]);
    md << "\n## Baselines on the same observations\n\n" << kSkillTableHeader;
    if (free_skill) {
      md << skillTableRow("free drift (`" + options.free_drift_run + "`)", *free_skill);
    }
    if (geo_skill)
      md << skillTableRow("linear geostrophic wind (fitted per bin and month)", *geo_skill);
    md << skillTableRow("zero motion", zero_skill);
    if (climatology_skill) {
      md << skillTableRow("buoy climatology (NSIDC-0116 monthly)", *climatology_skill);
    }
    if (interpolation) {
      md << skillTableRow(interpolationRowLabel(*interpolation), *interpolation_skill);
      md << skillTableRow("`" + options.runs[0] + "` + interpolated innovations",
                          *innovation_skill);
    }
    md << "\n";
    if (interpolation) md << interpolationNote(*interpolation);
    if (!free_skill)
      md << "- Free drift: no `--free-drift-run` was given, so there is no free-drift row (null in "
            "metrics.json).\n";
    if (!geo_skill)
      md << "- Linear geostrophic: the run has no wind_u/wind_v, so there is no row.\n";
    if (climatology_skill) {
      md << "- Buoy climatology: the NSIDC-0116 monthly motion climatology (satellite and buoy "
            "motion merged, not buoys alone) of the buoy-day's month at the buoy's position; "
         << climatology_unavailable << " buoy-days without a climatology value count as zero "
         << "motion.\n";
    } else {
      md << "- Buoy climatology: the NSIDC-0116 climatology was not found (null in "
            "metrics.json).\n";
    }
    md << "- The linear geostrophic model is fitted to these same observations (in-sample), so "
          "its errors are a lower bound for a wind-only model.\n\n";
    md << "## Breakdown of the first run\n\n### By season\n\n"
       << breakdownTable(skillBySeason(run_pairs[0], options.skill)) << "\n### By month\n\n"
       << breakdownTable(skillByMonth(run_pairs[0], options.skill)) << "\n### By region\n\n"
       << breakdownTable(skillByRegion(run_pairs[0], options.skill)) << "\n"
       << deformationSection(metrics["deformation"]) << fix_intervals.markdown;
    md << "## Quality control\n\n| rule | records |\n|---|---|\n";
    const json total = countsJson(qc.total);
    for (const auto& [key, value] : total.items()) md << "| " << key << " | " << value << " |\n";
    md << "\nBuoys read: " << qc.per_trajectory.size()
       << "; excluded by request: " << qc.excluded.size()
       << "; unreadable lines or files: " << qc.read_issues.size()
       << "; buoy-days outside every run's coverage are dropped (per buoy in qc.json).\n";
    for (const auto& w : qc.warnings) md << "\n- Warning: " << w << "\n";
    md << "\n## Figures\n\n";
    if (figures_made) {
      md << "![Speed scatter](figures/speed_scatter.png)\n\n"
         << "![Angle difference](figures/angle_histogram.png)\n\n"
         << "![RMS per bin](figures/rms_map.png)\n\n"
         << "![Binned R^2](figures/r2_map.png)\n\n"
         << "![Time series](figures/time_series.png)\n\n"
         << "![Trajectories](figures/trajectories.png)\n";
    } else {
      md << figures_note << ".\n";
    }
    writeFileAtomically(out_dir / "metrics.json", metrics.dump(2) + "\n");
    writeFileAtomically(out_dir / "qc.json", qc_json.dump(2) + "\n");
    writeFileAtomically(out_dir / "report.md", md.str());
    spdlog::info("validate: {} buoy-days, {} buoys, RMS {:.4f} m/s; wrote {}", observations.size(),
                 used_buoys.size(), run_skill[0].rms_vector_difference, out_dir.string());
  }
}

}  // namespace seaice
