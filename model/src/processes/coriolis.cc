#include "seaice/model/processes/coriolis.h"

#include <cmath>

#include "seaice/model/scene/named_choice.h"

namespace seaice {

namespace {

class ConstantCoriolis final : public Coriolis {
 public:
  explicit ConstantCoriolis(double f) : f_(f) {}
  std::string name() const override { return "constant"; }
  std::vector<double> atCells(const IceCells& cells) const override {
    return std::vector<double>(cells.size(), f_);
  }

 private:
  double f_;  // 1/s
};

class LatitudeCoriolis final : public Coriolis {
 public:
  explicit LatitudeCoriolis(const MapProjection& projection) : projection_(projection) {}
  std::string name() const override { return "latitude"; }
  std::vector<double> atCells(const IceCells& cells) const override {
    std::vector<double> f(cells.size());
    for (std::size_t i = 0; i < cells.size(); ++i) {
      f[i] =
          MapProjection::coriolisParameter(projection_.inverse({cells.x[i], cells.y[i]}).lat_deg);
    }
    return f;
  }

 private:
  const MapProjection& projection_;
};

using CoriolisMaker = std::unique_ptr<Coriolis> (*)(const PhysicsParameters&, const MapProjection*);

// The one list of Coriolis models: name and how to build it.
constexpr NamedChoice<CoriolisMaker> kCoriolisModels[] = {
    {"constant",
     [](const PhysicsParameters& p, const MapProjection*) -> std::unique_ptr<Coriolis> {
       const double f = p.coriolis_parameter > 0.0 ? p.coriolis_parameter
                                                   : 2.0 * MapProjection::kEarthRotationRate *
                                                         std::sin(p.coriolis_latitude);
       return std::make_unique<ConstantCoriolis>(f);
     }},
    {"latitude",
     [](const PhysicsParameters&, const MapProjection* projection) -> std::unique_ptr<Coriolis> {
       if (projection == nullptr) {
         throw SceneError("physics.coriolis = \"latitude\" needs a map-projected domain");
       }
       return std::make_unique<LatitudeCoriolis>(*projection);
     }},
};

}  // namespace

std::vector<std::string> coriolisNames() { return choiceNames(kCoriolisModels); }

std::unique_ptr<Coriolis> makeCoriolis(const PhysicsParameters& p,
                                       const MapProjection* projection) {
  if (const auto* make = findChoice(kCoriolisModels, p.coriolis)) return (*make)(p, projection);
  throw SceneError("physics.coriolis = \"" + p.coriolis + "\" is not a Coriolis model");
}

}  // namespace seaice
