#pragma once
// The "buoy climatology" baseline of the validation: the NSIDC-0116 monthly motion climatology
// (seaice/model/inputs/motion_climatology.h, data/nsidc-0116-monthly-climatology/) evaluated at
// each buoy-day, i.e. the climatological velocity of the observation's calendar month (UTC, taken
// at the buoy-day's 12 UTC time) at the buoy's 12 UTC position, rotated from east/north to the
// model plane with the validation's projection. NSIDC-0116 merges satellite-derived motion with
// IABP buoy motion (optimal interpolation), so it is a satellite+buoy climatology, not a pure buoy
// one: it tells what a model that knows only the mean seasonal drift would score.
//
// Where the climatology has no value (no neighbouring cell with data, e.g. near coasts) the
// prediction is zero motion and `available` is false, so the baseline still scores exactly the
// same observations as every other row; the number of such buoy-days is reported.
#include <vector>

#include "seaice/model/geometry/projection.h"
#include "seaice/model/inputs/motion_climatology.h"
#include "seaice/observations/positions.h"

namespace seaice {

struct ClimatologyPrediction {
  double u = 0.0, v = 0.0;  // m/s, model-plane components (0 where not available)
  bool available = false;   // false: no climatology value at the point (zero motion used)
};

ClimatologyPrediction climatologyVelocity(const DailyVelocity& observation,
                                          const MotionClimatology& climatology,
                                          const MapProjection& projection);

}  // namespace seaice
