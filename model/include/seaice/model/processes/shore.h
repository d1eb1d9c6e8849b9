#pragma once
// Where the water ends: coastal cells, land, open boundaries and the tessellation domain.
//
// The paper represents the coast by fixed cells with thick ice every 25 km along the coastline. A
// Shore supplies those cells, tells whether a point is water, land or beyond an open boundary, and
// gives the convex polygon that bounds the Voronoi tessellation. Idealized scenes use BoxShore (a
// rectangle with wall or open sides and optional headlands); real scenes use the coastline.
#include <limits>
#include <memory>
#include <vector>

#include "seaice/model/geometry/coastline.h"
#include "seaice/model/geometry/geometry.h"
#include "seaice/model/geometry/land_cover.h"
#include "seaice/model/geometry/projection.h"
#include "seaice/model/scene/scene.h"

namespace seaice {

class Shore {
 public:
  enum class Place { kWater, kLand, kOutside };  // kOutside: beyond an open boundary

  virtual ~Shore() = default;
  virtual std::vector<Point2> coastalCellPositions() const = 0;  // m
  virtual Polygon tessellationDomain() const = 0;                // convex, m
  virtual Place classify(const Point2& p) const = 0;
  // The water point nearest to a land point, `margin` (m) away from the coast.
  virtual Point2 returnToWater(const Point2& p, double margin) const = 0;
  // Distance (m) from p to the nearest real coastline; +infinity for a shore without one (an
  // idealized box, whose walls are only its rows of coastal cells).
  virtual double distanceToCoastline(const Point2& /*p*/) const {
    return std::numeric_limits<double>::infinity();
  }
  // The land inside the tessellation domain, rasterised at a fifth of the coast spacing
  // (land_cover.h), for the Voronoi areas of ice cells tessellated without the coastal cells;
  // nullptr where the domain holds no land (a box without headlands: its walls are its edges).
  virtual const LandCover* landCover() const { return nullptr; }
};

// A rectangle whose sides are open boundaries or straight walls (coastal cells along the side),
// with optional triangular headlands on the south and north walls that narrow a channel.
class BoxShore final : public Shore {
 public:
  BoxShore(const DomainParameters& domain, double coast_spacing /* m */);
  std::vector<Point2> coastalCellPositions() const override;
  Polygon tessellationDomain() const override { return domain_.box(); }
  Place classify(const Point2& p) const override;
  Point2 returnToWater(const Point2& p, double margin) const override;
  const LandCover* landCover() const override { return land_cover_.get(); }

 private:
  bool inHeadland(const Point2& p) const;
  DomainParameters domain_;
  double coast_spacing_;  // m
  std::vector<Polygon> headlands_;
  std::unique_ptr<LandCover> land_cover_;  // the headlands; null without them
};

// The real coast (GSHHG, Debian's gmt-gshhg-low) in a map projection: coastal cells every
// `coast_spacing` along the coast north of `domain.min_latitude`, the GSHHG land mask, and the
// latitude circle as the open boundary (approximated by an inscribed 256-gon, which is also the
// convex tessellation domain). Bays and straits cut by the circle (Fram Strait side, Barents Sea,
// Bering Strait, Baffin Bay) are thus open boundaries.
class CoastlineShore final : public Shore {
 public:
  CoastlineShore(const DomainParameters& domain, const MapProjection& projection,
                 double coast_spacing /* m */);
  std::vector<Point2> coastalCellPositions() const override { return coast_; }
  Polygon tessellationDomain() const override { return region_; }
  Place classify(const Point2& p) const override;
  Point2 returnToWater(const Point2& p, double margin) const override;
  double distanceToCoastline(const Point2& p) const override { return land_.distanceToCoast(p); }
  const LandCover* landCover() const override { return &land_cover_; }
  const ProjectedLandMask& landMask() const { return land_; }

 private:
  ProjectedLandMask land_;
  Polygon region_;
  std::vector<Point2> coast_;
  LandCover land_cover_;
};

// The scene's shore; `projection` must be given for domain.type = "coastline".
std::unique_ptr<Shore> makeShore(const Scene& scene, const MapProjection* projection);

}  // namespace seaice
