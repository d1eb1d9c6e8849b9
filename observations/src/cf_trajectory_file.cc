#include "seaice/observations/cf_trajectory_file.h"

namespace seaice {

CfTrajectoryFrame defineCfTrajectoryFrame(const netcdf::File& file, std::size_t trajectories,
                                          std::size_t observations, const std::string& time_units) {
  using netcdf::Type;
  const netcdf::Dimension trajectory = file.defineDimension("trajectory", trajectories);
  const netcdf::Dimension obs = file.defineDimension("obs", observations);
  file.putText("Conventions", "CF-1.8");
  file.putText("featureType", "trajectory");
  const netcdf::Variable id = file.defineVariable("trajectory_id", Type::kString, {trajectory});
  id.putText("cf_role", "trajectory_id");
  const netcdf::Variable rows = file.defineVariable("rowSize", Type::kInt, {trajectory});
  rows.putText("sample_dimension", "obs");
  rows.putText("long_name", "number of observations for this trajectory");
  const netcdf::Variable time = file.defineVariable("time", Type::kDouble, {obs});
  time.putText("standard_name", "time");
  time.putText("units", time_units);
  time.putText("calendar", "standard");
  return CfTrajectoryFrame{trajectory, obs, id, rows, time};
}

}  // namespace seaice
