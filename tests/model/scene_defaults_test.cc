// The scene schema (scene_keys_*.cc) binds each key to one field of the typed Scene (scene.h), and
// the field's initializer is the key's default: these tests check that every key reaches its own
// field, in the right units, and that the defaults read back are the parsed defaults.
#include <gtest/gtest.h>

#include <cstdio>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "seaice/model/scene/scene.h"

namespace seaice {
namespace {

std::string tomlText(const SceneValue& v) {
  std::ostringstream out;
  if (const auto* d = std::get_if<double>(&v)) {
    char text[40];
    std::snprintf(text, sizeof text, "%.10g", *d);
    out << text << (std::string(text).find_first_of(".e") == std::string::npos ? ".0" : "");
  } else if (const auto* i = std::get_if<long long>(&v)) {
    out << *i;
  } else if (const auto* b = std::get_if<bool>(&v)) {
    out << (*b ? "true" : "false");
  } else {
    out << '"' << std::get<std::string>(v) << '"';
  }
  return out.str();
}

// The choices `seaice scene-keys` lists for `key` ({a|b|c}), empty for a free text.
std::vector<std::string> choicesOf(const std::string& key) {
  std::istringstream lines(describeSceneKeys());
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind(key + "  ", 0) != 0) continue;
    const auto open = line.find("  {"), close = line.find('}', open);
    if (open == std::string::npos) return {};
    std::vector<std::string> out;
    std::istringstream list(line.substr(open + 3, close - open - 3));
    for (std::string c; std::getline(list, c, '|');) out.push_back(c);
    return out;
  }
  return {};
}

// Values to try for `key` instead of its default, in order: the first the parser accepts is used.
std::vector<SceneValue> otherValues(const std::string& key, const SceneValue& def) {
  if (const auto* d = std::get_if<double>(&def)) {
    return {*d * 1.25 + 0.01, *d * 0.8, *d - 0.01, *d + 1.0};
  }
  if (const auto* i = std::get_if<long long>(&def)) return {*i + 1, *i - 1};
  if (const auto* b = std::get_if<bool>(&def)) return {!*b};
  std::vector<SceneValue> out;
  for (const auto& c : choicesOf(key)) {
    if (c != std::get<std::string>(def)) out.emplace_back(c);
  }
  if (out.empty()) out.emplace_back(key == "scene.start_date" ? "2001-02-03" : "other-text");
  return out;
}

TEST(SceneSchema, TheDefaultSceneIsTheParsedEmptyScene) {
  const Scene parsed = parseScene("", "defaults");
  const Scene declared;
  const auto fields = sceneFieldValues(declared);
  EXPECT_EQ(sceneFieldValues(parsed), fields);
  for (const auto& [key, value] : fields) {
    EXPECT_EQ(parsed.values.at(key), value) << key << ": schema default vs field initializer";
  }
  // Unit factors applied exactly, not only to 12 digits (deg -> rad, day -> s, h -> s).
  EXPECT_EQ(parsed.physics.air_turning_angle, declared.physics.air_turning_angle);
  EXPECT_EQ(parsed.physics.water_turning_angle, declared.physics.water_turning_angle);
  EXPECT_EQ(parsed.physics.coriolis_latitude, declared.physics.coriolis_latitude);
  EXPECT_EQ(parsed.info.duration, declared.info.duration);
  EXPECT_EQ(parsed.numerics.full_step, declared.numerics.full_step);
  EXPECT_EQ(parsed.wind.period, declared.wind.period);
  EXPECT_EQ(parsed.output.interval, declared.output.interval);
  // The two forcings share a struct but not their defaults.
  EXPECT_EQ(parsed.values.at("forcing.current.type"), SceneValue(std::string("zero")));
  EXPECT_EQ(parsed.values.at("forcing.wind.type"), SceneValue(std::string("uniform")));
}

TEST(SceneSchema, EveryKeySetsItsOwnFieldInItsUnits) {
  const Scene base = parseScene("", "defaults");
  const auto defaults = sceneFieldValues(base);
  ASSERT_GT(defaults.size(), 100u);
  for (const auto& [key, def] : defaults) {
    bool done = false;
    for (const auto& value : otherValues(key, def)) {
      std::vector<std::string> sets = {key + "=" + tomlText(value)};
      // Keys refused with the defaults of another key (scene.cc), set together with it: the
      // explicit solver's tolerances with mEVP, the coastal force with the wall contact, the
      // replacement pressure with the free edge.
      std::string partner;
      if (key == "numerics.velocity_tolerance_m_per_s" || key == "numerics.position_tolerance_m") {
        partner = "numerics.stress_solver";
        sets.emplace_back("numerics.stress_solver=\"explicit\"");
      } else if (key == "physics.coastal_force_n_per_m2" ||
                 key == "physics.coastal_force_length_km") {
        partner = "physics.coast_treatment";
        sets.emplace_back("physics.coast_treatment=\"coastal-force\"");
      } else if (key == "physics.replacement_pressure") {
        partner = "numerics.free_edge_pressure";
        sets.emplace_back("numerics.free_edge_pressure=false");
      }
      Scene changed;
      try {
        changed = parseScene("", "defaults", sets);
      } catch (const SceneError&) {
        continue;  // out of range or refused with the defaults: try the next value
      }
      const auto fields = sceneFieldValues(changed);
      const SceneValue expected = changed.values.at(key);
      const auto* text = std::get_if<std::string>(&expected);
      EXPECT_TRUE(fields.at(key) == expected ||
                  (text && fields.at(key) == SceneValue(resolveDataPath(*text, ""))))
          << key << " = " << tomlText(value) << " reads back as " << tomlText(fields.at(key));
      for (const auto& [other, v] : fields) {
        const bool coupled =
            (!partner.empty() && other == partner) ||
            (key == "numerics.full_step_days" && other == "numerics.neighbour_update_days");
        if (other != key && !coupled) {
          EXPECT_EQ(v, defaults.at(other)) << "setting " << key << " changed " << other;
        }
      }
      done = true;
      break;
    }
    EXPECT_TRUE(done) << key << ": no other value accepted";
  }
}

TEST(SceneSchema, KeysWithoutAFieldAreTheDocumentedOnes) {
  const Scene parsed = parseScene("", "defaults");
  const auto fields = sceneFieldValues(parsed);
  // Resolved from several keys (scene.cc): the initial ice box and the analytic frame. The
  // [assimilation] and [ensemble] settings are read by name (Scene::number) by the assimilation
  // layer.
  const std::set<std::string> resolved = {"initial.ice_x_min_km",   "initial.ice_x_max_km",
                                          "initial.ice_y_min_km",   "initial.ice_y_max_km",
                                          "forcing.frame_x_min_km", "forcing.frame_y_min_km",
                                          "forcing.frame_side_km"};
  for (const auto& [key, value] : parsed.values) {
    if (fields.count(key)) continue;
    EXPECT_TRUE(resolved.count(key) || key.rfind("assimilation.", 0) == 0 ||
                key.rfind("ensemble.", 0) == 0)
        << key << " sets no field of the Scene and is not documented as read by name";
  }
}

}  // namespace
}  // namespace seaice
