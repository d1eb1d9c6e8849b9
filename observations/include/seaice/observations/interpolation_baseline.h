#pragma once
// The simplest statistical use of buoys that a model, or an analysis that uses the same buoys,
// must beat (DESIGN.md, "What an analysis must show"): optimal interpolation of the daily
// velocities of the analysis buoys (those an analysis used, or with no split every other buoy),
// day by day, with no model at all; and the same interpolation of the innovations (observed minus
// model) added to the model.
//
// Per day, with the analysis buoys' values y_k at positions p_k (one value per buoy and day), the
// interpolation at a point p is
//   f(p) = m + c(p)^T (C + r I)^-1 (y - m 1),  C_kl = exp(-|p_k - p_l|^2 / L^2),
//   c_k(p) = exp(-|p - p_k|^2 / L^2),
// for each velocity component, with m the day's mean of y for velocities (so that a point far
// from every buoy gets the day's mean drift) and 0 for innovations (the model unchanged there),
// unit signal variance and noise-to-signal ratio r (the nugget). L and r are fitted on the
// analysis buoys alone by leave-one-buoy-out cross-validation over a grid
// (kInterpolationLengths x kInterpolationNoiseRatios), with the exact leave-one-out residual of a
// Gaussian-process mean, y_i - f_{-i}(p_i) = [A^-1 (y - m)]_i / [A^-1]_ii, A = C + r I (with m
// from all the day's buoys).
#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace seaice {

// One buoy-day: its 12 UTC position, observed daily velocity and the model's there.
struct BuoyDayVelocity {
  std::string buoy;
  long day = 0;                         // days since the epoch
  double x = 0.0, y = 0.0;              // m, model plane
  double u = 0.0, v = 0.0;              // m/s, observed
  double model_u = 0.0, model_v = 0.0;  // m/s, the model at the buoy-day
};

enum class InterpolatedQuantity {
  kVelocity,    // the observed velocities, about the day's mean
  kInnovation,  // observed minus model, about zero; the prediction is model + interpolation
};

inline constexpr std::array<double, 7> kInterpolationLengths = {100e3, 150e3, 200e3, 300e3,
                                                                450e3, 600e3, 900e3};  // m
inline constexpr std::array<double, 5> kInterpolationNoiseRatios = {0.01, 0.03, 0.1, 0.3, 1.0};

struct InterpolationFit {
  double length = 0.0;                // m, L
  double noise_ratio = 0.0;           // 1, r
  double rms_cross_validation = 0.0;  // m/s, leave-one-buoy-out vector RMS at the fit
  std::size_t buoy_days = 0;          // analysis buoy-days in the fit (days with >= 2 buoys)
};

// The (L, r) of the grid with the smallest leave-one-buoy-out vector RMS over the analysis
// buoy-days (days with one buoy cannot leave one out and are not counted). Throws
// std::invalid_argument when no day has two buoys.
InterpolationFit fitInterpolation(const std::vector<BuoyDayVelocity>& analysis,
                                  InterpolatedQuantity quantity);

// Predictions (u, v) at each target buoy-day from the analysis buoy-days of the same day whose
// buoy differs from the target's (so that with the analysis set equal to the targets each is
// left out), with the fitted L and r. A target with no such analysis buoy gets the background:
// zero motion for velocities, the model for innovations. `without_analysis` (may be null)
// counts those.
std::vector<std::array<double, 2>> interpolateAt(const std::vector<BuoyDayVelocity>& targets,
                                                 const std::vector<BuoyDayVelocity>& analysis,
                                                 InterpolatedQuantity quantity,
                                                 const InterpolationFit& fit,
                                                 std::size_t* without_analysis);

}  // namespace seaice
