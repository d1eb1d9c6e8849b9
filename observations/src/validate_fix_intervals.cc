// `seaice validate`'s scores at the observations' own intervals (validate_fix_intervals.h).
#include "validate_fix_intervals.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "seaice/observations/climatology_baseline.h"
#include "seaice/observations/time.h"
#include "validate_deformation.h"
#include "validate_tables.h"

namespace seaice {

namespace {

using nlohmann::json;

// One scored interval: the interval, its days, and every run's mean over them.
struct ScoredInterval {
  FixInterval interval;
  std::vector<IntervalDay> days;
  std::vector<std::array<double, 2>> runs;  // m/s, per run
  std::optional<std::array<double, 2>> free_drift;
};

// The interval mean sum_d w_d f(day d, p(s_d)) of a daily model field, or nothing where the
// operator does not cover one of the days.
std::optional<std::array<double, 2>> intervalMean(const ModelVelocityOperator& op,
                                                  const FixInterval& f,
                                                  const std::vector<IntervalDay>& days) {
  std::array<double, 2> mean = {0.0, 0.0};
  for (const IntervalDay& d : days) {
    const ModelSample s = op.at(d.day, f.xAt(d.share), f.yAt(d.share));
    if (!s.valid) return std::nullopt;
    mean[0] += d.weight * s.u;
    mean[1] += d.weight * s.v;
  }
  return mean;
}

VelocityPair pairOf(const FixInterval& f, double share, long day, const MapProjection& projection) {
  VelocityPair p;
  p.id = f.id;
  p.time = f.start + share * f.duration();
  p.day = day;
  p.x = f.xAt(share);
  p.y = f.yAt(share);
  const LonLat geographic = projection.inverse(Point2(p.x, p.y));
  p.longitude = geographic.lon_deg;
  p.latitude = geographic.lat_deg;
  p.buoy_u = f.u;
  p.buoy_v = f.v;
  return p;
}

// Groups of intervals that share their start and end within `tolerance` (s), as each pair's `day`
// (the triangulation's grouping key), in order of start.
std::vector<VelocityPair> groupedByTimes(std::vector<VelocityPair> pairs,
                                         const std::vector<ScoredInterval>& scored,
                                         double tolerance) {
  std::vector<std::size_t> order(scored.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return std::make_pair(scored[a].interval.start, scored[a].interval.end) <
           std::make_pair(scored[b].interval.start, scored[b].interval.end);
  });
  long group = -1;
  double group_start = 0.0, group_end = 0.0;  // s, the group's first interval
  for (std::size_t i : order) {
    const FixInterval& f = scored[i].interval;
    if (group < 0 || std::abs(f.start - group_start) > tolerance ||
        std::abs(f.end - group_end) > tolerance) {
      ++group;
      group_start = f.start;
      group_end = f.end;
    }
    pairs[i].day = group;
  }
  return pairs;
}

}  // namespace

std::vector<BuoyDayVelocity> fixIntervalBuoyDays(const std::vector<Trajectory>& trajectories,
                                                 const FixIntervalSettings& settings,
                                                 const MapProjection& projection,
                                                 const ModelVelocityOperator& first_run,
                                                 double from, double to) {
  std::vector<BuoyDayVelocity> out;
  for (const Trajectory& t : trajectories) {
    for (const FixInterval& f : fixIntervals(t, projection, settings)) {
      if (f.start < from || f.end > to) continue;
      for (const IntervalDay& d : noonsOfInterval(f.start, f.end)) {
        const double x = f.xAt(d.share), y = f.yAt(d.share);
        const ModelSample m = first_run.at(d.day, x, y);
        if (!m.valid) continue;
        out.push_back({f.id, d.day, x, y, f.u, f.v, m.u, m.v});
      }
    }
  }
  return out;
}

FixIntervalScores scoreFixIntervals(const std::vector<Trajectory>& trajectories,
                                    const FixIntervalScoring& in) {
  const MapProjection& projection = *in.projection;
  FixIntervalScores out;
  std::vector<ScoredInterval> scored;
  long outside = 0, uncovered = 0;
  std::set<std::string> buoys;
  for (const Trajectory& t : trajectories) {
    for (FixInterval& f : fixIntervals(t, projection, in.settings)) {
      if (f.start < in.from || f.end > in.to) {
        ++outside;
        continue;
      }
      ScoredInterval s;
      s.days = daysOfInterval(f.start, f.end);
      bool covered = true;
      for (const ModelVelocityOperator* op : in.runs) {
        const auto mean = intervalMean(*op, f, s.days);
        covered = covered && mean.has_value();
        if (mean) s.runs.push_back(*mean);
      }
      if (in.free_drift) {
        s.free_drift = intervalMean(*in.free_drift, f, s.days);
        covered = covered && s.free_drift.has_value();
      }
      if (!covered) {
        ++uncovered;
        continue;
      }
      buoys.insert(f.id);
      s.interval = std::move(f);
      scored.push_back(std::move(s));
    }
  }
  out.intervals = scored.size();
  if (scored.empty() && outside == 0 && uncovered == 0) return out;  // no fix interval at all

  // The intervals as pairs at their midpoint, and every row's model.
  std::vector<VelocityPair> pairs;
  double duration_sum = 0.0;  // s
  for (const ScoredInterval& s : scored) {
    pairs.push_back(pairOf(s.interval, 0.5,
                           dayIndex(s.interval.start + 0.5 * s.interval.duration()), projection));
    duration_sum += s.interval.duration();
  }
  const auto rowOf = [&](const auto& model_of) {
    std::vector<std::array<double, 2>> model;
    for (const ScoredInterval& s : scored) model.push_back(model_of(s));
    return withModelVelocities(pairs, model);
  };
  std::vector<std::vector<VelocityPair>> run_pairs;
  for (std::size_t r = 0; r < in.runs.size(); ++r) {
    run_pairs.push_back(rowOf([r](const ScoredInterval& s) { return s.runs[r]; }));
  }
  const auto zero_pairs = rowOf([](const ScoredInterval&) {
    return std::array<double, 2>{0.0, 0.0};
  });
  std::optional<std::vector<VelocityPair>> free_pairs, climatology_pairs, velocity_oi,
      innovation_oi;
  if (in.free_drift) free_pairs = rowOf([](const ScoredInterval& s) { return *s.free_drift; });
  long climatology_unavailable = 0;  // interval-days without a climatology value (zero motion)
  if (in.climatology) {
    climatology_pairs = rowOf([&](const ScoredInterval& s) {
      std::array<double, 2> mean = {0.0, 0.0};
      for (const IntervalDay& d : s.days) {
        const VelocityPair p = pairOf(s.interval, d.share, d.day, projection);
        DailyVelocity at;
        at.time = static_cast<double>(d.day) * kSecondsPerDay + 43200.0;
        at.longitude = p.longitude;
        at.latitude = p.latitude;
        const ClimatologyPrediction c = climatologyVelocity(at, *in.climatology, projection);
        if (!c.available) ++climatology_unavailable;
        mean[0] += d.weight * c.u;
        mean[1] += d.weight * c.v;
      }
      return mean;
    });
  }
  std::optional<InterpolationBaselines> oi;
  if (in.interpolation) {
    // Each interval's days as targets with the first run there, then weighted as the model is.
    std::vector<VelocityPair> targets;
    for (const ScoredInterval& s : scored) {
      for (const IntervalDay& d : s.days) {
        VelocityPair p = pairOf(s.interval, d.share, d.day, projection);
        const ModelSample m = in.runs[0]->at(d.day, p.x, p.y);
        p.model_u = m.u;
        p.model_v = m.v;
        targets.push_back(p);
      }
    }
    oi = interpolationBaselines(targets, *in.interpolation);
    const auto weighted = [&](const std::vector<VelocityPair>& predicted) {
      std::size_t k = 0;
      return rowOf([&](const ScoredInterval& s) {
        std::array<double, 2> mean = {0.0, 0.0};
        for (const IntervalDay& d : s.days) {
          mean[0] += d.weight * predicted[k].model_u;
          mean[1] += d.weight * predicted[k].model_v;
          ++k;
        }
        return mean;
      });
    };
    velocity_oi = weighted(oi->velocity_pairs);
    innovation_oi = weighted(oi->innovation_pairs);
  }

  // metrics.json
  json& j = out.json;
  j["method"] =
      "each fix interval (consecutive records further apart than max_gap, at least "
      "min_interval and at most max_interval) scored by its mean velocity against the "
      "overlap-weighted mean of the model's daily fields along the straight path between the "
      "fixes (validate_fix_intervals.h, docs/validation-methods.md)";
  j["settings"] = {{"max_gap_hours", in.settings.max_gap / 3600.0},
                   {"min_interval_days", in.settings.min_interval / kSecondsPerDay},
                   {"max_interval_days", in.settings.max_interval / kSecondsPerDay},
                   {"same_time_tolerance_hours", in.same_time_tolerance / 3600.0}};
  j["n_intervals"] = scored.size();
  j["n_buoys"] = buoys.size();
  j["mean_interval_days"] =
      scored.empty() ? json(nullptr) : json(duration_sum / scored.size() / kSecondsPerDay);
  j["outside_dates"] = outside;
  j["not_covered_by_every_run"] = uncovered;
  std::vector<SkillMetrics> run_skill;
  for (const auto& p : run_pairs) run_skill.push_back(computeSkill(p, in.skill));
  j["model"] = skillMetricsJson(run_skill[0]);
  j["model"]["run"] = in.run_names[0];
  json runs = json::array();
  for (std::size_t r = 0; r < run_skill.size(); ++r) {
    runs.push_back(skillMetricsJson(run_skill[r]));
    runs.back()["run"] = in.run_names[r];
  }
  j["runs"] = runs;
  const auto skillOf = [&](const std::optional<std::vector<VelocityPair>>& p) {
    return p ? std::optional<SkillMetrics>(computeSkill(*p, in.skill)) : std::nullopt;
  };
  const auto free_skill = skillOf(free_pairs), climatology_skill = skillOf(climatology_pairs),
             velocity_skill = skillOf(velocity_oi), innovation_skill = skillOf(innovation_oi);
  const SkillMetrics zero_skill = computeSkill(zero_pairs, in.skill);
  const auto orNull = [](const std::optional<SkillMetrics>& s) {
    return s ? skillMetricsJson(*s) : json(nullptr);
  };
  j["baselines"] = {{"free_drift", orNull(free_skill)},
                    {"zero", skillMetricsJson(zero_skill)},
                    {"climatology", orNull(climatology_skill)},
                    {"interpolation", orNull(velocity_skill)},
                    {"model_plus_interpolated_innovations", orNull(innovation_skill)}};
  if (climatology_skill)
    j["baselines"]["climatology"]["n_days_without_value"] = climatology_unavailable;
  if (oi) {
    j["baselines"]["interpolation"].update(interpolationFitJson(*oi, false));
    j["baselines"]["model_plus_interpolated_innovations"].update(interpolationFitJson(*oi, true));
  }
  std::vector<std::vector<VelocityPair>> grouped;
  for (const auto& p : run_pairs)
    grouped.push_back(groupedByTimes(p, scored, in.same_time_tolerance));
  const CellSettings cells;
  nlohmann::ordered_json deformation = deformationJson(grouped, in.run_names, in.triangles, &cells);
  deformation["method"] =
      "Delaunay triangles of the intervals that share their start and end within "
      "same_time_tolerance, the interval mean velocities linear over each (the mean divergence "
      "and shear over the interval; triangle_deformation.h); and the RGPS-style cells among "
      "them, the quadrilaterals of points on a lattice, by the line integral around each";
  j["deformation"] = deformation;

  // report.md
  std::ostringstream md;
  md << "## Fix intervals: observations at their own times\n\n"
     << scored.size() << " fix intervals of " << buoys.size() << " buoys (records further apart "
     << "than " << in.settings.max_gap / 3600.0 << " h, at least "
     << in.settings.min_interval / kSecondsPerDay << " and at most "
     << in.settings.max_interval / kSecondsPerDay << " days; mean "
     << tableCell(scored.empty() ? NAN : duration_sum / scored.size() / kSecondsPerDay, 2)
     << " days), each scored by its mean velocity against the model's mean over the same "
        "interval: the daily fields of every day it overlaps, weighted by the overlap, at the "
        "overlap's midpoint on the straight path between the fixes. "
     << outside << " intervals lie outside the dates, " << uncovered
     << " are not covered by every run on every day. Every row is scored on the same "
        "intervals.\n\n"
     << kSkillTableHeader;
  for (std::size_t r = 0; r < run_skill.size(); ++r)
    md << skillTableRow("`" + in.run_names[r] + "`", run_skill[r]);
  if (free_skill) md << skillTableRow("free drift (`" + in.free_drift_name + "`)", *free_skill);
  md << skillTableRow("zero motion", zero_skill);
  if (climatology_skill)
    md << skillTableRow("buoy climatology (NSIDC-0116 monthly)", *climatology_skill);
  if (oi) {
    md << skillTableRow(interpolationRowLabel(*oi), *velocity_skill)
       << skillTableRow("`" + in.run_names[0] + "` + interpolated innovations", *innovation_skill);
  }
  md << "\nThe interpolation baselines predict each day of an interval from the analysis "
        "buoy-days of that day (daily velocities, and the fix intervals' velocities on the days "
        "whose noon they span) and are weighted as the model is.\n\n"
     << "### Deformation over fix intervals\n\nTriangles of the intervals that share their start "
        "and end within "
     << in.same_time_tolerance / 3600.0
     << " h (an RGPS image pair's points); the mean divergence and shear over each interval, "
        "1/day.\n\n"
     << deformationTable(deformation)
     << "\nRGPS-style cells among the same points: quadrilaterals of points on a lattice (sides "
        "within 30% of the median nearest-neighbour distance, corners within 30 deg of square), "
        "the gradient by the line integral around each (triangle_deformation.h):\n\n"
     << deformationTable(deformation, "cells") << "\n";
  out.markdown = md.str();

  // fix_intervals.csv
  std::ostringstream csv;
  csv.precision(10);
  csv << "buoy_id,start,end,duration_days,x,y,lon,lat,buoy_u,buoy_v";
  for (std::size_t r = 0; r < run_pairs.size(); ++r) csv << ",run" << r << "_u,run" << r << "_v";
  csv << ",free_drift_u,free_drift_v\n";
  for (std::size_t i = 0; i < scored.size(); ++i) {
    const FixInterval& f = scored[i].interval;
    const VelocityPair& p = pairs[i];
    csv << f.id << ',' << formatIsoTime(f.start) << ',' << formatIsoTime(f.end) << ','
        << f.duration() / kSecondsPerDay << ',' << p.x << ',' << p.y << ',' << p.longitude << ','
        << p.latitude << ',' << f.u << ',' << f.v;
    for (const auto& run : run_pairs) csv << ',' << run[i].model_u << ',' << run[i].model_v;
    if (free_pairs) {
      csv << ',' << (*free_pairs)[i].model_u << ',' << (*free_pairs)[i].model_v << '\n';
    } else {
      csv << ",,\n";
    }
  }
  out.csv = csv.str();
  return out;
}

}  // namespace seaice
