#pragma once
// Identical-twin experiments (`seaice twin`, docs/estimation.md): a truth run with
// known parameters generates synthetic buoys (synthetic_buoys.h: hourly fixes with Gaussian noise,
// or a dense RGPS-like lattice every 3 days), and the estimation (estimation.h) starts from
// perturbed parameters and must recover the truth. The truth, the start and the estimation run on
// one ModelInputs: they differ only in parameters.
#include <Eigen/Core>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "seaice/assimilation/assimilate.h"
#include "seaice/assimilation/estimation.h"
#include "seaice/assimilation/synthetic_buoys.h"
#include "seaice/model/scene/scene.h"

namespace seaice {

struct TwinSettings {
  SceneOverrides truth;  // keys set in the truth run (on top of the scene)
  SceneOverrides start;  // keys set at the estimation's start (on top of the truth)
  EstimationSettings estimation;
  SyntheticBuoySettings buoys;
  ObservationErrors errors;  // the whitening's position error (stated, like real buoys)
  // A known ocean-current correction of the truth run (m/s, model plane; null: none), added to the
  // scene's current (ModelInputs::withCurrentCorrection). With estimation.current_correction set,
  // the estimation starts from zero correction and must recover it.
  std::shared_ptr<const VectorField> truth_current;
  // The nudging twin: when set, the start model (the wrong parameters) is also nudged toward half
  // the synthetic buoys (--split 1/2 of their ids) into this run directory, and scored at the
  // other half against the same model free (assimilate.h). Empty: no nudging twin.
  std::string nudging_output;
  // The noise ensemble (--ensemble N): N more realisations of the synthetic observations, the
  // same truth with the noise seeds buoys.seed + 1 .. buoys.seed + N, each estimated from the
  // same start; the spread of their estimates is the sampling error the formal standard errors
  // claim to be (0: none). The members run one after another, each estimation's forward runs
  // through its MemberRunner as usual. Needs at least one estimated key (the spread is reported
  // per key; the correction's coefficients are estimated by every member but not summarised).
  int ensemble = 0;
  bool IsValid(std::string* error) const;
};

struct TwinResult {
  std::vector<double> truth;  // key units, the estimated parameters' truth values
  std::vector<double> start;  // key units
  EstimationResult estimation;
  std::size_t buoys = 0;          // synthetic trajectories
  std::size_t observations = 0;   // their fixes
  double truth_wall_seconds = 0;  // s, the truth run with the synthetic buoys
  // The current correction at the estimation grid's nodes (estimation.current_correction set):
  // the truth's (truth_current, zero when null) and the estimate's, and the RMS of the truth and
  // of the error |estimate - truth| over the nodes.
  bool current_estimated = false;
  std::vector<Eigen::Vector2d> current_truth, current_estimate;  // m/s, per node
  // The formal standard error of the estimated field (F1) at each node, per component: the
  // coefficients' covariance (std_error and correlation) propagated through the basis functions,
  // sqrt(phi^T C phi); NaN when no covariance was computed.
  std::vector<Eigen::Vector2d> current_std_error;  // m/s, per node
  double current_truth_rms = 0.0;                  // m/s
  double current_error_rms = 0.0;                  // m/s
  // The largest |estimate - truth| / std_error over the nodes and both components (NaN: none).
  double current_max_error_in_std_errors = 0.0;
  // The field's mean over the estimation points' start positions (the observed area): the truth's,
  // the estimate's and the estimate's standard error (the same propagation). For a truth outside
  // the basis' span (a uniform current: Gaussians cannot sum to a constant) the nodes carry the
  // representation error; this mean is what the observations constrain.
  Eigen::Vector2d current_mean_truth{0.0, 0.0}, current_mean_estimate{0.0, 0.0};  // m/s
  Eigen::Vector2d current_mean_std_error{0.0, 0.0};                               // m/s
  // The noise ensemble (settings.ensemble > 0): per member, the estimated parameters (key units,
  // the estimation's order), and per parameter the members' mean and sample standard deviation
  // (n - 1), the main estimate included (ensemble + 1 realisations).
  std::vector<std::vector<double>> ensemble_estimates;
  std::vector<double> ensemble_mean, ensemble_std;
  // Per member its standard errors clustered by buoy (clustered_uncertainty.h), and per parameter
  // their root-mean-square over the members: what the ensemble's sd is compared with.
  std::vector<std::vector<double>> ensemble_clustered_std_errors;
  std::vector<double> ensemble_mean_clustered_std_error;
  // With a current correction: each member's field mean over its points' start positions (the
  // main estimate first) and their sample sd per component (m/s).
  std::vector<Eigen::Vector2d> ensemble_current_means;
  Eigen::Vector2d ensemble_current_mean_std{0.0, 0.0};
  double ensemble_wall_seconds = 0.0;
  // The nudging twin (settings.nudging_output set): daily-velocity RMS at the withheld synthetic
  // buoys of the start model, free and nudged toward the used half.
  bool nudged = false;
  double nudging_rms_free = 0.0;    // m/s
  double nudging_rms_nudged = 0.0;  // m/s
  double nudging_reduction = 0.0;   // 1 - nudged / free
  long nudging_withheld_buoy_days = 0;
  std::size_t nudging_used = 0, nudging_withheld = 0;
  // The statistical baselines on the same withheld buoy-days (assimilate.h; NaN: none).
  double nudging_rms_interpolation = std::numeric_limits<double>::quiet_NaN();          // m/s
  double nudging_rms_free_plus_innovations = std::numeric_limits<double>::quiet_NaN();  // m/s
};

// Runs the twin on `scene`. Throws std::invalid_argument (bad settings, keys) or SceneError.
TwinResult runTwinExperiment(const Scene& scene, const TwinSettings& settings);

// The twin.json document of a result.
nlohmann::json twinJson(const TwinResult& result, const TwinSettings& settings);

// `seaice twin`.
struct TwinOptions {
  std::string scene_path;
  double days = -1.0;  // D (day); < 0: the scene's duration. Sets settings.estimation.duration.
  std::vector<std::string> overrides;  // --set
  std::string output;
  TwinSettings settings;
  // --current-correction: estimate a correction (settings.estimation.current_correction is then
  // set by runTwin) with the scene's correction settings (currentCorrectionSettings); without an
  // extent there, the grid covers the domain box (domain.{x,y}_{min,max}_km).
  bool current_correction = false;
  // --truth-current U,V: a uniform current (m/s, plane components) in the truth run only
  // (settings.truth_current is then set by runTwin); empty: none. At most 1 m/s per component.
  std::vector<double> truth_current;
  bool IsValid(std::string* error) const;
};

// Writes DIR/twin.json (and DIR/scene.toml, the truth scene). Returns 0 on success, 2 for bad
// input (logged, naming it; no twin.json), 1 for a failure.
int runTwin(const TwinOptions& options);

// Parses "KEY=VALUE[,KEY=VALUE...]" (--truth, --start); throws std::invalid_argument naming the
// item without '='.
SceneOverrides parseKeyValueList(const std::string& text);

}  // namespace seaice
