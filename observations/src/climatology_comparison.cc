#include "seaice/observations/climatology_comparison.h"

#include <spdlog/spdlog.h>

#include <cmath>
#include <complex>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "seaice/model/geometry/projection.h"
#include "seaice/model/io/atomic_file.h"
#include "seaice/observations/statistics.h"
#include "seaice/observations/time.h"

namespace seaice {

namespace {

void summarise(MonthlyDriftComparison& m, const std::vector<ComparisonPoint>& points) {
  std::vector<std::complex<double>> model, climatology;
  double model_speed = 0.0, climatology_speed = 0.0, squared = 0.0;
  for (const ComparisonPoint& p : points) {
    model.emplace_back(p.model_u, p.model_v);
    climatology.emplace_back(p.climatology_u, p.climatology_v);
    model_speed += std::abs(model.back());
    climatology_speed += std::abs(climatology.back());
    squared += std::norm(model.back() - climatology.back());
  }
  m.points = static_cast<long>(points.size());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (points.empty()) {
    m.model_speed = m.climatology_speed = m.rms_difference = m.speed_ratio = nan;
    m.vector_correlation = nan;
    return;
  }
  const double n = static_cast<double>(points.size());
  m.model_speed = model_speed / n;
  m.climatology_speed = climatology_speed / n;
  m.rms_difference = std::sqrt(squared / n);
  m.speed_ratio = climatology_speed > 0.0 ? model_speed / climatology_speed : nan;
  m.vector_correlation = vectorCorrelation(climatology, model);
}

nlohmann::json toJson(const MonthlyDriftComparison& m) {
  auto number = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  return {{"year", m.year},
          {"month", m.month},
          {"days", m.days},
          {"points", m.points},
          {"model_speed_m_per_s", number(m.model_speed)},
          {"climatology_speed_m_per_s", number(m.climatology_speed)},
          {"rms_difference_m_per_s", number(m.rms_difference)},
          {"speed_ratio", number(m.speed_ratio)},
          {"vector_correlation", number(m.vector_correlation)}};
}

}  // namespace

bool ClimatologyComparisonOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (run.empty()) return fail("no run directory given");
  if (stride < 1) return fail("stride must be at least 1");
  if (!(min_day_fraction > 0.0 && min_day_fraction <= 1.0)) {
    return fail("min_day_fraction must be in (0, 1]");
  }
  return model_operator.IsValid(error);
}

ClimatologyComparison compareWithClimatology(const ModelRun& run,
                                             const ClimatologyComparisonOptions& options) {
  const MotionClimatology climatology(options.climatology_directory);
  const MapProjection plane(options.projection);
  const ModelVelocityOperator model(run, options.model_operator);

  // The run's days by calendar month.
  std::map<std::pair<int, int>, std::vector<long>> days_of_month;
  for (const auto& [day, field] : run.days()) {
    const CivilTime civil = civilFromUnix((static_cast<double>(day) + 0.5) * kSecondsPerDay);
    days_of_month[{civil.year, civil.month}].push_back(day);
  }

  ClimatologyComparison result;
  for (const auto& [year_month, days] : days_of_month) {
    const auto [year, month] = year_month;
    std::vector<ComparisonPoint> points;
    for (int row = 0; row < MotionClimatology::kGridSize; row += options.stride) {
      for (int column = 0; column < MotionClimatology::kGridSize; column += options.stride) {
        if (climatology.cell(month, row, column).n <= 0) continue;
        const LonLat ll = climatology.cellLonLat(row, column);
        const auto east_north = climatology.velocityEastNorth(month, ll.lon_deg, ll.lat_deg);
        if (!east_north) continue;
        const Point2 xy = plane.forward(ll.lon_deg, ll.lat_deg);
        double sum_u = 0.0, sum_v = 0.0;
        int covered = 0;
        for (long day : days) {
          const ModelSample sample = model.at(day, xy.x(), xy.y());
          if (!sample.valid) continue;
          sum_u += sample.u;
          sum_v += sample.v;
          ++covered;
        }
        if (covered == 0 || covered < options.min_day_fraction * static_cast<double>(days.size())) {
          continue;
        }
        const Eigen::Vector2d clim = plane.eastNorthToGrid(*east_north, ll.lon_deg, ll.lat_deg);
        points.push_back(ComparisonPoint{year, month, ll.lon_deg, ll.lat_deg, xy.x(), xy.y(),
                                         sum_u / covered, sum_v / covered, clim.x(), clim.y()});
      }
    }
    MonthlyDriftComparison m;
    m.year = year;
    m.month = month;
    m.days = static_cast<int>(days.size());
    summarise(m, points);
    result.months.push_back(m);
    result.points.insert(result.points.end(), points.begin(), points.end());
  }
  summarise(result.all, result.points);
  for (const auto& m : result.months) result.all.days += m.days;
  return result;
}

int runClimatologyComparison(const ClimatologyComparisonOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) {
    spdlog::error("compare-climatology: {}", error);
    return 2;
  }
  try {
    const ModelRun run = ModelRun::read(options.run, options.model_velocity);
    const ClimatologyComparison comparison = compareWithClimatology(run, options);
    if (comparison.points.empty()) {
      throw std::runtime_error(options.run + ": no comparison point is covered by the run's ice");
    }
    namespace fs = std::filesystem;
    fs::create_directories(options.output);
    nlohmann::json json;
    json["run"] = options.run;
    json["climatology"] = options.climatology_directory;
    json["model_velocity"] = toString(options.model_velocity);
    json["stride_cells"] = options.stride;
    json["point_spacing_m"] = options.stride * MotionClimatology::kCellSize;
    json["min_day_fraction"] = options.min_day_fraction;
    json["all"] = toJson(comparison.all);
    for (const auto& m : comparison.months) json["months"].push_back(toJson(m));
    const fs::path json_path = fs::path(options.output) / "climatology.json";
    const fs::path csv_path = fs::path(options.output) / "climatology_points.csv";
    std::ostringstream out;
    out << "year,month,lon,lat,x_m,y_m,model_u,model_v,climatology_u,climatology_v\n";
    out.precision(9);
    for (const auto& p : comparison.points) {
      out << p.year << ',' << p.month << ',' << p.longitude << ',' << p.latitude << ',' << p.x
          << ',' << p.y << ',' << p.model_u << ',' << p.model_v << ',' << p.climatology_u << ','
          << p.climatology_v << '\n';
    }
    writeFileAtomically(json_path, json.dump(2) + "\n");
    writeFileAtomically(csv_path, out.str());
    spdlog::info(
        "compare-climatology: {} points over {} months, RMS {:.4f} m/s, correlation {:.3f}",
        comparison.all.points, comparison.months.size(), comparison.all.rms_difference,
        comparison.all.vector_correlation);
    return 0;
  } catch (const std::exception& e) {
    spdlog::error("compare-climatology: {}", e.what());
    return 1;
  }
}

}  // namespace seaice
