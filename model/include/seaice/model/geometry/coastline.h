#pragma once
// Real coastlines for the pan-Arctic scene (GSHHG, Wessel and Smith 1996; LGPL-3), from Debian
// packages:
//  - coastline polylines: `gmt-gshhg-low`, /usr/share/gmt-gshhg/binned_GSHHS_l.nc (binned netCDF;
//    level-1 = land/sea segments, clipped at 10-degree bin edges; stitched back together here);
//  - closed land polygons: `python-cartopy-data`,
//    /usr/share/cartopy/data/shapefiles/gshhs/c/GSHHS_c_L1.shp (crude resolution; read with
//    shapelib).
// The land mask of the Arctic scene is best built from the binned low-resolution file
// (ProjectedLandMask::fromGshhgBinned: its stitched level-1 rings all close), the same coast as the
// coastal cells; the crude shapefile polygons are too jagged near fjords (78.5 N 16 E reads as
// sea). The paper's coast is a row of fixed cells every 25 km along the real coastline (Lindsay and
// Stern 2003, section 2); coastalCellPositions() supplies their positions.
#include <memory>
#include <string>
#include <vector>

#include "seaice/model/geometry/geometry.h"
#include "seaice/model/geometry/projection.h"

namespace seaice {

inline constexpr const char* kGshhgBinnedLowPath = "/usr/share/gmt-gshhg/binned_GSHHS_l.nc";
inline constexpr const char* kGshhgCrudeLandShapefile =
    "/usr/share/cartopy/data/shapefiles/gshhs/c/GSHHS_c_L1.shp";

// Where coastal cells are wanted: north of a latitude and, if `polygon` is not empty, inside that
// polygon of the model plane (counter-clockwise or not; even-odd rule).
struct CoastRegion {
  double min_latitude_deg = 60.0;  // degrees
  std::vector<Point2> polygon;     // m, model plane; empty: no polygon restriction
  bool contains(const Point2& xy /* m */, double lat_deg) const;
};

// Level-1 (land/sea) coastline polylines of the binned GSHHG file in lon/lat (degrees), with the
// segments that the bins cut apart joined again end to start. Throws std::runtime_error naming the
// file and variable when the file is absent or malformed.
std::vector<std::vector<LonLat>> readGshhgCoastlines(const std::string& path = kGshhgBinnedLowPath,
                                                     double min_latitude_deg = -90.0);

// Points along the real coast inside region, consecutive points `spacing` apart (chord distance in
// the plane, exact except for the last interval of an open polyline, which is kept when it is at
// least half the spacing), each coastline resampled from its start; points closer than half the
// spacing to an earlier point (islands side by side, fjord walls) are dropped.
// The result is grouped by polyline: `runs` holds each polyline's resampled points in order.
struct CoastalCells {
  std::vector<std::vector<Point2>> runs;  // m
  std::vector<Point2> all() const;        // m, the runs concatenated
};
CoastalCells coastalCells(const MapProjection& projection, const CoastRegion& region,
                          double spacing = 25.0e3 /* m */,
                          const std::string& path = kGshhgBinnedLowPath);
std::vector<Point2> coastalCellPositions(const MapProjection& projection, const CoastRegion& region,
                                         double spacing = 25.0e3 /* m */,
                                         const std::string& path = kGshhgBinnedLowPath);

struct ProjectedLandMaskOptions {
  double lookup_cell_size = 50.0e3;  // m, cells of the precomputed in/out grid
  double lookup_half_width =
      6000.0e3;  // m, the grid covers |x|, |y| <= this (about 35 N and north)
  double coast_sample_spacing = 5.0e3;  // m, samples on the coast for the distance search
  double max_edge_degrees = 0.25;       // polygon edges longer than this in lon or lat are split
  double min_latitude_deg = 20.0;       // degrees; polygons wholly south of this are left out
  bool IsValid(std::string* error) const;
};

// Point-in-land test and distance to the coast in the model plane (the model's shore), from closed
// land polygons. (The observations library's LandMask is another thing: a lon/lat test for buoy
// QC.) Polygons are densified in lon/lat (edges of at most max_edge_degrees), then projected; land
// is inside an odd number of rings (even-odd rule; GSHHG level 1 has no holes, and pieces cut at
// the 180 meridian tile). Speed: a grid of precomputed flags answers points in cells no edge
// touches; points in the other cells are tested exactly against the edges that cross their grid
// row. Distance: kd-tree of coast samples, then exact point-segment distances within a radius that
// provably contains the nearest segment. Thread-safe for concurrent queries (const, no PROJ use).
class ProjectedLandMask {
 public:
  // rings: closed polygons in the model plane (m), first vertex not repeated.
  explicit ProjectedLandMask(const std::vector<std::vector<Point2>>& rings,
                             ProjectedLandMaskOptions options = {});
  // Reads the shapefile's polygons (lon/lat degrees), densifies and projects them. Throws
  // std::runtime_error naming the file when shapelib cannot read it.
  static ProjectedLandMask fromShapefile(const MapProjection& projection,
                                         const std::string& path = kGshhgCrudeLandShapefile,
                                         ProjectedLandMaskOptions options = {});
  // Builds the rings from the binned GSHHG file's level-1 segments, stitched into closed polygons
  // (the default for the Arctic scene: low resolution, the same coast as coastalCells()).
  static ProjectedLandMask fromGshhgBinned(const MapProjection& projection,
                                           const std::string& path = kGshhgBinnedLowPath,
                                           ProjectedLandMaskOptions options = {});
  ~ProjectedLandMask();
  ProjectedLandMask(ProjectedLandMask&&) noexcept;
  ProjectedLandMask& operator=(ProjectedLandMask&&) noexcept;

  bool isLand(const Point2& xy /* m */) const;
  // Exact even-odd test against every edge (slow; the reference for tests).
  bool isLandBruteForce(const Point2& xy /* m */) const;
  double distanceToCoast(const Point2& xy /* m */) const;    // m
  Point2 nearestCoastPoint(const Point2& xy /* m */) const;  // m
  size_t edgeCount() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace seaice
