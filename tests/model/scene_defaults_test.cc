// The scene structs' defaults (scene.h) against the scene schema's (scene_schema.cc): the two
// declarations of each default must agree.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>
#include <tuple>
#include <type_traits>
#include <vector>

#include "seaice/model/scene.h"

namespace seaice {
namespace {

// The scene schema (scene_schema.cc) declares each key's default; the structs of scene.h repeat
// them for code that builds a Scene without a file. Parsing an empty scene gives the schema's
// defaults converted to the structs' SI units (km -> m, day -> s, h -> s, deg -> rad); each field
// must equal its declared default, to 1e-15 relative (the rounding of the unit conversion), and a
// field that differs fails with its key's name. Every schema key is either checked or listed
// below with the reason it has no struct default.
class SchemaDefaults {
 public:
  SchemaDefaults() : parsed_(parseScene("", "defaults")) {}

  // `field` of the parsed scene's `parsed` part against the same field of `declared`.
  template <typename Struct, typename Field>
  void expect(const std::string& key, const Struct& parsed, const Struct& declared,
              Field Struct::*field) {
    checked_.insert(key);
    expectEqual(key, parsed.*field, declared.*field);
  }
  // A key whose parsed struct value is resolved from other keys: its raw schema default (scene
  // file units, times `to_si`) against the struct's declared default.
  void expectRaw(const std::string& key, double to_si, double declared) {
    checked_.insert(key);
    expectEqual(key, parsed_.number(key) * to_si, declared);
  }
  const Scene& parsed() const { return parsed_; }
  // Schema keys neither checked nor in `without_struct_default`.
  std::vector<std::string> unchecked(const std::set<std::string>& without_struct_default) const {
    std::vector<std::string> keys;
    for (const auto& [key, value] : parsed_.values) {
      if (!checked_.count(key) && !without_struct_default.count(key)) keys.push_back(key);
    }
    return keys;
  }

 private:
  template <typename T>
  static void expectEqual(const std::string& key, const T& from_schema, const T& declared) {
    if constexpr (std::is_floating_point_v<T>) {
      EXPECT_NEAR(declared, from_schema, 1e-15 * std::abs(from_schema))
          << key << ": the default in scene.h differs from the schema's";
    } else {
      EXPECT_EQ(declared, from_schema)
          << key << ": the default in scene.h differs from the schema's";
    }
  }
  Scene parsed_;
  std::set<std::string> checked_;
};

TEST(SceneSchema, StructDefaultsAreTheSchemaDefaults) {
  SchemaDefaults d;
  const Scene& s = d.parsed();
  const Scene declared;

  using I = SceneInfo;
  d.expect("scene.name", s.info, declared.info, &I::name);
  d.expect("scene.description", s.info, declared.info, &I::description);
  d.expect("scene.start_date", s.info, declared.info, &I::start_date);
  d.expect("scene.duration_days", s.info, declared.info, &I::duration);

  using P = PhysicsParameters;
  const P& p = s.physics;
  const P& pd = declared.physics;
  d.expect("physics.air_drag_coefficient", p, pd, &P::air_drag_coefficient);
  d.expect("physics.air_turning_angle_deg", p, pd, &P::air_turning_angle);
  d.expect("physics.water_drag_coefficient", p, pd, &P::water_drag_coefficient);
  d.expect("physics.water_turning_angle_deg", p, pd, &P::water_turning_angle);
  d.expect("physics.ice_strength_pstar", p, pd, &P::ice_strength_pstar);
  d.expect("physics.ice_strength_c", p, pd, &P::ice_strength_c);
  d.expect("physics.ellipse_aspect_ratio", p, pd, &P::ellipse_aspect_ratio);
  d.expect("physics.viscosity_cap_s", p, pd, &P::viscosity_cap);
  d.expect("physics.replacement_pressure", p, pd, &P::replacement_pressure);
  d.expect("physics.new_ice_thickness_m", p, pd, &P::new_ice_thickness);
  d.expect("physics.coastal_force_length_km", p, pd, &P::coastal_force_length);
  d.expect("physics.coastal_force_n_per_m2", p, pd, &P::coastal_force);
  d.expect("physics.coast_thickness_m", p, pd, &P::coast_thickness);
  d.expect("physics.coast_cell_area_km2", p, pd, &P::coast_cell_area);
  d.expect("physics.coast_lends_strength", p, pd, &P::coast_lends_strength);
  d.expect("physics.rheology", p, pd, &P::rheology);
  d.expect("physics.thermodynamics", p, pd, &P::thermodynamics);
  d.expect("physics.growth_table_file", p, pd, &P::growth_table_file);
  d.expect("physics.coriolis", p, pd, &P::coriolis);
  d.expect("physics.coriolis_latitude_deg", p, pd, &P::coriolis_latitude);
  d.expect("physics.coriolis_parameter_per_s", p, pd, &P::coriolis_parameter);
  d.expect("physics.ice_density_kg_per_m3", p, pd, &P::ice_density);
  d.expect("physics.snow_density_kg_per_m3", p, pd, &P::snow_density);
  d.expect("physics.water_density_kg_per_m3", p, pd, &P::water_density);
  d.expect("physics.air_density_kg_per_m3", p, pd, &P::air_density);
  d.expect("physics.sea_surface_tilt", p, pd, &P::sea_surface_tilt);
  d.expect("physics.stresses_scaled_by_compactness", p, pd, &P::stresses_scaled_by_compactness);
  d.expect("physics.minimum_inertial_thickness_m", p, pd, &P::minimum_inertial_thickness);

  using N = NumericsParameters;
  const N& n = s.numerics;
  const N& nd = declared.numerics;
  d.expect("numerics.initial_spacing_km", n, nd, &N::initial_spacing);
  d.expect("numerics.coast_spacing_km", n, nd, &N::coast_spacing);
  d.expect("numerics.neighbours", n, nd, &N::neighbours);
  d.expect("numerics.sph_length_km", n, nd, &N::sph_length);
  d.expect("numerics.smoothing_length_km", n, nd, &N::smoothing_length);
  d.expect("numerics.kernel", n, nd, &N::kernel);
  d.expect("numerics.gradient", n, nd, &N::gradient);
  d.expect("numerics.integrator", n, nd, &N::integrator);
  d.expect("numerics.coast_neighbours", n, nd, &N::coast_neighbours);
  d.expect("numerics.voronoi_coastal_cells", n, nd, &N::voronoi_coastal_cells);
  d.expect("numerics.voronoi_reach_fraction", n, nd, &N::voronoi_reach_fraction);
  d.expect("numerics.stress_point_interpolation", n, nd, &N::stress_point_interpolation);
  d.expect("numerics.stress_solver", n, nd, &N::stress_solver);
  d.expect("numerics.mevp_outer_step_s", n, nd, &N::mevp_outer_step);
  d.expect("numerics.mevp_subcycles", n, nd, &N::mevp_subcycles);
  d.expect("numerics.mevp_alpha", n, nd, &N::mevp_alpha);
  d.expect("numerics.mevp_beta", n, nd, &N::mevp_beta);
  d.expect("numerics.mevp_stability_factor", n, nd, &N::mevp_stability_factor);
  d.expect("numerics.position_tolerance_m", n, nd, &N::position_tolerance);
  d.expect("numerics.velocity_tolerance_m_per_s", n, nd, &N::velocity_tolerance);
  d.expect("numerics.full_step_days", n, nd, &N::full_step);
  d.expect("numerics.neighbour_update_days", n, nd, &N::neighbour_update);
  d.expect("numerics.voronoi_update_hours", n, nd, &N::voronoi_update_interval);
  d.expect("numerics.adaptive_sph_length", n, nd, &N::adaptive_sph_length);
  d.expect("numerics.stress_point_offset_fraction", n, nd, &N::stress_point_offset_fraction);
  d.expect("numerics.wall_contact_fraction", n, nd, &N::wall_contact_fraction);
  d.expect("numerics.initial_substep_s", n, nd, &N::initial_substep);
  d.expect("numerics.max_substeps_per_full_step", n, nd, &N::max_substeps_per_full_step);

  using C = CellParameters;
  d.expect("cells.management", s.cells, declared.cells, &C::management);
  d.expect("cells.removal_thickness_m", s.cells, declared.cells, &C::removal_thickness);
  d.expect("cells.merge_distance_fraction", s.cells, declared.cells, &C::merge_distance_fraction);
  d.expect("cells.creation_distance_fraction", s.cells, declared.cells,
           &C::creation_distance_fraction);
  d.expect("cells.creation_mask", s.cells, declared.cells, &C::creation_mask);

  using In = InitialParameters;
  const In& i = s.initial;
  const In& id = declared.initial;
  d.expect("initial.type", i, id, &In::type);
  d.expect("initial.thickness_m", i, id, &In::thickness);
  d.expect("initial.compactness", i, id, &In::compactness);
  d.expect("initial.snow_thickness_m", i, id, &In::snow_thickness);
  d.expect("initial.u_m_per_s", i, id, &In::u);
  d.expect("initial.v_m_per_s", i, id, &In::v);
  d.expect("initial.piomas_directory", i, id, &In::piomas_directory);
  d.expect("initial.thickness_scale", i, id, &In::thickness_scale);
  d.expect("initial.minimum_ice_thickness_m", i, id, &In::minimum_ice_thickness);
  d.expect("initial.full_compactness_thickness_m", i, id, &In::full_compactness_thickness);
  d.expect("initial.coast_distance_fraction", i, id, &In::coast_distance_fraction);

  using F = VectorForcingParameters;
  for (const auto& [prefix, parsed, declared_forcing] :
       {std::tuple<std::string, const F&, const F&>{"forcing.wind.", s.wind, declared.wind},
        {"forcing.current.", s.current, declared.current}}) {
    d.expect(prefix + "type", parsed, declared_forcing, &F::type);
    d.expect(prefix + "u_m_per_s", parsed, declared_forcing, &F::u);
    d.expect(prefix + "v_m_per_s", parsed, declared_forcing, &F::v);
    d.expect(prefix + "file", parsed, declared_forcing, &F::file);
    d.expect(prefix + "u_variable", parsed, declared_forcing, &F::u_variable);
    d.expect(prefix + "v_variable", parsed, declared_forcing, &F::v_variable);
    d.expect(prefix + "grid_crs", parsed, declared_forcing, &F::grid_crs);
    d.expect(prefix + "scale", parsed, declared_forcing, &F::scale);
  }
  d.expect("forcing.wind.period_days", s.wind, declared.wind, &F::period);
  d.expect("forcing.wind.amplitude_m_per_s", s.wind, declared.wind, &F::amplitude);
  d.expect("forcing.current.gyre_speed_m_per_s", s.current, declared.current, &F::gyre_speed);
  d.expect("forcing.current.drift_speed_m_per_s", s.current, declared.current, &F::drift_speed);

  using Dm = DomainParameters;
  const Dm& m = s.domain;
  const Dm& md = declared.domain;
  d.expect("domain.type", m, md, &Dm::type);
  d.expect("domain.projection", m, md, &Dm::projection);
  d.expect("domain.min_latitude_deg", m, md, &Dm::min_latitude);  // deg in the struct too
  d.expect("domain.coastline_file", m, md, &Dm::coastline_file);
  d.expect("domain.x_min_km", m, md, &Dm::x_min);
  d.expect("domain.x_max_km", m, md, &Dm::x_max);
  d.expect("domain.y_min_km", m, md, &Dm::y_min);
  d.expect("domain.y_max_km", m, md, &Dm::y_max);
  d.expect("domain.west", m, md, &Dm::west);
  d.expect("domain.east", m, md, &Dm::east);
  d.expect("domain.south", m, md, &Dm::south);
  d.expect("domain.north", m, md, &Dm::north);
  d.expect("domain.constriction_x_km", m, md, &Dm::constriction_x);
  d.expect("domain.constriction_gap_km", m, md, &Dm::constriction_gap);
  d.expect("domain.constriction_length_km", m, md, &Dm::constriction_length);

  // The parsed frame is resolved from the domain box when forcing.frame_side_km is 0.
  d.expectRaw("forcing.frame_x_min_km", 1.0e3, declared.frame.x0);
  d.expectRaw("forcing.frame_y_min_km", 1.0e3, declared.frame.y0);
  d.expectRaw("forcing.frame_side_km", 1.0e3, declared.frame.side);

  using O = OutputParameters;
  d.expect("output.interval_hours", s.output, declared.output, &O::interval);
  d.expect("output.restart_interval_days", s.output, declared.output, &O::restart_interval);

  const std::set<std::string> without_struct_default = {
      // InitialParameters::ice_region: empty (the whole domain) in scene.h, a 2e9 km box here.
      "initial.ice_x_min_km", "initial.ice_x_max_km", "initial.ice_y_min_km",
      "initial.ice_y_max_km",
      // Read by the assimilation layer by key (Scene::number), not through a scene.h struct.
      "assimilation.method", "assimilation.nudging_form", "assimilation.velocity_window_hours",
      "assimilation.radius_km", "assimilation.time_scale_hours", "assimilation.max_gap_hours",
      "assimilation.interpolation_length_km", "assimilation.position_error_m",
      "assimilation.position_relaxation", "assimilation.position_time_scale_hours",
      "assimilation.grid_spacing_km", "assimilation.correction_spacing_km",
      "assimilation.correction_width_factor", "assimilation.correction_sd_m_per_s",
      "assimilation.correction_difference_sd_m_per_s", "assimilation.correction_x_min_km",
      "assimilation.correction_x_max_km", "assimilation.correction_y_min_km",
      "assimilation.correction_y_max_km"};
  EXPECT_EQ(d.unchecked(without_struct_default), std::vector<std::string>{})
      << "schema keys with no default check: add them above";
}

}  // namespace
}  // namespace seaice
