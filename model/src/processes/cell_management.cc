#include "seaice/model/processes/cell_management.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <tuple>
#include <utility>

#include "seaice/model/numerics/lattice.h"
#include "seaice/model/numerics/neighbours.h"
#include "seaice/model/scene/named_choice.h"

namespace seaice {

bool FullCellManagement::Options::IsValid(std::string* error) const {
  std::string problem;
  if (!(removal_thickness >= 0.0)) problem = "removal thickness must not be negative";
  if (!(merge_distance_fraction >= 0.0)) problem = "merge distance fraction must not be negative";
  if (!(creation_distance_fraction >= 0.0))
    problem = "creation distance fraction must not be negative";
  if (!(initial_spacing > 0.0)) problem = "initial spacing must be positive";
  if (!(ice_density > 0.0) || !(snow_density >= 0.0)) problem = "densities must be positive";
  if (!problem.empty() && error != nullptr) *error = "FullCellManagement: " + problem;
  return problem.empty();
}

FullCellManagement::FullCellManagement(Options options) : options_(std::move(options)) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument(error);
}

bool FullCellManagement::apply(const CellManagementInputs& in, IceCells& cells,
                               CellManagementOutputs out) const {
  const std::size_t n0 = cells.size();
  removeEmpty(cells, out);
  const long long merged = mergeClose(in.scene, cells);
  out.counters.cells_merged += merged;
  createInOpenWater(in, cells, out);
  return merged > 0 || cells.size() != n0;
}

// 1. Removal of cells that hold (almost) no ice.
void FullCellManagement::removeEmpty(IceCells& cells, CellManagementOutputs& out) const {
  std::vector<char> remove(cells.size(), 0);
  bool any = false;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (cells.thickness(i) < options_.removal_thickness || cells.ice_area[i] <= 0.0) {
      remove[i] = 1;
      any = true;
      out.budget.cells_removed -= cells.ice_volume[i];
      ++out.counters.cells_removed;
    }
  }
  if (any) cells.eraseIf(remove);
}

// 2. Merging of cells closer than the merge distance, conserving volume, ice area and momentum;
// the merged cell sits at the pair's centre of mass. Pairs are taken closest first (ties by
// index), each cell merging at most once per full step, so the result is deterministic.
long long FullCellManagement::mergeClose(const Scene& scene, IceCells& cells) const {
  const double merge_distance = options_.merge_distance_fraction * options_.initial_spacing;
  if (!(merge_distance > 0.0) || cells.size() <= 1) return 0;
  NeighbourSearch search(cells.x, cells.y);
  struct Pair {
    double d2;
    std::size_t i, j;
  };
  std::vector<Pair> pairs;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    for (const std::int32_t j : search.withinRadius(cells.x[i], cells.y[i], merge_distance)) {
      if (static_cast<std::size_t>(j) <= i) continue;
      const double dx = cells.x[j] - cells.x[i], dy = cells.y[j] - cells.y[i];
      // In refinement regions the merge distance scales with the local spacing.
      const double local =
          options_.merge_distance_fraction * std::min(scene.localSpacing({cells.x[i], cells.y[i]}),
                                                      scene.localSpacing({cells.x[j], cells.y[j]}));
      if (dx * dx + dy * dy > local * local) continue;
      pairs.push_back({dx * dx + dy * dy, i, static_cast<std::size_t>(j)});
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) {
    return std::tie(a.d2, a.i, a.j) < std::tie(b.d2, b.i, b.j);
  });
  std::vector<char> used(cells.size(), 0), gone(cells.size(), 0);
  long long merged = 0;
  const double rho_i = options_.ice_density, rho_s = options_.snow_density;
  for (const auto& pr : pairs) {
    if (used[pr.i] || used[pr.j]) continue;
    used[pr.i] = used[pr.j] = 1;
    // Keep the cell with more ice (its id and tracer), absorb the other.
    std::size_t keep = pr.i, drop = pr.j;
    if (cells.ice_volume[drop] > cells.ice_volume[keep]) std::swap(keep, drop);
    const double mk = rho_i * cells.ice_volume[keep] + rho_s * cells.snow_volume[keep];
    const double md = rho_i * cells.ice_volume[drop] + rho_s * cells.snow_volume[drop];
    const double wk = (mk + md) > 0.0 ? mk / (mk + md) : 0.5, wd = 1.0 - wk;  // mass weights
    cells.x[keep] = wk * cells.x[keep] + wd * cells.x[drop];
    cells.y[keep] = wk * cells.y[keep] + wd * cells.y[drop];
    cells.u[keep] = wk * cells.u[keep] + wd * cells.u[drop];
    cells.v[keep] = wk * cells.v[keep] + wd * cells.v[drop];
    cells.area[keep] += cells.area[drop];
    cells.ice_volume[keep] += cells.ice_volume[drop];
    cells.ice_area[keep] += cells.ice_area[drop];
    cells.snow_volume[keep] += cells.snow_volume[drop];
    gone[drop] = 1;
    ++merged;
  }
  if (merged > 0) cells.eraseIf(gone);
  return merged;
}

// 3. Creation in open water that freezes: a lattice point of the initial spacing farther than the
// creation distance from every cell (ice or coastal) gets a new, still ice-free cell; its ice then
// grows by the open-water growth rate (booked as thermodynamics).
void FullCellManagement::createInOpenWater(const CellManagementInputs& in, IceCells& cells,
                                           CellManagementOutputs& out) const {
  if (!(in.open_water_growth_rate > 0.0)) return;
  std::vector<double> x(cells.x), y(cells.y);
  x.insert(x.end(), in.coast.x.begin(), in.coast.x.end());
  y.insert(y.end(), in.coast.y.begin(), in.coast.y.end());
  if (x.empty()) return;
  NeighbourSearch search(x, y);
  for (const Point2& p : cellLattice(in.scene, in.shore.tessellationDomain())) {
    if (in.shore.classify(p) != Shore::Place::kWater) continue;
    const double spacing = in.scene.localSpacing(p);  // m
    const double gap = options_.creation_distance_fraction * spacing;
    const auto nearest = search.nearest(p.x(), p.y(), 1);
    if (nearest.empty()) continue;
    if (std::hypot(x[nearest[0]] - p.x(), y[nearest[0]] - p.y()) < gap) continue;
    // Only where ice can form: the PIOMAS mask keeps the ice-free seas (warm Atlantic water,
    // which the growth table knows nothing of) from freezing over.
    if (options_.creation_mask_piomas &&
        in.piomas->thicknessAt(in.month, p) < options_.minimum_ice_thickness) {
      continue;
    }
    const int tracer = in.scene.tracerAt(p);
    cells.push_back(out.next_id++, p.x(), p.y(), 0.0, 0.0, spacing * spacing, 0.0, 0.0, 0.0,
                    tracer);
    ++out.counters.cells_created;
  }
}

namespace {

using CellManagementMaker = std::unique_ptr<CellManagement> (*)(const Scene&);

// The one list of cell managements: name and how to build it.
constexpr NamedChoice<CellManagementMaker> kCellManagements[] = {
    {"full",
     [](const Scene& scene) -> std::unique_ptr<CellManagement> {
       FullCellManagement::Options o;
       o.removal_thickness = scene.cells.removal_thickness;
       o.merge_distance_fraction = scene.cells.merge_distance_fraction;
       o.creation_distance_fraction = scene.cells.creation_distance_fraction;
       o.creation_mask_piomas = scene.cells.creation_mask == "piomas";
       o.minimum_ice_thickness = scene.initial.minimum_ice_thickness;
       o.initial_spacing = scene.numerics.initial_spacing;
       o.ice_density = scene.physics.ice_density;
       o.snow_density = scene.physics.snow_density;
       return std::make_unique<FullCellManagement>(std::move(o));
     }},
    // Off: absent (nullptr), so it costs nothing.
    {"none", [](const Scene&) -> std::unique_ptr<CellManagement> { return nullptr; }},
};

}  // namespace

std::vector<std::string> cellManagementNames() { return choiceNames(kCellManagements); }

std::unique_ptr<CellManagement> makeCellManagement(const Scene& scene) {
  if (const auto* make = findChoice(kCellManagements, scene.cells.management))
    return (*make)(scene);
  throw SceneError("cells.management = \"" + scene.cells.management +
                   "\" is not one of: " + choiceList(kCellManagements));
}

}  // namespace seaice
