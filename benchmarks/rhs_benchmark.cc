// Cost of the momentum right-hand side (dynamics.h): one evaluate() at 1k, 10k and 100k cells on
// 1 and 2 threads, divergence() and one full Model::step() at 10k cells.
//
// The state is what the model itself builds: a square box of side sqrt(N) x 100 km with walls on
// the west and south sides (coastal cells every 25 km), viscous-plastic rheology, uniform wind
// 10 m/s east, current 0.05 m/s north, cells on the 100 km lattice with Voronoi areas, jittered by
// +-20 km and given random velocities (sd 0.1 m/s, fixed seed), neighbour lists k = N_neibs + 1 =
// 21 built as Model does. items_per_second counts cell x stress-point x neighbour interactions (N x
// 4 x 21 per evaluation), the quantity of the >= 5e7 per core target (docs/performance.md).
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "seaice/model/engine/model.h"
#include "seaice/model/geometry/projection.h"
#include "seaice/model/inputs/forcing.h"
#include "seaice/model/numerics/neighbours.h"
#include "seaice/model/processes/dynamics.h"
#include "seaice/model/processes/rheology.h"
#include "seaice/model/scene/scene.h"

namespace seaice {
namespace {

constexpr double kEarthRotation = MapProjection::kEarthRotationRate;  // 1/s, the model's

std::string sceneText(std::int64_t cells, const std::string& rheology) {
  const int side = static_cast<int>(std::lround(std::sqrt(static_cast<double>(cells))));
  const std::string extent = std::to_string(side * 100.0);  // km
  return R"(
[scene]
name = "rhs-benchmark"
[physics]
rheology = ")" +
         rheology + R"("
thermodynamics = "none"
[numerics]
initial_spacing_km = 100.0
[forcing.wind]
type = "uniform"
u_m_per_s = 10.0
[forcing.current]
type = "uniform"
v_m_per_s = 0.05
[domain]
x_min_km = 0.0
x_max_km = )" +
         extent + R"(
y_min_km = 0.0
y_max_km = )" +
         extent + R"(
west = "wall"
south = "wall"
)";
}

// One prepared right-hand side: the scene's processes, the model's cells and coast, the lists.
struct Setup {
  Scene scene;
  IceCells cells;
  CoastCells coast;
  NeighbourLists lists;
  std::unique_ptr<Rheology> rheology;
  std::unique_ptr<VectorField> wind, current;
  std::unique_ptr<MomentumEquation> equation;
  std::vector<double> y;
};

Setup& setupFor(std::int64_t cells) {
  static std::map<std::int64_t, std::unique_ptr<Setup>> cache;
  auto& slot = cache[cells];
  if (slot) return *slot;
  slot = std::make_unique<Setup>();
  Setup& s = *slot;
  s.scene = parseScene(sceneText(cells, "viscous-plastic"), "rhs_benchmark");
  {
    const Model model(s.scene);
    s.cells = model.cells();
    s.coast = model.coast();
  }
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> jitter(-20.0e3, 20.0e3);  // m
  std::normal_distribution<double> speed(0.0, 0.1);                // m/s
  for (std::size_t i = 0; i < s.cells.size(); ++i) {
    s.cells.x[i] += jitter(random);
    s.cells.y[i] += jitter(random);
    s.cells.u[i] = speed(random);
    s.cells.v[i] = speed(random);
  }
  std::vector<double> x(s.cells.x), y(s.cells.y);
  x.insert(x.end(), s.coast.x.begin(), s.coast.x.end());
  y.insert(y.end(), s.coast.y.begin(), s.coast.y.end());
  const NeighbourSearch search(x, y);
  s.lists = search.nearestLists(s.cells.x, s.cells.y, s.scene.numerics.neighbours + 1);
  s.rheology = makeRheology(s.scene.physics);
  s.wind = makeWindField(s.scene);
  s.current = makeCurrentField(s.scene);
  s.equation = std::make_unique<MomentumEquation>(s.scene, *s.rheology, *s.wind, *s.current);
  const double f = 2.0 * kEarthRotation * std::sin(s.scene.physics.coriolis_latitude);  // 1/s
  s.equation->setCells(s.cells, s.coast, s.lists, std::vector<double>(s.cells.size(), f));
  s.y.resize(4 * s.cells.size());
  for (std::size_t i = 0; i < s.cells.size(); ++i) {
    s.y[4 * i] = s.cells.x[i];
    s.y[4 * i + 1] = s.cells.y[i];
    s.y[4 * i + 2] = s.cells.u[i];
    s.y[4 * i + 3] = s.cells.v[i];
  }
  return s;
}

void reportInteractions(benchmark::State& state, const Setup& s) {
  const double interactions = 4.0 * static_cast<double>(s.lists.indices.size());
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * interactions));
  state.counters["cells"] = static_cast<double>(s.cells.size());
  state.counters["coast"] = static_cast<double>(s.coast.size());
  // Seconds per cell per evaluation (the N^1.1 scaling target compares these across N).
  state.counters["s_per_cell"] = benchmark::Counter(
      static_cast<double>(s.cells.size()),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_RhsEvaluate(benchmark::State& state) {
  Setup& s = setupFor(state.range(0));
  s.equation->setThreadCount(static_cast<int>(state.range(1)));
  std::vector<double> dydt(s.y.size());
  for (auto _ : state) {
    s.equation->evaluate(0.0, s.y.data(), dydt.data());
    benchmark::DoNotOptimize(dydt.data());
    benchmark::ClobberMemory();
  }
  reportInteractions(state, s);
}
BENCHMARK(BM_RhsEvaluate)
    ->ArgsProduct({{1000, 10000, 100000}, {1, 2}})
    ->ArgNames({"cells", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_Divergence(benchmark::State& state) {
  Setup& s = setupFor(state.range(0));
  s.equation->setThreadCount(static_cast<int>(state.range(1)));
  std::vector<double> div(s.cells.size());
  for (auto _ : state) {
    s.equation->divergence(s.y.data(), div);
    benchmark::DoNotOptimize(div.data());
    benchmark::ClobberMemory();
  }
  // One kernel sum per neighbour (no stress points).
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * s.lists.indices.size()));
}
BENCHMARK(BM_Divergence)
    ->ArgsProduct({{10000}, {1, 2}})
    ->ArgNames({"cells", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// One full step (0.5 day) of the model: neighbour lists, the stress solver (explicit: the adaptive
// RKF45 at the paper's tolerances; mevp: the converged default, 2 h outer steps with subcycles in
// blocks until the residual targets are met), boundaries, Voronoi,
// smoothing, cell management. The model starts at rest under the wind, so the first step is the
// spin-up; the counters report its substeps (outer steps), RHS evaluations and subcycles.
void BM_ModelFullStep(benchmark::State& state) {
  const Scene scene = parseScene(
      sceneText(state.range(0), state.range(2) ? "viscous-plastic" : "none"), "rhs_benchmark",
      {std::string("numerics.stress_solver=") + (state.range(3) ? "mevp" : "explicit")});
  Model model(scene, ModelOptions{static_cast<int>(state.range(1))});
  RunCounters before = model.counters();
  for (auto _ : state) {
    model.step();
  }
  const RunCounters& after = model.counters();
  const double steps = static_cast<double>(state.iterations());
  state.counters["substeps"] =
      static_cast<double>(after.substeps_accepted - before.substeps_accepted) / steps;
  state.counters["rhs"] =
      static_cast<double>(after.rhs_evaluations - before.rhs_evaluations) / steps;
  state.counters["subcycles"] =
      static_cast<double>(after.mevp_subcycles - before.mevp_subcycles) / steps;
  state.counters["cells"] = static_cast<double>(model.cells().size());
}
BENCHMARK(BM_ModelFullStep)
    ->Args({10000, 2, 0, 0})
    ->Args({10000, 2, 1, 0})
    ->ArgsProduct({{1024, 10000, 99856}, {1, 2}, {1}, {1}})
    ->ArgNames({"cells", "threads", "vp", "mevp"})
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();

}  // namespace
}  // namespace seaice
