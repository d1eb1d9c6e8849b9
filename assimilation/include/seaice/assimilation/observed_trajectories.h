#pragma once
// Observed trajectories in the model's frame: buoy (or RGPS-style) positions after quality control,
// projected onto the model plane, on the model's clock (s since the scene start), split into the
// buoys an assimilation uses and the ones it withholds for scoring.
//
// Withholding: the BuoySelection of seaice/observations/buoy_selection.h (`--exclude-buoys`,
// `--split K/N`); withheld buoys are still carried and scored.
#include <cstdint>
#include <string>
#include <vector>

#include "seaice/model/geometry/projection.h"
#include "seaice/model/scene/scene.h"
#include "seaice/observations/buoy_selection.h"
#include "seaice/observations/qc.h"
#include "seaice/observations/trajectory.h"

namespace seaice {

// Observation errors of the trajectories (one standard deviation).
struct ObservationErrors {
  // Position error of a fix (IABP and RGPS: 200-300 m); displacements between two fixes have
  // sqrt(2) times it. Not below 200 m.
  double position = 250.0;  // m
  bool IsValid(std::string* error) const;
};

struct ObservedTrajectory {
  std::string id;
  bool used = true;                         // false: withheld (excluded or outside the split part)
  std::vector<double> time;                 // s since the scene start, increasing
  std::vector<double> x, y;                 // m, model plane
  std::vector<double> longitude, latitude;  // degrees (NaN for synthetic buoys on a plane)
  std::size_t size() const { return time.size(); }
  // The position at time t by linear interpolation between the records that bracket it, when
  // they are at most `max_gap` apart (a record exactly at t is used); false outside
  // (interpolatedPosition, positions.h).
  bool positionAt(double t, double max_gap, double& px, double& py) const;
};

struct ObservationSet {
  std::vector<ObservedTrajectory> trajectories;  // in buoy-id order
  ObservationErrors errors;
  std::size_t usedCount() const;
  std::size_t withheldCount() const;
  std::vector<std::string> usedIds() const;
  std::vector<std::string> withheldIds() const;
};

struct ObservationLoadOptions {
  std::string buoys;    // a buoy source (observations' readTrajectorySource)
  double begin = 0.0;   // s since the scene start: records before are dropped
  double end = 0.0;     // s since the scene start: records after are dropped
  int min_records = 2;  // trajectories with fewer records in the window are dropped
  BuoySelection selection;
  QcSettings qc;
  CsvColumnMapping csv_mapping;
  ObservationErrors errors;
  bool IsValid(std::string* error) const;
};

// Reads, quality-controls (qc.h) and projects the buoys of a map-projected scene, keeping the
// records within [begin, end] of the scene clock. Throws std::runtime_error naming the source when
// nothing can be read. `projection` is the scene's (Model::projection()).
ObservationSet loadObservations(const ObservationLoadOptions& options, const Scene& scene,
                                const MapProjection& projection);

}  // namespace seaice
