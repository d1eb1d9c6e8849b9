#include "validate_interpolation.h"

#include <set>
#include <sstream>

#include "seaice/observations/time.h"

namespace seaice {
namespace {

BuoyDayVelocity buoyDayOf(const VelocityPair& p) {
  return {p.id, p.day, p.x, p.y, p.buoy_u, p.buoy_v, p.model_u, p.model_v};
}

}  // namespace

std::vector<VelocityPair> withModelVelocities(std::vector<VelocityPair> pairs,
                                              const std::vector<std::array<double, 2>>& model) {
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    pairs[i].model_u = model[i][0];
    pairs[i].model_v = model[i][1];
  }
  return pairs;
}

BaselineAnalysis baselineAnalysis(const std::vector<VelocityPair>& scored,
                                  const std::vector<Trajectory>& others,
                                  const ModelVelocityOperator& first_run,
                                  const MapProjection& projection,
                                  const FixedTimeSettings& fixed_times, double from, double to,
                                  const std::vector<BuoyDayVelocity>& interval_days) {
  BaselineAnalysis out;
  if (others.empty()) {
    out.kind = "leave-one-buoy-out";
    for (const auto& p : scored) out.days.push_back(buoyDayOf(p));
  } else {
    out.kind = "other buoys";
    for (const auto& t : others) {
      for (const auto& d :
           dailyVelocities(positionsAtFixedTimes(t, projection, fixed_times), projection)) {
        const double day_start = static_cast<double>(d.day) * kSecondsPerDay;
        if (day_start < from || day_start >= to) continue;
        const ModelSample m = first_run.at(d.day, d.x, d.y);
        if (!m.valid) continue;
        out.days.push_back({d.id, d.day, d.x, d.y, d.u, d.v, m.u, m.v});
      }
    }
  }
  out.days.insert(out.days.end(), interval_days.begin(), interval_days.end());
  std::set<std::string> ids;
  for (const auto& d : out.days) ids.insert(d.buoy);
  out.buoys = ids.size();
  out.velocity_fit = fitInterpolation(out.days, InterpolatedQuantity::kVelocity);
  out.innovation_fit = fitInterpolation(out.days, InterpolatedQuantity::kInnovation);
  return out;
}

InterpolationBaselines interpolationBaselines(const std::vector<VelocityPair>& scored,
                                              const BaselineAnalysis& analysis) {
  std::vector<BuoyDayVelocity> targets;
  targets.reserve(scored.size());
  for (const auto& p : scored) targets.push_back(buoyDayOf(p));
  InterpolationBaselines out;
  out.analysis = analysis.kind;
  out.analysis_buoys = analysis.buoys;
  out.analysis_buoy_days = analysis.days.size();
  out.velocity_fit = analysis.velocity_fit;
  out.innovation_fit = analysis.innovation_fit;
  out.velocity_pairs = withModelVelocities(
      scored, interpolateAt(targets, analysis.days, InterpolatedQuantity::kVelocity,
                            out.velocity_fit, &out.velocity_without_analysis));
  out.innovation_pairs = withModelVelocities(
      scored, interpolateAt(targets, analysis.days, InterpolatedQuantity::kInnovation,
                            out.innovation_fit, &out.innovation_without_analysis));
  return out;
}

nlohmann::json interpolationFitJson(const InterpolationBaselines& b, bool innovations) {
  const InterpolationFit& fit = innovations ? b.innovation_fit : b.velocity_fit;
  return {{"analysis", b.analysis},
          {"analysis_buoys", b.analysis_buoys},
          {"analysis_buoy_days", b.analysis_buoy_days},
          {"length_m", fit.length},
          {"noise_ratio", fit.noise_ratio},
          {"rms_cross_validation_m_per_s", fit.rms_cross_validation},
          {"n_without_analysis",
           innovations ? b.innovation_without_analysis : b.velocity_without_analysis}};
}

std::string interpolationRowLabel(const InterpolationBaselines& b) {
  return b.analysis == "leave-one-buoy-out"
             ? "optimal interpolation of the other scored buoys' velocities"
             : "optimal interpolation of the velocities of the buoys outside the selection";
}

std::string interpolationNote(const InterpolationBaselines& b) {
  std::ostringstream md;
  md << "- Interpolation baselines (interpolation_baseline.h): "
     << (b.analysis == "leave-one-buoy-out"
             ? "each scored buoy-day from the other scored buoys of the same day"
             : "each scored buoy-day from the buoys outside the selection, the same day")
     << " (" << b.analysis_buoys << " buoys, " << b.analysis_buoy_days
     << " buoy-days); Gaussian covariance, length and noise ratio fitted by leave-one-buoy-out "
        "cross-validation on those buoys alone: velocities L = "
     << b.velocity_fit.length / 1000.0 << " km, r = " << b.velocity_fit.noise_ratio
     << "; innovations of the first run L = " << b.innovation_fit.length / 1000.0
     << " km, r = " << b.innovation_fit.noise_ratio << ". A buoy-day without analysis buoys that "
     << "day gets zero motion (" << b.velocity_without_analysis << ") or the model ("
     << b.innovation_without_analysis << ").\n";
  return md.str();
}

}  // namespace seaice
