#pragma once
// Identical twins of the ensemble filter (`seaice ensemble-twin`, docs/ensemble.md): a truth run
// with the scene's parameters changed by --truth and, with a truth seed, forcing errors that are
// one realisation of the members' own error model (ensemble_analysis.h: Gaussian fields of
// ensemble.perturbation_length_km with sds ensemble.wind_sd_m_per_s and current_sd_m_per_s, AR(1)
// from cycle to cycle with assimilation.analysis_wind_days and analysis_current_days, on a basis
// of assimilation.analysis_spacing_km over the domain box), carries synthetic buoys
// (synthetic_buoys.h); half of them (--split 1/2 of their ids) are assimilated by
// `seaice assimilate --method letkf` on the scene itself, the other half withheld. The ensemble's
// parameters are scored against the truth's, and its spread against its error.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "seaice/assimilation/assimilate.h"
#include "seaice/assimilation/synthetic_buoys.h"
#include "seaice/model/inputs/forcing.h"
#include "seaice/model/scene/scene.h"

namespace seaice {

struct EnsembleTwinOptions {
  SceneOverrides truth;          // keys set in the truth run only
  std::uint64_t truth_seed = 0;  // the truth's forcing-error realisation; 0: no forcing error
  double days = -1.0;            // day; < 0: the scene's duration
  int members = 0;               // 0: the scene's ensemble.members
  std::string output;            // DIR
  SyntheticBuoySettings buoys;
  ObservationErrors errors;
  bool IsValid(std::string* error) const;
};

struct EnsembleTwinResult {
  AssimilationResult run;
  std::vector<double> truth;  // key units, per ensemble parameter: the truth run's values
};

// One realisation of the members' forcing-error model for `scene` over `days` days (a wind error
// field, or a current error field): what the truth of an ensemble twin adds to the scene's forcing.
// Cycle k of the realisation holds from k T to (k + 1) T. Deterministic in `seed` (GSL MT19937).
std::shared_ptr<const VectorField> forcingErrorRealisation(const Scene& scene, double days,
                                                           bool wind, std::uint64_t seed);

// The twin; writes DIR (the `seaice assimilate` outputs) and DIR/ensemble_twin.json last. Throws
// std::invalid_argument for bad options, SceneError for scene problems.
EnsembleTwinResult runEnsembleTwin(const Scene& scene, const EnsembleTwinOptions& options);

}  // namespace seaice
