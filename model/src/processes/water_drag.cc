// The water-drag laws (water_drag.h).
#include "seaice/model/processes/water_drag.h"

#include <cmath>

#include "seaice/model/scene/named_choice.h"

namespace seaice {

WaterDrag::WaterDrag(double turning_angle)
    : turning_(std::cos(turning_angle), std::sin(turning_angle)) {}

Eigen::Vector2d WaterDrag::stress(const Eigen::Vector2d& current, const Eigen::Vector2d& velocity,
                                  double compactness) const {
  const Eigen::Vector2d relative = current - velocity;  // m/s
  const double c = factor(relative.x(), relative.y(), compactness);
  return {c * (turning_.x() * relative.x() - turning_.y() * relative.y()),
          c * (turning_.x() * relative.y() + turning_.y() * relative.x())};
}

namespace {

// Paper eq. 1: the drag grows with the square of the relative speed (an ocean boundary layer of
// fixed roughness, McPhee 1975).
class QuadraticWaterDrag final : public WaterDrag {
 public:
  explicit QuadraticWaterDrag(const PhysicsParameters& p)
      : WaterDrag(p.water_turning_angle),
        density_times_coefficient_(p.water_density * p.water_drag_coefficient),
        scaled_by_compactness_(p.stresses_scaled_by_compactness) {}
  std::string name() const override { return "quadratic"; }
  double factor(double relative_u, double relative_v, double compactness) const override {
    return density_times_coefficient_ *
           std::sqrt(relative_u * relative_u + relative_v * relative_v) *
           (scaled_by_compactness_ ? compactness : 1.0);
  }

 private:
  double density_times_coefficient_;  // kg/m^3, rho_w C_w
  bool scaled_by_compactness_;
};

using WaterDragMaker = std::unique_ptr<WaterDrag> (*)(const PhysicsParameters&);

// The one list of water-drag laws: name and how to build it.
constexpr NamedChoice<WaterDragMaker> kWaterDrags[] = {
    {"quadratic",
     [](const PhysicsParameters& p) -> std::unique_ptr<WaterDrag> {
       return std::make_unique<QuadraticWaterDrag>(p);
     }},
    {"none", [](const PhysicsParameters&) -> std::unique_ptr<WaterDrag> { return nullptr; }},
};

}  // namespace

std::vector<std::string> waterDragNames() { return choiceNames(kWaterDrags); }

std::unique_ptr<WaterDrag> makeWaterDrag(const PhysicsParameters& p) {
  if (const auto* make = findChoice(kWaterDrags, p.water_drag)) return (*make)(p);
  throw SceneError("physics.water_drag = \"" + p.water_drag + "\" is not a water-drag law (" +
                   choiceList(kWaterDrags) + ")");
}

}  // namespace seaice
