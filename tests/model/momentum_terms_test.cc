// The terms of the momentum equation as processes (dynamics.h): each chosen by name in the scene,
// absent when off, and each against its closed form on a hand-built particle set.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "seaice/model/processes/coast_treatment.h"
#include "seaice/model/processes/free_edge.h"
#include "seaice/model/processes/stress_divergence.h"
#include "seaice/model/processes/water_drag.h"
#include "seaice/model/scene/scene.h"

namespace seaice {
namespace {

const char* kScene = R"(
[scene]
name = "terms"
[domain]
x_max_km = 800.0
y_max_km = 800.0
)";

Scene scene(const std::vector<std::string>& overrides = {}) {
  return parseScene(kScene, "terms", overrides);
}

// One ice cell at (x0, y0) and a straight coast of coastal cells along y = 0, 10 km apart from
// x = -50 to 50 km, all in the ice cell's list.
struct CoastFixture {
  std::vector<double> x, y, area, spacing{25.0e3};
  std::vector<char> has_coast{1};
  NeighbourLists lists;
  CoastFixture(double x0, double y0) {
    x.push_back(x0);
    y.push_back(y0);
    lists.offsets = {0};
    for (int k = -5; k <= 5; ++k) {
      x.push_back(10.0e3 * k);
      y.push_back(0.0);
      lists.indices.push_back(static_cast<std::int32_t>(x.size() - 1));
    }
    lists.offsets.push_back(static_cast<std::int32_t>(lists.indices.size()));
    area.assign(x.size(), 1.0e8);
  }
  ParticleSet particles() const { return {1, x, y, area, &lists, has_coast, spacing}; }
  std::vector<double> state() const { return {x[0], y[0], 0.0, 0.0}; }
};

TEST(MomentumTerms, EachTermIsChosenByNameAndAbsentWhenOff) {
  EXPECT_EQ(coastTreatmentNames(), (std::vector<std::string>{"wall-contact", "coastal-force"}));
  EXPECT_EQ(waterDragNames(), (std::vector<std::string>{"quadratic", "none"}));
  EXPECT_EQ(stressDivergenceNames(), (std::vector<std::string>{"centred", "energy-consistent"}));
  EXPECT_EQ(makeCoastTreatment(scene())->name(), "wall-contact");
  EXPECT_EQ(makeCoastTreatment(scene({"physics.coast_treatment=coastal-force"}))->name(),
            "coastal-force");
  // Nothing to do: absent, not a term that adds zero.
  EXPECT_EQ(makeWaterDrag(scene({"physics.water_drag=none"}).physics), nullptr);
  Scene no_contact = scene();  // below the scene key's range, as a program may set it
  no_contact.numerics.wall_contact_fraction = 0.0;
  EXPECT_EQ(makeCoastTreatment(no_contact), nullptr);
  EXPECT_EQ(makeCoastTreatment(scene(
                {"physics.coast_treatment=coastal-force", "physics.coastal_force_n_per_m2=0"})),
            nullptr);
  // Unknown names are refused by the scene parser (the schema reads the factories' tables).
  EXPECT_THROW(scene({"physics.coast_treatment=sticky"}), SceneError);
  EXPECT_THROW(scene({"physics.water_drag=linear"}), SceneError);
  EXPECT_THROW(scene({"numerics.stress_divergence=upwind"}), SceneError);
  Scene unknown = scene();
  unknown.physics.water_drag = "linear";
  EXPECT_THROW(makeWaterDrag(unknown.physics), SceneError);
  EXPECT_THROW(makeStressDivergence("upwind", unknown.physics), SceneError);
}

// A straight coast: the wall's normal points into the land exactly, wherever the cell is along it,
// and the gap is the distance less the contact band (fraction x spacing).
TEST(MomentumTerms, WallContactFindsAStraightCoastExactly) {
  for (const double x0 : {0.0, 3.0e3, -7.5e3}) {
    CoastFixture f(x0, 12.0e3);
    auto wall = makeCoastTreatment(scene({"numerics.wall_contact_fraction=0.25"}));
    wall->setParticles(f.particles());
    const std::vector<double> y = f.state();
    wall->update(y.data());
    const Wall* w = wall->wall(0);
    ASSERT_NE(w, nullptr);
    EXPECT_NEAR(w->normal.x(), 0.0, 1e-12);
    EXPECT_NEAR(w->normal.y(), -1.0, 1e-12);
    EXPECT_NEAR(w->gap, 12.0e3 - 0.25 * 25.0e3, 1e-6);  // m
    EXPECT_FALSE(w->touched());
    EXPECT_EQ(wall->force(0), Eigen::Vector2d::Zero());
    EXPECT_TRUE(wall->hasWalls());
    // Closer than the band: in contact.
    std::vector<double> near = {x0, 5.0e3, 0.0, 0.0};
    wall->update(near.data());
    ASSERT_NE(wall->wall(0), nullptr);
    EXPECT_TRUE(wall->wall(0)->touched());
  }
  // A cell without coastal cells in its list sees no wall.
  CoastFixture f(0.0, 12.0e3);
  f.has_coast = {0};
  auto wall = makeCoastTreatment(scene());
  wall->setParticles(f.particles());
  const std::vector<double> y = f.state();
  wall->update(y.data());
  EXPECT_EQ(wall->wall(0), nullptr);
}

// The paper's coastal force: F_coast exp(-r / L_coast) away from the nearest coastal cell.
TEST(MomentumTerms, CoastalForceIsThePapersRepulsion) {
  CoastFixture f(3.0e3, 4.0e3);  // nearest coastal cell (0, 0) at r = 5 km
  auto coast = makeCoastTreatment(
      scene({"physics.coast_treatment=coastal-force", "physics.coastal_force_n_per_m2=0.2",
             "physics.coastal_force_length_km=10"}));
  coast->setParticles(f.particles());
  const std::vector<double> y = f.state();
  coast->update(y.data());
  const double magnitude = 0.2 * std::exp(-0.5);  // N/m^2
  EXPECT_NEAR(coast->force(0).x(), magnitude * 0.6, 1e-15);
  EXPECT_NEAR(coast->force(0).y(), magnitude * 0.8, 1e-15);
  EXPECT_EQ(coast->wall(0), nullptr);
  EXPECT_FALSE(coast->hasWalls());
}

// Quadratic drag (paper eq. 1): |tau_w| = rho_w C_w |U_w - u|^2, turned by beta to the left of
// the relative velocity (northern hemisphere), x A with stresses scaled by compactness.
TEST(MomentumTerms, QuadraticWaterDragByHand) {
  Scene s = scene({"physics.water_drag_coefficient=0.005", "physics.water_turning_angle_deg=30"});
  const auto drag = makeWaterDrag(s.physics);
  const double rho_w = s.physics.water_density;  // kg/m^3
  const Eigen::Vector2d tau = drag->stress({0.3, 0.0}, {0.1, 0.0}, 1.0);
  EXPECT_NEAR(tau.norm(), rho_w * 0.005 * 0.04, 1e-12);
  EXPECT_NEAR(std::atan2(tau.y(), tau.x()), std::numbers::pi / 6.0, 1e-12);
  EXPECT_NEAR(drag->factor(0.3, 0.4, 1.0), rho_w * 0.005 * 0.5, 1e-12);
  s.physics.stresses_scaled_by_compactness = true;
  EXPECT_NEAR(makeWaterDrag(s.physics)->factor(0.3, 0.4, 0.5), 0.5 * rho_w * 0.005 * 0.5, 1e-12);
}

// The free edge pushes a cell out across its open-water face by P/2 S / a.
TEST(MomentumTerms, FreeEdgePushesOutAcrossTheOpenFace) {
  FreeEdge edge;
  EXPECT_EQ(edge.force(0, 1.0e4, 1.0e8), Eigen::Vector2d::Zero());  // no faces yet
  const std::vector<Point2> faces = {{0.0, 0.0}, {3.0e3, -4.0e3}};
  edge.setOpenWaterFaces(faces, 2);
  EXPECT_EQ(edge.force(0, 1.0e4, 1.0e8), Eigen::Vector2d::Zero());  // cell 0 has no open face
  const Eigen::Vector2d f = edge.force(1, 1.0e4, 1.0e8);            // N/m^2
  EXPECT_DOUBLE_EQ(f.x(), 0.5 * 1.0e4 * 3.0e3 / 1.0e8);
  EXPECT_DOUBLE_EQ(f.y(), -0.5 * 1.0e4 * 4.0e3 / 1.0e8);
  EXPECT_THROW(edge.setOpenWaterFaces(faces, 3), std::invalid_argument);
  edge.clear();
  EXPECT_EQ(edge.force(1, 1.0e4, 1.0e8), Eigen::Vector2d::Zero());
}

// Centred differences are exact for a stress field linear in x and y; the energy-consistent form
// gathers (the solvers order their loops by it) and leaves the pressure out of the gathered part
// unless the replacement pressure makes the whole stress dissipative.
TEST(MomentumTerms, StressDivergenceForms) {
  const double d = 5.0e3;  // m
  // sigma_xx = a x, sigma_yy = b y, sigma_xy = c x + e y: div = (a + e, c + b).
  const double a = 2.0e-4, b = -1.0e-4, c = 3.0e-4, e = 0.5e-4;  // N/m^2
  auto at = [&](double x, double y) { return StressTensor{a * x, b * y, c * x + e * y}; };
  const StressTensor s[4] = {at(d, 0), at(-d, 0), at(0, d), at(0, -d)};
  const Eigen::Vector2d div = centredStressDivergence(s, d);
  EXPECT_NEAR(div.x(), a + e, 1e-18);
  EXPECT_NEAR(div.y(), c + b, 1e-18);

  PhysicsParameters physics;
  const auto centred = makeStressDivergence("centred", physics);
  StressPointOperator op;
  op.offset = {d};
  op.strength = {1.0e4, 1.0e4, 1.0e4, 1.0e4};
  EXPECT_FALSE(centred->gathers());
  EXPECT_EQ(centred->force(op, s, 0), div);
  const auto consistent = makeStressDivergence("energy-consistent", physics);
  EXPECT_TRUE(consistent->gathers());
  StressTensor parts[4];
  consistent->cellParts(op, 0, s, parts);
  EXPECT_DOUBLE_EQ(parts[0].xx, s[0].xx + 0.5e4);
  EXPECT_DOUBLE_EQ(parts[3].yy, s[3].yy + 0.5e4);
  EXPECT_DOUBLE_EQ(parts[0].xy, s[0].xy);
  physics.replacement_pressure = true;
  makeStressDivergence("energy-consistent", physics)->cellParts(op, 0, s, parts);
  EXPECT_DOUBLE_EQ(parts[0].xx, s[0].xx);
  centred->cellParts(op, 0, s, parts);
  EXPECT_DOUBLE_EQ(parts[2].xy, s[2].xy);
  // The stability factors calibrated from each form's spectrum (viscous_modes_test.cc).
  EXPECT_DOUBLE_EQ(calibratedStabilityFactor("centred"), 0.49);
  EXPECT_DOUBLE_EQ(calibratedStabilityFactor("energy-consistent"), 0.44);
}

}  // namespace
}  // namespace seaice
