#pragma once
// Columns of CF trajectory files (and of cells.nc) as the observations readers want them, over
// the project's NetCDF wrapper (seaice/model/io/netcdf_file.h): 1-D, missing values as NaN, times
// in seconds since 1970; errors name the file and the variable.
#include <stdexcept>
#include <string>
#include <vector>

#include "seaice/model/io/netcdf_file.h"
#include "seaice/observations/time.h"

namespace seaice::netcdf {

// The 1-D variable `name` as doubles, its _FillValue as NaN; throws when absent or not 1-D.
inline std::vector<double> readColumn(const Group& group, const std::string& name) {
  const Variable variable = group.requireVariable(name);
  variable.length();  // throws when not 1-D
  return variable.readMissingAsNaN();
}

// The 1-D integer variable `name`; throws when absent or not 1-D.
inline std::vector<long long> readIntegerColumn(const Group& group, const std::string& name) {
  const Variable variable = group.requireVariable(name);
  variable.length();  // throws when not 1-D
  return variable.read<long long>();
}

// The CF time variable `name` converted to seconds since 1970 (UTC); throws naming the file and
// variable when it has no units or units that are not "<unit> since <date>".
inline std::vector<double> readCfTimes(const Group& group, const std::string& name = "time") {
  const Variable variable = group.requireVariable(name);
  const auto units = variable.text("units");
  if (!units) group.fail("variable '" + name + "' has no units");
  CfTimeUnits time_units;
  try {
    time_units = parseCfTimeUnits(*units);
  } catch (const std::exception& e) {
    group.fail("variable '" + name + "': " + e.what());
  }
  std::vector<double> times = readColumn(group, name);
  for (double& t : times) t = time_units.toUnix(t);
  return times;
}

}  // namespace seaice::netcdf
