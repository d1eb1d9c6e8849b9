// Cost of the numerical kit: neighbour lists (k = 20), Voronoi areas, kernel evaluations.
// Points are a jittered 100 km lattice (the model's initial layout after some drift).
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "seaice/model/numerics/kernel.h"
#include "seaice/model/numerics/neighbours.h"
#include "seaice/model/numerics/voronoi.h"

namespace seaice {
namespace {

constexpr double kSpacing = 100.0e3;  // m

std::vector<Point2> jitteredLattice(std::int64_t count) {
  const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(count))));
  std::mt19937_64 random(1);
  std::uniform_real_distribution<double> jitter(-0.25, 0.25);
  std::vector<Point2> points;
  for (int i = 0; i < side && static_cast<std::int64_t>(points.size()) < count; ++i) {
    for (int j = 0; j < side && static_cast<std::int64_t>(points.size()) < count; ++j) {
      points.emplace_back((i + jitter(random)) * kSpacing, (j + jitter(random)) * kSpacing);
    }
  }
  return points;
}

void BM_NeighbourListsK20(benchmark::State& state) {
  const std::vector<Point2> points = jitteredLattice(state.range(0));
  std::vector<double> x, y;
  for (const Point2& p : points) {
    x.push_back(p.x());
    y.push_back(p.y());
  }
  const int threads = static_cast<int>(state.range(1));
  for (auto _ : state) {
    const NeighbourSearch search(x, y);  // tree build included: the model rebuilds both daily
    NeighbourLists lists = search.nearestLists(x, y, 20, threads);
    benchmark::DoNotOptimize(lists.indices.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_NeighbourListsK20)
    ->ArgsProduct({{1000, 10000, 100000}, {1, 2}})
    ->ArgNames({"cells", "threads"})
    ->Unit(benchmark::kMillisecond);

void BM_VoronoiAreas(benchmark::State& state) {
  const std::vector<Point2> points = jitteredLattice(state.range(0));
  const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(state.range(0)))));
  const Polygon domain = Polygon::rectangle(-0.5 * kSpacing, -0.5 * kSpacing,
                                            (side - 0.5) * kSpacing, (side - 0.5) * kSpacing);
  for (auto _ : state) {
    std::vector<double> areas = voronoiCellAreas(points, domain);
    benchmark::DoNotOptimize(areas.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_VoronoiAreas)
    ->Arg(1000)
    ->Arg(10000)
    ->Arg(100000)
    ->ArgName("cells")
    ->Unit(benchmark::kMillisecond);

void BM_KernelEvaluate(benchmark::State& state) {
  const Kernel kernel(static_cast<KernelType>(state.range(0)), 150.0e3);
  state.SetLabel(kernel.name());
  // Squared distances of a typical 20-neighbour list: up to ~2.5 spacings.
  std::mt19937_64 random(2);
  std::uniform_real_distribution<double> distance(0.0, 2.5 * kSpacing);
  std::vector<double> r2(4096);
  for (double& value : r2) value = std::pow(distance(random), 2);
  for (auto _ : state) {
    double sum_w = 0.0, sum_g = 0.0;
    for (double value : r2) {
      double w, g;
      kernel.evaluate(value, w, g);
      sum_w += w;
      sum_g += g;
    }
    benchmark::DoNotOptimize(sum_w);
    benchmark::DoNotOptimize(sum_g);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(r2.size()));
}
BENCHMARK(BM_KernelEvaluate)
    ->Arg(static_cast<int>(KernelType::kGaussian))
    ->Arg(static_cast<int>(KernelType::kWendlandC2))
    ->Arg(static_cast<int>(KernelType::kCubicSpline))
    ->ArgName("kernel");

}  // namespace
}  // namespace seaice
