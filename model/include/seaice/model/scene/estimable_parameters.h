#pragma once
// The estimable parameters: the scene keys that `seaice estimate` and `seaice twin` may estimate,
// with their estimation space, prior and bounds. They are declared once, in the scene schema next
// to each key's field and range (scene_keys_*.cc, KeySpec::estimation); this header lists them.
// Values are read and set by key through Scene::number and withOverrides (scene.h), in the units of
// the scene file (degrees for angles).
//
// Estimation space: a positive parameter that may change by a factor (drag coefficients, P*, e) is
// estimated as z = ln(value), so that steps are relative and the value stays positive; the others
// (turning angles) as z = value. The prior is Gaussian in that space: mean z(default), standard
// deviation prior_sd (ln units in log space, i.e. about a fraction prior_sd of the value; key units
// otherwise).
#include <string>
#include <vector>

namespace seaice {

struct EstimableParameter {
  std::string key;          // dotted scene key, e.g. "physics.air_drag_coefficient"
  std::string units;        // the key's units ("1", "deg", "N/m^2")
  std::string description;  // the schema's description
  bool log_space = false;   // estimated as ln(value)
  double prior_mean = 0.0;  // key units: the schema default
  double prior_sd = 0.0;    // in the estimation space (see above)
  double lower = 0.0;       // key units: estimation bounds
  double upper = 0.0;
  double toEstimationSpace(double value) const;  // ln(value) or value
  double fromEstimationSpace(double z) const;    // exp(z) or z
};

// Every estimable key, in schema order.
std::vector<EstimableParameter> estimableParameters();
// The estimable parameter of `key`. Throws SceneError naming the key when it is no scene key, or a
// scene key that is not estimable (the message lists the estimable ones).
EstimableParameter estimableParameter(const std::string& key);

}  // namespace seaice
