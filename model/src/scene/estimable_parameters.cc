// The estimable parameters (estimable_parameters.h), read from the scene schema.
#include "seaice/model/scene/estimable_parameters.h"

#include <cmath>

#include "scene_schema.h"
#include "seaice/model/scene/scene.h"

namespace seaice {

namespace {

EstimableParameter fromSpec(const scene_schema::KeySpec& spec) {
  const scene_schema::EstimationSpec& e = *spec.estimation;
  EstimableParameter p;
  p.key = spec.path;
  p.units = spec.units;
  p.description = spec.description;
  p.log_space = e.log_space;
  p.prior_mean = std::get<double>(spec.default_value);
  p.prior_sd = e.prior_sd;
  // Estimation bounds never wider than the key's range (a log-space parameter stays positive).
  p.lower = std::max(e.lower, spec.min);
  p.upper = std::min(e.upper, spec.max);
  return p;
}

}  // namespace

double EstimableParameter::toEstimationSpace(double value) const {
  return log_space ? std::log(value) : value;
}

double EstimableParameter::fromEstimationSpace(double z) const {
  return log_space ? std::exp(z) : z;
}

std::vector<EstimableParameter> estimableParameters() {
  std::vector<EstimableParameter> out;
  for (const auto& spec : scene_schema::schema()) {
    if (spec.estimation) out.push_back(fromSpec(spec));
  }
  return out;
}

EstimableParameter estimableParameter(const std::string& key) {
  for (const auto& spec : scene_schema::schema()) {
    if (spec.path != key) continue;
    if (spec.estimation) return fromSpec(spec);
    std::string list;
    for (const auto& p : estimableParameters()) list += (list.empty() ? "" : ", ") + p.key;
    throw SceneError("scene key '" + key + "' is not an estimable parameter (estimable: " + list +
                     ")");
  }
  throw SceneError("unknown scene key '" + key + "' (not an estimable parameter)");
}

}  // namespace seaice
