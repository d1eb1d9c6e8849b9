#pragma once
// Observed trajectories in the model's frame: buoy (or RGPS-style) positions after quality control,
// projected onto the model plane, on the model's clock (s since the scene start), split into the
// buoys an assimilation uses and the ones it withholds for scoring.
//
// Withholding (every assimilation command): `--exclude-buoys FILE|LIST` names buoys that are never
// used (a file of ids, one per line or comma-separated, '#' starts a comment; or a comma-separated
// list), and `--split K/N` uses only the buoys of part K of a deterministic N-way split of the ids
// (part = FNV-1a 64-bit hash of the id text mod N, plus 1), withholding the others. The split does
// not depend on which buoys are present or on their order, so two runs with K = 1/2 and 2/2 are
// complementary on any buoy set. Withheld buoys are still carried and scored.
#include <cstdint>
#include <string>
#include <vector>

#include "seaice/model/geometry/projection.h"
#include "seaice/model/scene/scene.h"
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

// The buoys an assimilation uses: `exclude` never, `split_part` of `split_parts` (1-based; 0/0 =
// no split) only.
struct BuoySelection {
  std::vector<std::string> exclude;
  int split_part = 0;
  int split_parts = 0;
  bool IsValid(std::string* error) const;
  // True when the id is used (not excluded, in the split part); false when withheld.
  bool uses(const std::string& id) const;
};

// Parses `--exclude-buoys`: an existing file of ids, or a comma-separated list. Throws
// std::runtime_error naming the file and line for a file that cannot be read.
std::vector<std::string> parseBuoyList(const std::string& file_or_list);
// Parses `--split K/N` (1 <= K <= N); throws std::invalid_argument naming the text otherwise.
void parseSplit(const std::string& text, BuoySelection& selection);
// The part (1..parts) of the deterministic split that holds the id.
int splitPartOf(const std::string& id, int parts);

struct ObservedTrajectory {
  std::string id;
  bool used = true;                         // false: withheld (excluded or outside the split part)
  std::vector<double> time;                 // s since the scene start, increasing
  std::vector<double> x, y;                 // m, model plane
  std::vector<double> longitude, latitude;  // degrees (NaN for synthetic buoys on a plane)
  std::size_t size() const { return time.size(); }
  // The position at time t by linear interpolation between the records that bracket it, when
  // they are at most `max_gap` apart (a record exactly at t is used); false outside.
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
