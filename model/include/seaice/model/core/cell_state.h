#pragma once
// The prognostic state of the Lagrangian ice cells (paper section 2), structure-of-arrays.
//
// Each ice cell carries position, velocity, its area (Voronoi at each full step, evolved by the SPH
// divergence in between), and two conserved quantities: its ice volume and its ice-covered area.
// Mean thickness h = volume / area and compactness A = min(1, ice_area / area) follow from them, so
// the dynamics conserves ice volume exactly (Hibler 1979 continuity in Lagrangian form: d(h a)/dt =
// 0).
//
// Coastal cells (paper: "fixed cells with very thick ice") live in a separate, immutable set.
#include <cstdint>
#include <vector>

namespace seaice {

struct IceCells {
  std::vector<std::int64_t> id;      // unique, never reused
  std::vector<double> x, y;          // m, model plane
  std::vector<double> u, v;          // m/s, model-plane components
  std::vector<double> area;          // m^2, cell (ice + open water) area
  std::vector<double> ice_volume;    // m^3
  std::vector<double> ice_area;      // m^2, ice-covered part of the cell area (<= area)
  std::vector<double> snow_volume;   // m^3 (snow carried as mass only; 0 unless the scene sets it)
  std::vector<std::int32_t> tracer;  // source-region id, 0 = none

  std::size_t size() const { return id.size(); }
  double thickness(std::size_t i) const {
    return area[i] > 0.0 ? ice_volume[i] / area[i] : 0.0;
  }  // m
  double compactness(std::size_t i) const {
    if (!(area[i] > 0.0)) return 0.0;
    const double a = ice_area[i] / area[i];
    return a < 1.0 ? a : 1.0;
  }

  void resize(std::size_t n);
  void erase(std::size_t i);  // swap-free: keeps the order of the remaining cells
  void push_back(std::int64_t id, double x, double y, double u, double v, double area,
                 double ice_volume, double ice_area, double snow_volume, std::int32_t tracer);
  // Removes every cell whose flag is true, preserving order.
  void eraseIf(const std::vector<char>& remove);
};

// Fixed coastal cells: velocity 0, thickness and area from the scene (paper: 10 m, 2500 km^2).
struct CoastCells {
  std::vector<double> x, y;  // m
  double thickness = 10.0;   // m
  double area = 2.5e9;       // m^2
  double compactness = 1.0;

  std::size_t size() const { return x.size(); }
};

}  // namespace seaice
