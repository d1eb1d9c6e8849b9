#pragma once
// Small helpers over the NetCDF C API (observations and assimilation): every failure throws with
// the file and variable.
#include <netcdf.h>

#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "seaice/model/netcdf_lock.h"
#include "seaice/observations/time.h"

namespace seaice::netcdf {

inline void check(int status, const std::string& path, const std::string& what) {
  if (status != NC_NOERR) {
    throw std::runtime_error(path + ": " + what + ": " + nc_strerror(status));
  }
}

class File {
  NetcdfLock lock_;  // held while the file is open (seaice/model/netcdf_lock.h)

 public:
  File(const std::string& path, int mode, bool create) : path_(path) {
    if (create) {
      check(nc_create(path.c_str(), mode, &id_), path, "cannot create");
    } else {
      check(nc_open(path.c_str(), mode, &id_), path, "cannot open");
    }
  }
  ~File() {
    if (id_ >= 0) nc_close(id_);
  }
  File(const File&) = delete;
  File& operator=(const File&) = delete;
  void close() {
    if (id_ >= 0) {
      const int status = nc_close(id_);
      id_ = -1;
      check(status, path_, "close");
    }
  }
  int id() const { return id_; }
  const std::string& path() const { return path_; }

  std::optional<int> variable(const std::string& name) const {
    int var;
    if (nc_inq_varid(id_, name.c_str(), &var) != NC_NOERR) return std::nullopt;
    return var;
  }
  int requireVariable(const std::string& name) const {
    auto var = variable(name);
    if (!var) throw std::runtime_error(path_ + ": missing variable '" + name + "'");
    return *var;
  }
  std::size_t dimensionLength(const std::string& name) const {
    int dim;
    check(nc_inq_dimid(id_, name.c_str(), &dim), path_, "dimension '" + name + "'");
    std::size_t length;
    check(nc_inq_dimlen(id_, dim, &length), path_, "dimension '" + name + "'");
    return length;
  }
  std::size_t variableLength(int var, const std::string& name) const {
    int ndims;
    check(nc_inq_varndims(id_, var, &ndims), path_, name);
    if (ndims != 1) throw std::runtime_error(path_ + ": variable '" + name + "' is not 1-D");
    int dim;
    check(nc_inq_vardimid(id_, var, &dim), path_, name);
    std::size_t length;
    check(nc_inq_dimlen(id_, dim, &length), path_, name);
    return length;
  }
  std::vector<double> readDoubles(const std::string& name) const {
    const int var = requireVariable(name);
    std::vector<double> values(variableLength(var, name));
    if (!values.empty())
      check(nc_get_var_double(id_, var, values.data()), path_, "read '" + name + "'");
    // Honour _FillValue: the missing value becomes NaN.
    double fill;
    if (nc_get_att_double(id_, var, "_FillValue", &fill) == NC_NOERR) {
      for (double& v : values) {
        if (v == fill) v = std::numeric_limits<double>::quiet_NaN();
      }
    }
    return values;
  }
  std::vector<long long> readInt64(const std::string& name) const {
    const int var = requireVariable(name);
    std::vector<long long> values(variableLength(var, name));
    if (!values.empty())
      check(nc_get_var_longlong(id_, var, values.data()), path_, "read '" + name + "'");
    return values;
  }
  std::optional<std::string> textAttribute(int var, const std::string& name) const {
    std::size_t length;
    nc_type type;
    if (nc_inq_att(id_, var, name.c_str(), &type, &length) != NC_NOERR) return std::nullopt;
    if (type == NC_CHAR) {
      std::string text(length, '\0');
      check(nc_get_att_text(id_, var, name.c_str(), text.data()), path_, "attribute " + name);
      while (!text.empty() && text.back() == '\0') text.pop_back();
      return text;
    }
    if (type == NC_STRING && length == 1) {
      char* value = nullptr;
      check(nc_get_att_string(id_, var, name.c_str(), &value), path_, "attribute " + name);
      std::string text = value ? value : "";
      nc_free_string(1, &value);
      return text;
    }
    return std::nullopt;
  }
  std::optional<double> numberAttribute(int var, const std::string& name) const {
    double value;
    if (nc_get_att_double(id_, var, name.c_str(), &value) != NC_NOERR) return std::nullopt;
    return value;
  }
  void putText(int var, const std::string& name, const std::string& value) {
    check(nc_put_att_text(id_, var, name.c_str(), value.size(), value.c_str()), path_,
          "attribute " + name);
  }

 private:
  std::string path_;
  int id_ = -1;
};

// The CF time variable `name` converted to seconds since 1970 (UTC); throws naming the file and
// variable when it has no units or units that are not "<unit> since <date>".
inline std::vector<double> readCfTimes(File& file, const std::string& path,
                                       const std::string& name = "time") {
  const int id = file.requireVariable(name);
  const auto units = file.textAttribute(id, "units");
  if (!units) throw std::runtime_error(path + ": variable '" + name + "' has no units");
  CfTimeUnits time_units;
  try {
    time_units = parseCfTimeUnits(*units);
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": variable '" + name + "': " + e.what());
  }
  std::vector<double> times = file.readDoubles(name);
  for (double& t : times) t = time_units.toUnix(t);
  return times;
}

}  // namespace seaice::netcdf
