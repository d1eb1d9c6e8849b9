#pragma once
// Synthetic observations for twin experiments: a truth model run carries passive points from a
// layout (like the real network, or a regular one), and their positions at the observation times,
// plus Gaussian noise of the stated position error (fixed seed), become an ObservationSet exactly
// like the one loadObservations() gives for real buoys.
#include <cstdint>
#include <string>
#include <vector>

#include "seaice/assimilation/observed_trajectories.h"
#include "seaice/model/engine/model.h"

namespace seaice {

struct SyntheticBuoySettings {
  // Where the buoys start: "lattice" (a regular lattice of `spacing` over the ice-covered part of
  // the domain, at least `margin` from the domain's walls and coasts) or "cells" (every k-th ice
  // cell, k chosen to give about `count` buoys).
  std::string layout = "lattice";
  double spacing = 150e3;         // m, lattice layout
  double margin = 100e3;          // m
  int count = 20;                 // cells layout
  double interval = 3600.0;       // s between fixes (hourly, like IABP)
  double noise = 250.0;           // m, standard deviation of the position noise per component
  std::uint64_t seed = 20240101;  // the noise's random seed (std::mt19937_64)
  // RGPS-like: a dense lattice (rgps_spacing) observed every rgps_interval instead.
  bool rgps = false;
  double rgps_spacing = 50e3;          // m
  double rgps_interval = 3.0 * 86400;  // s
  bool IsValid(std::string* error) const;
};

// Advances `truth` (from its current time) by `duration` seconds and returns the synthetic
// observations of its passive points, ids "syn0000", "syn0001", ... (all `used`; apply a
// BuoySelection afterwards to withhold some). Positions are in the model plane; longitude and
// latitude are NaN unless the model is map-projected.
ObservationSet syntheticObservations(Model& truth, double duration,
                                     const SyntheticBuoySettings& settings,
                                     const ObservationErrors& errors);

// Marks each trajectory used or withheld by `selection` (BuoySelection::uses).
void applySelection(ObservationSet& observations, const BuoySelection& selection);

}  // namespace seaice
