// The scene schema (scene_schema.h), its keys of the ensemble filter ([ensemble], read by name;
// `seaice assimilate --method letkf`, ensemble_analysis.h). The cycle, the correction fields' grid
// and their AR(1) times are the cycled analysis's ([assimilation] analysis_*): one home each.
#include "scene_schema.h"

// Only the estimable keys give KeySpec::estimation; every other entry leaves it empty on purpose.
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"

namespace seaice::scene_schema {

std::vector<KeySpec> ensembleKeys() {
  return {
      {"ensemble.members", 20.0, 2.0, 1000.0, {}, "1", "k, members of the ensemble filter"},
      {"ensemble.seed",
       1.0,
       0.0,
       1.0e15,
       {},
       "1",
       "seed of every member's random perturbations (a member's draws depend on it, the member "
       "and the cycle only)"},
      {"ensemble.parameters",
       std::string("physics.air_drag_coefficient,physics.air_turning_angle_deg"),
       0,
       0,
       {},
       "",
       "estimable physics keys the members perturb (from their registry priors, centred on the "
       "scene's values) and the filter analyses by state augmentation, comma-separated; empty: "
       "none (physics.ice_strength_pstar may be added: drift alone hardly tells it, "
       "docs/ensemble.md)"},
      {"ensemble.diagnostics_spinup_days",
       3.0,
       0.0,
       1.0e4,
       {},
       "day",
       "cycles left out of the spread-skill ratios (the spin-up from the priors; every cycle is "
       "still in assimilation.json)"},
      {"ensemble.wind_sd_m_per_s",
       2.0,
       0.0,
       50.0,
       {},
       "m/s",
       "sd per component of the members' 10 m wind perturbation (AR(1) with "
       "assimilation.analysis_wind_days)"},
      {"ensemble.current_sd_m_per_s",
       0.08,
       0.0,
       2.0,
       {},
       "m/s",
       "sd per component of the members' ocean-current perturbation (AR(1) with "
       "assimilation.analysis_current_days)"},
      {"ensemble.perturbation_length_km",
       500.0,
       10.0,
       1.0e4,
       {},
       "km",
       "correlation length of the perturbation fields (Gaussian, on the correction basis)"},
      {"ensemble.thickness_sd_fraction",
       0.0,
       0.0,
       0.9,
       {},
       "1",
       "sd of the members' initial thickness factor 1 + eps(x, y) (a field of the perturbation "
       "length; 0: the same initial thickness in every member)"},
      {"ensemble.localisation_km",
       500.0,
       0.0,
       1.0e5,
       {},
       "km",
       "c, Gaspari-Cohn half width of the local analyses (observations beyond 2 c do not count); "
       "0: one global analysis"},
      {"ensemble.inflation",
       1.0,
       1.0,
       10.0,
       {},
       "1",
       "rho, multiplicative prior inflation of the ensemble-space analysis"},
      {"ensemble.adaptive_inflation",
       std::string("global"),
       0,
       0,
       {"off", "global"},
       "",
       "off: the perturbation sds as set; global: the variance of the members' new AR(1) "
       "perturbations is scaled by one factor lambda that the used buoys' innovations update "
       "every cycle (Li et al. 2009, Miyoshi 2011; docs/ensemble.md)"},
      {"ensemble.adaptive_inflation_sd",
       0.1,
       1.0e-3,
       1.0,
       {},
       "1",
       "sd of the carried adaptive inflation against each cycle's estimate (smaller: slower to "
       "follow the error)"},
      {"ensemble.adaptive_inflation_max",
       5.0,
       1.0,
       100.0,
       {},
       "1",
       "the largest adaptive inflation (a variance factor; the smallest is 1)"},
      {"ensemble.iterations",
       2.0,
       1.0,
       10.0,
       {},
       "1",
       "N_a, analyses of each cycle's observations (multiple data assimilation, Emerick and "
       "Reynolds 2013: each with N_a sigma_o^2, the members rerunning the cycle between them; each "
       "step costs one more run of every member)"},
      {"ensemble.relaxation_to_prior_spread",
       0.5,
       0.0,
       1.0,
       {},
       "1",
       "alpha of Whitaker and Hamill (2012): the analysis spread relaxed toward the forecast's"},
      {"ensemble.parameter_relaxation_to_prior_spread",
       0.5,
       0.0,
       1.0,
       {},
       "1",
       "alpha for the parameters (0 lets their spread shrink as a Kalman filter's of a constant "
       "does, which with a wind error leaves them 3-5 sds from the truth: docs/ensemble.md)"},
      {"ensemble.parameter_analysis",
       std::string("local-mean"),
       0,
       0,
       {"local-mean", "global"},
       "",
       "local-mean: the parameters by the mean of the local analyses' transforms (Kang et al. "
       "2011); global: by one analysis of every used observation"},
      {"ensemble.parameter_sd_floor",
       0.1,
       0.0,
       0.99,
       {},
       "1",
       "the parameters' least ensemble sd, a share of their prior sd (Aksoy et al. 2006's minimum "
       "spread: without it a persistent parameter's spread shrinks to nothing over a season)"},
      {"ensemble.observation_sd_m_per_s",
       0.02,
       1.0e-4,
       1.0,
       {},
       "m/s",
       "sigma_o, error sd per component of an observed displacement over a cycle per time (the "
       "fixes' and the model's unresolved error)"},
  };
}

}  // namespace seaice::scene_schema
