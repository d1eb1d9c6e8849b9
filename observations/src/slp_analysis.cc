// Daily SLP analysis by optimal interpolation of buoy pressures and the geostrophic wind; see
// slp_analysis.h for the method and docs/forcing-slp.md for parameters and the 2024 numbers.
#include "seaice/observations/slp_analysis.h"
#include "seaice/model/netcdf_lock.h"

#include <netcdf.h>
#include <spdlog/spdlog.h>

#include <Eigen/Cholesky>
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

#include "seaice/model/time_utils.h"
#include "seaice/observations/land_mask.h"
#include "seaice/observations/trajectory.h"

namespace seaice {

namespace {

constexpr double kSecondsPerDay = 86400.0;  // s
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDegree = std::numbers::pi / 180.0;  // rad
constexpr double kHectopascal = 100.0;                // Pa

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

std::string pressureSourceName(PressureSource source) {
  switch (source) {
    case PressureSource::kMeasured:
      return "BP";
    case PressureSource::kReanalysis:
      return "iBP";
    case PressureSource::kBoth:
      return "both";
  }
  return "?";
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

// ---------------------------------------------------------------------------------------------
// Grid and geometry
// ---------------------------------------------------------------------------------------------

double projectionScaleFactor(const MapProjection& projection, double lon_deg, double lat_deg) {
  // WGS84 meridional radius of curvature M(phi) = a (1 - e^2) / (1 - e^2 sin^2 phi)^(3/2).
  constexpr double kSemiMajor = 6378137.0;             // m
  constexpr double kEccentricity2 = 6.69437999014e-3;  // WGS84 e^2
  constexpr double kStep = 1e-3;                       // degrees
  const double high = std::min(lat_deg + kStep, 90.0);
  const double low = high - 2.0 * kStep;
  const double plane =
      (projection.forward(lon_deg, high) - projection.forward(lon_deg, low)).norm();
  const double s = std::sin(0.5 * (high + low) * kDegree);
  const double meridional_radius =
      kSemiMajor * (1.0 - kEccentricity2) / std::pow(1.0 - kEccentricity2 * s * s, 1.5);  // m
  return plane / (meridional_radius * 2.0 * kStep * kDegree);
}

SlpGrid makeSlpGrid(const SlpAnalysisOptions& options, const MapProjection& projection) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("SLP analysis options: " + why);
  SlpGrid grid;
  const auto half = static_cast<long>(std::floor(options.extent / options.grid_spacing + 1e-9));
  for (long k = -half; k <= half; ++k) {
    grid.x.push_back(static_cast<double>(k) * options.grid_spacing);
    grid.y.push_back(static_cast<double>(k) * options.grid_spacing);
  }
  const auto nx = static_cast<Eigen::Index>(grid.nx()), ny = static_cast<Eigen::Index>(grid.ny());
  grid.lon_deg.resize(ny, nx);
  grid.lat_deg.resize(ny, nx);
  grid.scale_factor.resize(ny, nx);
  grid.coriolis.resize(ny, nx);
  grid.grid_rotation.resize(ny, nx);
  std::vector<Point2> points;
  points.reserve(static_cast<std::size_t>(nx * ny));
  for (Eigen::Index j = 0; j < ny; ++j)
    for (Eigen::Index i = 0; i < nx; ++i)
      points.emplace_back(grid.x[static_cast<std::size_t>(i)], grid.y[static_cast<std::size_t>(j)]);
  const std::vector<LonLat> lon_lat = projection.inverse(points);
  for (Eigen::Index j = 0; j < ny; ++j) {
    for (Eigen::Index i = 0; i < nx; ++i) {
      const LonLat& ll = lon_lat[static_cast<std::size_t>(j * nx + i)];
      grid.lon_deg(j, i) = ll.lon_deg;
      grid.lat_deg(j, i) = ll.lat_deg;
      grid.scale_factor(j, i) = projectionScaleFactor(projection, ll.lon_deg, ll.lat_deg);
      grid.coriolis(j, i) = MapProjection::coriolisParameter(ll.lat_deg);
      grid.grid_rotation(j, i) = projection.gridRotationAngle(ll.lon_deg, ll.lat_deg);
    }
  }
  return grid;
}

// ---------------------------------------------------------------------------------------------
// Optimal interpolation
// ---------------------------------------------------------------------------------------------

OptimalInterpolation::OptimalInterpolation(CovarianceModel model, double length_scale,
                                           double background_variance)
    : model_(model), length_scale_(length_scale), background_variance_(background_variance) {
  if (!(length_scale > 0.0 && background_variance > 0.0))
    throw std::invalid_argument("OptimalInterpolation: length_scale and background_variance > 0");
}

double OptimalInterpolation::correlation(double distance) const {
  const double r = distance / length_scale_;
  if (model_ == CovarianceModel::kGaussian) return std::exp(-0.5 * r * r);
  return (1.0 + r) * std::exp(-r);
}

namespace {

double trueDistance(double x1, double y1, double m1, double x2, double y2, double m2) {
  return std::hypot(x1 - x2, y1 - y2) * 2.0 / (m1 + m2);  // m
}

}  // namespace

std::vector<bool> OptimalInterpolation::qualityControl(const std::vector<PointObservation>& obs,
                                                       double background,
                                                       const std::vector<double>& obs_scale,
                                                       double background_k, double buddy_k,
                                                       std::size_t* background_rejected,
                                                       std::size_t* buddy_rejected) {
  std::vector<bool> rejected(obs.size(), false);
  std::size_t n_background = 0, n_buddy = 0;
  if (background_k > 0.0) {
    for (std::size_t i = 0; i < obs.size(); ++i) {
      const double sigma = std::sqrt(background_variance_ + obs[i].error_variance);
      if (std::abs(obs[i].value - background) > background_k * sigma) {
        rejected[i] = true;
        ++n_background;
      }
    }
  }
  // Leave-one-out cross-validation (file comment of slp_analysis.h, item 3), one rejection at a
  // time so that one bad value does not condemn its neighbours.
  while (buddy_k > 0.0) {
    std::vector<std::size_t> active;
    for (std::size_t i = 0; i < obs.size(); ++i)
      if (!rejected[i]) active.push_back(i);
    const auto n = static_cast<Eigen::Index>(active.size());
    if (n < 3) break;
    Eigen::MatrixXd c(n, n);
    Eigen::VectorXd d(n);
    for (Eigen::Index a = 0; a < n; ++a) {
      const PointObservation& oa = obs[active[static_cast<std::size_t>(a)]];
      const double ma = obs_scale[active[static_cast<std::size_t>(a)]];
      d(a) = oa.value - background;
      for (Eigen::Index b = 0; b <= a; ++b) {
        const PointObservation& ob = obs[active[static_cast<std::size_t>(b)]];
        const double mb = obs_scale[active[static_cast<std::size_t>(b)]];
        c(a, b) = c(b, a) =
            background_variance_ * correlation(trueDistance(oa.x, oa.y, ma, ob.x, ob.y, mb));
      }
      c(a, a) += oa.error_variance;
    }
    const Eigen::LLT<Eigen::MatrixXd> llt(c);
    if (llt.info() != Eigen::Success) throw std::runtime_error("OI: covariance not positive");
    const Eigen::MatrixXd inverse = llt.solve(Eigen::MatrixXd::Identity(n, n));
    const Eigen::VectorXd alpha = inverse * d;
    Eigen::Index worst = -1;
    double worst_z = buddy_k;
    for (Eigen::Index a = 0; a < n; ++a) {
      const double z = std::abs(alpha(a)) / std::sqrt(inverse(a, a));
      if (z > worst_z) {
        worst_z = z;
        worst = a;
      }
    }
    if (worst < 0) break;
    rejected[active[static_cast<std::size_t>(worst)]] = true;
    ++n_buddy;
  }
  if (background_rejected) *background_rejected += n_background;
  if (buddy_rejected) *buddy_rejected += n_buddy;
  return rejected;
}

void OptimalInterpolation::analyse(const std::vector<PointObservation>& obs,
                                   const std::vector<bool>& rejected, double background,
                                   const std::vector<double>& obs_scale,
                                   const std::vector<Point2>& targets,
                                   const std::vector<double>& target_scale,
                                   Eigen::VectorXd* analysis, Eigen::VectorXd* error_std) const {
  std::vector<std::size_t> active;
  for (std::size_t i = 0; i < obs.size(); ++i)
    if (rejected.empty() || !rejected[i]) active.push_back(i);
  const auto n = static_cast<Eigen::Index>(active.size());
  const auto nt = static_cast<Eigen::Index>(targets.size());
  if (analysis) analysis->setConstant(nt, background);
  if (error_std) error_std->setConstant(nt, std::sqrt(background_variance_));
  if (n == 0) return;
  Eigen::MatrixXd c(n, n);
  Eigen::VectorXd d(n);
  for (Eigen::Index a = 0; a < n; ++a) {
    const std::size_t ia = active[static_cast<std::size_t>(a)];
    d(a) = obs[ia].value - background;
    for (Eigen::Index b = 0; b <= a; ++b) {
      const std::size_t ib = active[static_cast<std::size_t>(b)];
      c(a, b) = c(b, a) =
          background_variance_ * correlation(trueDistance(obs[ia].x, obs[ia].y, obs_scale[ia],
                                                          obs[ib].x, obs[ib].y, obs_scale[ib]));
    }
    c(a, a) += obs[ia].error_variance;
  }
  const Eigen::LLT<Eigen::MatrixXd> llt(c);
  if (llt.info() != Eigen::Success) throw std::runtime_error("OI: covariance not positive");
  const Eigen::VectorXd weights = llt.solve(d);
  // Covariances between targets and observations, (n, nt).
  Eigen::MatrixXd cross(n, nt);
  for (Eigen::Index t = 0; t < nt; ++t) {
    const Point2& p = targets[static_cast<std::size_t>(t)];
    const double mt = target_scale[static_cast<std::size_t>(t)];
    for (Eigen::Index a = 0; a < n; ++a) {
      const std::size_t ia = active[static_cast<std::size_t>(a)];
      cross(a, t) = background_variance_ * correlation(trueDistance(p.x(), p.y(), mt, obs[ia].x,
                                                                    obs[ia].y, obs_scale[ia]));
    }
  }
  if (analysis) *analysis = (cross.transpose() * weights).array() + background;
  if (error_std) {
    // c^T C^-1 c = |L^-1 c|^2 with C = L L^T.
    const Eigen::MatrixXd v = llt.matrixL().solve(cross);
    *error_std = (background_variance_ - v.colwise().squaredNorm().transpose().array())
                     .max(0.0)
                     .sqrt()
                     .matrix();
  }
}

// ---------------------------------------------------------------------------------------------
// Geostrophic wind
// ---------------------------------------------------------------------------------------------

namespace {

// Derivative along x (axis = 1, columns) or y (axis = 0, rows) of a field on a uniform grid:
// centred in the interior, second-order one-sided at the edges.
Eigen::MatrixXd gridDerivative(const Eigen::MatrixXd& f, int axis, double spacing /* m */) {
  const Eigen::MatrixXd g =
      axis == 1 ? f : Eigen::MatrixXd(f.transpose());  // differentiate along columns
  const Eigen::Index rows = g.rows(), cols = g.cols();
  Eigen::MatrixXd out(rows, cols);
  for (Eigen::Index r = 0; r < rows; ++r) {
    if (cols < 3) {
      out.row(r).setConstant(cols == 2 ? (g(r, 1) - g(r, 0)) / spacing : 0.0);
      continue;
    }
    for (Eigen::Index k = 1; k + 1 < cols; ++k)
      out(r, k) = (g(r, k + 1) - g(r, k - 1)) / (2.0 * spacing);
    out(r, 0) = (-3.0 * g(r, 0) + 4.0 * g(r, 1) - g(r, 2)) / (2.0 * spacing);
    out(r, cols - 1) =
        (3.0 * g(r, cols - 1) - 4.0 * g(r, cols - 2) + g(r, cols - 3)) / (2.0 * spacing);
  }
  return axis == 1 ? out : Eigen::MatrixXd(out.transpose());
}

}  // namespace

void geostrophicWind(const SlpGrid& grid, const Eigen::MatrixXd& pressure, double air_density,
                     double min_abs_latitude_deg, Eigen::MatrixXd* ug, Eigen::MatrixXd* vg) {
  const auto nx = static_cast<Eigen::Index>(grid.nx()), ny = static_cast<Eigen::Index>(grid.ny());
  if (pressure.rows() != ny || pressure.cols() != nx)
    throw std::invalid_argument("geostrophicWind: pressure field does not match the grid");
  if (nx < 2 || ny < 2) throw std::invalid_argument("geostrophicWind: grid needs 2 points a side");
  const double dx = grid.x[1] - grid.x[0], dy = grid.y[1] - grid.y[0];  // m
  const Eigen::MatrixXd dpdx = gridDerivative(pressure, 1, dx);         // Pa per grid m
  const Eigen::MatrixXd dpdy = gridDerivative(pressure, 0, dy);         // Pa per grid m
  ug->resize(ny, nx);
  vg->resize(ny, nx);
  for (Eigen::Index j = 0; j < ny; ++j) {
    for (Eigen::Index i = 0; i < nx; ++i) {
      if (std::abs(grid.lat_deg(j, i)) < min_abs_latitude_deg) {
        (*ug)(j, i) = (*vg)(j, i) = kNaN;
        continue;
      }
      // True gradient = m * grid gradient (m: grid metres per true metre).
      const double factor = grid.scale_factor(j, i) / (air_density * grid.coriolis(j, i));
      (*ug)(j, i) = -factor * dpdy(j, i);  // m/s
      (*vg)(j, i) = factor * dpdx(j, i);   // m/s
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Daily analysis
// ---------------------------------------------------------------------------------------------

SlpAnalysisResult analyseDailySlp(const std::vector<PressureObservation>& observations,
                                  const std::string& start_date, const std::string& end_date,
                                  const SlpAnalysisOptions& options,
                                  const PressureQcCounts& loader_counts) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("SLP analysis options: " + why);
  const double start = static_cast<double>(daysFromDateString(start_date)) * kSecondsPerDay;  // s
  const double end = static_cast<double>(daysFromDateString(end_date)) * kSecondsPerDay;      // s
  if (!(end > start))
    throw std::invalid_argument("end date " + end_date + " is not after start date " + start_date);
  const auto n_days = static_cast<std::size_t>(std::llround((end - start) / kSecondsPerDay));

  MapProjection projection(options.crs);
  SlpAnalysisResult result;
  result.counts = loader_counts;
  result.grid = makeSlpGrid(options, projection);
  const SlpGrid& grid = result.grid;
  const auto nx = static_cast<Eigen::Index>(grid.nx()), ny = static_cast<Eigen::Index>(grid.ny());
  std::vector<Point2> targets;
  std::vector<double> target_scale;
  for (Eigen::Index j = 0; j < ny; ++j)
    for (Eigen::Index i = 0; i < nx; ++i) {
      targets.emplace_back(grid.x[static_cast<std::size_t>(i)],
                           grid.y[static_cast<std::size_t>(j)]);
      target_scale.push_back(grid.scale_factor(j, i));
    }

  // Daily sums per (day, buoy, source).
  struct Accumulator {
    double x = 0.0, y = 0.0;            // m (sums)
    double pressure = 0.0;              // Pa (sum)
    double wind_u = 0.0, wind_v = 0.0;  // m/s (sums, grid components)
    std::size_t count = 0, wind_count = 0;
  };
  std::vector<std::map<std::pair<std::string, bool>, Accumulator>> daily(n_days);
  for (const PressureObservation& o : observations) {
    if (o.unix_time < start || o.unix_time >= end) continue;
    const auto day = static_cast<std::size_t>(std::floor((o.unix_time - start) / kSecondsPerDay));
    if (day >= n_days) continue;
    const Point2 xy = projection.forward(o.lon_deg, o.lat_deg);
    Accumulator& acc = daily[day][{o.buoy_id, o.from_reanalysis}];
    acc.x += xy.x();
    acc.y += xy.y();
    acc.pressure += o.pressure;
    ++acc.count;
    if (options.analyse_wind && std::isfinite(o.wind_east) && std::isfinite(o.wind_north)) {
      const double angle = projection.gridRotationAngle(o.lon_deg, o.lat_deg);  // rad
      const double c = std::cos(angle), s = std::sin(angle);
      acc.wind_u += c * o.wind_east - s * o.wind_north;
      acc.wind_v += s * o.wind_east + c * o.wind_north;
      ++acc.wind_count;
    }
  }

  const double background_variance = options.background_error_std * options.background_error_std;
  OptimalInterpolation oi(options.covariance, options.length_scale, background_variance);
  OptimalInterpolation wind_oi(
      options.covariance, options.length_scale,
      options.wind_background_error_std * options.wind_background_error_std);
  auto toGrid = [&](const Eigen::VectorXd& v) {
    Eigen::MatrixXd m(ny, nx);
    for (Eigen::Index j = 0; j < ny; ++j)
      for (Eigen::Index i = 0; i < nx; ++i) m(j, i) = v(j * nx + i);
    return m;
  };

  for (std::size_t day = 0; day < n_days; ++day) {
    std::vector<PointObservation> obs, wind_u, wind_v;
    std::vector<double> obs_scale, wind_scale;
    std::string last_wind_buoy;
    for (const auto& [key, acc] : daily[day]) {
      if (acc.count < options.min_daily_values) {
        ++result.counts.too_few_daily_values;
        continue;
      }
      const double count = static_cast<double>(acc.count);
      PointObservation p;
      p.x = acc.x / count;
      p.y = acc.y / count;
      p.value = acc.pressure / count;
      const double sigma = key.second ? options.reanalysis_error_std : options.measured_error_std;
      p.error_variance = sigma * sigma;
      const LonLat ll = projection.inverse(Point2(p.x, p.y));
      const double scale = projectionScaleFactor(projection, ll.lon_deg, ll.lat_deg);
      obs.push_back(p);
      obs_scale.push_back(scale);
      // One wind observation per buoy-day (with source "both" the BP and iBP entries carry the
      // same wind columns; take the first).
      if (options.analyse_wind && acc.wind_count >= options.min_daily_values &&
          key.first != last_wind_buoy) {
        last_wind_buoy = key.first;
        PointObservation w = p;
        w.error_variance = options.wind_error_std * options.wind_error_std;
        w.value = acc.wind_u / static_cast<double>(acc.wind_count);
        wind_u.push_back(w);
        w.value = acc.wind_v / static_cast<double>(acc.wind_count);
        wind_v.push_back(w);
        wind_scale.push_back(scale);
      }
    }
    result.counts.daily_observations += obs.size();

    DailySlpField field;
    field.day_start_unix = start + static_cast<double>(day) * kSecondsPerDay;
    auto mean = [](const std::vector<PointObservation>& v, const std::vector<bool>* rejected) {
      double sum = 0.0;
      std::size_t n = 0;
      for (std::size_t i = 0; i < v.size(); ++i)
        if (!rejected || !(*rejected)[i]) {
          sum += v[i].value;
          ++n;
        }
      return n ? sum / static_cast<double>(n) : kNaN;
    };
    double background = obs.empty() ? options.climatological_pressure : mean(obs, nullptr);  // Pa
    std::size_t n_background = 0, n_buddy = 0;
    const std::vector<bool> rejected =
        oi.qualityControl(obs, background, obs_scale, options.background_check_k,
                          options.buddy_check_k, &n_background, &n_buddy);
    result.counts.background_rejected += n_background;
    result.counts.buddy_rejected += n_buddy;
    field.n_rejected = n_background + n_buddy;
    field.n_obs = obs.size() - field.n_rejected;
    if (field.n_obs > 0) background = mean(obs, &rejected);
    field.background = background;
    Eigen::VectorXd analysis, error_std;
    oi.analyse(obs, rejected, background, obs_scale, targets, target_scale, &analysis, &error_std);
    field.slp = toGrid(analysis);
    field.slp_error = toGrid(error_std);
    geostrophicWind(grid, field.slp, options.air_density, options.min_abs_latitude_deg, &field.ug,
                    &field.vg);
    field.ug_east.resize(ny, nx);
    field.vg_north.resize(ny, nx);
    for (Eigen::Index j = 0; j < ny; ++j)
      for (Eigen::Index i = 0; i < nx; ++i) {
        // grid = R(angle) (east, north), so (east, north) = R(-angle) grid.
        const double c = std::cos(grid.grid_rotation(j, i)), s = std::sin(grid.grid_rotation(j, i));
        field.ug_east(j, i) = c * field.ug(j, i) + s * field.vg(j, i);
        field.vg_north(j, i) = -s * field.ug(j, i) + c * field.vg(j, i);
      }
    if (options.analyse_wind) {
      Eigen::VectorXd u, v;
      const double bu = wind_u.empty() ? 0.0 : mean(wind_u, nullptr);  // m/s
      const double bv = wind_v.empty() ? 0.0 : mean(wind_v, nullptr);  // m/s
      wind_oi.analyse(wind_u, {}, bu, wind_scale, targets, target_scale, &u, nullptr);
      wind_oi.analyse(wind_v, {}, bv, wind_scale, targets, target_scale, &v, nullptr);
      field.wind_u = toGrid(u);
      field.wind_v = toGrid(v);
    }
    result.days.push_back(std::move(field));
  }
  return result;
}

// ---------------------------------------------------------------------------------------------
// NetCDF output
// ---------------------------------------------------------------------------------------------

namespace {

class NcWriter {
  NetcdfLock lock_;  // held while the file is open (netcdf_lock.h)

 public:
  explicit NcWriter(std::string path) : path_(std::move(path)) {}
  void check(int status, const std::string& what, const std::string& variable) const {
    if (status != NC_NOERR)
      throw std::runtime_error(path_ + ": " + what + " (" + variable + "): " + nc_strerror(status));
  }
  void text(int ncid, int varid, const std::string& name, const std::string& value,
            const std::string& variable) const {
    check(nc_put_att_text(ncid, varid, name.c_str(), value.size(), value.c_str()),
          "writing attribute " + name, variable);
  }
  void number(int ncid, int varid, const std::string& name, double value,
              const std::string& variable) const {
    check(nc_put_att_double(ncid, varid, name.c_str(), NC_DOUBLE, 1, &value),
          "writing attribute " + name, variable);
  }

 private:
  std::string path_;
};

}  // namespace

void writeSlpNetcdf(const std::string& path, const SlpAnalysisResult& result,
                    const std::string& start_date, const SlpAnalysisOptions& options,
                    const std::string& history) {
  const std::string tmp = path + ".tmp";
  NcWriter w(tmp);
  int ncid = -1;
  w.check(nc_create(tmp.c_str(), NC_NETCDF4 | NC_CLOBBER, &ncid), "creating file", "-");
  try {
    const SlpGrid& grid = result.grid;
    const std::size_t nt = result.days.size(), ny = grid.ny(), nx = grid.nx();
    int time_dim, y_dim, x_dim, nv_dim;
    w.check(nc_def_dim(ncid, "time", nt, &time_dim), "defining dimension", "time");
    w.check(nc_def_dim(ncid, "y", ny, &y_dim), "defining dimension", "y");
    w.check(nc_def_dim(ncid, "x", nx, &x_dim), "defining dimension", "x");
    w.check(nc_def_dim(ncid, "nv", 2, &nv_dim), "defining dimension", "nv");
    auto define = [&](const std::string& name, nc_type type, std::vector<int> dims,
                      const std::string& units, const std::string& long_name,
                      const std::string& standard_name) {
      int varid;
      w.check(
          nc_def_var(ncid, name.c_str(), type, static_cast<int>(dims.size()), dims.data(), &varid),
          "defining variable", name);
      if (dims.size() == 3) {
        const std::size_t chunk[3] = {1, ny, nx};
        w.check(nc_def_var_chunking(ncid, varid, NC_CHUNKED, chunk), "setting chunking", name);
        w.check(nc_def_var_deflate(ncid, varid, 1, 1, 5), "setting compression", name);
      }
      if (!units.empty()) w.text(ncid, varid, "units", units, name);
      w.text(ncid, varid, "long_name", long_name, name);
      if (!standard_name.empty()) w.text(ncid, varid, "standard_name", standard_name, name);
      return varid;
    };
    const bool stereographic = options.crs == "EPSG:3413";
    const std::string reference = "days since " + start_date + " 00:00:00";
    const int time_id = define("time", NC_DOUBLE, {time_dim}, reference,
                               "centre of the UTC day of the daily analysis", "time");
    w.text(ncid, time_id, "calendar", "standard", "time");
    w.text(ncid, time_id, "axis", "T", "time");
    w.text(ncid, time_id, "bounds", "time_bnds", "time");
    const int bnds_id = define("time_bnds", NC_DOUBLE, {time_dim, nv_dim}, reference,
                               "UTC day averaged by the analysis", "");
    const int y_id = define("y", NC_DOUBLE, {y_dim}, "m", "y coordinate of projection",
                            "projection_y_coordinate");
    w.text(ncid, y_id, "axis", "Y", "y");
    const int x_id = define("x", NC_DOUBLE, {x_dim}, "m", "x coordinate of projection",
                            "projection_x_coordinate");
    w.text(ncid, x_id, "axis", "X", "x");
    const int lat_id =
        define("lat", NC_DOUBLE, {y_dim, x_dim}, "degrees_north", "latitude", "latitude");
    const int lon_id =
        define("lon", NC_DOUBLE, {y_dim, x_dim}, "degrees_east", "longitude", "longitude");
    const int crs_id = define("crs", NC_INT, {}, "", "coordinate reference system", "");
    if (stereographic) {
      w.text(ncid, crs_id, "grid_mapping_name", "polar_stereographic", "crs");
      w.number(ncid, crs_id, "latitude_of_projection_origin", 90.0, "crs");
      w.number(ncid, crs_id, "straight_vertical_longitude_from_pole", -45.0, "crs");
      w.number(ncid, crs_id, "standard_parallel", 70.0, "crs");
      w.number(ncid, crs_id, "false_easting", 0.0, "crs");
      w.number(ncid, crs_id, "false_northing", 0.0, "crs");
      w.number(ncid, crs_id, "semi_major_axis", 6378137.0, "crs");
      w.number(ncid, crs_id, "inverse_flattening", 298.257223563, "crs");
      w.text(ncid, crs_id, "epsg_code", "EPSG:3413", "crs");
    } else {
      w.text(ncid, crs_id, "crs", options.crs, "crs");
    }
    const int n_obs_id = define("n_obs", NC_INT, {time_dim}, "1",
                                "number of buoy-day pressure means used by the analysis", "");
    const int n_rej_id =
        define("n_rejected", NC_INT, {time_dim}, "1",
               "number of buoy-day pressure means rejected by quality control", "");
    const int bg_id = define("slp_background", NC_DOUBLE, {time_dim}, "Pa",
                             "background (mean of the day's accepted buoy pressures)", "");

    // Lossy BitRound quantisation keeps `bits` mantissa bits (relative error <= 2^-(bits+1)), so
    // the fields compress well: slp 17 bits (<= 0.25 Pa below 1.31e5 Pa), winds 10 bits
    // (<= 0.008 m/s below 32 m/s), the error 8 bits (0.2 %).
    struct Field {
      std::string name, units, long_name, standard_name;
      Eigen::MatrixXd DailySlpField::*member;
      int bits = 10;
    };
    std::vector<Field> fields = {
        {"slp", "Pa", "sea-level pressure, optimal interpolation of buoy pressures",
         "air_pressure_at_mean_sea_level", &DailySlpField::slp, 17},
        {"slp_error", "Pa", "analysis error standard deviation of slp (OI formula)", "",
         &DailySlpField::slp_error, 8},
        {"ug", "m s-1",
         "geostrophic wind, component along the grid x axis (model plane, not eastward)", "",
         &DailySlpField::ug},
        {"vg", "m s-1",
         "geostrophic wind, component along the grid y axis (model plane, not northward)", "",
         &DailySlpField::vg},
        {"ug_east", "m s-1", "geostrophic wind, eastward component", "", &DailySlpField::ug_east},
        {"vg_north", "m s-1", "geostrophic wind, northward component", "",
         &DailySlpField::vg_north},
    };
    if (options.analyse_wind) {
      fields.push_back({"wind_u", "m s-1",
                        "reanalysis near-surface wind at the buoys (iWindE/N_0Layer) by optimal "
                        "interpolation, grid x component",
                        "", &DailySlpField::wind_u});
      fields.push_back({"wind_v", "m s-1",
                        "reanalysis near-surface wind at the buoys (iWindE/N_0Layer) by optimal "
                        "interpolation, grid y component",
                        "", &DailySlpField::wind_v});
    }
    std::vector<int> field_ids;
    const float fill = NC_FILL_FLOAT;
    for (const Field& f : fields) {
      const int id =
          define(f.name, NC_FLOAT, {time_dim, y_dim, x_dim}, f.units, f.long_name, f.standard_name);
      w.check(nc_def_var_fill(ncid, id, 0, &fill), "setting fill value", f.name);
      w.check(nc_def_var_quantize(ncid, id, NC_QUANTIZE_BITROUND, f.bits), "setting quantisation",
              f.name);
      w.text(ncid, id, "coordinates", "lat lon", f.name);
      w.text(ncid, id, "grid_mapping", "crs", f.name);
      field_ids.push_back(id);
    }

    w.text(ncid, NC_GLOBAL, "Conventions", "CF-1.8", "global");
    w.text(ncid, NC_GLOBAL, "title",
           "Daily sea-level pressure and geostrophic wind from IABP buoy pressures", "global");
    w.text(ncid, NC_GLOBAL, "source",
           "optimal interpolation of daily buoy-mean pressures (seaice forcing slp); data: "
           "International Arctic Buoy Programme",
           "global");
    w.text(ncid, NC_GLOBAL, "history", history, "global");
    w.text(ncid, NC_GLOBAL, "references", "docs/forcing-slp.md", "global");
    w.text(ncid, NC_GLOBAL, "covariance_model",
           options.covariance == CovarianceModel::kGaussian ? "gaussian" : "soar", "global");
    w.number(ncid, NC_GLOBAL, "length_scale_m", options.length_scale, "global");
    w.number(ncid, NC_GLOBAL, "background_error_std_Pa", options.background_error_std, "global");
    w.number(ncid, NC_GLOBAL, "measured_error_std_Pa", options.measured_error_std, "global");
    w.number(ncid, NC_GLOBAL, "reanalysis_error_std_Pa", options.reanalysis_error_std, "global");
    w.number(ncid, NC_GLOBAL, "air_density_kg_m-3", options.air_density, "global");
    w.check(nc_enddef(ncid), "leaving define mode", "-");

    std::vector<double> time(nt), bounds(2 * nt), n_bg(nt);
    std::vector<int> n_obs(nt), n_rej(nt);
    const double start = static_cast<double>(daysFromDateString(start_date)) * kSecondsPerDay;
    for (std::size_t k = 0; k < nt; ++k) {
      const double day = (result.days[k].day_start_unix - start) / kSecondsPerDay;
      time[k] = day + 0.5;
      bounds[2 * k] = day;
      bounds[2 * k + 1] = day + 1.0;
      n_obs[k] = static_cast<int>(result.days[k].n_obs);
      n_rej[k] = static_cast<int>(result.days[k].n_rejected);
      n_bg[k] = result.days[k].background;
    }
    if (nt > 0) {
      w.check(nc_put_var_double(ncid, time_id, time.data()), "writing", "time");
      w.check(nc_put_var_double(ncid, bnds_id, bounds.data()), "writing", "time_bnds");
      w.check(nc_put_var_int(ncid, n_obs_id, n_obs.data()), "writing", "n_obs");
      w.check(nc_put_var_int(ncid, n_rej_id, n_rej.data()), "writing", "n_rejected");
      w.check(nc_put_var_double(ncid, bg_id, n_bg.data()), "writing", "slp_background");
    }
    w.check(nc_put_var_double(ncid, x_id, grid.x.data()), "writing", "x");
    w.check(nc_put_var_double(ncid, y_id, grid.y.data()), "writing", "y");
    // Eigen is column-major; NetCDF wants (y, x) with x fastest.
    auto rowMajor = [&](const Eigen::MatrixXd& m) {
      std::vector<double> out(ny * nx);
      for (std::size_t j = 0; j < ny; ++j)
        for (std::size_t i = 0; i < nx; ++i)
          out[j * nx + i] = m(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(i));
      return out;
    };
    w.check(nc_put_var_double(ncid, lat_id, rowMajor(grid.lat_deg).data()), "writing", "lat");
    w.check(nc_put_var_double(ncid, lon_id, rowMajor(grid.lon_deg).data()), "writing", "lon");
    const int crs_value = 0;
    w.check(nc_put_var_int(ncid, crs_id, &crs_value), "writing", "crs");
    std::vector<float> slab(ny * nx);
    for (std::size_t f = 0; f < fields.size(); ++f) {
      for (std::size_t k = 0; k < nt; ++k) {
        const Eigen::MatrixXd& m = result.days[k].*(fields[f].member);
        for (std::size_t j = 0; j < ny; ++j)
          for (std::size_t i = 0; i < nx; ++i) {
            const double v = m(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(i));
            slab[j * nx + i] = std::isfinite(v) ? static_cast<float>(v) : fill;
          }
        const std::size_t origin[3] = {k, 0, 0}, count[3] = {1, ny, nx};
        w.check(nc_put_vara_float(ncid, field_ids[f], origin, count, slab.data()), "writing",
                fields[f].name);
      }
    }
    w.check(nc_close(ncid), "closing", "-");
    ncid = -1;
  } catch (...) {
    if (ncid >= 0) nc_close(ncid);
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw;
  }
  std::error_code error;
  std::filesystem::rename(tmp, path, error);
  if (error) throw std::runtime_error("renaming " + tmp + " to " + path + ": " + error.message());
}

}  // namespace seaice
