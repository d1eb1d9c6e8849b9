// Daily SLP analysis by optimal interpolation of buoy pressures and the geostrophic wind; see
// slp_analysis.h for the method and docs/forcing-slp.md for parameters and the 2024 numbers.
// The pressure loader is in slp_pressure_observations.cc, the NetCDF writer in slp_netcdf.cc.
#include "seaice/observations/slp_analysis.h"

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

#include "seaice/model/io/time_utils.h"
#include "seaice/observations/land_mask.h"
#include "seaice/observations/time.h"
#include "seaice/observations/trajectory.h"

namespace seaice {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDegree = std::numbers::pi / 180.0;  // rad
}  // namespace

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

}  // namespace seaice
