// Pressure observations for the daily SLP analysis: option parsing and the IABP pressure loader
// with its quality control (slp_analysis.h; docs/forcing-slp.md).
#include "seaice/observations/slp_analysis.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "seaice/model/io/time_utils.h"
#include "seaice/observations/land_mask.h"
#include "seaice/observations/time.h"
#include "seaice/observations/trajectory.h"

namespace seaice {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string lower(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream stream(line);
  while (std::getline(stream, field, ',')) fields.push_back(field);
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

}  // namespace

PressureSource parsePressureSource(const std::string& text) {
  const std::string key = lower(text);
  if (key == "bp") return PressureSource::kMeasured;
  if (key == "ibp") return PressureSource::kReanalysis;
  if (key == "both") return PressureSource::kBoth;
  throw std::invalid_argument("pressure source \"" + text + "\": expected BP, iBP or both");
}

CovarianceModel parseCovarianceModel(const std::string& text) {
  const std::string key = lower(text);
  if (key == "gaussian") return CovarianceModel::kGaussian;
  if (key == "soar") return CovarianceModel::kSoar;
  throw std::invalid_argument("covariance model \"" + text + "\": expected gaussian or soar");
}

bool PressureLoadOptions::IsValid(std::string* error) const {
  std::string why;
  if (!(min_pressure > 0.0 && max_pressure > min_pressure))
    why = "min_pressure/max_pressure: need 0 < min < max (Pa)";
  else if (!(min_latitude_deg >= -90.0 && min_latitude_deg < 90.0))
    why = "min_latitude_deg: need -90 <= value < 90";
  if (error) *error = why;
  return why.empty();
}

bool SlpAnalysisOptions::IsValid(std::string* error) const {
  std::string why;
  if (!(extent > 0.0))
    why = "extent: need > 0 m";
  else if (!(grid_spacing > 0.0 && grid_spacing <= extent))
    why = "grid_spacing: need 0 < spacing <= extent (m)";
  else if (extent / grid_spacing > 2000.0)
    why = "grid_spacing: more than 4001 points a side";
  else if (!(length_scale > 0.0))
    why = "length_scale: need > 0 m";
  else if (!(background_error_std > 0.0))
    why = "background_error_std: need > 0 Pa";
  else if (!(measured_error_std > 0.0 && reanalysis_error_std > 0.0))
    why = "measured_error_std/reanalysis_error_std: need > 0 Pa";
  else if (!(climatological_pressure > 0.0))
    why = "climatological_pressure: need > 0 Pa";
  else if (!(air_density > 0.0))
    why = "air_density: need > 0 kg/m^3";
  else if (!(min_abs_latitude_deg >= 0.0 && min_abs_latitude_deg < 90.0))
    why = "min_abs_latitude_deg: need 0 <= value < 90";
  else if (!(wind_background_error_std > 0.0 && wind_error_std > 0.0))
    why = "wind_background_error_std/wind_error_std: need > 0 m/s";
  else if (min_daily_values < 1)
    why = "min_daily_values: need >= 1";
  if (error) *error = why;
  return why.empty();
}

// ---------------------------------------------------------------------------------------------
// Loader
// ---------------------------------------------------------------------------------------------

std::vector<PressureObservation> loadIabpPressureObservations(
    const std::string& dir, const std::string& start_date, const std::string& end_date,
    PressureSource source, PressureQcCounts* counts_out, const PressureLoadOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("pressure loader options: " + why);
  const double start = static_cast<double>(daysFromDateString(start_date)) * kSecondsPerDay;  // s
  const double end = static_cast<double>(daysFromDateString(end_date)) * kSecondsPerDay;      // s
  if (!(end > start))
    throw std::invalid_argument("end date " + end_date + " is not after start date " + start_date);
  namespace fs = std::filesystem;
  if (!fs::is_directory(dir)) throw std::runtime_error("buoy directory " + dir + " not found");
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.is_regular_file() && entry.path().extension() == ".csv")
      files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  if (files.empty()) throw std::runtime_error("buoy directory " + dir + " holds no *.csv file");

  // The land mask is loaded once for all files (qualityControl of a set would do the same).
  std::unique_ptr<LandMask> land;
  const std::string& land_path = options.position_qc.land_mask_path;
  if (!land_path.empty() && fs::exists(land_path)) {
    land = std::make_unique<LandMask>(land_path);
  } else if (!land_path.empty()) {
    spdlog::warn("land mask {} not found: the on-land QC rule is skipped", land_path);
  }

  PressureQcCounts local;
  PressureQcCounts& counts = counts_out ? *counts_out : local;
  std::vector<PressureObservation> observations;
  const bool want_measured = source != PressureSource::kReanalysis;
  const bool want_reanalysis = source != PressureSource::kMeasured;

  for (const fs::path& file : files) {
    // The pressure analysis needs both pressure columns, which the trajectory reader treats as
    // optional.
    {
      std::ifstream in(file);
      if (!in) throw std::runtime_error("cannot open " + file.string());
      std::string header;
      if (!std::getline(in, header)) throw std::runtime_error(file.string() + ":1: empty file");
      if (!header.empty() && header.back() == '\r') header.pop_back();
      const std::vector<std::string> columns = splitCsv(header);
      for (const char* name : {"BP", "iBP"})
        if (std::find(columns.begin(), columns.end(), name) == columns.end())
          throw std::runtime_error(file.string() + ":1: header lacks column " + name);
    }
    std::vector<ReadIssue> issues;
    Trajectory trajectory = readIabpCsv(file.string(), &issues);
    ++counts.files;
    counts.rows += trajectory.size() + issues.size();
    counts.unreadable_rows += issues.size();
    for (const ReadIssue& issue : issues) {
      if (counts.messages.size() < options.max_messages)
        counts.messages.push_back(issue.file + ":" + std::to_string(issue.line) + ": " +
                                  issue.message);
    }
    const QcCounts qc = qualityControl(trajectory, options.position_qc, land.get());
    counts.invalid_position += static_cast<std::size_t>(qc.missing + qc.sentinel);
    counts.non_increasing_time +=
        static_cast<std::size_t>(qc.duplicate_time + qc.non_increasing_time);
    counts.on_land += static_cast<std::size_t>(qc.on_land);
    counts.spike += static_cast<std::size_t>(qc.spike);
    counts.stationary += static_cast<std::size_t>(qc.stationary);
    counts.too_short += static_cast<std::size_t>(qc.too_short);

    const bool has_reanalysis = trajectory.reanalysis_pressure.size() == trajectory.size();
    for (std::size_t i = 0; i < trajectory.size(); ++i) {
      if (trajectory.latitude[i] < options.min_latitude_deg) {
        ++counts.invalid_position;  // south of the analysis region
        continue;
      }
      const double time = trajectory.time[i];  // s
      if (time < start || time >= end) {
        ++counts.outside_period;
        continue;
      }
      double wind_e = trajectory.wind_east.empty() ? kNaN : trajectory.wind_east[i];    // m/s
      double wind_n = trajectory.wind_north.empty() ? kNaN : trajectory.wind_north[i];  // m/s
      if (!std::isfinite(wind_e) || !std::isfinite(wind_n)) wind_e = wind_n = kNaN;
      auto take = [&](double pressure /* Pa, NaN when missing */, bool reanalysis) {
        if (!std::isfinite(pressure)) {
          ++counts.missing_pressure;
          return;
        }
        if (pressure < options.min_pressure || pressure > options.max_pressure) {
          ++counts.implausible_pressure;
          return;
        }
        ++counts.accepted;
        PressureObservation obs;
        obs.unix_time = time;
        obs.lon_deg = trajectory.longitude[i];
        obs.lat_deg = trajectory.latitude[i];
        obs.pressure = pressure;
        obs.buoy_id = trajectory.id;
        obs.wind_east = wind_e;
        obs.wind_north = wind_n;
        obs.from_reanalysis = reanalysis;
        observations.push_back(std::move(obs));
      };
      if (want_measured) take(trajectory.pressure[i], false);
      if (want_reanalysis) take(has_reanalysis ? trajectory.reanalysis_pressure[i] : kNaN, true);
    }
  }
  return observations;
}

}  // namespace seaice
