// Identical twins of the ensemble filter (ensemble_twin.h).
#include "seaice/assimilation/ensemble_twin.h"

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "seaice/assimilation/cycled_analysis.h"
#include "seaice/assimilation/ensemble_analysis.h"
#include "seaice/model/engine/model.h"
#include "seaice/model/engine/model_inputs.h"
#include "seaice/model/io/atomic_file.h"

namespace seaice {

namespace fs = std::filesystem;

namespace {

// A field that is one correction field per cycle.
class PiecewiseField final : public VectorField {
 public:
  PiecewiseField(std::string name, std::vector<std::shared_ptr<CycledCorrectionField>> cycles,
                 double cycle)
      : name_(std::move(name)), cycles_(std::move(cycles)), cycle_(cycle) {}
  std::string name() const override { return name_; }
  Eigen::Vector2d at(double x, double y, double t) const override {
    const double k =
        std::clamp(std::floor(t / cycle_ + 1e-9), 0.0, static_cast<double>(cycles_.size() - 1));
    return cycles_[static_cast<std::size_t>(k)]->at(x, y, t);
  }

 private:
  std::string name_;
  std::vector<std::shared_ptr<CycledCorrectionField>> cycles_;
  double cycle_ = 86400.0;  // s
};

}  // namespace

bool EnsembleTwinOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = "ensemble twin: " + m;
    return false;
  };
  if (output.empty()) return fail("no output directory given");
  if (members < 0 || members == 1) return fail("--members must be >= 2");
  return buoys.IsValid(error);
}

std::shared_ptr<const VectorField> forcingErrorRealisation(const Scene& scene, double days,
                                                           bool wind, std::uint64_t seed) {
  const EnsembleSettings s = EnsembleSettings::fromScene(scene);
  const double x0 = scene.number("domain.x_min_km") * 1e3,
               x1 = scene.number("domain.x_max_km") * 1e3;
  const double y0 = scene.number("domain.y_min_km") * 1e3,
               y1 = scene.number("domain.y_max_km") * 1e3;
  CurrentCorrectionGrid prior;
  prior.width_factor = s.cycling.width_factor;
  const CurrentCorrectionGrid grid =
      correctionGridCovering(x0, x1, y0, y1, s.cycling.spacing, prior);
  const Eigen::MatrixXd factor =
      coefficientDrawFactor(grid, s.cycling.spacing, s.perturbation_length);
  const double sigma = wind ? s.wind_sd : s.current_sd;                    // m/s
  const double tau = wind ? s.cycling.wind_time : s.cycling.current_time;  // s
  gsl_rng* rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, static_cast<unsigned long>(seed * 2 + (wind ? 0 : 1)));
  const auto drawField = [&] {
    Eigen::VectorXd re(grid.centres()), im(grid.centres());
    for (auto& v : re) v = gsl_ran_gaussian_ziggurat(rng, 1.0);
    for (auto& v : im) v = gsl_ran_gaussian_ziggurat(rng, 1.0);
    Eigen::VectorXcd z(grid.centres());
    z.real() = sigma * (factor * re);
    z.imag() = sigma * (factor * im);
    return z;
  };
  const double a = std::exp(-s.cycling.cycle / tau);
  std::vector<std::shared_ptr<CycledCorrectionField>> fields;
  Eigen::VectorXcd z = drawField();
  const int cycles = std::max(1, static_cast<int>(std::ceil(days * 86400.0 / s.cycling.cycle)));
  for (int k = 0; k < cycles; ++k) {
    if (k > 0) z = a * z + std::sqrt(1.0 - a * a) * drawField();
    auto field = std::make_shared<CycledCorrectionField>(
        wind ? "truth-wind-error" : "truth-current-error", grid);
    field->set(std::vector<std::complex<double>>(z.data(), z.data() + z.size()));
    fields.push_back(std::move(field));
  }
  gsl_rng_free(rng);
  return std::make_shared<PiecewiseField>(wind ? "truth-wind-error" : "truth-current-error",
                                          std::move(fields), s.cycling.cycle);
}

EnsembleTwinResult runEnsembleTwin(const Scene& scene, const EnsembleTwinOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  const double days = options.days > 0.0 ? options.days : scene.info.duration / 86400.0;
  const Scene truth_scene = withOverrides(scene, options.truth);
  const auto base = ModelInputs::load(scene);
  std::shared_ptr<const VectorField> wind_error, current_error;
  if (options.truth_seed != 0) {
    if (truth_scene.number("ensemble.wind_sd_m_per_s") > 0.0) {
      wind_error = forcingErrorRealisation(truth_scene, days, true, options.truth_seed);
    }
    if (truth_scene.number("ensemble.current_sd_m_per_s") > 0.0) {
      current_error = forcingErrorRealisation(truth_scene, days, false, options.truth_seed);
    }
  }
  Model truth(truth_scene, ModelInputs::withForcingCorrections(base, wind_error, current_error),
              ModelOptions{.threads = 1});
  ObservationSet observations =
      syntheticObservations(truth, days * 86400.0, options.buoys, options.errors);
  BuoySelection split;
  split.split_part = 1;
  split.split_parts = 2;
  applySelection(observations, split);

  AssimilateOptions assimilate;
  assimilate.method = "letkf";
  assimilate.members = options.members;
  assimilate.days = days;
  assimilate.threads = 1;
  assimilate.output = options.output;
  assimilate.selection = split;
  fs::remove(fs::path(options.output) / "ensemble_twin.json");
  EnsembleTwinResult result;
  result.run = runAssimilation(scene, observations, assimilate, base);
  const EnsembleAnalysis& e = *result.run.ensemble;

  nlohmann::ordered_json j;
  j["scene"] = scene.info.name;
  j["days"] = days;
  j["members"] = e.settings().members;
  j["truth_seed"] = options.truth_seed;
  j["truth_forcing_error"] = {
      {"wind_sd_m_per_s", wind_error ? truth_scene.number("ensemble.wind_sd_m_per_s") : 0.0},
      {"current_sd_m_per_s",
       current_error ? truth_scene.number("ensemble.current_sd_m_per_s") : 0.0}};
  j["buoys"] = {{"used", observations.usedCount()}, {"withheld", observations.withheldCount()}};
  nlohmann::ordered_json parameters = nlohmann::ordered_json::array();
  const EnsembleCycle* last = e.cycles().empty() ? nullptr : &e.cycles().back();
  for (std::size_t p = 0; p < e.parameters().size(); ++p) {
    const std::string& key = e.parameters()[p].key;
    const double t = truth_scene.number(key);
    result.truth.push_back(t);
    nlohmann::ordered_json one = {{"key", key}, {"truth", t}, {"start", e.parameterCentre()[p]}};
    if (last) {
      const double mean = last->parameter_mean[p], sd = last->parameter_sd[p];
      one["estimate"] = mean;
      one["sd"] = sd;
      one["error"] = mean - t;
      one["relative_error"] = t != 0.0 ? (mean - t) / t : 0.0;
      one["error_in_sds"] = sd > 0.0 ? (mean - t) / sd : 0.0;
    }
    parameters.push_back(one);
  }
  j["parameters"] = parameters;
  j["spread_skill_ratio_used"] = e.spreadSkillRatio(true);
  j["spread_skill_ratio_withheld"] = e.spreadSkillRatio(false);
  j["withheld_rms_m_per_s"] = {
      {"free", result.run.free_withheld.rms},
      {"ensemble_mean_run", result.run.nudged_withheld.rms},
      {"interpolation", result.run.withheld_rms_interpolation},
      {"free_plus_interpolated_innovations", result.run.withheld_rms_free_plus_innovations}};
  writeFileAtomically(fs::path(options.output) / "ensemble_twin.json", j.dump(2) + "\n");
  return result;
}

}  // namespace seaice
