// The scores of `seaice assimilate` (assimilation_scores.h).
#include "assimilation_scores.h"

#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>
#include <map>

#include "seaice/model/io/time_utils.h"
#include "seaice/observations/interpolation_baseline.h"
#include "seaice/observations/positions.h"
#include "seaice/observations/time.h"

namespace seaice {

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

namespace {
// An observed buoy-day velocity (m/s) at (x, y) (m), placed at the day's 12 UTC; no model value.
VelocityPair observedDay(const std::string& id, long epoch_day, double x, double y, double u,
                         double v) {
  VelocityPair pair;
  pair.id = id;
  pair.day = epoch_day;
  pair.time = epoch_day * 86400.0 + 43200.0;
  pair.x = x;
  pair.y = y;
  pair.buoy_u = u;
  pair.buoy_v = v;
  return pair;
}
}  // namespace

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
      const VelocityPair pair = observedDay(t.id, epoch_day, xm, ym, buoy_u, buoy_v);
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

std::vector<ScoredDay> usedFixIntervalDays(const Scene& scene, const ObservationSet& observations,
                                           long first_day, double days, const std::string& free_dir,
                                           const ObservationOperatorSettings& operator_settings,
                                           const CycledAnalysisSettings& settings,
                                           const std::vector<ScoredDay>& scored) {
  std::vector<ScoredDay> out;
  if (settings.max_fix_interval <= 0.0) return out;
  const ModelRun free_run = ModelRun::read(free_dir, ModelVelocityKind::kDisplacement);
  const ModelVelocityOperator free_op(free_run, operator_settings);
  const long first_epoch_day = static_cast<long>(daysFromDateString(scene.info.start_date));
  const long whole_days = static_cast<long>(std::floor(days + 1e-9));
  std::map<std::pair<std::size_t, long>, bool> has_day;  // (trajectory, model day) scored
  for (const ScoredDay& s : scored) has_day[{s.trajectory, s.model_day}] = true;
  for (std::size_t k = 0; k < observations.trajectories.size(); ++k) {
    const ObservedTrajectory& t = observations.trajectories[k];
    if (!t.used) continue;
    for (std::size_t i = 1; i < t.size(); ++i) {
      const double ta = t.time[i - 1], tb = t.time[i];
      if (!settings.isFixInterval(tb - ta)) continue;
      const double u = (t.x[i] - t.x[i - 1]) / (tb - ta), v = (t.y[i] - t.y[i - 1]) / (tb - ta);
      for (const IntervalDay& noon : noonsOfInterval(ta, tb)) {
        const long d = noon.day;
        if (d < first_day || d >= first_day + whole_days || has_day.count({k, d})) continue;
        const double s = noon.share;
        const double x = t.x[i - 1] + s * (t.x[i] - t.x[i - 1]);
        const double y = t.y[i - 1] + s * (t.y[i] - t.y[i - 1]);
        const long epoch_day = first_epoch_day + d;
        const ModelSample f = free_op.at(epoch_day, x, y);
        if (!f.valid) continue;
        VelocityPair pair = observedDay(t.id, epoch_day, x, y, u, v);
        pair.model_u = f.u;
        pair.model_v = f.v;
        out.push_back({k, d, pair, pair});
      }
    }
  }
  return out;
}

// The statistical baselines at the withheld buoy-days, from the used ones
// (interpolation_baseline.h), into `result` and as assimilation.json's "baselines" (null when
// nothing is withheld or no day has two used buoys).
nlohmann::ordered_json withheldBaselines(const std::vector<ScoredDay>& scored,
                                         const ObservationSet& observations,
                                         AssimilationResult& result,
                                         const std::vector<ScoredDay>& used_intervals) {
  std::vector<BuoyDayVelocity> used, withheld;
  for (const ScoredDay& s : scored) {
    const VelocityPair& p = s.free;
    (observations.trajectories[s.trajectory].used ? used : withheld)
        .push_back({p.id, p.day, p.x, p.y, p.buoy_u, p.buoy_v, p.model_u, p.model_v});
  }
  for (const ScoredDay& s : used_intervals) {
    const VelocityPair& p = s.free;
    used.push_back({p.id, p.day, p.x, p.y, p.buoy_u, p.buoy_v, p.model_u, p.model_v});
  }
  if (withheld.empty()) return nullptr;
  nlohmann::ordered_json out;
  // Per calendar month (YYYY-MM): the squared errors of both baselines and the buoy-days.
  std::map<std::string, std::array<double, 3>> monthly;
  const auto monthOf = [](long epoch_day) {
    return formatIsoDate(static_cast<double>(epoch_day) * 86400.0).substr(0, 7);  // YYYY-MM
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
  out["used_fix_interval_days"] = used_intervals.size();
  out["method"] =
      "optimal interpolation of the used buoys' daily velocities, and of the free run's "
      "innovations "
      "at them added to the free run; L and the noise ratio fitted by leave-one-buoy-out "
      "cross-validation on the used buoys (docs/validation-methods.md); a used buoy's fix "
      "intervals, where the analysis takes them, give its mean velocity on the days they span";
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

}  // namespace seaice
