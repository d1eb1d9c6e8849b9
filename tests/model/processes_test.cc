// The processes chosen by name that a model may leave out: smoothing (smoothing.h) and cell
// management (cell_management.h). Off means absent; on, each conserves what the paper says.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "seaice/model/numerics/neighbours.h"
#include "seaice/model/processes/cell_management.h"
#include "seaice/model/processes/smoothing.h"
#include "seaice/model/scene/scene.h"

namespace seaice {
namespace {

const char* kScene = R"(
[scene]
name = "processes"
[domain]
x_max_km = 800.0
y_max_km = 800.0
)";

Scene scene(const std::vector<std::string>& overrides = {}) {
  return parseScene(kScene, "processes", overrides);
}

TEST(Processes, OffIsAbsent) {
  EXPECT_EQ(makeSmoothing(scene({"numerics.smoothing_length_km=0"}), 1), nullptr);
  EXPECT_EQ(makeCellManagement(scene({"cells.management=\"none\""})), nullptr);
  ASSERT_NE(makeSmoothing(scene(), 1), nullptr);
  EXPECT_EQ(makeSmoothing(scene(), 1)->name(), "sph");
  ASSERT_NE(makeCellManagement(scene()), nullptr);
  EXPECT_EQ(makeCellManagement(scene())->name(), "full");
  EXPECT_EQ(cellManagementNames(), (std::vector<std::string>{"full", "none"}));
}

// Uniform fields are fixed points of the (normalised) SPH interpolation, and the renormalisation
// keeps the total ice volume to rounding, whatever the fields.
TEST(Processes, SmoothingKeepsUniformFieldsAndVolume) {
  IceCells cells;
  for (int j = 0; j < 6; ++j) {
    for (int i = 0; i < 6; ++i) {
      const double h = 1.0 + 0.1 * ((i * 7 + j * 3) % 5);  // m, uneven thickness
      cells.push_back(j * 6 + i, 50e3 + 100e3 * i, 50e3 + 100e3 * j, 0.1, -0.05, 1.0e10, h * 1.0e10,
                      0.9e10, 0.0, 0);
    }
  }
  const CoastCells coast;
  const NeighbourLists lists =
      NeighbourSearch(cells.x, cells.y).nearestLists(cells.x, cells.y, 12, 1);
  double before = 0.0;
  for (double v : cells.ice_volume) before += v;
  makeSmoothing(scene(), 1)->apply(cells, coast, lists, {}, SmoothedFields::kAll);
  double after = 0.0;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    EXPECT_NEAR(cells.u[i], 0.1, 1e-12);
    EXPECT_NEAR(cells.v[i], -0.05, 1e-12);
    EXPECT_NEAR(cells.compactness(i), 0.9, 1e-12);
    after += cells.ice_volume[i];
  }
  EXPECT_NEAR(after, before, 1e-12 * before);
}

// After a retessellation within the full step only the compactness is smoothed (model.cc): the
// velocities (in the solver's state then) and the ice volumes stay exactly as they were.
TEST(Processes, CompactnessSmoothingLeavesVelocityAndVolume) {
  IceCells cells;
  for (int j = 0; j < 6; ++j) {
    for (int i = 0; i < 6; ++i) {
      const double compactness = (i + j) % 2 == 0 ? 1.0 : 0.35;  // the wall row's alternation
      cells.push_back(j * 6 + i, 50e3 + 100e3 * i, 50e3 + 100e3 * j, 0.01 * i, -0.02 * j, 1.0e10,
                      (1.0 + 0.1 * i) * 1.0e10, compactness * 1.0e10, 0.0, 0);
    }
  }
  const IceCells before = cells;
  const CoastCells coast;
  const NeighbourLists lists =
      NeighbourSearch(cells.x, cells.y).nearestLists(cells.x, cells.y, 12, 1);
  makeSmoothing(scene(), 1)->apply(cells, coast, lists, {}, SmoothedFields::kCompactness);
  double spread = 0.0;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    EXPECT_EQ(cells.u[i], before.u[i]);
    EXPECT_EQ(cells.v[i], before.v[i]);
    EXPECT_EQ(cells.ice_volume[i], before.ice_volume[i]);
    EXPECT_LE(cells.ice_area[i], cells.area[i]);
    spread = std::max(spread, std::abs(cells.compactness(i) - 0.675));
  }
  EXPECT_LT(spread, 0.325 * 0.8);  // the 0.35 / 1 alternation is damped
}

// Two cells closer than the merge distance become one at their centre of mass, with their summed
// volume, area and momentum; a cell without ice is removed and booked.
TEST(Processes, CellManagementMergesAndRemoves) {
  const Scene s = scene({"physics.thermodynamics=\"none\""});
  IceCells cells;
  cells.push_back(0, 100e3, 100e3, 0.2, 0.0, 1.0e10, 2.0e10, 1.0e10, 0.0, 0);  // 2 m
  cells.push_back(1, 110e3, 100e3, 0.0, 0.1, 1.0e10, 1.0e10, 1.0e10, 0.0, 0);  // 1 m, 10 km off
  cells.push_back(2, 500e3, 500e3, 0.0, 0.0, 1.0e10, 0.0, 0.0, 0.0, 0);        // no ice
  cells.push_back(3, 700e3, 700e3, 0.0, 0.0, 1.0e10, 1.0e10, 1.0e10, 0.0, 0);  // alone
  const CoastCells coast;
  const BoxShore shore(s.domain, s.numerics.coast_spacing);
  std::int64_t next_id = 4;
  VolumeBudget budget;
  RunCounters counters;
  const CellManagementInputs in{s, coast, shore, nullptr, 1, 0.0};
  EXPECT_TRUE(makeCellManagement(s)->apply(in, cells, {next_id, budget, counters}));
  ASSERT_EQ(cells.size(), 2u);
  EXPECT_EQ(counters.cells_removed, 1);
  EXPECT_EQ(counters.cells_merged, 1);
  EXPECT_EQ(counters.cells_created, 0);
  EXPECT_EQ(budget.cells_removed, 0.0);
  // Cell 0 holds more ice: it keeps its id; mass weights 2/3 and 1/3 (no snow).
  EXPECT_EQ(cells.id[0], 0);
  EXPECT_NEAR(cells.x[0], (2.0 * 100e3 + 110e3) / 3.0, 1e-6);
  EXPECT_NEAR(cells.u[0], 2.0 * 0.2 / 3.0, 1e-15);
  EXPECT_NEAR(cells.v[0], 0.1 / 3.0, 1e-15);
  EXPECT_DOUBLE_EQ(cells.ice_volume[0], 3.0e10);
  EXPECT_DOUBLE_EQ(cells.area[0], 2.0e10);
  EXPECT_EQ(cells.id[1], 3);
}

}  // namespace
}  // namespace seaice
