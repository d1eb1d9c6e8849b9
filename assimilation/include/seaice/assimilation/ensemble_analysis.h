#pragma once
// The ensemble filter: `seaice assimilate --method letkf --members N` (docs/ensemble.md). A local
// ensemble transform Kalman filter (letkf.h) over N model members that differ by their forcing
// and their parameters, cycled like the deterministic analysis (cycled_analysis.h).
//
// Members. Member i runs the scene with its own physics parameters theta_i (the keys of
// ensemble.parameters, in their estimation space: ln for drag coefficients and P*, degrees for
// turning angles) and its own wind and ocean-current correction fields on the analysis's radial
// basis (CycledCorrectionField; centres S apart over the used buoys, width R). The coefficients
// z_i = (c_i, w_i) are the member's forcing perturbation and, after the first analysis, its
// analysed correction at once: between cycles each is a first-order autoregressive process,
//   z^f_{i,k+1} = A z^a_{i,k} + sqrt(I - A^2) sigma L xi_{i,k},   xi ~ N(0, I) (complex),
// with A = diag(e^{-T/tau_w}, e^{-T/tau_a}) (assimilation.analysis_current_days, _wind_days),
// sigma the perturbation sd per velocity component (ensemble.current_sd_m_per_s,
// ensemble.wind_sd_m_per_s) and L L^T the coefficients' Gaussian correlation for the length
// ensemble.perturbation_length_km (coefficientCorrelation, a unit field variance at the grid's
// centre). The first cycle's z_i are stationary draws, recentred on zero; theta_i are drawn
// from the registry priors (estimable_parameters.h) centred on the scene's values and recentred
// there; the parameters persist between cycles (theta^f_{k+1} = theta^a_k). Optionally the
// initial thickness is scaled by 1 + f eps_i(x, y) (ensemble.thickness_sd_fraction, eps a unit
// field of the same length). Every draw comes from GSL's MT19937 seeded by (ensemble.seed,
// member, cycle) only, so the ensemble does not depend on threads or on which member ran where.
//
// Observations. At the start t_k of each cycle every buoy with fixes at t_k and t_k + T (bridged
// over at most assimilation.max_gap_hours) starts a passive point in every member at its observed
// position; the observation is its observed displacement over the cycle per time, the member's
// value its point's displacement (both m/s, two components), placed at the middle of the
// observed displacement. Used buoys are analysed, withheld ones only scored.
//
// Adaptive inflation (ensemble.adaptive_inflation "global"). The forecast step's new
// perturbations have the variance lambda sigma^2 instead of sigma^2 (an additive inflation: the
// model-error variance of the AR(1), so the coefficients' stationary variance is lambda sigma^2),
// and the cycle's innovations at the used buoys update lambda for the next forecast (letkf.h
// updateInflation): a fixed perturbation sd cannot follow an error that grows with the season
// (the melt season's forecast is under-dispersed with the fixed sds, docs/ensemble.md). Not a
// multiplicative inflation of the carried coefficients: where the drift hardly constrains them
// (the ocean current, A close to 1; any centre far from the used buoys) their variance would grow
// by lambda A^2 > 1 every cycle without bound (measured: a member's mEVP diverged in July with
// the forcing that growth gave it). The parameters are not inflated: their spread has its own
// relaxation and floor.
//
// Iterations (ensemble.iterations N_a > 1). The cycle's observations are analysed N_a times,
// each time with the observation error variance N_a sigma_o^2, and between the analyses every
// member reruns the cycle with its updated state, whose values give the next Y and departures:
// multiple data assimilation (Emerick and Reynolds 2013, Computers & Geosciences 55, 3). For a
// linear model it is the one analysis (Sum 1 / N_a = 1; `Letkf.MultipleDataAssimilation...`);
// for a nonlinear one each step is smaller and linearised about the ensemble that the previous
// step moved, as the deterministic analysis's Gauss-Newton iterations are. The relaxation to
// prior spread is applied once, after the last step, toward the forecast's spread.
//
// Analysis. The forecast ensemble's values at the used buoys give Y; every state variable's
// members are transformed by the LETKF's T of its region (letkf.h): each basis centre's four real
// coefficients (current and wind, u and v) by the local analysis of the observations within 2 c of
// it (R^-1 = GC(d / c) / sigma_o^2), the parameters by one global analysis of all used
// observations (a parameter belongs to no place). Then relaxation to prior spread per variable
// (ensemble.relaxation_to_prior_spread), the parameters' spread kept at least a share of their
// prior sd (ensemble.parameter_sd_floor) and the parameters clipped to their estimation bounds.
//
// The cell velocities are not analysed directly: each member runs the cycle again from its state
// at t_k with its analysed corrections and parameters (an incremental analysis update through the
// dynamics, as in the deterministic analysis), so the analysis state of every member is a model
// solution. The members' cells differ (each Lagrangian member tessellates and manages its own), so
// a direct velocity update would need a reference grid and a map back; the ice velocity has almost
// no memory of its own (docs/assimilation.md), the forcing and the parameters have; and a rerun
// adds no cell, loses no volume and keeps each member's budget closed. The product (the run in
// DIR) is the ensemble-mean run: the scene driven by the ensemble mean of the analysed corrections
// and parameters of each cycle (a control run, not the mean of the members' cells).
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "seaice/assimilation/current_correction.h"
#include "seaice/assimilation/cycled_analysis.h"
#include "seaice/assimilation/gridded_daily.h"
#include "seaice/assimilation/observed_trajectories.h"
#include "seaice/model/engine/model.h"
#include "seaice/model/scene/estimable_parameters.h"
#include "seaice/model/scene/scene.h"

namespace seaice {

struct EnsembleSettings {
  int members = 20;                     // k
  std::uint64_t seed = 1;               // of every draw
  std::vector<std::string> parameters;  // estimable physics keys, augmenting the state
  double wind_sd = 2.0;                 // m/s per component
  double current_sd = 0.08;             // m/s per component
  double perturbation_length = 500e3;   // m
  double thickness_sd_fraction = 0.0;   // 1
  double localisation = 500e3;          // m, c (0: one global analysis)
  double inflation = 1.0;               // rho
  // Adaptive inflation of the variance of the new AR(1) perturbations (letkf.h updateInflation):
  // "off" or "global" (one lambda from every used observation), the carried value's sd per cycle
  // and the largest value (the smallest is 1: no deflation).
  std::string adaptive_inflation = "global";
  double adaptive_inflation_sd = 0.1;
  double adaptive_inflation_max = 5.0;
  double relaxation = 0.5;            // alpha of the relaxation to prior spread (the fields)
  double parameter_relaxation = 0.5;  // alpha for the parameters
  std::string parameter_analysis = "local-mean";  // or "global"
  double parameter_sd_floor = 0.1;  // the parameters' least spread, a share of the prior sd
  double observation_sd = 0.02;     // m/s per component, sigma_o
  // N_a, analyses of each cycle's observations (multiple data assimilation: each with
  // N_a sigma_o^2, the members rerunning the cycle between them; 1: one analysis)
  int iterations = 2;
  double spinup = 3.0 * 86400.0;  // s, cycles left out of the spread-skill ratios
  // The cycle T, the grid (spacing S, width factor), the AR(1) times tau_w and tau_a, the longest
  // gap bridged and the passive points' operator: the cycled analysis's.
  CycledAnalysisSettings cycling;
  // Members across MPI ranks (when the program runs under mpirun; member i on rank i % size,
  // threads within a rank): every rank must call analyse() at the same times, from the thread
  // that initialised MPI (MemberRunner). False: every member on this process's threads.
  bool use_mpi = true;
  bool IsValid(std::string* error) const;
  // The scene's [ensemble] keys and the [assimilation] keys named above.
  static EnsembleSettings fromScene(const Scene& scene);
};

// Observation-space scores of an ensemble at one group of buoys (the observed displacement over
// the cycle per time against each member's).
struct EnsembleScores {
  long count = 0;  // buoys
  // RMS of |ybar - y^o| (m/s, both components) and the ensemble spread sqrt(<var u + var v>)
  // (m/s, the members' sample variance, k - 1); NaN without buoys.
  double rmse = std::numeric_limits<double>::quiet_NaN();
  double spread = std::numeric_limits<double>::quiet_NaN();
};

struct EnsembleCycle {
  double time = 0.0;  // s since the scene start, t_k
  EnsembleScores forecast_used, forecast_withheld, analysis_used, analysis_withheld;
  bool analysed = false;  // false: no used buoy this cycle (the forecast carries on)
  int local_regions = 0;  // basis centres whose local analysis had an observation
  // The ensemble mean's RMSE at the used buoys after each analysis step's rerun (m/s; N_a
  // values, the last the analysis's).
  std::vector<double> iteration_used_rmse;
  // The parameters' ensemble mean and sd, before and after the analysis (key units), and every
  // member's analysed value (members x parameters, key units).
  std::vector<double> parameter_forecast_mean, parameter_forecast_sd;
  std::vector<double> parameter_mean, parameter_sd;
  std::vector<std::vector<double>> member_parameters;
  // The ensemble-mean analysed corrections' RMS at the used buoys and the members' sd there
  // (m/s, both components).
  double current_rms = 0.0, wind_rms = 0.0, current_spread = 0.0, wind_spread = 0.0;
  // Desroziers et al. (2005): sqrt(<d^a . d^f> / 2) at the used buoys (m/s; NaN: none), the
  // observation error sd the innovations say, beside the sigma_o the analysis used.
  double desroziers_observation_sd = std::numeric_limits<double>::quiet_NaN();
  // The adaptive inflation (settings adaptive_inflation): the variance factor the forecast's
  // coefficient perturbations were inflated by, the value this cycle's innovations observed
  // (NaN: none) and the updated value, which the next forecast takes.
  double inflation = 1.0, inflation_observed = std::numeric_limits<double>::quiet_NaN(),
         inflation_updated = 1.0;
  double wall_seconds = 0.0;  // s, the cycle's forecasts, analysis and reruns
};

class EnsembleAnalysis {
 public:
  // Keeps a copy of `observations`. Throws std::invalid_argument for invalid settings, a cycle
  // that is no whole number of full steps, or no used buoy in [start, end]; SceneError for a
  // parameter key that is not an estimable physics key. `threads`: members run at once (each
  // member's model on one thread).
  EnsembleAnalysis(const Scene& scene, const ObservationSet& observations,
                   std::shared_ptr<const ModelInputs> base, const EnsembleSettings& settings,
                   double start, double end, int threads);
  ~EnsembleAnalysis();

  // The scene's inputs with the ensemble-mean correction fields: the mean run uses these.
  const std::shared_ptr<const ModelInputs>& inputs() const { return inputs_; }
  bool isAnalysisTime(double time) const;  // t_k = start + k T < end
  // The cycle from `mean_run`'s time t_k (an analysis time): the members (created from its state
  // at the first call) forecast the cycle, the LETKF analyses it, the members run it again with
  // their analyses; afterwards the mean fields hold the analysis mean for the cycle, and
  // meanParameters() the parameters the mean run should take for it. Throws std::runtime_error
  // naming the member when a member's model fails.
  void analyse(const Model& mean_run);
  // The analysis mean of the parameters (key units), as Model::setPhysicsParameters takes them;
  // the scene's values before the first analysis.
  SceneOverrides meanParameters() const;

  const std::vector<EnsembleCycle>& cycles() const { return cycles_; }
  const EnsembleSettings& settings() const { return settings_; }
  const CurrentCorrectionGrid& grid() const { return grid_; }
  const std::vector<EstimableParameter>& parameters() const { return parameters_; }
  const std::vector<double>& parameterCentre() const { return centre_; }  // the scene's, key units
  const CycledCorrectionField& meanCurrentCorrection() const { return *mean_current_; }
  const CycledCorrectionField& meanWindCorrection() const { return *mean_wind_; }
  // Rank of each observed component among the members' forecast values plus draws of the
  // observation error (Hamill 2001), k + 1 bins, over every cycle: used or withheld buoys.
  const std::vector<long>& rankHistogram(bool used) const {
    return used ? rank_used_ : rank_withheld_;
  }
  // The forecast's spread-skill ratio over the cycles after the spin-up at the used or withheld
  // buoys:
  // sqrt(<spread^2> + 2 sigma_o^2) / sqrt(<|ybar - y^o|^2>) (the RMSE against observations holds
  // their error, so the spread it is compared with does too; 1 for a consistent ensemble); with
  // `ensemble_only` the ensemble's spread alone. NaN without buoys.
  double spreadSkillRatio(bool used, bool ensemble_only = false) const;
  // Every member's daily fields of the analysis runs (cycles of one UTC day; none otherwise), for
  // the ensemble mean and sd in gridded_daily.nc.
  EnsembleDailyFields memberDailyFields() const;

 private:
  struct Member;
  Scene scene_;
  ObservationSet observations_;
  EnsembleSettings settings_;
  double start_ = 0.0, end_ = 0.0, full_step_ = 0.0;  // s
  long start_epoch_day_ = 0;                          // the scene clock's day 0 since epoch
  int threads_ = 1;
  CurrentCorrectionGrid grid_;
  Eigen::MatrixXd draw_factor_;  // L, centres x centres: L L^T the coefficients' correlation
  std::vector<EstimableParameter> parameters_;
  std::vector<double> centre_;      // key units, the scene's values
  std::vector<double> mean_theta_;  // estimation space, the last analysis mean
  double inflation_ = 1.0;          // lambda, the adaptive inflation of the next forecast
  std::shared_ptr<CycledCorrectionField> mean_current_, mean_wind_;
  std::shared_ptr<const ModelInputs> base_, inputs_;
  std::vector<std::unique_ptr<Member>> members_;
  // The fix intervals of cycled_analysis.h (1') that begin before the cycle they end in: each
  // member carries a point from their first fixes (from the first analysis on).
  std::vector<CarriedFixInterval> carried_;
  std::vector<EnsembleCycle> cycles_;
  std::vector<long> rank_used_, rank_withheld_;
  void createMembers(const Model& mean_run);
  bool ownsMember(std::size_t member) const;  // its model runs in this process
  // The analysis of the members' state from the forecast's observation-space perturbations Y,
  // the departures y^o - ybar and the observations' positions (m), two components per buoy.
  // `variance_factor` multiplies sigma_o^2 (N_a); `last`: the last step, which relaxes toward the
  // forecast's spread (the members' z_forecast and theta_forecast).
  void updateMembers(const Eigen::MatrixXd& y_perturbations, const Eigen::VectorXd& departure,
                     const std::vector<std::array<double, 2>>& where, EnsembleCycle& diag,
                     double variance_factor, bool last);
  // A complex draw sigma L xi of the member's stream for `cycle` and `stream` (0 current, 1 wind,
  // 2 thickness, 3 parameters).
  Eigen::VectorXcd draw(std::size_t member, long cycle, int stream, double sigma) const;
  SceneOverrides overridesOf(const Eigen::VectorXd& theta) const;  // estimation space -> keys
};

}  // namespace seaice
