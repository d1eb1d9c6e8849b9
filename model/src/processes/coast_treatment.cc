// The coastal treatments (coast_treatment.h): the walls as contacts, and the paper's repulsive
// coastal force.
#include "seaice/model/processes/coast_treatment.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "seaice/model/scene/named_choice.h"

namespace seaice {

namespace {

// The wall of each cell from the coastal cells in its list, weighted by 1/r^2: where they lie
// along a line (their weighted spread elongated), the normal to its direction (exact for a
// straight coast wherever the cell is), else (a corner) the weighted sum of the unit vectors toward
// them; the distance is the smallest projection of the vectors to them on that normal. A cell is in
// contact within `contact_fraction` of its local spacing.
class WallContact final : public CoastTreatment {
 public:
  explicit WallContact(double contact_fraction) : contact_fraction_(contact_fraction) {}
  std::string name() const override { return "wall-contact"; }
  void setParticles(const ParticleSet& particles) override {
    particles_ = particles;
    walls_.assign(particles.ice_count, Wall{});
    seen_.assign(particles.ice_count, 0);
  }
  void update(const double* y) override;
  Eigen::Vector2d force(std::size_t) const override { return Eigen::Vector2d::Zero(); }
  const Wall* wall(std::size_t i) const override { return seen_[i] ? &walls_[i] : nullptr; }
  bool hasWalls() const override { return true; }

 private:
  double contact_fraction_;  // 1, of the local spacing
  ParticleSet particles_;
  std::vector<Wall> walls_;  // per ice cell, from update
  std::vector<char> seen_;   // per ice cell: walls_[i] is a wall it sees
};

void WallContact::update(const double* y) {
  const ParticleSet& p = particles_;
  std::fill(seen_.begin(), seen_.end(), 0);
  for (std::size_t i = 0; i < p.ice_count; ++i) {
    if (!p.has_coast[i]) continue;
    const double x = y[4 * i], yy = y[4 * i + 1];
    // The coastal cells of the list, weighted by 1/r^2: their weighted mean and the direction of
    // their weighted spread (the wall's tangent where they lie on a line).
    double sw = 0.0, mx = 0.0, my = 0.0, sx = 0.0, sy = 0.0;  // weights (1/m^2), first moments
    for (const std::int32_t k : p.neighbours->of(i)) {
      if (!p.isCoastal(k)) continue;
      const double ex = p.x[k] - x, ey = p.y[k] - yy;
      const double r2 = ex * ex + ey * ey;
      if (!(r2 > 0.0)) continue;
      const double w = 1.0 / r2;
      sw += w;
      mx += w * ex;
      my += w * ey;
      sx += w * ex / std::sqrt(r2);
      sy += w * ey / std::sqrt(r2);
    }
    if (!(sw > 0.0)) continue;
    mx /= sw;
    my /= sw;
    double cxx = 0.0, cxy = 0.0, cyy = 0.0;  // m^2, weighted covariance about the mean
    for (const std::int32_t k : p.neighbours->of(i)) {
      if (!p.isCoastal(k)) continue;
      const double ex = p.x[k] - x, ey = p.y[k] - yy;
      const double r2 = ex * ex + ey * ey;
      if (!(r2 > 0.0)) continue;
      const double w = 1.0 / r2 / sw;
      cxx += w * (ex - mx) * (ex - mx);
      cxy += w * (ex - mx) * (ey - my);
      cyy += w * (ey - my) * (ey - my);
    }
    const double half_difference = 0.5 * (cxx - cyy);
    const double radius = std::hypot(half_difference, cxy);
    const double mean_spread = 0.5 * (cxx + cyy);
    double nx, ny;
    if (radius > 0.5 * mean_spread && mean_spread > 0.0) {
      // Elongated (smallest eigenvalue below a third of the largest): a coast line, whose normal
      // is exact for a straight coast wherever the cell is along it, turned toward the coast.
      const double angle = 0.5 * std::atan2(cxy, half_difference);  // rad, of the tangent
      nx = -std::sin(angle);
      ny = std::cos(angle);
      if (nx * mx + ny * my < 0.0) {
        nx = -nx;
        ny = -ny;
      }
    } else {
      // A corner or a single coastal cell: the weighted sum of the unit vectors toward them.
      const double norm = std::hypot(sx, sy);
      if (!(norm > 0.0)) continue;
      nx = sx / norm;
      ny = sy / norm;
    }
    double distance = std::numeric_limits<double>::infinity();  // m
    for (const std::int32_t k : p.neighbours->of(i)) {
      if (!p.isCoastal(k)) continue;
      const double along = (p.x[k] - x) * nx + (p.y[k] - yy) * ny;
      if (along > 0.0) distance = std::min(distance, along);
    }
    if (!std::isfinite(distance)) continue;
    seen_[i] = 1;
    walls_[i].normal = {nx, ny};
    walls_[i].gap = distance - contact_fraction_ * p.spacing[i];
  }
}

// Paper: a repulsive force from the nearest coastal cell among the neighbours, of magnitude
// F_coast exp(-r / L_coast), directed away from it.
class CoastalForce final : public CoastTreatment {
 public:
  CoastalForce(double magnitude, double length) : magnitude_(magnitude), length_(length) {}
  std::string name() const override { return "coastal-force"; }
  void setParticles(const ParticleSet& particles) override {
    particles_ = particles;
    fx_.assign(particles.ice_count, 0.0);
    fy_.assign(particles.ice_count, 0.0);
  }
  void update(const double* y) override;
  Eigen::Vector2d force(std::size_t i) const override { return {fx_[i], fy_[i]}; }
  const Wall* wall(std::size_t) const override { return nullptr; }
  bool hasWalls() const override { return false; }

 private:
  double magnitude_;  // N/m^2, F_coast
  double length_;     // m, L_coast
  ParticleSet particles_;
  std::vector<double> fx_, fy_;  // N/m^2, per ice cell, from update
};

void CoastalForce::update(const double* y) {
  const ParticleSet& p = particles_;
  for (std::size_t i = 0; i < p.ice_count; ++i) {
    fx_[i] = fy_[i] = 0.0;
    if (!p.has_coast[i]) continue;
    const double x = y[4 * i], yy = y[4 * i + 1];
    double best = std::numeric_limits<double>::infinity();
    std::int32_t nearest = -1;
    for (const std::int32_t k : p.neighbours->of(i)) {
      if (!p.isCoastal(k)) continue;
      const double r2 = (p.x[k] - x) * (p.x[k] - x) + (p.y[k] - yy) * (p.y[k] - yy);
      if (r2 < best) {
        best = r2;
        nearest = k;
      }
    }
    if (nearest < 0 || !(best > 0.0)) continue;
    const double r = std::sqrt(best);
    const double f = magnitude_ * std::exp(-r / length_);
    fx_[i] = f * (x - p.x[nearest]) / r;
    fy_[i] = f * (yy - p.y[nearest]) / r;
  }
}

using CoastTreatmentMaker = std::unique_ptr<CoastTreatment> (*)(const Scene&);

// The one list of coastal treatments: name and how to build it (nullptr: nothing to do).
constexpr NamedChoice<CoastTreatmentMaker> kCoastTreatments[] = {
    {"wall-contact",
     [](const Scene& s) -> std::unique_ptr<CoastTreatment> {
       if (!(s.numerics.wall_contact_fraction > 0.0)) return nullptr;
       return std::make_unique<WallContact>(s.numerics.wall_contact_fraction);
     }},
    {"coastal-force",
     [](const Scene& s) -> std::unique_ptr<CoastTreatment> {
       if (!(s.physics.coastal_force > 0.0)) return nullptr;
       return std::make_unique<CoastalForce>(s.physics.coastal_force,
                                             s.physics.coastal_force_length);
     }},
};

}  // namespace

std::vector<std::string> coastTreatmentNames() { return choiceNames(kCoastTreatments); }

std::unique_ptr<CoastTreatment> makeCoastTreatment(const Scene& s) {
  if (const auto* make = findChoice(kCoastTreatments, s.physics.coast_treatment)) return (*make)(s);
  throw SceneError("physics.coast_treatment = \"" + s.physics.coast_treatment +
                   "\" is not a coastal treatment (" + choiceList(kCoastTreatments) + ")");
}

}  // namespace seaice
