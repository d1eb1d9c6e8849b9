#pragma once
// The scene schema: every scene key with its field in the typed Scene, range or choices, units and
// meaning, declared once. Private to the scene files (scene.cc, scene_schema.cc, scene_keys_*.cc,
// estimable_parameters.cc).
//
// A key's default is the initializer of the field it sets (scene.h): the schema reads it back from
// a default-constructed Scene, in the key's units, instead of repeating it. The few keys that set
// no field of their own (the [assimilation] settings, read by name through Scene::number; the
// initial ice box and the analytic frame, resolved from several keys) carry their default here.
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

// Where a key's value lives in the typed Scene: a function returning a reference to the field,
// the factor from the key's units to the field's SI units (km -> m: 1e3), and whether the value
// is a data path resolved beside the scene file (resolveDataPath). A key without a field holds
// its default instead.
template <typename T>
using FieldRef = T& (*)(Scene&);
struct Field {
  std::variant<std::monostate, FieldRef<double>, FieldRef<int>, FieldRef<long long>,
               FieldRef<std::string>, FieldRef<bool>>
      ref;
  double to_si = 1.0;
  bool data_path = false;
  Value default_without_field;

  template <typename T>
  Field(FieldRef<T> field, double key_to_si = 1.0, bool is_data_path = false)
      : ref(field), to_si(key_to_si), data_path(is_data_path) {}
  Field(double default_value) : default_without_field(default_value) {}                  // NOLINT
  Field(long long default_value) : default_without_field(default_value) {}               // NOLINT
  Field(bool default_value) : default_without_field(default_value) {}                    // NOLINT
  Field(std::string default_value) : default_without_field(std::move(default_value)) {}  // NOLINT
  bool bound() const { return ref.index() != 0; }
};

// The field `member` of Scene (e.g. physics.air_drag_coefficient), in the key's units times
// `to_si`; SEAICE_PATH_FIELD for data paths.
#define SEAICE_FIELD(member) \
  ::seaice::scene_schema::Field(+[](::seaice::Scene & s) -> auto& { return s.member; })
#define SEAICE_FIELD_SI(member, to_si) \
  ::seaice::scene_schema::Field(       \
      +[](::seaice::Scene & s) -> auto& { return s.member; }, to_si)
#define SEAICE_PATH_FIELD(member) \
  ::seaice::scene_schema::Field(  \
      +[](::seaice::Scene & s) -> auto& { return s.member; }, 1.0, true)

// One scene key: its dotted path, field (or default), allowed range or choices, units and meaning.
struct KeySpec {
  std::string path;
  Field field;
  double min = -kInf, max = kInf;  // inclusive range for numbers
  std::vector<std::string> choices;
  std::string units;
  std::string description;
  std::optional<EstimationSpec> estimation;  // set for the keys `seaice estimate` may estimate
  Value default_value;  // filled by schema(): the field's initializer in key units, or the default
};

// The table, in the order `seaice scene-keys` lists it and scene.toml is written.
const std::vector<KeySpec>& schema();
// Its sections, in that order (scene_keys_*.cc), before schema() fills their defaults.
std::vector<KeySpec> physicsKeys();       // [scene], [physics]
std::vector<KeySpec> numericsKeys();      // [numerics], [cells]
std::vector<KeySpec> setupKeys();         // [initial], [forcing], [domain]
std::vector<KeySpec> assimilationKeys();  // [assimilation]
std::vector<KeySpec> ensembleKeys();      // [ensemble]

// The value of `spec`'s field in `scene`, in the key's units (a double rounded to 12 significant
// digits when a unit factor applies, so that 30 deg reads back as 30, not 29.999999999999996).
// Requires spec.field.bound().
Value fieldValue(const KeySpec& spec, const Scene& scene);
// Sets `spec`'s field of `scene` from `value` (key units; data paths resolved for `scene_path`).
void setField(const KeySpec& spec, const Value& value, const std::string& scene_path, Scene& scene);

}  // namespace seaice::scene_schema
