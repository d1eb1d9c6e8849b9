#pragma once
// The sequential analysis with memory: `seaice assimilate --method analysis` (docs/assimilation.md,
// "Cycled analysis"). A filter: each analysis uses only the observations up to its time.
//
// Cycles. The run is cut into cycles of length T (assimilation.analysis_cycle_hours, a whole
// number of full steps; default one day). At the start t_k of each cycle the analysis model's
// state is copied into a forecast model, which runs the cycle with the forcing corrections
// carried over from the last analysis, z^f. Every buoy with fixes at t_k and t_k + T (bridged over
// at most assimilation.max_gap_hours) starts a passive point (passive_points.h) at its observed
// position at t_k; the innovation is its observed minus forecast displacement over the cycle,
//   d_b = (p_b(t_k + T) - q_b(t_k + T)) / T   (m/s),                                       (1)
// placed at the middle of the observed displacement. Withheld buoys get innovations too (the
// one-cycle forecast's score there); only the used ones are analysed.
//
// Fixes at irregular times (RGPS-style points every 1-6 days at any hour; a buoy's outage).
// A buoy without a fix within max_gap of both ends of the cycle is analysed, when
// analysis_max_fix_interval_days D > 0, through each pair of consecutive fixes (t_a, p_a),
// (t_b, p_b) with t_b in (t_k, t_k + T] and t_b - t_a > max_gap, >= T and <= D (a shorter
// interval's velocity holds sub-daily motion that R does not describe): its point starts at
// p_a at t_a if t_a lies in the cycle, else at the position at t_k of a point that the analysis
// run has carried from p_a since t_a (the past cycles' analyses are fixed: only this cycle's
// corrections can move it). The innovation is the observed minus forecast displacement over the
// fixes' own interval, per time, less what the past cycles' corrections z^a_j, where they differ
// from today's z^f, made of it (s_j the share of the interval in cycle j, H_b of (2)):
//   d_b = (p_b - q_b(t_b)) / (t_b - t_a) - sum_{j<k} s_j H_b (z^f - z^a_j).              (1')
// The forcing error is taken as persistent over the interval, so d_b observes H_b (e - z^f) for
// today's error e, as (1) does (docs/assimilation.md says why not an AR(1) weighting). beta is
// fitted on the share s_k H_b that the analysis run can move, and the smoother uses s_k H_b for
// the cycle's controls.
//
// State. Two correction fields on one grid of Gaussian radial basis functions
// (current_correction.h: centres S = assimilation.analysis_spacing_km apart over the used buoys'
// box, width R = correction_width_factor S), with complex coefficients (u + i v):
//   dU_w(p) = sum_k c_k phi_k(p)   added to the ocean current (m/s),
//   dU_a(p) = sum_k w_k phi_k(p)   added to the 10 m wind (m/s), whose stress the model's
//                                  quadratic drag law makes.
// Each is a first-order autoregressive process in time with its own decorrelation time, tau_w
// (analysis_current_days, persistent) and tau_a (analysis_wind_days, synoptic):
//   z^f_{k+1} = A z^a_k,  P^f_{k+1} = A P^a_k A + (I - A^2) B,  A = diag(e^{-T/tau_w},
//   e^{-T/tau_a}),
// so an error seen today at a buoy corrects tomorrow's drift there, decaying with tau, and moves
// the ice upstream of the buoy as well (the field is smooth over R).
//
// Observation operator. The one-cycle velocity response at the buoy: a current correction moves
// free-drifting ice with it (d u / d U_w = 1: the water drag acts on u - U_w), and a wind
// correction by the model's own wind factor gamma = sum conj(U_a) (u - U_w) / sum |U_a|^2 over
// the forecast's cells (complex: speed ratio and turning; the quadratic laws make u - U_w linear
// in U_a, so gamma is also the derivative):
//   H_b = beta [phi(p_b)^T, gamma phi(p_b)^T].                                               (2)
// Where the pack is compact its internal stress takes up part of a forcing change, so the ice
// moves less than free drift says; beta (complex) is that response as the model shows it: the
// analysis run carries its own passive points from the same observed positions, and its
// displacement change at the used buoys against the forecast's, d^f - d^a, regressed on the
// predicted H_b (z^a - z^f) over the history window, gives beta (1 before the first cycle ends;
// |beta| clipped to [0.2, 1.5]).
//
// Covariances from the innovations themselves. The innovations the forcing errors made, d_b +
// H_b z^f (what the uncorrected model would have missed), of the last analysis_history_days give
// the background variance sigma_b^2, its length L and the observation (and unresolved) variance
// sigma_o^2 (innovation_covariance.h; analysis_covariance): by default cross-validated, the one
// Gaussian length and nugget that best predict each used buoy's innovation from the others' of
// the same cycle; or by the Hollingsworth-Loennberg fit of binned pair covariances (two scales
// and a constant, its shortest length S: a shorter error is one the corrections cannot hold),
// with Desroziers' R. Either way sigma_o^2 is at least the share analysis_nugget_floor (0.1) of
// the innovations' variance and
// the fixes' own error. And the lag-one correlation rho_b of their correlated part. rho_b splits
// sigma_b^2 between the fields: a mixture of the two AR(1) processes has rho_b = f a_w + (1 - f)
// a_a, so the persistent (current) share is f = (rho_b - a_a) / (a_w - a_a) (clipped to [0.05,
// 0.95]; analysis_current_fraction >= 0 sets it instead). Then B = diag(f sigma_b^2 G, (1 - f)
// sigma_b^2 / |gamma|^2 G), each variance at most analysis_current_sd_max / analysis_wind_sd_max
// squared, G the coefficients' Gaussian correlation with length L_c = sqrt(max(L^2 - 2 R^2,
// (S/2)^2)) (the basis adds 2 R^2 to the field's squared length), scaled so that a field at the
// grid's centre has unit variance.
//
// With analysis_wind_scale_sd > 0 (0.1 by default) the state has one more coefficient, the scale
// epsilon of the scene's wind (WindScaleField), AR(1) with tau_s = analysis_wind_scale_days and
// prior sd analysis_wind_scale_sd, independent of the fields in B; its row of (2) at a buoy is
// beta gamma Wbar, Wbar the scene's wind there averaged over the cycle's full steps. The
// covariance fit sees the forcing error without epsilon's part, d + H_fields z^f_fields.
//
// Analysis (the Kalman filter on the coefficients): S = H P^f H^* + sigma_o^2 I,
//   K = P^f H^* S^{-1},  z^a = z^f + K d,  P^a = P^f - K H P^f.
// The analysis model then runs the cycle with z^a: the increment z^a - z^f is applied as a forcing
// over the whole cycle, an incremental analysis update (Bloom et al. 1996) through the dynamics,
// not a jump of the cell velocities, so the rheology shapes how the ice takes it. The consistency
// of the covariances is reported per cycle as d^* S^{-1} d / (2 m) (1 when they are right: two
// components per innovation).
#include <Eigen/Core>
#include <array>
#include <complex>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "seaice/assimilation/analysis_error_map.h"
#include "seaice/assimilation/correction_fields_output.h"
#include "seaice/assimilation/current_correction.h"
#include "seaice/assimilation/gridded_daily.h"
#include "seaice/assimilation/innovation_covariance.h"
#include "seaice/assimilation/observed_trajectories.h"
#include "seaice/assimilation/passive_points.h"
#include "seaice/assimilation/window_smoother.h"
#include "seaice/model/engine/model.h"
#include "seaice/model/engine/observation_operator.h"
#include "seaice/model/inputs/forcing.h"
#include "seaice/model/scene/scene.h"

namespace seaice {

struct CycledAnalysisSettings {
  double cycle = 86400.0;                // s, T
  double spacing = 150e3;                // m, S
  double width_factor = 1.0;             // R / S
  double current_time = 20.0 * 86400.0;  // s, tau_w
  double wind_time = 2.0 * 86400.0;      // s, tau_a
  double current_fraction = -1.0;        // f; < 0: from the innovations' lag correlation
  double history = 30.0 * 86400.0;       // s, innovations the covariance fit uses
  // How B and R are estimated from them (innovation_covariance.h): "cross-validation" or
  // "hollingsworth-loennberg" (with Desroziers' R).
  std::string covariance = "cross-validation";
  int iterations = 2;           // outer iterations of the update (1: linear)
  double current_sd_max = 0.2;  // m/s, the current correction's largest prior sd
  double wind_sd_max = 5.0;     // m/s, the wind correction's
  double nugget_floor = 0.1;    // 1, least share of C(0) in R
  // The analysed scale of the wind (WindScaleField): prior sd of epsilon (0: not analysed) and
  // its decorrelation time.
  double wind_scale_sd = 0.1;               // 1
  double wind_scale_time = 30.0 * 86400.0;  // s, tau_s
  double max_gap = 6.0 * 3600.0;            // s, longest gap between fixes bridged
  double max_fix_interval = 0.0;            // s, D of (1'): longest fix interval analysed (0: none)
  // Is a gap between two fixes an interval of (1')? Longer than max_gap, at least a cycle (a
  // shorter interval's mean velocity holds sub-daily motion that R does not describe), at most D.
  bool isFixInterval(double gap) const;
  double position_error = 250.0;               // m, of a fix: floor of sigma_o^2 (2 sigma^2 / T^2)
  ObservationOperatorSettings model_operator;  // the passive points' SPH operator
  std::string mode = "filter";                 // or "smoother" (window_smoother.h)
  WindowSmootherSettings smoother;             // windows and stride in cycles
  bool IsValid(std::string* error) const;
  // The scene's [assimilation] keys analysis_* (and max_gap_hours, position_error_m,
  // interpolation_length_km, correction_width_factor).
  static CycledAnalysisSettings fromScene(const Scene& scene);
};

// A correction field with coefficients that the analysis replaces between cycles: the sum of the
// grid's basis functions times complex coefficients, sampled on a raster (spacing S/5, bilinear;
// the Gaussian's interpolation error is below 1%) so that the model evaluates it at the cost of a
// gridded field. Zero beyond 3 R of the outermost centres. Not steady (the model samples it every
// step). Its coefficients must only change while no model that uses it is advancing.
class CycledCorrectionField final : public VectorField {
 public:
  CycledCorrectionField(std::string name, const CurrentCorrectionGrid& grid);
  std::string name() const override { return name_; }
  Eigen::Vector2d at(double x, double y, double t) const override;
  void set(const std::vector<std::complex<double>>& coefficients);  // m/s, one per centre
  const std::vector<std::complex<double>>& coefficients() const { return coefficients_; }
  // The exact field (not the raster) at (x, y): for scoring the correction against a truth.
  Eigen::Vector2d exactAt(double x, double y) const;

 private:
  std::string name_;
  CurrentCorrectionGrid grid_;
  std::vector<std::complex<double>> coefficients_;
  double x0_ = 0.0, y0_ = 0.0, step_ = 1.0;  // m, the raster's origin and spacing
  int nx_ = 0, ny_ = 0;
  std::vector<std::complex<double>> raster_;  // m/s, row-major, nx_ * ny_
};

// The analysed scale of the scene's wind: epsilon W(x, t), epsilon complex, added to the wind W,
// so that the corrected wind is (1 + epsilon) W: rotated by arg(1 + epsilon) and scaled by
// |1 + epsilon|, which changes the air stress's drag by |1 + epsilon|^2 and its turning by the
// rotation. Unlike the additive wind correction it follows the weather: an error of the drag or
// the turning that lasts while the wind changes direction (a season's bias of speed or angle).
class WindScaleField final : public VectorField {
 public:
  explicit WindScaleField(std::shared_ptr<const VectorField> wind);
  std::string name() const override { return "analysed-wind-scale"; }
  Eigen::Vector2d at(double x, double y, double t) const override;
  void checkCoverage(double t_begin, double t_end) const override {
    wind_->checkCoverage(t_begin, t_end);
  }
  bool isThreadSafe() const override { return wind_->isThreadSafe(); }
  void set(std::complex<double> epsilon) { epsilon_ = epsilon; }
  std::complex<double> epsilon() const { return epsilon_; }

 private:
  std::shared_ptr<const VectorField> wind_;
  std::complex<double> epsilon_{0.0, 0.0};
};

// The scene's full step (s), after checking that `cycle` (s) is a whole number of them; throws
// std::invalid_argument naming assimilation.analysis_cycle_hours otherwise.
double cycleFullStep(const Scene& scene, double cycle);

// The corrections' grid of an analysis: centres `spacing` apart (width factor R / S) covering the
// used buoys' positions in [start, end] (s) with a margin of one spacing. Throws
// std::invalid_argument when no used buoy has a fix there.
CurrentCorrectionGrid analysisCorrectionGrid(const ObservationSet& observations, double start,
                                             double end, double spacing, double width_factor);

// The Gaussian correlation of the grid's coefficients that makes a field of correlation length
// `field_length` (m): the basis adds 2 R^2 to a correlation's squared length, so the coefficients'
// length is sqrt(max(L^2 - 2 R^2, (S/2)^2)) with S the grid's `spacing`. `term` divided by
// `centre_variance` gives a field of unit variance at the grid's centre (phi^T term phi there).
struct CoefficientCorrelation {
  Eigen::MatrixXd term;
  double centre_variance = 1.0;
};
CoefficientCorrelation coefficientCorrelation(const CurrentCorrectionGrid& grid, double spacing,
                                              double field_length);
// L with L L^T the unit-field coefficient correlation of coefficientCorrelation (centres x
// centres), from its eigenvectors: a Gaussian correlation of close centres is singular to rounding,
// so its negative eigenvalues are cut. L xi (xi ~ N(0, I)) draws a field of unit variance at the
// grid's centre: the ensemble's perturbations and its twins' truth errors.
Eigen::MatrixXd coefficientDrawFactor(const CurrentCorrectionGrid& grid, double spacing,
                                      double field_length);

// The observed displacements of one cycle [t0, t1] ((1) and (1')), for the deterministic and the
// ensemble filters. A fix interval of (1') that began before the cycle is carried: the analysis
// run (each member's, in the ensemble) carries a point from its first fix, and the cycle's
// forecast starts from that point's position at t0.
struct CarriedFixInterval {
  std::size_t trajectory = 0, fix = 0;  // the interval (fix - 1, fix) of that trajectory
  double cycle_start = 0.0;             // s, t_k of the cycle it ends in
};
// Every fix interval of (1') of `observations` that begins at or after `first` (s, the first
// analysis), ends by `end` and begins before the cycle it ends in (cycles of settings.cycle from
// `start`), ordered by trajectory and fix. Empty when settings.max_fix_interval is 0.
std::vector<CarriedFixInterval> carriedFixIntervals(const ObservationSet& observations,
                                                    const CycledAnalysisSettings& settings,
                                                    double start, double first, double end);
struct CycleDisplacement {
  std::size_t trajectory = 0;
  bool used = true;
  // Observed: the start (the position at t0, or the interval's first fix) and the end (at t1, or
  // the second fix), and the interval between them.
  double start_time = 0.0, start_x = 0.0, start_y = 0.0;  // s, m
  double end_time = 0.0, end_x = 0.0, end_y = 0.0;        // s, m
  double interval = 0.0;                                  // s
  long carried = -1;  // index into carriedFixIntervals' list when it began before t0; else -1
};
// A buoy with fixes within settings.max_gap of t0 and of t1 gives one displacement over the
// cycle; one without gives each fix interval of (1') that ends in (t0, t1] (`carried`: the list of
// carriedFixIntervals, which those that begin before t0 must be in; others are skipped).
std::vector<CycleDisplacement> cycleDisplacements(const ObservationSet& observations,
                                                  const CycledAnalysisSettings& settings,
                                                  const std::vector<CarriedFixInterval>& carried,
                                                  double t0, double t1);

// One cycle's analysis, as assimilation.json reports it.
struct CycleDiagnostics {
  double time = 0.0;            // s since the scene start, t_k
  long used = 0, withheld = 0;  // innovations (buoys with a forecast displacement)
  double forecast_rms_used = 0.0, forecast_rms_withheld = 0.0;  // m/s, |d| RMS (NaN: none)
  bool analysed = false;               // false: too few innovations for the covariances (z^a = z^f)
  InnovationCovarianceFit covariance;  // bins dropped
  double current_fraction = 0.0;       // f
  std::complex<double> wind_response;  // gamma
  double chi2_per_observation = 0.0;   // d^* S^{-1} d / (2 m) (NaN when not analysed)
  double current_rms = 0.0, wind_rms = 0.0;  // m/s, the analysed fields' RMS at the used buoys
  std::complex<double> response{1.0, 0.0};   // beta in (2) this cycle's analysis used
  double inflation = 1.0;                    // lambda, Q's inflation
  // With the wind scale analysed: 1 + epsilon^a the analysis run used, and epsilon's sd.
  std::complex<double> wind_scale{1.0, 0.0};
  double wind_scale_sd = kNotKnown;
  // The RMS of y - h(z) at the used buoys for the forecast (z^f) and after each outer iteration's
  // forecast with the iterate (m/s); iterations whose misfit exceeds the forecast's are counted.
  std::vector<double> outer_misfit_rms;
  int outer_iterations_worse = 0;
  double observation_variance = 0.0;  // m^2/s^2 per component, the R this cycle used
  // Observed minus analysis displacement over the cycle (the analysis run's passive points), RMS
  // (m/s; NaN: none or not yet known), and Desroziers et al. (2005)'s observation variance
  // <d^a . d^f> / 2 per component at the used buoys (m^2/s^2; NaN: none).
  double analysis_rms_used = kNotKnown, analysis_rms_withheld = kNotKnown;
  double desroziers_observation_variance = kNotKnown;
  static constexpr double kNotKnown = std::numeric_limits<double>::quiet_NaN();
};

// One forecast innovation (observed minus forecast displacement over a cycle, per time) at a buoy.
struct CycleInnovation {
  long cycle = 0;
  std::size_t trajectory = 0;
  bool used = true;
  double x = 0.0, y = 0.0;  // m
  double u = 0.0, v = 0.0;  // m/s, observed minus forecast (before the past offset of (1'))
  // The observed displacement the innovation compares: a model point starts at (start_x,
  // start_y) at start_time (the observed position, or for a fix interval that began before the
  // cycle the analysis run's carried point at t_k) and is compared with the observed (end_x,
  // end_y) at end_time; the misfit per time divides by `interval` (t1 - t0, or the fixes'
  // interval of (1')), and the cycle's corrections act on the share `share` of it.
  double start_time = 0.0, start_x = 0.0, start_y = 0.0;  // s, m
  double end_time = 0.0, end_x = 0.0, end_y = 0.0;        // s, m
  double interval = 0.0;                                  // s
  double share = 1.0;                                     // 1
  // The analysis's predicted change at the buoy, H_b (z^a - z^f) without beta (used buoys of
  // analysed cycles; 0 otherwise), and the observed minus analysis displacement (NaN until the
  // analysis run has finished the cycle, or when its point left the ice).
  std::complex<double> predicted{0.0, 0.0};  // m/s
  double analysis_u = CycleDiagnostics::kNotKnown, analysis_v = CycleDiagnostics::kNotKnown;
  // The analysis's error estimate at the innovation's position, sigma_a^2 of
  // analysis_error_map.h per component, plus the fixes' own displacement error 2 sigma_fix^2 / T^2
  // (m^2/s^2): what the variance of (analysis_u, analysis_v) per component should be, when the
  // cycle was analysed (NaN otherwise).
  double expected_analysis_variance = CycleDiagnostics::kNotKnown;
};

// The update of the coefficients' covariance P^f by m complex innovations with operator H (m x n)
// and per-component observation variance R: the gain K = P^f H^* S^{-1} (n x m), S = H P^f H^* +
// R I, the posterior P^f - K H P^f (made exactly Hermitian), and d^* S^{-1} d / (2 m). Throws
// std::invalid_argument for inconsistent sizes, std::runtime_error when S is not positive definite.
struct KalmanUpdate {
  Eigen::MatrixXcd gain;       // K
  Eigen::MatrixXcd posterior;  // P^a
  double chi2_per_component = 0.0;
};
KalmanUpdate kalmanUpdate(const Eigen::MatrixXcd& prior, const Eigen::MatrixXcd& h,
                          double observation_variance, const Eigen::VectorXcd& d);
// The same with H P^f given (m x n: the analysis has it from its inflation estimate).
KalmanUpdate kalmanUpdate(const Eigen::MatrixXcd& prior, const Eigen::MatrixXcd& h,
                          const Eigen::MatrixXcd& hp, double observation_variance,
                          const Eigen::VectorXcd& d);

class CycledAnalysis {
 public:
  // The analysis keeps a copy of `observations`. The corrections' grid covers the used buoys'
  // positions in [start, end] with a margin of one spacing. Throws std::invalid_argument for
  // invalid settings, a cycle that is no whole number of full steps, or no used buoy there.
  CycledAnalysis(const Scene& scene, const ObservationSet& observations,
                 std::shared_ptr<const ModelInputs> base, const CycledAnalysisSettings& settings,
                 double start, double end, int threads);
  ~CycledAnalysis();

  // The scene's inputs with the two correction fields added: the analysis run uses these.
  const std::shared_ptr<const ModelInputs>& inputs() const { return inputs_; }
  // True at the start of a cycle before the end of the run (t_k = start + k T < end).
  bool isAnalysisTime(double time) const;
  // The analysis at `model`'s time (an analysis time): the forecast over the cycle, its
  // innovations, the Kalman update; afterwards the correction fields hold z^a for the cycle.
  void analyse(const Model& model);
  // Sets the correction fields to the last analysis propagated `cycles_ahead` cycles, A^n z^a
  // (A of one full cycle): what a forecast from the analysis runs with on its n-th day. The next
  // analyse() sets them again.
  void setForecastCorrections(int cycles_ahead);
  // The analysis run's substeps (its passive points from each cycle's observed positions): give it
  // to the analysis run's observer, besides any other.
  void observe(const SubstepView& view);
  // Reads the last cycle's analysis displacements and frees the forecast model; call once the
  // analysis run has ended.
  void finish();

  const std::vector<CycleDiagnostics>& cycles() const { return cycles_; }
  const std::vector<CycleInnovation>& innovations() const { return innovations_; }
  const CurrentCorrectionGrid& grid() const { return grid_; }
  const CycledCorrectionField& currentCorrection() const { return *current_; }
  const CycledCorrectionField& windCorrection() const { return *wind_; }
  const CycledAnalysisSettings& settings() const { return settings_; }
  // The error estimate of the analysis's daily velocity (analysis_error_map.h) of every analysed
  // cycle, by the UTC day (since epoch; `start_epoch_day` is the day of the scene clock's 0) whose
  // noon the cycle holds.
  VelocityErrorMaps errorMaps(long start_epoch_day) const;
  // The correction fields each cycle's run used, with the filter's error estimate of them
  // (correction_fields_output.h): the filter's z^a, or with `smoothed` the smoother's result
  // (throws std::logic_error before smooth()).
  CorrectionFields correctionFields(bool smoothed) const;
  // The smoother (window_smoother.h) over every cycle so far: what the filter knew of each cycle
  // (z^a, z^f and its sd, A, B's sds, beta, gamma, R and the analysis run's misfits at the used
  // buoys), re-estimated over overlapping windows. Call after finish(); keeps the result for
  // setSmoothedCorrections.
  const SmootherResult& smooth();
  // Sets the correction fields to the smoothed ones of the cycle that starts at `time` (an
  // analysis time): what the smoother's run uses. Throws std::logic_error before smooth().
  void setSmoothedCorrections(double time);
  // The smoother's outer iterations (Gauss-Newton against the model): the run with the smoothed
  // corrections carries passive points from each cycle's observed positions, as the analysis run
  // does, and the next smooth() is linearised about that run (its corrections and its misfits at
  // the used buoys) instead of the filter's. Call beginSmoothedCycle at each analysis time of
  // that run (it also sets the fields, as setSmoothedCorrections), give the run's substeps to
  // observe(), and call finishSmoothedRun once it has ended.
  void beginSmoothedCycle(const Model& model);
  void finishSmoothedRun();
  // RMS of observed minus smoothed-run displacement per time at the used buoys of the last
  // smoothed run (m/s; NaN before one), one entry per smoothed run.
  const std::vector<double>& smoothedMisfitRms() const { return smoothed_misfit_rms_; }
  // The smoother's result, or nullptr before smooth().
  const SmootherResult* smoothed() const { return smoothed_ready_ ? &smoothed_ : nullptr; }

 private:
  struct Filter;  // the coefficients and their covariance (analysis_cycle.h)
  // The steps of analyse(), in order, on one cycle's working data (analysis_cycle.h): the forecast
  // over the cycle and its innovations (cycled_analysis.cc), then the covariances, the update and
  // what the cycle keeps (cycled_analysis_update.cc).
  struct Cycle;
  Cycle beginCycle(const Model& model);  // z^f set, the displacements to compare
  // The forecast over the cycle from the cycle's state with the fields as set: each segment's
  // model position at t1 (valid false where it left the ice); with `gamma`, the wind factor
  // regressed over the forecast's cells at every full step.
  std::vector<TrackedPosition> runCycleForecast(const Cycle& cycle, std::complex<double>* gamma);
  void takeInnovations(Cycle& cycle, const std::vector<TrackedPosition>& forecast_ends);
  bool fitCycleCovariance(Cycle& cycle);  // false: the cycle cannot be analysed
  void keepUnanalysedCycle(Cycle& cycle, SmootherCycle record);
  void fitBackground(Cycle& cycle);      // f, g, B
  void updateCorrections(Cycle& cycle);  // R, lambda, the Kalman update and outer iterations
  void keepAnalysedCycle(Cycle& cycle, SmootherCycle record);
  void setCorrectionFields(const Eigen::VectorXcd& z);
  Eigen::VectorXcd propagated(double time) const;  // A z^a over `time` (s): the AR(1) decay (A2)
  ObservationSet observations_;
  CycledAnalysisSettings settings_;
  Scene scene_;
  double start_ = 0.0, end_ = 0.0, full_step_ = 0.0;  // s
  int threads_ = 1;
  CurrentCorrectionGrid grid_;
  std::shared_ptr<CycledCorrectionField> current_, wind_;
  // With settings_.wind_scale_sd > 0: epsilon, the coefficient after the fields' (index
  // 2 centres), of every cycle as the analysis run used it.
  std::shared_ptr<const VectorField> base_wind_;
  std::shared_ptr<WindScaleField> wind_scale_;
  std::vector<std::complex<double>> wind_scales_;
  int coefficients() const { return 2 * grid_.centres() + (wind_scale_ ? 1 : 0); }
  std::shared_ptr<const ModelInputs> inputs_;
  void harvestAnalysisCycle();  // the analysis run's points of the cycle that just ended
  std::unique_ptr<Model> forecast_;
  // Passive points of a run over one cycle [t0, t1], started where the innovation rows say
  // (CycleInnovation::start_*: what the analysis run and the smoothed run carry).
  struct CyclePoints {
    std::unique_ptr<PassivePointTracker> tracker;
    std::vector<std::size_t> rows;  // point q is innovations_[rows[q]]'s
  };
  void startCyclePoints(CyclePoints& points, std::vector<std::size_t> rows, double t0,
                        const Model& model) const;
  // The fix intervals of (1') that begin before the cycle they end in: the analysis run carries
  // a point from each interval's first fix (started at the first analysis; freed by finish()).
  std::unique_ptr<PassivePointTracker> carried_points_;
  std::vector<CarriedFixInterval> carried_fixes_;  // point q's interval
  void startCarriedPoints(const Model& model);
  // Observed minus model displacement per time of each point (NaN where it left the ice); frees
  // the tracker.
  std::vector<std::complex<double>> harvestCyclePoints(CyclePoints& points) const;
  CyclePoints analysis_points_;              // the analysis run's, of the running cycle
  std::complex<double> response_{1.0, 0.0};  // beta
  std::unique_ptr<Filter> filter_;
  std::vector<CycleDiagnostics> cycles_;
  std::vector<CycleInnovation> innovations_;
  std::vector<Innovation> forcing_innovations_;  // d + H z^f at the used buoys, for the fit
  GridSpec error_raster_;                        // analysisErrorRaster(grid_)
  struct ErrorMap {
    double time = 0.0;                // s, t_k
    std::vector<double> variance;     // m^2/s^2 on error_raster_
    double outside = 0.0;             // m^2/s^2
    CorrectionVariances corrections;  // each field's own, on error_raster_
  };
  std::vector<ErrorMap> error_maps_;            // analysed cycles
  std::vector<SmootherCycle> smoother_cycles_;  // every cycle, for smooth()
  // The smoother's correlation modes by the fitted covariance's shape (short share, short length,
  // length, uniform share), shared by the cycles that have it (weak: the records own them).
  std::map<std::array<double, 4>, std::weak_ptr<const CorrelationModes>> correlation_modes_;
  // Keeps `record` for the smoother; with the mode "smoother", gives it the modes of g (the
  // cycle's coefficient correlation; nullptr: an unanalysed cycle, which keeps the last's). The
  // modes (centres^2 reals) are computed once per shape: the cross-validated fit picks its length
  // from a grid, so a few serve every cycle; the Hollingsworth-Loennberg fit's continuous shapes
  // give every analysed cycle its own.
  // With `forecast_covariance` (P^f), a cycle where a window can start keeps P^f in its kept
  // modes when they are at most kMaxBackgroundModes (the window's exact background).
  void keepSmootherCycle(SmootherCycle record, const Eigen::MatrixXd* g,
                         const InnovationCovarianceFit* fit,
                         const Eigen::MatrixXcd* forecast_covariance);
  static constexpr int kMaxBackgroundModes = 300;
  SmootherResult smoothed_;
  bool smoothed_ready_ = false;
  CyclePoints smoothed_points_;                        // the smoothed run's, of the running cycle
  std::vector<std::complex<double>> smoothed_misfit_;  // m/s per innovation row (NaN: none)
  bool relinearise_ = false;  // the last smoothed run's misfits are complete
  std::vector<double> smoothed_misfit_rms_;
  void harvestSmoothedCycle();
};

}  // namespace seaice
