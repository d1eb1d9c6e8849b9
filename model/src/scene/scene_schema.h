#pragma once
// The scene schema: every scene key with its default, range or choices, units and meaning.
// Private to scene.cc and scene_schema.cc.
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "seaice/model/scene/scene.h"

namespace seaice::scene_schema {

constexpr double kDegree = std::numbers::pi / 180.0;  // rad
constexpr double kDay = 86400.0;                      // s
constexpr double kInf = std::numeric_limits<double>::infinity();

using Value = SceneValue;

// How an estimable key is estimated (seaice/model/scene/estimable_parameters.h). The prior mean is
// the key's default.
struct EstimationSpec {
  bool log_space = false;  // estimate ln(value): positive parameters spanning a factor
  double prior_sd = 0.0;   // prior standard deviation: of ln(value) in log space, else key units
  double lower = -kInf, upper = kInf;  // estimation bounds, key units, within [min, max]
};

// One scene key: its dotted path, default, allowed range or choices, units and meaning.
struct KeySpec {
  std::string path;
  Value default_value;
  double min = -kInf, max = kInf;  // inclusive range for numbers
  std::vector<std::string> choices;
  std::string units;
  std::string description;
  std::optional<EstimationSpec> estimation;  // set for the keys `seaice estimate` may estimate
};

// The table, in the order `seaice scene-keys` lists it and scene.toml is written.
const std::vector<KeySpec>& schema();

}  // namespace seaice::scene_schema
