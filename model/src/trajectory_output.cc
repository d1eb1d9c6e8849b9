// cells.nc writer: CF-1.8 trajectory feature type stored as an indexed ragged array (CF 1.8 section
// H.4.4), because cells appear (creation in open water) and disappear (removal, merging, leaving
// the domain) during a run, so the records per trajectory are neither equal in number nor
// contiguous.
//
// One table of fields (name, units, long_name, standard_name, type, column extractor) drives both
// the variable definitions and the writing, so a field cannot be defined without being written or
// the other way round (the Oceananigans convention of the design).
#include "seaice/model/trajectory_output.h"
#include "seaice/model/netcdf_lock.h"

#include <netcdf.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <string>
#include <system_error>
#include <unordered_map>
#include <utility>
#include <vector>

#include "seaice/model/atomic_file.h"
#include "seaice/model/interval_velocity.h"

namespace seaice {
namespace {

constexpr const char* kSource = "seaice Lagrangian SPH model (Lindsay and Stern 2003)";
constexpr const char* kObsDim = "obs";
constexpr const char* kTrajectoryDim = "trajectory";
constexpr std::size_t kObsChunk = 65536;         // records per chunk along obs
constexpr std::size_t kTrajectoryChunk = 16384;  // trajectories per chunk
// Deflate (level 1, with the shuffle filter) is applied to the fields that shrink many times under
// it: identifiers, indices, tracers, time, compactness (mostly exactly 1). The other real fields
// carry full-entropy mantissas: deflating them saved 16 % of the file but made appending 100k cells
// ten times slower (0.15 s instead of 0.015 s per record), so they are stored uncompressed.
constexpr int kDeflateLevel = 1;
// Chunk cache per variable: the record being appended touches at most two chunks, so a small cache
// keeps memory bounded (the default would hold every chunk of a run in memory until close).
constexpr std::size_t kChunkCacheBytes = 4 << 20;
constexpr std::size_t kChunkCacheSlots = 1009;

// Everything a column extractor may read for one record.
struct RecordView {
  double time;  // s since the start
  const IceCells& cells;
  const TrajectoryExtras& extras;
  const std::vector<int>& trajectory_index;
};

// Scratch space for columns that are computed rather than stored in IceCells.
struct ColumnBuffer {
  std::vector<double> real;
  std::vector<std::int64_t> int64;
};

// Returns a pointer to n values of the field's NetCDF type for the record.
using ColumnExtractor = const void* (*)(const RecordView&, ColumnBuffer&);

struct FieldSpec {
  std::string name;
  std::string units;  // empty: no units attribute (identifiers, categories)
  std::string long_name;
  std::string standard_name;  // empty: no CF standard name fits
  nc_type type;
  bool compress;  // deflate + shuffle; see kDeflateLevel for why real fields are not compressed
  ColumnExtractor column;
};

const double* computed(ColumnBuffer& buffer, std::size_t n, auto&& value_of) {
  buffer.real.resize(n);
  for (std::size_t i = 0; i < n; ++i) buffer.real[i] = value_of(i);
  return buffer.real.data();
}

// A column that may be absent from the extras: absent, every value is missing.
const double* optionalColumn(std::span<const double> values, std::size_t n, ColumnBuffer& buffer) {
  if (!values.empty()) return values.data();
  return computed(buffer, n, [](std::size_t) { return IntervalVelocityTracker::kMissing; });
}

// The table of fields of cells.nc, in file order. The time units depend on the start date.
std::vector<FieldSpec> fieldTable(const TrajectoryOutputOptions& options) {
  std::vector<FieldSpec> fields = {
      {"time", "seconds since " + options.start_date, "time of the record", "time", NC_DOUBLE, true,
       [](const RecordView& r, ColumnBuffer& b) -> const void* {
         return computed(b, r.cells.size(), [&](std::size_t) { return r.time; });
       }},
      {"cell_id", "", "ice cell identifier (unique within a run, never reused)", "", NC_INT64, true,
       [](const RecordView& r, ColumnBuffer&) -> const void* { return r.cells.id.data(); }},
      {"trajectory_index", "", "index of the trajectory (cell) this record belongs to", "", NC_INT,
       true,
       [](const RecordView& r, ColumnBuffer&) -> const void* { return r.trajectory_index.data(); }},
      {"x", "m", "cell position, x coordinate in the model plane", "projection_x_coordinate",
       NC_DOUBLE, false,
       [](const RecordView& r, ColumnBuffer&) -> const void* { return r.cells.x.data(); }},
      {"y", "m", "cell position, y coordinate in the model plane", "projection_y_coordinate",
       NC_DOUBLE, false,
       [](const RecordView& r, ColumnBuffer&) -> const void* { return r.cells.y.data(); }},
      {"u", "m s-1",
       "instantaneous ice velocity at the record time (after the step's smoothing and cell "
       "management), x component in the model plane",
       "sea_ice_x_velocity", NC_DOUBLE, false,
       [](const RecordView& r, ColumnBuffer&) -> const void* { return r.cells.u.data(); }},
      {"v", "m s-1",
       "instantaneous ice velocity at the record time (after the step's smoothing and cell "
       "management), y component in the model plane",
       "sea_ice_y_velocity", NC_DOUBLE, false,
       [](const RecordView& r, ColumnBuffer&) -> const void* { return r.cells.v.data(); }},
      {"u_mean", "m s-1",
       "mean ice velocity over the preceding output interval (displacement since the cell's "
       "previous record, or its birth, / mean_velocity_interval), x component in the model plane",
       "sea_ice_x_velocity", NC_DOUBLE, false,
       [](const RecordView& r, ColumnBuffer& b) -> const void* {
         return optionalColumn(r.extras.u_mean, r.cells.size(), b);
       }},
      {"v_mean", "m s-1",
       "mean ice velocity over the preceding output interval (displacement since the cell's "
       "previous record, or its birth, / mean_velocity_interval), y component in the model plane",
       "sea_ice_y_velocity", NC_DOUBLE, false,
       [](const RecordView& r, ColumnBuffer& b) -> const void* {
         return optionalColumn(r.extras.v_mean, r.cells.size(), b);
       }},
      {"mean_velocity_interval", "s",
       "time over which u_mean and v_mean are averaged (since the cell's previous record, or its "
       "birth)",
       "", NC_DOUBLE, false,
       [](const RecordView& r, ColumnBuffer& b) -> const void* {
         return optionalColumn(r.extras.mean_velocity_interval, r.cells.size(), b);
       }},
      // CF's sea_ice_thickness is the thickness over the ice-covered area; h = volume / cell area
      // is the grid-box mean (CMIP5 style), so no standard name is claimed for it.
      {"thickness", "m", "mean ice thickness (ice volume per cell area)", "", NC_DOUBLE, false,
       [](const RecordView& r, ColumnBuffer& b) -> const void* {
         return computed(b, r.cells.size(), [&](std::size_t i) { return r.cells.thickness(i); });
       }},
      {"compactness", "1", "ice compactness (ice-covered fraction of the cell area, <= 1)",
       "sea_ice_area_fraction", NC_DOUBLE, true,
       [](const RecordView& r, ColumnBuffer& b) -> const void* {
         return computed(b, r.cells.size(), [&](std::size_t i) { return r.cells.compactness(i); });
       }},
      {"area", "m2", "cell area (ice and open water)", "", NC_DOUBLE, false,
       [](const RecordView& r, ColumnBuffer&) -> const void* { return r.cells.area.data(); }},
      {"tracer", "", "source-region tracer id (0 = none)", "", NC_INT, true,
       [](const RecordView& r, ColumnBuffer&) -> const void* { return r.cells.tracer.data(); }},
      {"ice_volume", "m3", "ice volume of the cell", "", NC_DOUBLE, false,
       [](const RecordView& r, ColumnBuffer&) -> const void* { return r.cells.ice_volume.data(); }},
      {"wind_u", "m s-1", "forcing wind at the cell, x component in the model plane", "", NC_DOUBLE,
       false,
       [](const RecordView& r, ColumnBuffer&) -> const void* { return r.extras.wind_u.data(); }},
      {"wind_v", "m s-1", "forcing wind at the cell, y component in the model plane", "", NC_DOUBLE,
       false,
       [](const RecordView& r, ColumnBuffer&) -> const void* { return r.extras.wind_v.data(); }},
  };
  if (options.geographic) {
    fields.push_back(
        {"lon", "degrees_east", "longitude of the cell", "longitude", NC_DOUBLE, false,
         [](const RecordView& r, ColumnBuffer&) -> const void* { return r.extras.lon.data(); }});
    fields.push_back(
        {"lat", "degrees_north", "latitude of the cell", "latitude", NC_DOUBLE, false,
         [](const RecordView& r, ColumnBuffer&) -> const void* { return r.extras.lat.data(); }});
  }
  return fields;
}

// Fields that can be missing (CF _FillValue) and their CF cell_methods (instantaneous or mean).
bool hasFillValue(const std::string& name) {
  return name == "u_mean" || name == "v_mean" || name == "mean_velocity_interval";
}
const char* cellMethods(const std::string& name) {
  if (name == "u" || name == "v") return "time: point";
  if (name == "u_mean" || name == "v_mean") return "time: mean";
  return nullptr;
}

bool isCoordinate(const std::string& name) {
  return name == "time" || name == "x" || name == "y" || name == "lon" || name == "lat" ||
         name == "cell_id" || name == "trajectory_index";
}

std::string readTextAttribute(int ncid, int varid, const char* name) {
  nc_type type;
  std::size_t length;
  if (nc_inq_att(ncid, varid, name, &type, &length) != NC_NOERR || type != NC_CHAR) return {};
  std::string value(length, '\0');
  if (nc_get_att_text(ncid, varid, name, value.data()) != NC_NOERR) return {};
  return value;
}

}  // namespace

struct TrajectoryWriter::Impl {
  std::string path;      // the final name
  std::string tmp_path;  // the name while open
  TrajectoryOutputOptions options;
  std::vector<FieldSpec> fields;
  std::vector<int> field_varids;
  int ncid = -1;
  int trajectory_id_varid = -1;
  std::size_t obs_count = 0;
  std::size_t trajectory_count = 0;
  double last_time = -std::numeric_limits<double>::infinity();  // s
  std::unordered_map<std::int64_t, int> trajectory_of_cell;
  // Scratch reused across records so that appending allocates nothing in steady state.
  std::vector<int> trajectory_index;
  std::vector<std::int64_t> new_ids;
  ColumnBuffer buffer;

  // Throws naming the file, the variable (or "-" for the file itself) and the NetCDF error.
  void check(int status, const std::string& what, const std::string& variable) const {
    if (status == NC_NOERR) return;
    throw std::runtime_error("cells.nc writer: " + tmp_path + ": " + what + " (variable '" +
                             variable + "'): " + nc_strerror(status));
  }

  void closeQuietly() {
    if (ncid >= 0) nc_close(ncid);
    ncid = -1;
  }

  void putText(int varid, const char* name, const std::string& value, const std::string& var) {
    check(nc_put_att_text(ncid, varid, name, value.size(), value.c_str()),
          "writing attribute " + std::string(name), var);
  }

  void setCache(int varid, const std::string& variable) {
    check(nc_set_var_chunk_cache(ncid, varid, kChunkCacheBytes, kChunkCacheSlots, 1.0f),
          "setting the chunk cache", variable);
  }

  void defineFile() {
    // Every value of every record is written, so HDF5 need not pre-fill new chunks.
    int old_fill_mode;
    check(nc_set_fill(ncid, NC_NOFILL, &old_fill_mode), "setting no-fill mode", "-");
    int obs_dim, trajectory_dim;
    check(nc_def_dim(ncid, kObsDim, NC_UNLIMITED, &obs_dim), "defining dimension obs", kObsDim);
    check(nc_def_dim(ncid, kTrajectoryDim, NC_UNLIMITED, &trajectory_dim),
          "defining dimension trajectory", kTrajectoryDim);

    const bool polar_stereographic = options.projection == "EPSG:3413";
    if (polar_stereographic) defineCrs();
    const std::string coordinates = options.geographic ? "time lat lon" : "time y x";

    field_varids.clear();
    for (const FieldSpec& field : fields) {
      int varid;
      check(nc_def_var(ncid, field.name.c_str(), field.type, 1, &obs_dim, &varid),
            "defining variable", field.name);
      check(nc_def_var_chunking(ncid, varid, NC_CHUNKED, &kObsChunk), "setting chunking",
            field.name);
      if (field.compress)
        check(nc_def_var_deflate(ncid, varid, 1, 1, kDeflateLevel), "setting compression",
              field.name);
      setCache(varid, field.name);
      if (!field.units.empty()) putText(varid, "units", field.units, field.name);
      putText(varid, "long_name", field.long_name, field.name);
      if (!field.standard_name.empty())
        putText(varid, "standard_name", field.standard_name, field.name);
      if (field.name == "time") putText(varid, "calendar", "standard", field.name);
      if (hasFillValue(field.name)) {
        const double fill = IntervalVelocityTracker::kMissing;
        check(nc_put_att_double(ncid, varid, "_FillValue", NC_DOUBLE, 1, &fill),
              "writing attribute _FillValue", field.name);
      }
      if (const char* methods = cellMethods(field.name))
        putText(varid, "cell_methods", methods, field.name);
      if (field.name == "trajectory_index")
        putText(varid, "instance_dimension", kTrajectoryDim, field.name);
      if (!isCoordinate(field.name)) {
        putText(varid, "coordinates", coordinates, field.name);
        if (polar_stereographic) putText(varid, "grid_mapping", "crs", field.name);
      }
      field_varids.push_back(varid);
    }

    check(nc_def_var(ncid, "trajectory_id", NC_INT64, 1, &trajectory_dim, &trajectory_id_varid),
          "defining variable", "trajectory_id");
    check(nc_def_var_chunking(ncid, trajectory_id_varid, NC_CHUNKED, &kTrajectoryChunk),
          "setting chunking", "trajectory_id");
    check(nc_def_var_deflate(ncid, trajectory_id_varid, 1, 1, kDeflateLevel), "setting compression",
          "trajectory_id");
    setCache(trajectory_id_varid, "trajectory_id");
    putText(trajectory_id_varid, "long_name", "ice cell identifier of the trajectory",
            "trajectory_id");
    putText(trajectory_id_varid, "cf_role", "trajectory_id", "trajectory_id");

    putText(NC_GLOBAL, "Conventions", "CF-1.8", "global");
    putText(NC_GLOBAL, "featureType", "trajectory", "global");
    putText(NC_GLOBAL, "title",
            "Ice cell trajectories of the seaice model, scene " + options.scene_name, "global");
    putText(NC_GLOBAL, "scene", options.scene_name, "global");
    putText(NC_GLOBAL, "projection", options.projection, "global");
    check(nc_put_att_double(ncid, NC_GLOBAL, "output_interval_seconds", NC_DOUBLE, 1,
                            &options.output_interval),
          "writing attribute output_interval_seconds", "global");
    putText(NC_GLOBAL, "history", "created by the seaice model", "global");
    putText(NC_GLOBAL, "source", kSource, "global");
    check(nc_enddef(ncid), "ending definitions", "-");
  }

  // CF grid mapping of NSIDC polar stereographic north (EPSG:3413) on WGS 84.
  void defineCrs() {
    int varid;
    check(nc_def_var(ncid, "crs", NC_INT, 0, nullptr, &varid), "defining variable", "crs");
    // The value of a grid-mapping variable carries no meaning; fill it with 0 so that files do not
    // hold whatever the unwritten scalar happened to contain.
    const int zero = 0;
    check(nc_def_var_fill(ncid, varid, 0, &zero), "setting the fill value", "crs");
    putText(varid, "grid_mapping_name", "polar_stereographic", "crs");
    putText(varid, "long_name", "NSIDC sea ice polar stereographic north (EPSG:3413)", "crs");
    putText(varid, "crs_wkt_id", "EPSG:3413", "crs");
    const std::pair<const char*, double> parameters[] = {
        {"straight_vertical_longitude_from_pole", -45.0},
        {"latitude_of_projection_origin", 90.0},
        {"standard_parallel", 70.0},
        {"false_easting", 0.0},
        {"false_northing", 0.0},
        {"semi_major_axis", 6378137.0},
        {"inverse_flattening", 298.257223563},
    };
    for (const auto& [name, value] : parameters)
      check(nc_put_att_double(ncid, varid, name, NC_DOUBLE, 1, &value),
            std::string("writing attribute ") + name, "crs");
  }

  void requireSize(std::size_t size, std::size_t n, const char* name) const {
    if (size != n)
      throw std::invalid_argument("cells.nc writer: " + tmp_path + ": variable '" +
                                  std::string(name) + "' has " + std::to_string(size) +
                                  " values for " + std::to_string(n) + " cells");
  }

  void append(double time, const IceCells& cells, const TrajectoryExtras& extras) {
    if (ncid < 0) throw std::logic_error("cells.nc writer: " + tmp_path + ": append after close");
    if (!(time > last_time))
      throw std::invalid_argument("cells.nc writer: " + tmp_path + ": variable 'time': record at " +
                                  std::to_string(time) + " s is not after the last one at " +
                                  std::to_string(last_time) + " s");
    const std::size_t n = cells.size();
    requireSize(cells.x.size(), n, "x");
    requireSize(cells.y.size(), n, "y");
    requireSize(cells.u.size(), n, "u");
    requireSize(cells.v.size(), n, "v");
    requireSize(cells.area.size(), n, "area");
    requireSize(cells.ice_volume.size(), n, "ice_volume");
    requireSize(cells.ice_area.size(), n, "ice_area");
    requireSize(cells.tracer.size(), n, "tracer");
    requireSize(extras.wind_u.size(), n, "wind_u");
    requireSize(extras.wind_v.size(), n, "wind_v");
    if (!extras.u_mean.empty()) requireSize(extras.u_mean.size(), n, "u_mean");
    if (!extras.v_mean.empty()) requireSize(extras.v_mean.size(), n, "v_mean");
    if (!extras.mean_velocity_interval.empty())
      requireSize(extras.mean_velocity_interval.size(), n, "mean_velocity_interval");
    if (options.geographic) {
      requireSize(extras.lon.size(), n, "lon");
      requireSize(extras.lat.size(), n, "lat");
    }

    // A cell gets its trajectory the first time it is written.
    trajectory_index.resize(n);
    new_ids.clear();
    for (std::size_t i = 0; i < n; ++i) {
      const auto [it, inserted] = trajectory_of_cell.try_emplace(
          cells.id[i], static_cast<int>(trajectory_count + new_ids.size()));
      if (inserted) new_ids.push_back(cells.id[i]);
      trajectory_index[i] = it->second;
    }
    if (trajectory_count + new_ids.size() >
        static_cast<std::size_t>(std::numeric_limits<int>::max()))
      throw std::runtime_error("cells.nc writer: " + tmp_path + ": more than 2^31 trajectories");

    if (!new_ids.empty()) {
      const std::size_t start = trajectory_count, count = new_ids.size();
      check(nc_put_vara(ncid, trajectory_id_varid, &start, &count, new_ids.data()), "writing",
            "trajectory_id");
      trajectory_count += count;
    }
    if (n > 0) {
      const RecordView record{time, cells, extras, trajectory_index};
      const std::size_t start = obs_count, count = n;
      for (std::size_t f = 0; f < fields.size(); ++f)
        check(nc_put_vara(ncid, field_varids[f], &start, &count, fields[f].column(record, buffer)),
              "writing", fields[f].name);
      obs_count += n;
    }
    last_time = time;
  }

  // Reads back the state of a file to continue it.
  void readExisting() {
    const std::string units = [&] {
      int varid;
      check(nc_inq_varid(ncid, "time", &varid), "finding variable", "time");
      return readTextAttribute(ncid, varid, "units");
    }();
    const std::string prefix = "seconds since ";
    if (units.rfind(prefix, 0) != 0)
      throw std::runtime_error("cells.nc writer: " + tmp_path + ": variable 'time' has units '" +
                               units + "', expected 'seconds since <date>'");
    options.start_date = units.substr(prefix.size());
    options.scene_name = readTextAttribute(ncid, NC_GLOBAL, "scene");
    options.projection = readTextAttribute(ncid, NC_GLOBAL, "projection");
    check(nc_get_att_double(ncid, NC_GLOBAL, "output_interval_seconds", &options.output_interval),
          "reading attribute output_interval_seconds", "global");
    int lon_varid;
    options.geographic = nc_inq_varid(ncid, "lon", &lon_varid) == NC_NOERR;
    fields = fieldTable(options);

    field_varids.clear();
    for (const FieldSpec& field : fields) {
      int varid;
      check(nc_inq_varid(ncid, field.name.c_str(), &varid), "finding variable", field.name);
      nc_type type;
      check(nc_inq_vartype(ncid, varid, &type), "reading type", field.name);
      if (type != field.type)
        throw std::runtime_error("cells.nc writer: " + tmp_path + ": variable '" + field.name +
                                 "' has the wrong type");
      setCache(varid, field.name);
      field_varids.push_back(varid);
    }
    check(nc_inq_varid(ncid, "trajectory_id", &trajectory_id_varid), "finding variable",
          "trajectory_id");
    setCache(trajectory_id_varid, "trajectory_id");

    int obs_dim, trajectory_dim;
    check(nc_inq_dimid(ncid, kObsDim, &obs_dim), "finding dimension", kObsDim);
    check(nc_inq_dimid(ncid, kTrajectoryDim, &trajectory_dim), "finding dimension", kTrajectoryDim);
    check(nc_inq_dimlen(ncid, obs_dim, &obs_count), "reading dimension", kObsDim);
    check(nc_inq_dimlen(ncid, trajectory_dim, &trajectory_count), "reading dimension",
          kTrajectoryDim);

    std::vector<std::int64_t> ids(trajectory_count);
    if (trajectory_count > 0) {
      const std::size_t start = 0;
      check(nc_get_vara(ncid, trajectory_id_varid, &start, &trajectory_count, ids.data()),
            "reading", "trajectory_id");
    }
    trajectory_of_cell.clear();
    trajectory_of_cell.reserve(trajectory_count);
    for (std::size_t t = 0; t < trajectory_count; ++t)
      if (!trajectory_of_cell.emplace(ids[t], static_cast<int>(t)).second)
        throw std::runtime_error("cells.nc writer: " + tmp_path +
                                 ": variable 'trajectory_id' repeats cell id " +
                                 std::to_string(ids[t]));
    if (obs_count > 0) {
      double time;
      const std::size_t index = obs_count - 1;
      check(nc_get_var1(ncid, field_varids[0], &index, &time), "reading", "time");
      last_time = time;
    }
  }
};

TrajectoryWriter::TrajectoryWriter(const std::string& path, const TrajectoryOutputOptions& options)
    : impl_(std::make_unique<Impl>()) {
  const NetcdfLock lock;  // netcdf_lock.h
  if (!(options.output_interval > 0.0))
    throw std::invalid_argument("cells.nc writer: " + path + ": output_interval must be positive");
  impl_->path = path;
  impl_->tmp_path = temporaryPath(path).string();
  impl_->options = options;
  impl_->fields = fieldTable(options);
  impl_->check(nc_create(impl_->tmp_path.c_str(), NC_NETCDF4 | NC_CLOBBER, &impl_->ncid),
               "creating the file", "-");
  try {
    impl_->defineFile();
  } catch (...) {
    impl_->closeQuietly();
    std::error_code ignored;
    std::filesystem::remove(impl_->tmp_path, ignored);
    throw;
  }
}

TrajectoryWriter::~TrajectoryWriter() {
  const NetcdfLock lock;  // netcdf_lock.h
  if (!impl_ || impl_->ncid < 0) return;
  // Not closed: the run failed, so leave no file that looks complete (a reopened file keeps its
  // previous, complete contents under the final name).
  impl_->closeQuietly();
  std::error_code ignored;
  std::filesystem::remove(impl_->tmp_path, ignored);
}

void TrajectoryWriter::append(double time, const IceCells& cells, const TrajectoryExtras& extras) {
  const NetcdfLock lock;  // netcdf_lock.h
  impl_->append(time, cells, extras);
}

void TrajectoryWriter::close() {
  const NetcdfLock lock;  // netcdf_lock.h
  if (impl_->ncid < 0) return;
  const int status = nc_close(impl_->ncid);
  impl_->ncid = -1;
  if (status != NC_NOERR) {
    std::error_code ignored;
    std::filesystem::remove(impl_->tmp_path, ignored);
    impl_->check(status, "closing the file", "-");
  }
  moveIntoPlace(impl_->tmp_path, impl_->path);
}

std::unique_ptr<TrajectoryWriter> TrajectoryWriter::reopen(const std::string& path) {
  const NetcdfLock lock;  // netcdf_lock.h
  std::unique_ptr<TrajectoryWriter> writer(new TrajectoryWriter());
  writer->impl_ = std::make_unique<Impl>();
  Impl& impl = *writer->impl_;
  impl.path = path;
  impl.tmp_path = temporaryPath(path).string();
  // Work on a copy, so the closed file stays intact under its name until close() replaces it.
  std::error_code error;
  std::filesystem::copy_file(path, impl.tmp_path, std::filesystem::copy_options::overwrite_existing,
                             error);
  if (error)
    throw std::runtime_error("cells.nc writer: copying " + path + " to " + impl.tmp_path + ": " +
                             error.message());
  try {
    impl.check(nc_open(impl.tmp_path.c_str(), NC_WRITE, &impl.ncid), "opening the file", "-");
    impl.readExisting();
  } catch (...) {
    impl.closeQuietly();
    std::filesystem::remove(impl.tmp_path, error);
    throw;
  }
  return writer;
}

}  // namespace seaice
