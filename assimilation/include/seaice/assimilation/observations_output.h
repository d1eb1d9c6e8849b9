#pragma once
// DIR/observations.nc: the observed trajectories an assimilation carried and their model
// counterparts (CF-1.8 trajectory, contiguous ragged layout). Per trajectory: trajectory_id, used
// (1 assimilated, 0 withheld), rowSize; per observation: time (s since the scene start, CF units),
// the observed x, y (model plane) and lat, lon, and the model's position of the same point at the
// same time (model_x, model_y, model_lat, model_lon; _FillValue where the point was not tracked or
// had left the ice). Written to PATH.tmp, then renamed.
#include <string>
#include <vector>

#include "seaice/assimilation/observed_trajectories.h"
#include "seaice/assimilation/passive_points.h"
#include "seaice/model/geometry/projection.h"

namespace seaice {

// The model's positions of one observed trajectory at its observation times (NaN where none).
struct ModelCounterpart {
  std::vector<double> x, y;  // m, model plane, one per observation of the trajectory
};

// `model` has one entry per trajectory of `observations`, each as long as the trajectory.
// `projection` may be null (an idealized plane: no lat/lon of the model positions). Throws
// std::invalid_argument for mismatched lengths and std::runtime_error naming the file on failure.
void writeObservationsNetcdf(const std::string& path, const ObservationSet& observations,
                             const std::vector<ModelCounterpart>& model, const Scene& scene,
                             const MapProjection* projection);

// The passive points of every trajectory of `observations` (used and withheld) from its first
// observation in [begin, end] to its last one there, recorded at its observation times; a
// trajectory without one there gets a point that never starts (start after the end), so point k is
// trajectory k. Start the tracker on the model and give its observer to advanceTo.
PassivePointTracker observationTracker(const ObservationSet& observations,
                                       const ObservationOperatorSettings& settings, double end,
                                       double begin = 0.0);

// The model positions of the tracker's points at each observation time (NaN where none), for
// writeObservationsNetcdf.
std::vector<ModelCounterpart> modelCounterparts(const ObservationSet& observations,
                                                const PassivePointTracker& tracker);

}  // namespace seaice
