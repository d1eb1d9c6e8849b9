#include "seaice/model/geometry/coastline.h"

#include <shapefil.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <stdexcept>
#include <unordered_map>

#include "seaice/model/io/netcdf_file.h"
#include "seaice/model/numerics/neighbours.h"

namespace seaice {

namespace {

// Even-odd point-in-ring (geometry.h's edge test).
bool insideRing(const std::vector<Point2>& ring, const Point2& p) {
  bool inside = false;
  for (size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++) {
    if (rayCrossesEdge(p, ring[i], ring[j])) inside = !inside;
  }
  return inside;
}

Point2 closestOnSegment(const Point2& p, const Point2& a, const Point2& b) {
  const Point2 ab = b - a;
  const double length2 = ab.squaredNorm();
  if (length2 <= 0.0) return a;
  const double t = std::clamp((p - a).dot(ab) / length2, 0.0, 1.0);
  return a + t * ab;
}

// A 1-D variable of a GSHHG binned file (errors read "GSHHG: <path>: ...").
template <class T>
std::vector<T> readGshhgArray(const netcdf::File& file, const char* name) {
  const netcdf::Variable variable = file.requireVariable(name);
  variable.length();  // throws when not 1-D
  return variable.read<T>();
}

std::int64_t endpointKey(const LonLat& p) {
  // Endpoints on bin edges coincide exactly (corner + 65535 * size / 65535); 1e-6 degree keys
  // absorb rounding, longitude taken modulo 360.
  double lon = std::fmod(p.lon_deg, 360.0);
  if (lon < 0) lon += 360.0;
  const auto ilon = static_cast<std::int64_t>(std::llround(lon * 1e6)) % 360000000;
  const auto ilat = static_cast<std::int64_t>(std::llround((p.lat_deg + 90.0) * 1e6));
  return ilat * 400000000LL + ilon;
}

// Densifies lon/lat rings (edges of at most max_edge_degrees), drops a repeated closing vertex,
// and projects them to the plane.
std::vector<std::vector<Point2>> projectRings(const MapProjection& projection,
                                              const std::vector<std::vector<LonLat>>& rings,
                                              const ProjectedLandMaskOptions& options) {
  std::vector<std::vector<Point2>> out;
  for (const auto& input : rings) {
    std::vector<LonLat> ring;
    for (const LonLat& p : input) {
      if (!ring.empty()) {
        const LonLat q = ring.back();
        // Longitude steps the short way round (binned rings cross 0/360 as 359.9 -> 0.1).
        const double dlon = std::remainder(p.lon_deg - q.lon_deg, 360.0);  // degrees
        const double span = std::max(std::abs(dlon), std::abs(p.lat_deg - q.lat_deg));
        const int pieces = static_cast<int>(std::ceil(span / options.max_edge_degrees));
        for (int s = 1; s < pieces; ++s) {
          const double t = static_cast<double>(s) / pieces;
          ring.push_back({q.lon_deg + t * dlon, q.lat_deg + t * (p.lat_deg - q.lat_deg)});
        }
      }
      ring.push_back(p);
    }
    if (ring.size() > 1 && endpointKey(ring.front()) == endpointKey(ring.back())) ring.pop_back();
    // Keep the pole's latitude off 90 so any CRS stays finite there.
    for (auto& p : ring) p.lat_deg = std::clamp(p.lat_deg, -89.999999, 89.999999);
    if (ring.size() >= 3) out.push_back(projection.forward(ring));
  }
  return out;
}

}  // namespace

bool CoastRegion::contains(const Point2& xy, double lat_deg) const {
  if (lat_deg < min_latitude_deg) return false;
  return polygon.empty() || insideRing(polygon, xy);
}

std::vector<std::vector<LonLat>> readGshhgCoastlines(const std::string& path,
                                                     double min_latitude_deg) {
  const netcdf::File file(path, netcdf::Mode::kRead, "GSHHG: ");
  const int bin_minutes = readGshhgArray<int>(file, "Bin_size_in_minutes").at(0);
  const int bins_in_longitude = readGshhgArray<int>(file, "N_bins_in_360_longitude_range").at(0);
  const auto first_segment = readGshhgArray<int>(file, "Id_of_first_segment_in_a_bin");
  const auto segments_in_bin = readGshhgArray<short>(file, "N_segments_in_a_bin");
  const auto info = readGshhgArray<int>(file, "Embedded_npts_levels_exit_entry_for_a_segment");
  const auto first_point = readGshhgArray<int>(file, "Id_of_first_point_in_a_segment");
  const auto relative_lon = readGshhgArray<short>(file, "Relative_longitude_from_SW_corner_of_bin");
  const auto relative_lat = readGshhgArray<short>(file, "Relative_latitude_from_SW_corner_of_bin");
  if (bin_minutes <= 0 || bins_in_longitude <= 0 ||
      segments_in_bin.size() != first_segment.size() || info.size() != first_point.size() ||
      relative_lon.size() != relative_lat.size()) {
    throw std::runtime_error("GSHHG: " + path + ": inconsistent bin/segment/point arrays");
  }
  const double bin_degrees = bin_minutes / 60.0;  // degrees

  std::vector<std::vector<LonLat>> segments;
  for (size_t bin = 0; bin < first_segment.size(); ++bin) {
    const double west = static_cast<double>(bin % bins_in_longitude) * bin_degrees;
    const double south = 90.0 - static_cast<double>(bin / bins_in_longitude + 1) * bin_degrees;
    if (south + bin_degrees < min_latitude_deg) continue;
    for (int s = 0; s < segments_in_bin[bin]; ++s) {
      const size_t segment = static_cast<size_t>(first_segment[bin]) + s;
      if (segment >= info.size()) throw std::runtime_error("GSHHG: " + path + ": bad segment id");
      const int points = info[segment] >> 9;
      const int level = (info[segment] >> 6) & 7;
      if (level != 1) continue;
      const size_t start = static_cast<size_t>(first_point[segment]);
      if (start + points > relative_lon.size()) {
        throw std::runtime_error("GSHHG: " + path + ": segment points outside the point arrays");
      }
      std::vector<LonLat> polyline(points);
      for (int k = 0; k < points; ++k) {
        const auto dlon = static_cast<std::uint16_t>(relative_lon[start + k]);
        const auto dlat = static_cast<std::uint16_t>(relative_lat[start + k]);
        polyline[k] = {west + dlon * bin_degrees / 65535.0, south + dlat * bin_degrees / 65535.0};
      }
      if (polyline.size() >= 2) segments.push_back(std::move(polyline));
    }
  }

  // Stitch: follow each segment's end to the segment that starts there.
  std::unordered_multimap<std::int64_t, size_t> by_start;
  std::unordered_map<std::int64_t, int> end_count;
  for (size_t i = 0; i < segments.size(); ++i) {
    by_start.emplace(endpointKey(segments[i].front()), i);
    ++end_count[endpointKey(segments[i].back())];
  }
  std::vector<bool> used(segments.size(), false);
  std::vector<std::vector<LonLat>> polylines;
  auto chain_from = [&](size_t head) {
    std::vector<LonLat> chain = segments[head];
    used[head] = true;
    for (;;) {
      const std::int64_t key = endpointKey(chain.back());
      if (endpointKey(chain.front()) == key && chain.size() > 2) break;  // closed
      auto [begin, end] = by_start.equal_range(key);
      size_t next = segments.size();
      for (auto it = begin; it != end; ++it) {
        if (!used[it->second]) {
          next = it->second;
          break;
        }
      }
      if (next == segments.size()) break;
      used[next] = true;
      chain.insert(chain.end(), segments[next].begin() + 1, segments[next].end());
    }
    polylines.push_back(std::move(chain));
  };
  // Heads first (segments nobody ends at), then whatever remains lies on closed loops.
  for (size_t i = 0; i < segments.size(); ++i) {
    if (!used[i] && end_count.find(endpointKey(segments[i].front())) == end_count.end()) {
      chain_from(i);
    }
  }
  for (size_t i = 0; i < segments.size(); ++i) {
    if (!used[i]) chain_from(i);
  }
  return polylines;
}

std::vector<Point2> CoastalCells::all() const {
  std::vector<Point2> points;
  for (const auto& run : runs) points.insert(points.end(), run.begin(), run.end());
  return points;
}

namespace {

// Resamples a plane polyline at constant chord distance `spacing` from its first point.
std::vector<Point2> resampleByChord(const std::vector<Point2>& line, double spacing, bool closed) {
  std::vector<Point2> out;
  if (line.empty()) return out;
  out.push_back(line.front());
  Point2 current = line.front();
  const double spacing2 = spacing * spacing;
  for (size_t i = 0; i + 1 < line.size(); ++i) {
    Point2 a = line[i];
    const Point2 b = line[i + 1];
    // The point may leave the circle around `current` more than once on one segment.
    for (;;) {
      if ((b - current).squaredNorm() < spacing2) break;
      // Solve |a + t (b - a) - current| = spacing for the smallest t in [0, 1] beyond a.
      const Point2 d = b - a, f = a - current;
      const double qa = d.squaredNorm(), qb = 2.0 * f.dot(d), qc = f.squaredNorm() - spacing2;
      const double discriminant = std::max(qb * qb - 4.0 * qa * qc, 0.0);
      const double t = std::clamp((-qb + std::sqrt(discriminant)) / (2.0 * qa), 0.0, 1.0);
      current = a + t * d;
      out.push_back(current);
      a = current;
    }
  }
  const Point2& last = line.back();
  const double tail = (last - current).norm();  // m
  if (closed) {
    // The closing gap is `tail` (< spacing); drop the last point if it crowds the first.
    if (out.size() > 1 && (out.back() - out.front()).norm() < 0.5 * spacing) out.pop_back();
  } else if (tail >= 0.5 * spacing) {
    out.push_back(last);
  }
  return out;
}

}  // namespace

CoastalCells coastalCells(const MapProjection& projection, const CoastRegion& region,
                          double spacing, const std::string& path) {
  if (!(spacing > 0.0)) throw std::invalid_argument("coastalCells: spacing must be > 0 m");
  const auto polylines = readGshhgCoastlines(path, region.min_latitude_deg);
  CoastalCells cells;
  // Hash grid of accepted points for the half-spacing exclusion.
  const double bucket = 0.5 * spacing;  // m
  std::unordered_map<std::int64_t, std::vector<Point2>> accepted;
  auto key_of = [bucket](std::int64_t ix, std::int64_t iy) { return ix * 1000003LL + iy; };
  auto crowded = [&](const Point2& p) {
    const auto ix = static_cast<std::int64_t>(std::floor(p.x() / bucket));
    const auto iy = static_cast<std::int64_t>(std::floor(p.y() / bucket));
    for (std::int64_t dx = -1; dx <= 1; ++dx)
      for (std::int64_t dy = -1; dy <= 1; ++dy) {
        auto it = accepted.find(key_of(ix + dx, iy + dy));
        if (it == accepted.end()) continue;
        for (const Point2& q : it->second)
          if ((q - p).norm() < 0.5 * spacing) return true;
      }
    return false;
  };
  auto accept = [&](const Point2& p) {
    const auto ix = static_cast<std::int64_t>(std::floor(p.x() / bucket));
    const auto iy = static_cast<std::int64_t>(std::floor(p.y() / bucket));
    accepted[key_of(ix, iy)].push_back(p);
  };

  for (const auto& polyline : polylines) {
    const std::vector<Point2> plane = projection.forward(polyline);
    const bool closed = endpointKey(polyline.front()) == endpointKey(polyline.back());
    // Split into the runs that lie inside the region.
    std::vector<std::vector<Point2>> pieces(1);
    bool all_inside = true;
    for (size_t i = 0; i < plane.size(); ++i) {
      if (region.contains(plane[i], polyline[i].lat_deg)) {
        pieces.back().push_back(plane[i]);
      } else {
        all_inside = false;
        if (!pieces.back().empty()) pieces.emplace_back();
      }
    }
    for (const auto& piece : pieces) {
      if (piece.empty()) continue;
      std::vector<Point2> run;
      for (const Point2& p : resampleByChord(piece, spacing, closed && all_inside)) {
        if (crowded(p)) continue;
        accept(p);
        run.push_back(p);
      }
      if (!run.empty()) cells.runs.push_back(std::move(run));
    }
  }
  return cells;
}

std::vector<Point2> coastalCellPositions(const MapProjection& projection, const CoastRegion& region,
                                         double spacing, const std::string& path) {
  return coastalCells(projection, region, spacing, path).all();
}

// ---------------------------------------------------------------------------------------------
// ProjectedLandMask

bool ProjectedLandMaskOptions::IsValid(std::string* error) const {
  auto fail = [error](const char* message) {
    if (error) *error = message;
    return false;
  };
  if (!(lookup_cell_size > 0.0))
    return fail("ProjectedLandMaskOptions.lookup_cell_size must be > 0 m");
  if (!(lookup_half_width >= lookup_cell_size))
    return fail("ProjectedLandMaskOptions.lookup_half_width must be >= lookup_cell_size");
  if (lookup_half_width / lookup_cell_size > 4000)
    return fail("ProjectedLandMaskOptions: lookup grid larger than 8000 x 8000 cells");
  if (!(coast_sample_spacing > 0.0))
    return fail("ProjectedLandMaskOptions.coast_sample_spacing must be > 0 m");
  if (!(max_edge_degrees > 0.0))
    return fail("ProjectedLandMaskOptions.max_edge_degrees must be > 0");
  return true;
}

struct ProjectedLandMask::Impl {
  enum Flag : std::uint8_t { kOut = 0, kIn = 1, kMixed = 2 };
  ProjectedLandMaskOptions options;
  std::vector<Point2> edge_a, edge_b;  // m
  int cells_per_side = 0;
  double origin = 0.0;                                // m, lower-left corner of the grid (x and y)
  std::vector<std::uint8_t> flags;                    // [row][column]
  std::vector<std::vector<std::uint32_t>> row_edges;  // edges overlapping each row's y range
  std::vector<std::uint32_t> sample_edge;
  // Coast samples (m) for the distance search; ties by index, so the nearest point is
  // deterministic.
  std::vector<double> sample_x, sample_y;
  std::unique_ptr<NeighbourSearch> samples;

  bool rayCast(const Point2& p, const std::vector<std::uint32_t>& edges) const {
    bool inside = false;
    for (std::uint32_t e : edges) {
      if (rayCrossesEdge(p, edge_a[e], edge_b[e])) inside = !inside;
    }
    return inside;
  }
  bool bruteForce(const Point2& p) const {
    bool inside = false;
    for (size_t e = 0; e < edge_a.size(); ++e) {
      if (rayCrossesEdge(p, edge_a[e], edge_b[e])) inside = !inside;
    }
    return inside;
  }
  int cellIndex(double coordinate) const {
    return static_cast<int>(std::floor((coordinate - origin) / options.lookup_cell_size));
  }
};

ProjectedLandMask::ProjectedLandMask(const std::vector<std::vector<Point2>>& rings,
                                     ProjectedLandMaskOptions options)
    : impl_(std::make_unique<Impl>()) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  Impl& m = *impl_;
  m.options = options;
  for (const auto& ring : rings) {
    if (ring.size() < 3) continue;
    for (size_t i = 0; i < ring.size(); ++i) {
      m.edge_a.push_back(ring[i]);
      m.edge_b.push_back(ring[(i + 1) % ring.size()]);
    }
  }
  const double cell = options.lookup_cell_size;
  m.cells_per_side = static_cast<int>(std::ceil(2.0 * options.lookup_half_width / cell));
  m.origin = -0.5 * m.cells_per_side * cell;
  const int n = m.cells_per_side;
  m.flags.assign(static_cast<size_t>(n) * n, Impl::kOut);
  m.row_edges.assign(n, {});
  for (size_t e = 0; e < m.edge_a.size(); ++e) {
    const Point2& a = m.edge_a[e];
    const Point2& b = m.edge_b[e];
    const int r0 = std::max(m.cellIndex(std::min(a.y(), b.y())), 0);
    const int r1 = std::min(m.cellIndex(std::max(a.y(), b.y())), n - 1);
    const int c0 = std::max(m.cellIndex(std::min(a.x(), b.x())), 0);
    const int c1 = std::min(m.cellIndex(std::max(a.x(), b.x())), n - 1);
    for (int r = r0; r <= r1; ++r) {
      m.row_edges[r].push_back(static_cast<std::uint32_t>(e));
      // Conservative: every cell of the edge's bounding box needs the exact test.
      for (int c = c0; c <= c1; ++c) m.flags[static_cast<size_t>(r) * n + c] = Impl::kMixed;
    }
  }
  // Cells no edge touches are wholly in or out: classify their centres, one scanline per row.
  for (int r = 0; r < n; ++r) {
    const double yc = m.origin + (r + 0.5) * cell;
    std::vector<double> crossings;
    for (std::uint32_t e : m.row_edges[r]) {
      const Point2& a = m.edge_a[e];
      const Point2& b = m.edge_b[e];
      if ((a.y() > yc) != (b.y() > yc)) {
        crossings.push_back(a.x() + (yc - a.y()) / (b.y() - a.y()) * (b.x() - a.x()));
      }
    }
    std::sort(crossings.begin(), crossings.end());
    size_t passed = 0;  // crossings left of the centre
    for (int c = 0; c < n; ++c) {
      const double xc = m.origin + (c + 0.5) * cell;
      while (passed < crossings.size() && crossings[passed] <= xc) ++passed;
      auto& flag = m.flags[static_cast<size_t>(r) * n + c];
      if (flag != Impl::kMixed)
        flag = ((crossings.size() - passed) % 2 == 1) ? Impl::kIn : Impl::kOut;
    }
  }
  // Coast samples for the distance search.
  std::vector<Point2> points;
  for (size_t e = 0; e < m.edge_a.size(); ++e) {
    const Point2& a = m.edge_a[e];
    const Point2& b = m.edge_b[e];
    const int pieces =
        std::max(1, static_cast<int>(std::ceil((b - a).norm() / options.coast_sample_spacing)));
    for (int k = 0; k < pieces; ++k) {
      points.push_back(a + (b - a) * (static_cast<double>(k) / pieces));
      m.sample_edge.push_back(static_cast<std::uint32_t>(e));
    }
  }
  if (points.empty())
    throw std::invalid_argument("ProjectedLandMask: no polygon with 3 or more vertices");
  for (const Point2& p : points) {
    m.sample_x.push_back(p.x());
    m.sample_y.push_back(p.y());
  }
  m.samples = std::make_unique<NeighbourSearch>(m.sample_x, m.sample_y);
}

ProjectedLandMask ProjectedLandMask::fromShapefile(const MapProjection& projection,
                                                   const std::string& path,
                                                   ProjectedLandMaskOptions options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  SHPHandle handle = SHPOpen(path.c_str(), "rb");
  if (handle == nullptr)
    throw std::runtime_error("ProjectedLandMask: cannot open shapefile " + path);
  int count = 0, type = 0;
  double lower[4], upper[4];
  SHPGetInfo(handle, &count, &type, lower, upper);
  if (type != SHPT_POLYGON) {
    SHPClose(handle);
    throw std::runtime_error("ProjectedLandMask: " + path + " does not hold polygons");
  }
  std::vector<std::vector<LonLat>> lon_lat_rings;
  for (int i = 0; i < count; ++i) {
    SHPObject* shape = SHPReadObject(handle, i);
    if (shape == nullptr) {
      SHPClose(handle);
      throw std::runtime_error("ProjectedLandMask: " + path + ": cannot read shape " +
                               std::to_string(i));
    }
    if (shape->dfYMax >= options.min_latitude_deg) {
      for (int part = 0; part < shape->nParts; ++part) {
        const int begin = shape->panPartStart[part];
        const int end = part + 1 < shape->nParts ? shape->panPartStart[part + 1] : shape->nVertices;
        std::vector<LonLat> ring;
        for (int k = begin; k < end; ++k) ring.push_back({shape->padfX[k], shape->padfY[k]});
        lon_lat_rings.push_back(std::move(ring));
      }
    }
    SHPDestroyObject(shape);
  }
  SHPClose(handle);
  return ProjectedLandMask(projectRings(projection, lon_lat_rings, options), options);
}

ProjectedLandMask ProjectedLandMask::fromGshhgBinned(const MapProjection& projection,
                                                     const std::string& path,
                                                     ProjectedLandMaskOptions options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  // Whole globe, so that every ring closes; keep closed rings reaching min_latitude_deg.
  std::vector<std::vector<LonLat>> rings;
  for (auto& line : readGshhgCoastlines(path, -90.0)) {
    if (line.size() < 4 || endpointKey(line.front()) != endpointKey(line.back())) continue;
    double max_lat = -90.0;
    for (const auto& p : line) max_lat = std::max(max_lat, p.lat_deg);
    if (max_lat >= options.min_latitude_deg) rings.push_back(std::move(line));
  }
  if (rings.empty())
    throw std::runtime_error("ProjectedLandMask: no closed level-1 ring in " + path);
  return ProjectedLandMask(projectRings(projection, rings, options), options);
}

ProjectedLandMask::~ProjectedLandMask() = default;
ProjectedLandMask::ProjectedLandMask(ProjectedLandMask&&) noexcept = default;
ProjectedLandMask& ProjectedLandMask::operator=(ProjectedLandMask&&) noexcept = default;

size_t ProjectedLandMask::edgeCount() const { return impl_->edge_a.size(); }

bool ProjectedLandMask::isLand(const Point2& xy) const {
  const Impl& m = *impl_;
  const int r = m.cellIndex(xy.y()), c = m.cellIndex(xy.x());
  if (r < 0 || r >= m.cells_per_side || c < 0 || c >= m.cells_per_side) return m.bruteForce(xy);
  const auto flag = m.flags[static_cast<size_t>(r) * m.cells_per_side + c];
  if (flag != Impl::kMixed) return flag == Impl::kIn;
  return m.rayCast(xy, m.row_edges[r]);
}

bool ProjectedLandMask::isLandBruteForce(const Point2& xy) const { return impl_->bruteForce(xy); }

Point2 ProjectedLandMask::nearestCoastPoint(const Point2& xy) const {
  const Impl& m = *impl_;
  const std::int32_t nearest = m.samples->nearest(xy.x(), xy.y(), 1).front();
  Point2 best(m.sample_x[nearest], m.sample_y[nearest]);
  double best2 = (best - xy).squaredNorm();  // m^2
  // The true nearest coast point has a sample within half a sample spacing on its edge, so every
  // candidate edge has a sample within this radius.
  const double radius = std::sqrt(best2) + m.options.coast_sample_spacing;  // m
  for (const std::int32_t sample : m.samples->withinRadius(xy.x(), xy.y(), radius)) {
    const std::uint32_t e = m.sample_edge[sample];
    const Point2 q = closestOnSegment(xy, m.edge_a[e], m.edge_b[e]);
    const double q2 = (q - xy).squaredNorm();
    if (q2 < best2) {
      best2 = q2;
      best = q;
    }
  }
  return best;
}

double ProjectedLandMask::distanceToCoast(const Point2& xy) const {
  return (nearestCoastPoint(xy) - xy).norm();
}

}  // namespace seaice
