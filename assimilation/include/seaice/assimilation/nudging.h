#pragma once
// Nudging (Newtonian relaxation) of the ice velocities toward observed buoy drift: the sequential
// method of `seaice assimilate --method nudging` (docs/assimilation.md, nudging).
//
// Observed velocity. A buoy's velocity at time t is its displacement over a centred window W,
//   u_b(t) = (p_b(t + W/2) - p_b(t - W/2)) / W,                                        (1)
// with p_b the observed position linearly interpolated between fixes at most max_gap apart
// (ObservedTrajectory::positionAt). Hourly IABP fixes carry 250 m of error: over one hour (1)
// would have sqrt(2) 250 m / 3600 s = 0.1 m/s of noise, as large as the drift itself; over 24 h it
// has 0.004 m/s. Without both ends of the window the buoy gives no observation at t.
//
// Spreading. A buoy's correction d_b reaches cell i with the Gaussian weight
//   w_ib = exp(-|x_i - p_b(t)|^2 / R^2)   (cut at 3 R, where it is 1.2e-4),                 (2)
// and every cell relaxes, du_i/dt += r_i (u*_i - u_i), with
//   r_i = min(1, S_i) / tau,  S_i = sum_b w_ib,                                              (3)
// so a cell at a buoy relaxes with the time scale tau and the pull fades with the distance to the
// nearest buoys; where several buoys overlap their corrections are averaged, not added.
//
// Forms (assimilation.nudging_form):
//  - "innovation" (default): d_b = u_b - U(p_b), the observed minus the model's velocity at the
//    buoy (the SPH interpolation of the cells' velocities, the validation's operator,
//    observation_operator.h), and u*_i = u_i + sum_b w_ib d_b / S_i. The cells near a buoy are
//    all shifted by the same increment, so the model keeps its own shear and convergence between
//    cells (the rheology's structure) and only the misfit seen at the buoys is removed; the
//    increment vanishes once the model matches the buoy, so the relaxation does not fight the
//    interpolation's smoothing. This is the successive-correction form of optimal
//    interpolation (Cressman 1959 weights; Meier and Maslanik 2001 used optimal interpolation of
//    buoy drift), and the one the project recommends.
//  - "target": u*_i = sum_b w_ib u_b / S_i, each cell pulled to the weighted mean observed
//    velocity. Simpler, but it flattens the model's velocity gradients within R of the buoys
//    and, since neighbouring cells share one target, it also damps the deformation the
//    observations do not constrain.
//
// Position relaxation (TRAM; assimilation.position_relaxation). Each used buoy also has a passive
// point (passive_points.h) moved by the model's velocity from its first observed position; the
// difference e_b = p_b(t) - q_b(t) between the observed and the passive point's model position
// adds the corrective velocity
//   c_b = (1 - delta / |e_b|)_+ e_b / T,  delta = 2 sqrt(2) sigma,                            (4)
// to d_b (innovation form) or u_b (target form). sigma is the position error of a fix; a
// difference of two independent fixes has sqrt(2) sigma per component, so delta is two standard
// deviations of it: differences within the observation error are not chased, larger ones are
// reduced with the time scale T (the soft threshold keeps the gain continuous).
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "seaice/assimilation/observed_trajectories.h"
#include "seaice/assimilation/passive_points.h"
#include "seaice/model/engine/observation_operator.h"
#include "seaice/model/processes/velocity_relaxation.h"
#include "seaice/model/scene/scene.h"

namespace seaice {

struct NudgingSettings {
  std::string form = "innovation";   // "innovation" or "target" (see above)
  double velocity_window = 86400.0;  // s, W in (1)
  double max_gap = 6.0 * 3600.0;     // s, longest gap between fixes bridged
  double radius = 300e3;             // m, R in (2)
  // s, tau in (3). Far below the water-drag time of the ice, m / (rho_w C_w |u|) ~ 1 h for 2 m
  // at 0.1 m/s, or the drag undoes the pull (docs/assimilation.md, nudging: 6 h moves the ice by
  // 13% of the misfit); tuned on the 2024 Arctic (108 s).
  double time_scale = 0.03 * 3600.0;
  ObservationOperatorSettings model_operator;  // U(p) at a buoy (SPH, 100 km)
  bool position_relaxation = false;            // TRAM (4)
  double position_time_scale = 2.0 * 86400.0;  // s, T in (4)
  double position_error = 250.0;               // m, sigma in (4)
  bool IsValid(std::string* error) const;
  // The scene's [assimilation] keys (scene_keys_assimilation.cc), read through
  // Scene::number/flag/text.
  static NudgingSettings fromScene(const Scene& scene);
};

// The relaxation of a model toward the used trajectories of an observation set (withheld ones are
// ignored). The observations must outlive it; so must the tracker, when position relaxation is
// on: point k of the tracker is trajectory k of the set (PassivePointTracker::add in set order).
class BuoyNudging final : public VelocityRelaxation {
 public:
  // Throws std::invalid_argument when the settings are not valid, or position relaxation is on
  // without a tracker holding one point per trajectory.
  BuoyNudging(const ObservationSet& observations, const NudgingSettings& settings,
              const PassivePointTracker* tracker = nullptr);

  void evaluate(double t, std::span<const double> x, std::span<const double> y,
                std::span<const double> u, std::span<const double> v, std::span<const double> area,
                std::span<double> rate, std::span<double> target_u,
                std::span<double> target_v) const override;

  // The observed velocity (1) of trajectory k at t and its position there; false when the window
  // or the position is not covered by fixes.
  bool observedVelocity(std::size_t k, double t, double& px, double& py, double& u,
                        double& v) const;
  const NudgingSettings& settings() const { return settings_; }

 private:
  const ObservationSet& observations_;
  NudgingSettings settings_;
  const PassivePointTracker* tracker_;
};

}  // namespace seaice
