#pragma once
// The frame every CF-1.8 trajectory file of the project shares (the observations' trajectory
// NetCDF and the assimilation's observations.nc): the contiguous ragged array representation of
// the CF conventions (appendix H.4.3), with one row of observations per trajectory.
#include <cstddef>
#include <string>
#include <vector>

#include "seaice/model/io/netcdf_file.h"

namespace seaice {

// The dimensions and variables of the frame; data variables are defined on `obs`.
struct CfTrajectoryFrame {
  netcdf::Dimension trajectory;    // one entry per trajectory
  netcdf::Dimension obs;           // all observations, trajectory after trajectory
  netcdf::Variable trajectory_id;  // string (trajectory), cf_role = "trajectory_id"
  netcdf::Variable row_size;       // int (trajectory), "rowSize", sample_dimension = "obs"
  netcdf::Variable time;           // double (obs), standard_name = "time"
};

// Defines, in `file` (define mode), the dimensions trajectory and obs, the global attributes
// Conventions = "CF-1.8" and featureType = "trajectory", and the variables trajectory_id, rowSize
// and time (units `time_units`, e.g. "seconds since 1970-01-01 00:00:00", calendar "standard").
CfTrajectoryFrame defineCfTrajectoryFrame(const netcdf::File& file, std::size_t trajectories,
                                          std::size_t observations, const std::string& time_units);

}  // namespace seaice
