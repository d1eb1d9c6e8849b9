// cells.nc writer: CF-1.8 trajectory feature type stored as an indexed ragged array (CF 1.8 section
// H.4.4), because cells appear (creation in open water) and disappear (removal, merging, leaving
// the domain) during a run, so the records per trajectory are neither equal in number nor
// contiguous.
//
// One table of fields (name, units, long_name, standard_name, type, column extractor) drives both
// the variable definitions and the writing, so a field cannot be defined without being written or
// the other way round (the Oceananigans convention of the design).
#include "seaice/model/io/trajectory_output.h"

#include "seaice/model/io/cf_grid_mapping.h"

#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <system_error>
#include <unordered_map>
#include <utility>
#include <vector>

#include "seaice/model/engine/interval_velocity.h"
#include "seaice/model/io/atomic_file.h"
#include "seaice/model/io/netcdf_file.h"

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
  netcdf::Type type;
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
      {"time", "seconds since " + options.start_date, "time of the record", "time",
       netcdf::Type::kDouble, true,
       [](const RecordView& r, ColumnBuffer& b) -> const void* {
         return computed(b, r.cells.size(), [&](std::size_t) { return r.time; });
       }},
      {"cell_id", "", "ice cell identifier (unique within a run, never reused)", "",
       netcdf::Type::kInt64, true,
       [](const RecordView& r, ColumnBuffer&) -> const void* { return r.cells.id.data(); }},
      {"trajectory_index", "", "index of the trajectory (cell) this record belongs to", "",
       netcdf::Type::kInt, true,
       [](const RecordView& r, ColumnBuffer&) -> const void* { return r.trajectory_index.data(); }},
      {"x", "m", "cell position, x coordinate in the model plane", "projection_x_coordinate",
       netcdf::Type::kDouble, false,
       [](const RecordView& r, ColumnBuffer&) -> const void* { return r.cells.x.data(); }},
      {"y", "m", "cell position, y coordinate in the model plane", "projection_y_coordinate",
       netcdf::Type::kDouble, false,
       [](const RecordView& r, ColumnBuffer&) -> const void* { return r.cells.y.data(); }},
      {"u", "m s-1",
       "instantaneous ice velocity at the record time (after the step's smoothing and cell "
       "management), x component in the model plane",
       "sea_ice_x_velocity", netcdf::Type::kDouble, false,
       [](const RecordView& r, ColumnBuffer&) -> const void* { return r.cells.u.data(); }},
      {"v", "m s-1",
       "instantaneous ice velocity at the record time (after the step's smoothing and cell "
       "management), y component in the model plane",
       "sea_ice_y_velocity", netcdf::Type::kDouble, false,
       [](const RecordView& r, ColumnBuffer&) -> const void* { return r.cells.v.data(); }},
      {"u_mean", "m s-1",
       "mean ice velocity over the preceding output interval (displacement since the cell's "
       "previous record, or its birth, / mean_velocity_interval), x component in the model plane",
       "sea_ice_x_velocity", netcdf::Type::kDouble, false,
       [](const RecordView& r, ColumnBuffer& b) -> const void* {
         return optionalColumn(r.extras.u_mean, r.cells.size(), b);
       }},
      {"v_mean", "m s-1",
       "mean ice velocity over the preceding output interval (displacement since the cell's "
       "previous record, or its birth, / mean_velocity_interval), y component in the model plane",
       "sea_ice_y_velocity", netcdf::Type::kDouble, false,
       [](const RecordView& r, ColumnBuffer& b) -> const void* {
         return optionalColumn(r.extras.v_mean, r.cells.size(), b);
       }},
      {"mean_velocity_interval", "s",
       "time over which u_mean and v_mean are averaged (since the cell's previous record, or its "
       "birth)",
       "", netcdf::Type::kDouble, false,
       [](const RecordView& r, ColumnBuffer& b) -> const void* {
         return optionalColumn(r.extras.mean_velocity_interval, r.cells.size(), b);
       }},
      // CF's sea_ice_thickness is the thickness over the ice-covered area; h = volume / cell area
      // is the grid-box mean (CMIP5 style), so no standard name is claimed for it.
      {"thickness", "m", "mean ice thickness (ice volume per cell area)", "", netcdf::Type::kDouble,
       false,
       [](const RecordView& r, ColumnBuffer& b) -> const void* {
         return computed(b, r.cells.size(), [&](std::size_t i) { return r.cells.thickness(i); });
       }},
      {"compactness", "1", "ice compactness (ice-covered fraction of the cell area, <= 1)",
       "sea_ice_area_fraction", netcdf::Type::kDouble, true,
       [](const RecordView& r, ColumnBuffer& b) -> const void* {
         return computed(b, r.cells.size(), [&](std::size_t i) { return r.cells.compactness(i); });
       }},
      {"area", "m2", "cell area (ice and open water)", "", netcdf::Type::kDouble, false,
       [](const RecordView& r, ColumnBuffer&) -> const void* { return r.cells.area.data(); }},
      {"tracer", "", "source-region tracer id (0 = none)", "", netcdf::Type::kInt, true,
       [](const RecordView& r, ColumnBuffer&) -> const void* { return r.cells.tracer.data(); }},
      {"ice_volume", "m3", "ice volume of the cell", "", netcdf::Type::kDouble, false,
       [](const RecordView& r, ColumnBuffer&) -> const void* { return r.cells.ice_volume.data(); }},
      {"wind_u", "m s-1", "forcing wind at the cell, x component in the model plane", "",
       netcdf::Type::kDouble, false,
       [](const RecordView& r, ColumnBuffer&) -> const void* { return r.extras.wind_u.data(); }},
      {"wind_v", "m s-1", "forcing wind at the cell, y component in the model plane", "",
       netcdf::Type::kDouble, false,
       [](const RecordView& r, ColumnBuffer&) -> const void* { return r.extras.wind_v.data(); }},
  };
  if (options.geographic) {
    fields.push_back(
        {"lon", "degrees_east", "longitude of the cell", "longitude", netcdf::Type::kDouble, false,
         [](const RecordView& r, ColumnBuffer&) -> const void* { return r.extras.lon.data(); }});
    fields.push_back(
        {"lat", "degrees_north", "latitude of the cell", "latitude", netcdf::Type::kDouble, false,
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

}  // namespace

struct TrajectoryWriter::Impl {
  std::string path;      // the final name
  std::string tmp_path;  // the name while open
  TrajectoryOutputOptions options;
  std::vector<FieldSpec> fields;
  std::unique_ptr<netcdf::File> file;  // errors read "cells.nc writer: <tmp_path>: ..."
  std::vector<netcdf::Variable> field_variables;
  std::optional<netcdf::Variable> trajectory_id;
  std::size_t obs_count = 0;
  std::size_t trajectory_count = 0;
  double last_time = -std::numeric_limits<double>::infinity();  // s
  std::unordered_map<std::int64_t, int> trajectory_of_cell;
  // Scratch reused across records so that appending allocates nothing in steady state.
  std::vector<int> trajectory_index;
  std::vector<std::int64_t> new_ids;
  ColumnBuffer buffer;

  static constexpr const char* kContext = "cells.nc writer: ";

  void closeQuietly() { file.reset(); }  // ~File closes without throwing

  void defineFile() {
    // Every value of every record is written, so HDF5 need not pre-fill new chunks.
    file->setNoFill();
    const netcdf::Dimension obs_dim = file->defineDimension(kObsDim, netcdf::kUnlimited);
    const netcdf::Dimension trajectory_dim =
        file->defineDimension(kTrajectoryDim, netcdf::kUnlimited);

    const bool polar_stereographic = options.projection == "EPSG:3413";
    if (polar_stereographic) defineCrs();
    const std::string coordinates = options.geographic ? "time lat lon" : "time y x";

    field_variables.clear();
    for (const FieldSpec& field : fields) {
      const netcdf::Variable var = file->defineVariable(field.name, field.type, {obs_dim});
      var.setChunking({kObsChunk});
      if (field.compress) var.setDeflate(true, kDeflateLevel);
      var.setChunkCache(kChunkCacheBytes, kChunkCacheSlots, 1.0f);
      if (!field.units.empty()) var.putText("units", field.units);
      var.putText("long_name", field.long_name);
      if (!field.standard_name.empty()) var.putText("standard_name", field.standard_name);
      if (field.name == "time") var.putText("calendar", "standard");
      if (hasFillValue(field.name)) var.put("_FillValue", IntervalVelocityTracker::kMissing);
      if (const char* methods = cellMethods(field.name)) var.putText("cell_methods", methods);
      if (field.name == "trajectory_index") var.putText("instance_dimension", kTrajectoryDim);
      if (!isCoordinate(field.name)) {
        var.putText("coordinates", coordinates);
        if (polar_stereographic) var.putText("grid_mapping", "crs");
      }
      field_variables.push_back(var);
    }

    trajectory_id = file->defineVariable("trajectory_id", netcdf::Type::kInt64, {trajectory_dim});
    trajectory_id->setChunking({kTrajectoryChunk});
    trajectory_id->setDeflate(true, kDeflateLevel);
    trajectory_id->setChunkCache(kChunkCacheBytes, kChunkCacheSlots, 1.0f);
    trajectory_id->putText("long_name", "ice cell identifier of the trajectory");
    trajectory_id->putText("cf_role", "trajectory_id");

    file->putText("Conventions", "CF-1.8");
    file->putText("featureType", "trajectory");
    file->putText("title",
                  "Ice cell trajectories of the seaice model, scene " + options.scene_name);
    file->putText("scene", options.scene_name);
    file->putText("projection", options.projection);
    file->put("output_interval_seconds", options.output_interval);
    file->putText("history", "created by the seaice model");
    file->putText("source", kSource);
    file->endDefinitions();
  }

  // CF grid mapping of NSIDC polar stereographic north (EPSG:3413) on WGS 84.
  void defineCrs() {
    const netcdf::Variable crs = file->defineVariable("crs", netcdf::Type::kInt, {});
    // The value of a grid-mapping variable carries no meaning; fill it with 0 so that files do not
    // hold whatever the unwritten scalar happened to contain.
    crs.setFill(0);
    putCfGridMapping(crs, "EPSG:3413");
  }

  void requireSize(std::size_t size, std::size_t n, const char* name) const {
    if (size != n)
      throw std::invalid_argument("cells.nc writer: " + tmp_path + ": variable '" +
                                  std::string(name) + "' has " + std::to_string(size) +
                                  " values for " + std::to_string(n) + " cells");
  }

  void append(double time, const IceCells& cells, const TrajectoryExtras& extras) {
    if (!file) throw std::logic_error("cells.nc writer: " + tmp_path + ": append after close");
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
      trajectory_id->write({trajectory_count}, {new_ids.size()}, new_ids.data());
      trajectory_count += new_ids.size();
    }
    if (n > 0) {
      const RecordView record{time, cells, extras, trajectory_index};
      for (std::size_t f = 0; f < fields.size(); ++f)
        field_variables[f].writeRaw({obs_count}, {n}, fields[f].column(record, buffer));
      obs_count += n;
    }
    last_time = time;
  }

  netcdf::Dimension requireDimension(const char* name) const {
    const auto dimension = file->dimension(name);
    if (!dimension) file->fail(std::string("missing dimension '") + name + "'");
    return *dimension;
  }

  // Reads back the state of a file to continue it.
  void readExisting() {
    const std::string units = file->requireVariable("time").text("units").value_or("");
    const std::string prefix = "seconds since ";
    if (units.rfind(prefix, 0) != 0)
      throw std::runtime_error("cells.nc writer: " + tmp_path + ": variable 'time' has units '" +
                               units + "', expected 'seconds since <date>'");
    options.start_date = units.substr(prefix.size());
    options.scene_name = file->text("scene").value_or("");
    options.projection = file->text("projection").value_or("");
    options.output_interval = file->values<double>("output_interval_seconds").at(0);
    options.geographic = file->variable("lon").has_value();
    fields = fieldTable(options);

    field_variables.clear();
    for (const FieldSpec& field : fields) {
      const netcdf::Variable var = file->requireVariable(field.name);
      if (var.type() != field.type)
        throw std::runtime_error("cells.nc writer: " + tmp_path + ": variable '" + field.name +
                                 "' has the wrong type");
      var.setChunkCache(kChunkCacheBytes, kChunkCacheSlots, 1.0f);
      field_variables.push_back(var);
    }
    trajectory_id = file->requireVariable("trajectory_id");
    trajectory_id->setChunkCache(kChunkCacheBytes, kChunkCacheSlots, 1.0f);

    obs_count = requireDimension(kObsDim).length;
    trajectory_count = requireDimension(kTrajectoryDim).length;

    std::vector<std::int64_t> ids(trajectory_count);
    trajectory_id->read({0}, {trajectory_count}, ids.data());
    trajectory_of_cell.clear();
    trajectory_of_cell.reserve(trajectory_count);
    for (std::size_t t = 0; t < trajectory_count; ++t)
      if (!trajectory_of_cell.emplace(ids[t], static_cast<int>(t)).second)
        throw std::runtime_error("cells.nc writer: " + tmp_path +
                                 ": variable 'trajectory_id' repeats cell id " +
                                 std::to_string(ids[t]));
    if (obs_count > 0) field_variables[0].read({obs_count - 1}, {1}, &last_time);
  }
};

TrajectoryWriter::TrajectoryWriter(const std::string& path, const TrajectoryOutputOptions& options)
    : impl_(std::make_unique<Impl>()) {
  if (!(options.output_interval > 0.0))
    throw std::invalid_argument("cells.nc writer: " + path + ": output_interval must be positive");
  impl_->path = path;
  impl_->tmp_path = temporaryPath(path).string();
  impl_->options = options;
  impl_->fields = fieldTable(options);
  impl_->file =
      std::make_unique<netcdf::File>(impl_->tmp_path, netcdf::Mode::kCreate, Impl::kContext);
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
  if (!impl_ || !impl_->file) return;
  // Not closed: the run failed, so leave no file that looks complete (a reopened file keeps its
  // previous, complete contents under the final name).
  impl_->closeQuietly();
  std::error_code ignored;
  std::filesystem::remove(impl_->tmp_path, ignored);
}

void TrajectoryWriter::append(double time, const IceCells& cells, const TrajectoryExtras& extras) {
  impl_->append(time, cells, extras);
}

void TrajectoryWriter::close() {
  if (!impl_->file) return;
  try {
    impl_->file->close();
    impl_->file.reset();
  } catch (...) {
    impl_->file.reset();
    std::error_code ignored;
    std::filesystem::remove(impl_->tmp_path, ignored);
    throw;
  }
  moveIntoPlace(impl_->tmp_path, impl_->path);
}

std::unique_ptr<TrajectoryWriter> TrajectoryWriter::reopen(const std::string& path) {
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
    impl.file = std::make_unique<netcdf::File>(impl.tmp_path, netcdf::Mode::kWrite, Impl::kContext);
    impl.readExisting();
  } catch (...) {
    impl.closeQuietly();
    std::filesystem::remove(impl.tmp_path, error);
    throw;
  }
  return writer;
}

}  // namespace seaice
