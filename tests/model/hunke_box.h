#pragma once
// The coarse Hunke (2001) box and the checks on it shared by the mEVP tests (mevp_test.cc, and the
// long mevp_energy_consistent_long_test.cc).
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "seaice/model/engine/model.h"
#include "seaice/model/scene/scene.h"

namespace seaice::hunke_box {

inline double meanSpeed(const IceCells& c) {
  double sum = 0.0;
  for (std::size_t i = 0; i < c.size(); ++i) sum += std::hypot(c.u[i], c.v[i]);
  return c.size() > 0 ? sum / static_cast<double>(c.size()) : 0.0;
}

inline Model runDays(const Scene& scene, double days) {
  Model model(scene);
  while (model.time() < days * 86400.0 - 1.0) model.step();
  return model;
}

// The Hunke box at 64 km (hunke2001-box.toml coarsened), with extra settings.
inline Scene coarseHunkeBox(const std::vector<std::string>& extra) {
  std::vector<std::string> settings = {"numerics.initial_spacing_km=64",
                                       "numerics.coast_spacing_km=32", "numerics.sph_length_km=96",
                                       "numerics.smoothing_length_km=64"};
  settings.insert(settings.end(), extra.begin(), extra.end());
  return loadScene(SEAICE_SOURCE_DIR "/experiments/scenes/hunke2001-box.toml", settings);
}

// mEVP with 20 and 400 subcycles and the explicit reference, 2 days of the coarse box, for either
// force of the stresses (numerics.stress_divergence; "" keeps the default). The tests check that
// the residual falls with the subcycles and that the converged mEVP matches the reference.
struct Convergence {
  double residual_few = 0.0, residual_many = 0.0;  // 1, mean relative VP residual
  double speed_many = 0.0, speed_reference = 0.0;  // m/s, mean ice speed on day 2
};

inline Convergence convergenceAgainstExplicit(const std::string& divergence) {
  const std::vector<std::string> form =
      divergence.empty() ? std::vector<std::string>{}
                         : std::vector<std::string>{"numerics.stress_divergence=" + divergence};
  auto with = [&](std::vector<std::string> settings) {
    settings.insert(settings.end(), form.begin(), form.end());
    return coarseHunkeBox(settings);
  };
  const Model few = runDays(with({"numerics.mevp_subcycles=20"}), 2.0);
  const Model many = runDays(with({"numerics.mevp_subcycles=400"}), 2.0);
  const Model reference =
      runDays(with({"numerics.stress_solver=explicit", "numerics.velocity_tolerance_m_per_s=1e-5",
                    "numerics.position_tolerance_m=5"}),
              2.0);
  auto mean_residual = [](const Model& m) {
    return m.counters().mevp_residual_sum / static_cast<double>(m.counters().substeps_accepted);
  };
  Convergence out;
  out.residual_few = mean_residual(few);
  out.residual_many = mean_residual(many);
  out.speed_many = meanSpeed(many.cells());
  out.speed_reference = meanSpeed(reference.cells());
  std::printf(
      "%s: mean residual %.3e (20 subcycles) -> %.3e (400); mean speed %.4f mEVP, %.4f explicit\n",
      divergence.empty() ? "default" : divergence.c_str(), out.residual_few, out.residual_many,
      out.speed_many, out.speed_reference);
  return out;
}

}  // namespace seaice::hunke_box
