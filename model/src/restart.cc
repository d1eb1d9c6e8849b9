// Restart files (NetCDF-4). Layout, format_version 3 (version 2, without /gates, is still read):
//   /            attributes: format_version, title, every scalar of RestartState (NC_DOUBLE or
//   NC_INT64
//                attributes: IEEE doubles stored as they are, so the round trip is bit for bit),
//                scene_toml (text)
//   /cells       dimension cell; variables id (int64), x, y, u, v, area, ice_volume, ice_area,
//                snow_volume (double), tracer (int)
//   /coast       dimension coast; variables x, y (double); attributes thickness, area, compactness
//   /neighbours  dimensions neighbour_offset, neighbour_index; variables offsets, indices (int)
//   /gates       dimension gate; variables area, volume (double); attribute names (the gate names,
//                one per line, in the scene's order)
//   /output_anchors  dimension anchor; variables id (int64), x, y, time (double): the start of each
//                live cell's current cells.nc interval (optional when reading: absent = none)
// A zero-length dimension is stored as an unlimited one (NetCDF has no fixed dimension of length
// 0).
#include "seaice/model/restart.h"
#include "seaice/model/atomic_file.h"
#include "seaice/model/netcdf_lock.h"

#include <netcdf.h>

#include <algorithm>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>
#include <type_traits>
#include <vector>

namespace seaice {
namespace {

constexpr int kFormatVersion = 3;              // 2: mEVP counters; 3: gate totals
constexpr int kFormatVersionWithoutGates = 2;  // before the gate totals were stored

static_assert(sizeof(long long) == sizeof(std::int64_t));

template <class T>
constexpr nc_type ncTypeOf() {
  if constexpr (std::is_same_v<T, double>) return NC_DOUBLE;
  if constexpr (std::is_same_v<T, std::int64_t> || std::is_same_v<T, long long>) return NC_INT64;
  if constexpr (std::is_same_v<T, std::int32_t>) return NC_INT;
}

// Calls f(name, member) for every scalar of the state; S is RestartState or const RestartState, so
// one list serves writing and reading.
template <class S, class F>
void visitScalars(S& s, F&& f) {
  f("time", s.time);
  f("neighbours_built_time", s.neighbours_built_time);
  f("suggested_substep", s.suggested_substep);
  f("next_cell_id", s.next_cell_id);
  f("ice_volume_start", s.ice_volume_start);
  f("next_output_time", s.next_output_time);
  f("budget_dynamics", s.budget.dynamics);
  f("budget_thermodynamics", s.budget.thermodynamics);
  f("budget_cells_removed", s.budget.cells_removed);
  f("budget_left_domain", s.budget.left_domain);
  f("budget_on_land", s.budget.on_land);
  f("counter_full_steps", s.counters.full_steps);
  f("counter_substeps_accepted", s.counters.substeps_accepted);
  f("counter_substeps_rejected", s.counters.substeps_rejected);
  f("counter_rhs_evaluations", s.counters.rhs_evaluations);
  f("counter_cells_removed", s.counters.cells_removed);
  f("counter_cells_merged", s.counters.cells_merged);
  f("counter_cells_created", s.counters.cells_created);
  f("counter_cells_left_domain", s.counters.cells_left_domain);
  f("counter_cells_on_land", s.counters.cells_on_land);
  f("counter_max_speed", s.counters.max_speed);
  f("counter_mevp_subcycles", s.counters.mevp_subcycles);
  f("counter_mevp_residual_max", s.counters.mevp_residual_max);
  f("counter_mevp_residual_sum", s.counters.mevp_residual_sum);
}

template <class C, class F>
void visitCellArrays(C& c, F&& f) {
  f("id", c.id);
  f("x", c.x);
  f("y", c.y);
  f("u", c.u);
  f("v", c.v);
  f("area", c.area);
  f("ice_volume", c.ice_volume);
  f("ice_area", c.ice_area);
  f("snow_volume", c.snow_volume);
  f("tracer", c.tracer);
}

class RestartFile {
  NetcdfLock lock_;  // held while the file is open (netcdf_lock.h)

 public:
  explicit RestartFile(std::string path) : path_(std::move(path)) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error("restart file " + path_ + ": " + what);
  }
  void check(int status, const std::string& what) const {
    if (status != NC_NOERR) fail(what + ": " + nc_strerror(status));
  }

  // --- writing ---
  void create() { check(nc_create(path_.c_str(), NC_NETCDF4 | NC_CLOBBER, &ncid_), "creating"); }
  int group(const char* name) {
    int gid;
    check(nc_def_grp(ncid_, name, &gid), std::string("defining group ") + name);
    return gid;
  }
  int dimension(int gid, const char* name, std::size_t length) {
    int dimid;
    check(nc_def_dim(gid, name, length == 0 ? NC_UNLIMITED : length, &dimid),
          std::string("defining dimension ") + name);
    return dimid;
  }
  template <class T>
  void putAttribute(int gid, const char* name, const T& value) {
    check(nc_put_att(gid, NC_GLOBAL, name, ncTypeOf<T>(), 1, &value),
          std::string("writing attribute ") + name);
  }
  void putText(int gid, const char* name, const std::string& value) {
    check(nc_put_att_text(gid, NC_GLOBAL, name, value.size(), value.data()),
          std::string("writing attribute ") + name);
  }
  template <class T>
  int defineArray(int gid, const char* name, int dimid) {
    int varid;
    check(nc_def_var(gid, name, ncTypeOf<T>(), 1, &dimid, &varid),
          std::string("defining variable ") + name);
    return varid;
  }
  template <class T>
  void putArray(int gid, const char* name, const std::vector<T>& values) {
    if (values.empty()) return;
    int varid;
    check(nc_inq_varid(gid, name, &varid), std::string("finding variable ") + name);
    const std::size_t start = 0, count = values.size();
    check(nc_put_vara(gid, varid, &start, &count, values.data()),
          std::string("writing variable ") + name);
  }
  void enddef() { check(nc_enddef(ncid_), "ending definitions"); }

  // --- reading ---
  void open() { check(nc_open(path_.c_str(), NC_NOWRITE, &ncid_), "opening"); }
  int findGroup(const char* name) const {
    int gid;
    if (nc_inq_ncid(ncid_, name, &gid) != NC_NOERR) fail(std::string("missing group ") + name);
    return gid;
  }
  std::size_t dimensionLength(int gid, const char* group, const char* name, int* dimid) const {
    if (nc_inq_dimid(gid, name, dimid) != NC_NOERR)
      fail(std::string("missing dimension ") + group + "/" + name);
    std::size_t length;
    check(nc_inq_dimlen(gid, *dimid, &length), std::string("reading dimension ") + name);
    return length;
  }
  template <class T>
  void getAttribute(int gid, const char* name, T& value) const {
    nc_type type;
    std::size_t length;
    if (nc_inq_att(gid, NC_GLOBAL, name, &type, &length) != NC_NOERR)
      fail(std::string("missing attribute ") + name);
    if (type != ncTypeOf<T>() || length != 1)
      fail(std::string("malformed attribute ") + name + " (wrong type or length)");
    check(nc_get_att(gid, NC_GLOBAL, name, &value), std::string("reading attribute ") + name);
  }
  std::string getText(int gid, const char* name) const {
    nc_type type;
    std::size_t length;
    if (nc_inq_att(gid, NC_GLOBAL, name, &type, &length) != NC_NOERR)
      fail(std::string("missing attribute ") + name);
    if (type != NC_CHAR) fail(std::string("malformed attribute ") + name + " (not text)");
    std::string value(length, '\0');
    if (length > 0)
      check(nc_get_att_text(gid, NC_GLOBAL, name, value.data()),
            std::string("reading attribute ") + name);
    return value;
  }
  // Reads a 1-d variable that must lie on `dimid` and have the type of T.
  template <class T>
  void getArray(int gid, const char* group, const char* name, int dimid, std::size_t length,
                std::vector<T>& values) const {
    const std::string full = std::string(group) + "/" + name;
    int varid;
    if (nc_inq_varid(gid, name, &varid) != NC_NOERR) fail("missing variable " + full);
    nc_type type;
    int ndims;
    check(nc_inq_vartype(gid, varid, &type), "reading type of " + full);
    check(nc_inq_varndims(gid, varid, &ndims), "reading rank of " + full);
    if (type != ncTypeOf<T>()) fail("malformed variable " + full + " (wrong type)");
    int var_dimid = -1;
    if (ndims == 1) check(nc_inq_vardimid(gid, varid, &var_dimid), "reading dimension of " + full);
    if (ndims != 1 || var_dimid != dimid)
      fail("malformed variable " + full + " (not on its dimension)");
    values.resize(length);
    if (length == 0) return;
    const std::size_t start = 0;
    check(nc_get_vara(gid, varid, &start, &length, values.data()), "reading variable " + full);
  }

  void close() {
    if (ncid_ < 0) return;
    const int status = nc_close(ncid_);
    ncid_ = -1;
    check(status, "closing");
  }
  ~RestartFile() {
    if (ncid_ >= 0) nc_close(ncid_);
  }
  int ncid() const { return ncid_; }

 private:
  std::string path_;
  int ncid_ = -1;
};

void requireCellArrayLengths(const std::string& path, const IceCells& cells) {
  visitCellArrays(cells, [&](const char* name, const auto& values) {
    if (values.size() != cells.size())
      throw std::invalid_argument("restart file " + path + ": cells." + name + " has " +
                                  std::to_string(values.size()) + " values for " +
                                  std::to_string(cells.size()) + " cells");
  });
}

void writeContents(RestartFile& file, const RestartState& state) {
  const int root = file.ncid();
  file.putAttribute(root, "format_version", kFormatVersion);
  file.putText(root, "title", "seaice model restart file");
  file.putText(root, "source", "seaice Lagrangian SPH model (Lindsay and Stern 2003)");
  visitScalars(state,
               [&](const char* name, const auto& value) { file.putAttribute(root, name, value); });
  file.putText(root, "scene_toml", state.scene_toml);

  const int cells = file.group("cells");
  const int cell_dim = file.dimension(cells, "cell", state.cells.size());
  visitCellArrays(state.cells, [&](const char* name, const auto& values) {
    file.defineArray<typename std::decay_t<decltype(values)>::value_type>(cells, name, cell_dim);
  });

  const int coast = file.group("coast");
  const int coast_dim = file.dimension(coast, "coast", state.coast.size());
  file.defineArray<double>(coast, "x", coast_dim);
  file.defineArray<double>(coast, "y", coast_dim);
  file.putAttribute(coast, "thickness", state.coast.thickness);
  file.putAttribute(coast, "area", state.coast.area);
  file.putAttribute(coast, "compactness", state.coast.compactness);

  const int neighbours = file.group("neighbours");
  const int offset_dim =
      file.dimension(neighbours, "neighbour_offset", state.neighbours.offsets.size());
  const int index_dim =
      file.dimension(neighbours, "neighbour_index", state.neighbours.indices.size());
  file.defineArray<std::int32_t>(neighbours, "offsets", offset_dim);
  file.defineArray<std::int32_t>(neighbours, "indices", index_dim);

  const int gates = file.group("gates");
  const int gate_dim = file.dimension(gates, "gate", state.gate_transports.size());
  file.defineArray<double>(gates, "area", gate_dim);
  file.defineArray<double>(gates, "volume", gate_dim);
  std::string names;
  std::vector<double> gate_area, gate_volume;
  for (const GateTransport& g : state.gate_transports) {
    if (g.name.find('\n') != std::string::npos)
      file.fail("gate name \"" + g.name + "\" holds a line break");
    names += (names.empty() ? "" : "\n") + g.name;
    gate_area.push_back(g.area);
    gate_volume.push_back(g.volume);
  }
  file.putText(gates, "names", names);
  const IntervalAnchors& anchors = state.output_anchors;
  const int anchor_group = file.group("output_anchors");
  const int anchor_dim = file.dimension(anchor_group, "anchor", anchors.size());
  file.defineArray<std::int64_t>(anchor_group, "id", anchor_dim);
  for (const char* name : {"x", "y", "time"})
    file.defineArray<double>(anchor_group, name, anchor_dim);
  file.enddef();

  visitCellArrays(state.cells, [&](const char* name, const auto& values) {
    file.putArray(cells, name, values);
  });
  file.putArray(coast, "x", state.coast.x);
  file.putArray(coast, "y", state.coast.y);
  file.putArray(neighbours, "offsets", state.neighbours.offsets);
  file.putArray(neighbours, "indices", state.neighbours.indices);
  file.putArray(gates, "area", gate_area);
  file.putArray(gates, "volume", gate_volume);
  file.putArray(anchor_group, "id", anchors.id);
  file.putArray(anchor_group, "x", anchors.x);
  file.putArray(anchor_group, "y", anchors.y);
  file.putArray(anchor_group, "time", anchors.time);
}

}  // namespace

void writeRestart(const std::string& path, const RestartState& state) {
  requireCellArrayLengths(path, state.cells);
  const IntervalAnchors& anchors = state.output_anchors;
  if (anchors.x.size() != anchors.size() || anchors.y.size() != anchors.size() ||
      anchors.time.size() != anchors.size())
    throw std::invalid_argument("restart file " + path +
                                ": output_anchors id, x, y and time differ in length");
  if (state.coast.x.size() != state.coast.y.size())
    throw std::invalid_argument("restart file " + path + ": coast.x and coast.y differ in length");
  writeFileAtomically(path, [&](const std::filesystem::path& temporary) {
    RestartFile file(temporary.string());
    file.create();
    writeContents(file, state);
    file.close();
  });
}

RestartState readRestart(const std::string& path) {
  RestartFile file(path);
  file.open();
  const int root = file.ncid();
  int version = 0;
  file.getAttribute(root, "format_version", version);
  if (version != kFormatVersion && version != kFormatVersionWithoutGates)
    file.fail("unknown format_version " + std::to_string(version) + " (this build reads " +
              std::to_string(kFormatVersion) + ")");

  RestartState state;
  visitScalars(state, [&](const char* name, auto& value) { file.getAttribute(root, name, value); });
  state.scene_toml = file.getText(root, "scene_toml");

  const int cells = file.findGroup("cells");
  int cell_dim;
  const std::size_t cell_count = file.dimensionLength(cells, "cells", "cell", &cell_dim);
  visitCellArrays(state.cells, [&](const char* name, auto& values) {
    file.getArray(cells, "cells", name, cell_dim, cell_count, values);
  });

  const int coast = file.findGroup("coast");
  int coast_dim;
  const std::size_t coast_count = file.dimensionLength(coast, "coast", "coast", &coast_dim);
  file.getArray(coast, "coast", "x", coast_dim, coast_count, state.coast.x);
  file.getArray(coast, "coast", "y", coast_dim, coast_count, state.coast.y);
  file.getAttribute(coast, "thickness", state.coast.thickness);
  file.getAttribute(coast, "area", state.coast.area);
  file.getAttribute(coast, "compactness", state.coast.compactness);

  const int neighbours = file.findGroup("neighbours");
  int offset_dim, index_dim;
  const std::size_t offset_count =
      file.dimensionLength(neighbours, "neighbours", "neighbour_offset", &offset_dim);
  const std::size_t index_count =
      file.dimensionLength(neighbours, "neighbours", "neighbour_index", &index_dim);
  file.getArray(neighbours, "neighbours", "offsets", offset_dim, offset_count,
                state.neighbours.offsets);
  file.getArray(neighbours, "neighbours", "indices", index_dim, index_count,
                state.neighbours.indices);

  if (version >= kFormatVersion) {
    const int gates = file.findGroup("gates");
    int gate_dim;
    const std::size_t gate_count = file.dimensionLength(gates, "gates", "gate", &gate_dim);
    std::vector<double> gate_area, gate_volume;
    file.getArray(gates, "gates", "area", gate_dim, gate_count, gate_area);
    file.getArray(gates, "gates", "volume", gate_dim, gate_count, gate_volume);
    const std::string names = file.getText(gates, "names");
    std::size_t begin = 0;
    for (std::size_t g = 0; g < gate_count; ++g) {
      const std::size_t end = std::min(names.find('\n', begin), names.size());
      if (begin > names.size()) file.fail("attribute gates/names holds fewer names than gates");
      state.gate_transports.push_back(
          {names.substr(begin, end - begin), gate_area[g], gate_volume[g]});
      begin = end + 1;
    }
    if (begin < names.size()) file.fail("attribute gates/names holds more names than gates");
  }
  int anchor_group;
  if (nc_inq_ncid(root, "output_anchors", &anchor_group) == NC_NOERR) {
    int anchor_dim;
    const std::size_t anchor_count =
        file.dimensionLength(anchor_group, "output_anchors", "anchor", &anchor_dim);
    IntervalAnchors& anchors = state.output_anchors;
    file.getArray(anchor_group, "output_anchors", "id", anchor_dim, anchor_count, anchors.id);
    file.getArray(anchor_group, "output_anchors", "x", anchor_dim, anchor_count, anchors.x);
    file.getArray(anchor_group, "output_anchors", "y", anchor_dim, anchor_count, anchors.y);
    file.getArray(anchor_group, "output_anchors", "time", anchor_dim, anchor_count, anchors.time);
  }
  file.close();

  // The compressed-row lists must describe exactly the stored indices.
  const auto& offsets = state.neighbours.offsets;
  const auto& indices = state.neighbours.indices;
  if (offsets.empty()) {
    if (!indices.empty()) file.fail("variable neighbours/offsets is empty but indices are not");
  } else {
    if (offsets.front() != 0) file.fail("variable neighbours/offsets does not start at 0");
    for (std::size_t q = 1; q < offsets.size(); ++q)
      if (offsets[q] < offsets[q - 1]) file.fail("variable neighbours/offsets decreases");
    if (static_cast<std::size_t>(offsets.back()) != indices.size())
      file.fail("variable neighbours/offsets ends at " + std::to_string(offsets.back()) +
                " but neighbours/indices has " + std::to_string(indices.size()) + " values");
  }
  const std::size_t point_count = cell_count + coast_count;
  for (std::int32_t index : indices)
    if (index < 0 || static_cast<std::size_t>(index) >= point_count)
      file.fail("variable neighbours/indices holds " + std::to_string(index) + ", outside the " +
                std::to_string(point_count) + " ice and coast cells");
  return state;
}

}  // namespace seaice
