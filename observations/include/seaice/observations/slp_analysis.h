#pragma once
// Daily sea-level-pressure (SLP) analysis from drifting-buoy pressure records, and the geostrophic
// wind derived from it: the forcing of the 2024 Arctic scene (DESIGN.md, "Forcing and data").
//
// Method (docs/forcing-slp.md has the full account and the numbers of the 2024 run).
//  1. Observations: per buoy and UTC day, the mean of the day's quality-controlled pressures at the
//     mean of the day's positions (averaged in the projected plane, so the date line and the pole
//     are harmless). The measured (BP) and reanalysis (iBP) columns are separate observations with
//     their own error variances.
//  2. Background: the day's mean of those daily observations (a constant field; 1013 hPa when the
//     day has none), background error variance sigma_b^2 with a homogeneous isotropic correlation
//     rho(r), r the distance in the projected plane (corrected for the map scale factor at the
//     midpoint): Gaussian rho = exp(-r^2 / (2 L^2)) or second-order autoregressive (SOAR)
//     rho = (1 + r / L) exp(-r / L).
//  3. Quality control against the background: reject |o - b| > k_b sqrt(sigma_b^2 + sigma_o^2);
//     then a buddy check by leave-one-out cross-validation of the OI itself: with C = B + R at the
//     observations and d = o - b, the residual of observation i against the analysis of all others
//     is (C^-1 d)_i / (C^-1)_ii with variance 1 / (C^-1)_ii; the worst beyond k_x standard
//     deviations is rejected and the solve repeated until none is.
//  4. Optimal interpolation (Gandin 1963; Daley 1991, ch. 4): analysis p_a(x) = b + c(x)^T C^-1 d,
//     analysis error variance sigma_a^2(x) = sigma_b^2 - c(x)^T C^-1 c(x), c(x) = B(x, obs). One
//     Cholesky factorisation (Eigen LLT) per day.
//  5. Geostrophic wind G = k x grad(p) / (rho_a f) (Lindsay and Stern 2003, section 2, "Forcings"):
//     ug = -(m / (rho_a f)) dp/dy, vg = (m / (rho_a f)) dp/dx with centred differences on the grid
//     (second-order one-sided at its edges), m the polar stereographic scale factor (grid metres
//     per true metre) and f = 2 Omega sin(lat) at each grid point. Components are along the grid
//     axes (EPSG:3413 x, y: the model plane); east/north components are also given.
// Optionally the reanalysis near-surface wind columns (iWindE/N_0Layer) are analysed the same way
// (grid components, one OI per component), a second choice of wind forcing.
//
// The loader reads the IABP files with the observations library's IABP reader (trajectory.h) and
// cleans the positions and times with its trajectory QC (qc.h); the checks specific to pressure
// (missing and plausible range here, background and buddy checks in the analysis) come on top.
#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

#include "seaice/model/geometry/projection.h"
#include "seaice/observations/qc.h"

namespace seaice {

enum class PressureSource { kMeasured /* BP */, kReanalysis /* iBP */, kBoth };
// "BP", "iBP" or "both" (case-insensitive); throws std::invalid_argument naming the text.
PressureSource parsePressureSource(const std::string& text);

struct PressureObservation {
  double unix_time = 0.0;  // s since 1970-01-01 00:00 UTC
  double lon_deg = 0.0;    // degrees east
  double lat_deg = 0.0;    // degrees north
  double pressure = 0.0;   // Pa
  std::string buoy_id;
  double wind_east = 0.0;        // m/s, NaN when missing (reanalysis wind at the buoy)
  double wind_north = 0.0;       // m/s, NaN when missing
  bool from_reanalysis = false;  // true for an iBP value, false for a measured BP value
};

// Counts of the loader's and the analysis's quality control, for the log and the documentation.
struct PressureQcCounts {
  std::size_t files = 0;
  std::size_t rows = 0;                 // data rows read (header and blank lines excluded)
  std::size_t unreadable_rows = 0;      // rows the IABP reader skipped (too few fields, unparsable)
  std::size_t outside_period = 0;       // time outside [start, end)
  std::size_t invalid_position = 0;     // QC missing/sentinel lat/lon, or south of min_latitude_deg
  std::size_t non_increasing_time = 0;  // QC repeated or decreasing time
  std::size_t on_land = 0;              // QC on-land positions
  std::size_t spike = 0;                // QC position spikes (implied speed above max_speed)
  std::size_t stationary = 0;           // QC stationary records (flagged; dropped if configured)
  std::size_t too_short = 0;            // records of trajectories QC dropped as too short
  std::size_t missing_pressure = 0;     // -999 (per source value)
  std::size_t implausible_pressure = 0;  // outside [min, max] (per source value)
  std::size_t accepted = 0;              // pressure values kept by the loader
  std::size_t too_few_daily_values = 0;  // buoy-days dropped for fewer than min_daily_values
  std::size_t daily_observations = 0;    // buoy-day means entering the analysis (before checks)
  std::size_t background_rejected = 0;   // buoy-day means rejected by the background check
  std::size_t buddy_rejected = 0;        // buoy-day means rejected by the cross-validation check
  std::vector<std::string> messages;     // "FILE:LINE: why" for the first unreadable rows
};

struct PressureLoadOptions {
  double min_pressure = 900e2;     // Pa, lower plausibility bound
  double max_pressure = 1100e2;    // Pa, upper plausibility bound
  double min_latitude_deg = 40.0;  // degrees north; rows south of it are dropped
  std::size_t max_messages = 20;   // unreadable-row messages kept
  // Trajectory QC of positions and times (qc.h). Stationary records are kept: a buoy grounded or
  // frozen into fast ice still measures sea-level pressure; only its drift is useless. Likewise a
  // buoy in open water: the open-water rule is off.
  QcSettings position_qc = [] {
    QcSettings settings;
    settings.drop_stationary = false;
    settings.min_ice_concentration = -1.0;
    return settings;
  }();
  bool IsValid(std::string* error) const;
};

// Reads every *.csv in `dir` (IABP Level-1 columns, see ../shared/data/iabp-2024/README.md) with
// readIabpCsv, applies qualityControl(trajectory, options.position_qc, land mask) to each file's
// whole trajectory, and returns the pressure observations between start_date (inclusive) and
// end_date (exclusive), "YYYY-MM-DD", of the chosen source. Times are the reader's (position-fix
// time POS_DOY, DOY where it is missing). Unreadable rows are skipped, counted and named
// (file:line) in counts->messages; a missing directory, a file without the BP and iBP columns, or
// no file at all throws std::runtime_error naming it.
std::vector<PressureObservation> loadIabpPressureObservations(
    const std::string& dir, const std::string& start_date, const std::string& end_date,
    PressureSource source = PressureSource::kMeasured, PressureQcCounts* counts = nullptr,
    const PressureLoadOptions& options = {});

enum class CovarianceModel { kGaussian, kSoar };
CovarianceModel parseCovarianceModel(const std::string& text);  // "gaussian" or "soar"

struct SlpAnalysisOptions {
  // Grid: square, centred on the pole of the projection, x and y from -extent to +extent.
  std::string crs = "EPSG:3413";
  double extent = 3000e3;       // m, half width of the grid
  double grid_spacing = 100e3;  // m
  // Covariance model (see the file comment and docs/forcing-slp.md for the choice).
  CovarianceModel covariance = CovarianceModel::kSoar;
  double length_scale = 1000e3;             // m, L
  double background_error_std = 8e2;        // Pa, sigma_b
  double measured_error_std = 1e2;          // Pa, sigma_o of a daily BP mean
  double reanalysis_error_std = 0.7e2;      // Pa, sigma_o of a daily iBP mean
  double climatological_pressure = 1013e2;  // Pa, background of a day without observations
  // Quality control against the background and by cross-validation (k in standard deviations).
  double background_check_k = 4.0;
  double buddy_check_k = 5.0;
  std::size_t min_daily_values = 4;  // a buoy-day mean needs at least this many records
  // Geostrophic wind.
  double air_density = 1.3;            // kg/m^3, rho_a
  double min_abs_latitude_deg = 20.0;  // degrees; G is NaN where |lat| is smaller (f -> 0)
  // Also analyse the reanalysis near-surface wind at the buoys (grid components).
  bool analyse_wind = false;
  double wind_background_error_std = 4.0;  // m/s
  double wind_error_std = 1.0;             // m/s
  bool IsValid(std::string* error) const;
};

// A regular grid on the projected plane; index (j, i) = (y, x), row-major with x fastest.
struct SlpGrid {
  std::vector<double> x, y;          // m, cell centres
  Eigen::MatrixXd lon_deg, lat_deg;  // degrees, (ny, nx)
  Eigen::MatrixXd scale_factor;      // grid m per true m, (ny, nx)
  Eigen::MatrixXd coriolis;          // 1/s, (ny, nx)
  Eigen::MatrixXd grid_rotation;     // rad, true north -> grid north, (ny, nx)
  std::size_t nx() const { return x.size(); }
  std::size_t ny() const { return y.size(); }
};
SlpGrid makeSlpGrid(const SlpAnalysisOptions& options, const MapProjection& projection);

struct DailySlpField {
  double day_start_unix = 0.0;        // s, 00:00 UTC of the day
  Eigen::MatrixXd slp;                // Pa, (ny, nx)
  Eigen::MatrixXd slp_error;          // Pa, analysis error standard deviation
  Eigen::MatrixXd ug, vg;             // m/s, geostrophic wind, grid components
  Eigen::MatrixXd ug_east, vg_north;  // m/s, geostrophic wind, east/north components
  Eigen::MatrixXd wind_u, wind_v;     // m/s, analysed reanalysis wind, grid (when requested)
  double background = 0.0;            // Pa
  std::size_t n_obs = 0;              // buoy-day means used
  std::size_t n_rejected = 0;         // buoy-day means rejected by the checks
};

// One observation as the OI sees it: a location on the plane, a value, an error variance.
struct PointObservation {
  double x = 0.0, y = 0.0;      // m
  double value = 0.0;           // Pa (or m/s for wind)
  double error_variance = 0.0;  // value units squared
};

// Optimal interpolation of point observations onto a grid with a constant background. Exposed for
// the tests and for other scalar fields. Observations with `rejected` set are left out.
class OptimalInterpolation {
 public:
  OptimalInterpolation(CovarianceModel model, double length_scale /* m */,
                       double background_variance /* value^2 */);
  double correlation(double distance /* m */) const;
  // Runs the background and cross-validation checks (k <= 0 disables one) and returns the mask of
  // rejected observations; afterwards analyse() uses the survivors.
  std::vector<bool> qualityControl(const std::vector<PointObservation>& obs, double background,
                                   const std::vector<double>& obs_scale, double background_k,
                                   double buddy_k, std::size_t* background_rejected = nullptr,
                                   std::size_t* buddy_rejected = nullptr);
  // Analysis and analysis error standard deviation at the target points. Distances are plane
  // distances divided by the mean of the two points' map scale factors (obs_scale, target_scale:
  // grid m per true m; pass 1 for a true plane), i.e. approximately true distances.
  void analyse(const std::vector<PointObservation>& obs, const std::vector<bool>& rejected,
               double background, const std::vector<double>& obs_scale,
               const std::vector<Point2>& targets, const std::vector<double>& target_scale,
               Eigen::VectorXd* analysis, Eigen::VectorXd* error_std) const;

 private:
  CovarianceModel model_;
  double length_scale_;
  double background_variance_;
};

// Geostrophic wind of a pressure field on the grid (file comment, item 5): grid components.
// Points with |lat| below min_abs_latitude_deg get NaN.
void geostrophicWind(const SlpGrid& grid, const Eigen::MatrixXd& pressure /* Pa */,
                     double air_density /* kg/m^3 */, double min_abs_latitude_deg,
                     Eigen::MatrixXd* ug, Eigen::MatrixXd* vg);

// Polar stereographic / conformal scale factor m (grid m per true m) at a point, computed from the
// projection: plane distance of a small meridional step over its WGS84 arc length.
double projectionScaleFactor(const MapProjection& projection, double lon_deg, double lat_deg);

struct SlpAnalysisResult {
  SlpGrid grid;
  std::vector<DailySlpField> days;
  PressureQcCounts counts;
};

// Daily analyses for each UTC day in [start_date, end_date) from the given observations (any
// order). `counts` (may be null) receives the analysis's check counts added to those passed in.
SlpAnalysisResult analyseDailySlp(const std::vector<PressureObservation>& observations,
                                  const std::string& start_date, const std::string& end_date,
                                  const SlpAnalysisOptions& options,
                                  const PressureQcCounts& loader_counts = {});

// CF-1.8 NetCDF-4 file with dimensions (time, y, x): slp, slp_error, ug, vg, ug_east, vg_north
// (and wind_u, wind_v when analysed), n_obs, lat, lon, the crs grid mapping. Written to PATH.tmp,
// then renamed. Throws std::runtime_error naming the file and the variable on failure.
void writeSlpNetcdf(const std::string& path, const SlpAnalysisResult& result,
                    const std::string& start_date, const SlpAnalysisOptions& options,
                    const std::string& history);

}  // namespace seaice
