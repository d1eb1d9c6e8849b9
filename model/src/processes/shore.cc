#include "seaice/model/processes/shore.h"

#include <cmath>
#include <numbers>

namespace seaice {
namespace {

// Land pixels per coast spacing: 5 km pixels for the 25 km coast of the standard case, so the
// coastline is resolved well below the coastal cells' spacing and the 100 km ice spacing.
constexpr double kLandPixelsPerCoastSpacing = 5.0;

Eigen::AlignedBox2d boundingBox(const Polygon& polygon) {
  Eigen::AlignedBox2d box;
  for (const Point2& p : polygon.vertices) box.extend(p);
  return box;
}

}  // namespace

BoxShore::BoxShore(const DomainParameters& domain, double coast_spacing)
    : domain_(domain), coast_spacing_(coast_spacing) {
  if (domain.constriction_gap > 0.0 && domain.constriction_length > 0.0) {
    // Two triangles, one on each of the south and north walls, with their apexes on either side of
    // the channel axis leaving `constriction_gap` open.
    const double cx = domain.constriction_x, half = domain.constriction_length;
    const double mid = 0.5 * (domain.y_min + domain.y_max);
    const double south_apex = mid - 0.5 * domain.constriction_gap;
    const double north_apex = mid + 0.5 * domain.constriction_gap;
    headlands_.push_back(
        Polygon{{{cx - half, domain.y_min}, {cx + half, domain.y_min}, {cx, south_apex}}});
    headlands_.push_back(
        Polygon{{{cx + half, domain.y_max}, {cx - half, domain.y_max}, {cx, north_apex}}});
    land_cover_ = std::make_unique<LandCover>([this](const Point2& p) { return inHeadland(p); },
                                              boundingBox(domain_.box()),
                                              coast_spacing / kLandPixelsPerCoastSpacing);
  }
}

namespace {
void sampleSegment(const Point2& a, const Point2& b, double spacing, std::vector<Point2>& out,
                   bool include_end) {
  const double length = (b - a).norm();
  const int n = std::max(1, static_cast<int>(std::round(length / spacing)));
  for (int k = 0; k < n + (include_end ? 1 : 0); ++k) out.push_back(a + (b - a) * (double(k) / n));
}
}  // namespace

std::vector<Point2> BoxShore::coastalCellPositions() const {
  std::vector<Point2> points;
  const auto& d = domain_;
  const Point2 sw(d.x_min, d.y_min), se(d.x_max, d.y_min), ne(d.x_max, d.y_max),
      nw(d.x_min, d.y_max);
  // Walls are sampled corner to corner; a corner shared by two walls is emitted once.
  const bool south = d.south == "wall", east = d.east == "wall", north = d.north == "wall",
             west = d.west == "wall";
  if (south) sampleSegment(sw, se, coast_spacing_, points, !east);
  if (east) sampleSegment(se, ne, coast_spacing_, points, !north);
  if (north) sampleSegment(ne, nw, coast_spacing_, points, !west);
  if (west) sampleSegment(nw, sw, coast_spacing_, points, !south);
  for (const auto& h : headlands_) {
    // The two slanted edges; the base lies on the wall, which already has cells (or is open).
    sampleSegment(h.vertices[1], h.vertices[2], coast_spacing_, points, true);
    sampleSegment(h.vertices[2], h.vertices[0], coast_spacing_, points, false);
  }
  return points;
}

bool BoxShore::inHeadland(const Point2& p) const {
  for (const auto& h : headlands_) {
    if (h.contains(p)) return true;
  }
  return false;
}

Shore::Place BoxShore::classify(const Point2& p) const {
  const auto& d = domain_;
  auto beyond = [&](bool past, const std::string& side) {
    return past ? (side == "wall" ? Place::kLand : Place::kOutside) : Place::kWater;
  };
  for (const Place place : {beyond(p.x() < d.x_min, d.west), beyond(p.x() > d.x_max, d.east),
                            beyond(p.y() < d.y_min, d.south), beyond(p.y() > d.y_max, d.north)}) {
    if (place == Place::kOutside) return place;
  }
  if (p.x() < d.x_min || p.x() > d.x_max || p.y() < d.y_min || p.y() > d.y_max) return Place::kLand;
  return inHeadland(p) ? Place::kLand : Place::kWater;
}

Point2 BoxShore::returnToWater(const Point2& p, double margin) const {
  const auto& d = domain_;
  Point2 q(std::clamp(p.x(), d.x_min + margin, d.x_max - margin),
           std::clamp(p.y(), d.y_min + margin, d.y_max - margin));
  for (const auto& h : headlands_) {
    if (!h.contains(q)) continue;
    const Point2 edge = h.nearestBoundaryPoint(q);
    const Point2 away = (edge - q).norm() > 0.0 ? (edge - q).normalized() : Point2(1.0, 0.0);
    q = edge + margin * away;
  }
  return q;
}

namespace {
Polygon latitudeCircle(const MapProjection& projection, double min_latitude) {
  constexpr int kVertices = 256;
  const double radius = projection.forward(0.0, min_latitude).norm();  // m, polar stereographic
  Polygon circle;
  for (int k = 0; k < kVertices; ++k) {
    const double angle = 2.0 * std::numbers::pi * k / kVertices;
    circle.vertices.emplace_back(radius * std::cos(angle), radius * std::sin(angle));
  }
  return circle;
}

std::string coastlinePath(const DomainParameters& domain) {
  return domain.coastline_file.empty() ? std::string(kGshhgBinnedLowPath) : domain.coastline_file;
}
}  // namespace

CoastlineShore::CoastlineShore(const DomainParameters& domain, const MapProjection& projection,
                               double coast_spacing)
    : land_(ProjectedLandMask::fromGshhgBinned(projection, coastlinePath(domain))),
      region_(latitudeCircle(projection, domain.min_latitude)),
      land_cover_([this](const Point2& p) { return land_.isLand(p); }, boundingBox(region_),
                  coast_spacing / kLandPixelsPerCoastSpacing) {
  CoastRegion region;
  region.min_latitude_deg = domain.min_latitude;
  coast_ = seaice::coastalCellPositions(projection, region, coast_spacing, coastlinePath(domain));
}

Shore::Place CoastlineShore::classify(const Point2& p) const {
  if (!region_.contains(p)) return Place::kOutside;
  return land_.isLand(p) ? Place::kLand : Place::kWater;
}

Point2 CoastlineShore::returnToWater(const Point2& p, double margin) const {
  // Across the nearest coast point and on into the water, trying wider margins where the coast is
  // ragged; the caller removes (and books) a cell that still ends on land.
  const Point2 coast = land_.nearestCoastPoint(p);
  const Point2 offset = coast - p;
  const Point2 direction = offset.norm() > 0.0 ? Point2(offset.normalized()) : Point2(1.0, 0.0);
  for (const double factor : {1.0, 2.0, 4.0, 8.0}) {
    const Point2 candidate = coast + factor * margin * direction;
    if (region_.contains(candidate) && !land_.isLand(candidate)) return candidate;
  }
  return p;
}

std::unique_ptr<Shore> makeShore(const Scene& scene, const MapProjection* projection) {
  if (scene.domain.type == "coastline") {
    if (projection == nullptr) throw SceneError("domain.type = \"coastline\" needs a projection");
    return std::make_unique<CoastlineShore>(scene.domain, *projection,
                                            scene.numerics.coast_spacing);
  }
  return std::make_unique<BoxShore>(scene.domain, scene.numerics.coast_spacing);
}

}  // namespace seaice
