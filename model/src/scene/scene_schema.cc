// The scene schema (scene_schema.h): the one table of scene keys, put together from the
// sections' tables (scene_keys_*.cc), and the reading and setting of the fields they name.
#include "scene_schema.h"

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <type_traits>

// Only the estimable keys give KeySpec::estimation; every other entry leaves it empty on purpose.
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"

namespace seaice::scene_schema {

namespace {
double numberOf(const Value& v) {
  return v.index() == 0 ? std::get<double>(v) : static_cast<double>(std::get<long long>(v));
}

// A converted default back in key units: 12 significant digits undo the unit factor's rounding.
double roundedToTwelveDigits(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.12g", x);
  return std::strtod(text, nullptr);
}

// Fills each key's default: its field's initializer in a default Scene, or its own default.
std::vector<KeySpec> withDefaults(std::vector<KeySpec> keys) {
  const Scene defaults;
  for (auto& spec : keys) {
    spec.default_value =
        spec.field.bound() ? fieldValue(spec, defaults) : spec.field.default_without_field;
  }
  return keys;
}

}  // namespace

// [output]: the last section of scene-keys.
std::vector<KeySpec> outputKeys() {
  return {
      {"output.interval_hours",
       SEAICE_FIELD_SI(output.interval, 3600.0),
       1.0 / 3600.0,
       8784.0,
       {},
       "h",
       "cells.nc record interval"},
      {"output.restart_interval_days",
       SEAICE_FIELD_SI(output.restart_interval, kDay),
       0.0,
       36600.0,
       {},
       "day",
       "restart file interval (0 = only at the end)"},
  };
}

const std::vector<KeySpec>& schema() {
  static const std::vector<KeySpec> keys = [] {
    std::vector<KeySpec> all;
    for (auto&& section : {physicsKeys(), numericsKeys(), setupKeys(), assimilationKeys(),
                           ensembleKeys(), outputKeys()}) {
      all.insert(all.end(), section.begin(), section.end());
    }
    return withDefaults(std::move(all));
  }();
  return keys;
}

Value fieldValue(const KeySpec& spec, const Scene& scene) {
  // The field functions hand out a reference; it is only read here.
  auto& fields = const_cast<Scene&>(scene);  // NOLINT(cppcoreguidelines-pro-type-const-cast)
  return std::visit(
      [&](auto field) -> Value {
        if constexpr (std::is_same_v<decltype(field), std::monostate>) {
          throw std::logic_error(spec.path + ": a scene key without a field has no field value");
        } else {
          const auto& v = field(fields);
          using T = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<T, double>) {
            return spec.field.to_si == 1.0 ? v : roundedToTwelveDigits(v / spec.field.to_si);
          } else if constexpr (std::is_same_v<T, int>) {
            return static_cast<long long>(v);
          } else {
            return v;
          }
        }
      },
      spec.field.ref);
}

void setField(const KeySpec& spec, const Value& value, const std::string& scene_path,
              Scene& scene) {
  std::visit(
      [&](auto field) {
        if constexpr (!std::is_same_v<decltype(field), std::monostate>) {
          auto& target = field(scene);
          using T = std::decay_t<decltype(target)>;
          if constexpr (std::is_same_v<T, double>) {
            target = numberOf(value) * spec.field.to_si;
          } else if constexpr (std::is_same_v<T, int>) {
            target = static_cast<int>(std::get<long long>(value));
          } else if constexpr (std::is_same_v<T, std::string>) {
            const auto& text = std::get<std::string>(value);
            target = spec.field.data_path ? resolveDataPath(text, scene_path) : text;
          } else {
            target = std::get<T>(value);
          }
        }
      },
      spec.field.ref);
}

}  // namespace seaice::scene_schema
