#pragma once
// Scene files (TOML): every setting of a run, with defaults, units and ranges in one schema.
//
// A scene is read from a TOML file, overridden by `--set section.key=value` strings, validated
// against the schema (unknown key, wrong type, out-of-range value and unknown choice are refused
// with a message naming the key), and resolved: every default written out, so that the `scene.toml`
// a run leaves behind reproduces it exactly. Units follow the key's suffix (_km, _deg, _days,
// _m_per_s, ...); inside the model everything is SI (the typed structs below hold SI values).
//
// Each key is declared once, in the schema (scene_keys_*.cc: its field below, range or choices,
// units and meaning); its default is the initializer of its field here, which the schema reads
// back in the key's units. So a default Scene and the parse of an empty file are the same scene
// (tests/model/scene_defaults_test.cc).
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "seaice/model/geometry/geometry.h"

namespace seaice {

struct SceneInfo {
  std::string name = "unnamed";
  std::string description;
  std::string start_date = "2000-01-01";  // UTC, YYYY-MM-DD
  double duration = 10.0 * 86400.0;       // s
};

struct PhysicsParameters {
  double air_drag_coefficient = 0.0012;           // 1, C_g (paper Table 1)
  double air_turning_angle = 0.5235987755982988;  // rad, alpha = 30 deg
  double water_drag_coefficient = 0.0055;  // 1, C_w (Table 1 prints 0.055; see docs/physics.md)
  double water_turning_angle = 0.4363323129985824;  // rad, beta = 25 deg
  std::string water_drag = "quadratic";  // the ocean drag law (water_drag.h)
  double ice_strength_pstar = 5000.0;               // N/m^2, P*
  double ice_strength_c = 20.0;                     // 1, C in P = P* h exp(-C (1 - A))
  double ellipse_aspect_ratio = 2.0;                // 1, e
  double viscosity_cap = 2.5e8;                     // s, zeta_max = viscosity_cap * P (Hibler 1979)
  bool replacement_pressure = false;    // Hibler 1979 uses -P/2; Hunke (2001) replaces it
  double minimum_bulk_viscosity = 0.0;  // kg/s, zeta_min (Hibler 1979: 4e8; 0: none, LS03)
  // "advected" (continuity: h and A follow the ice) | "held-in-place" (h and A at each cell are the
  // initial state's at its position, as CICE's ktransport = -1 holds them on its grid) |
  // "held-with-cells" (each cell keeps its h and A).
  std::string ice_fields = "advected";
  double new_ice_thickness = 0.1;        // m, h0
  double coastal_force_length = 25.0e3;  // m, L_coast
  // How coasts hold the ice, one treatment at a time: "wall-contact" (the wall takes the normal
  // force that stops a cell in the contact band, numerics.wall_contact_fraction) or
  // "coastal-force" (the paper's repulsive F_coast exp(-r / L_coast)).
  std::string coast_treatment = "wall-contact";
  double coastal_force = 0.1;     // N/m^2, F_coast (coast_treatment = "coastal-force" only)
  double coast_thickness = 10.0;  // m, thickness of the fixed coastal cells
  double coast_cell_area = 0.0;   // m^2, area of the fixed coastal cells; 0 = coast x ice spacing
  bool coast_lends_strength = false;  // paper: coastal h, A enter the stress-point interpolation
  std::string rheology = "viscous-plastic";     // "viscous-plastic" | "none"
  std::string thermodynamics = "growth-table";  // "growth-table" | "none"
  std::string growth_table_file;                // empty: the shipped default table
  std::string coriolis = "constant";  // "constant" (f from coriolis_latitude) | "latitude"
  double coriolis_latitude = 1.3089969389957472;  // rad, 75 N for constant f
  double coriolis_parameter = 0.0;                // 1/s; if > 0 overrides coriolis_latitude
  double ice_density = 900.0;                     // kg/m^3
  double snow_density = 330.0;                    // kg/m^3
  double water_density = 1026.0;                  // kg/m^3
  double air_density = 1.3;                       // kg/m^3
  std::string sea_surface_tilt = "none";  // "none" | "geostrophic" (-m g grad H = m f k x U_w)
  bool stresses_scaled_by_compactness = false;  // CICE scales air and water stress by A
  double minimum_inertial_thickness = 0.05;     // m, floor on h in the inertia m = rho h
};

struct NumericsParameters {
  double initial_spacing = 100.0e3;    // m, Delta x
  double coast_spacing = 25.0e3;       // m
  int neighbours = 20;                 // N_neibs
  double sph_length = 150.0e3;         // m, L
  double smoothing_length = 100.0e3;   // m, L_smth (0 = off)
  std::string kernel = "gaussian";     // "gaussian" | "wendland-c2" | "cubic-spline"
  std::string gradient = "corrected";  // "corrected" | "standard" (paper eq. 5)
  std::string integrator = "rkf45";    // "rkf45" | "rk2" | "rk4" | "rkck" | "rk8pd"
  int coast_neighbours = 8;  // coastal cells per list after the N ice neighbours (0: shared)
  bool voronoi_coastal_cells = false;  // paper: coastal cells bound the ice cells' Voronoi areas
  double voronoi_reach_fraction =
      1.5;                         // of the local spacing: Voronoi cells clipped to it (0: off)
  bool free_edge_pressure = true;  // the open-water face of a cell pushes it outward by P/2
  std::string stress_point_interpolation = "linear";    // "linear" | "shepard" (paper)
  std::string stress_solver = "mevp";                   // "mevp" | "explicit" (paper)
  std::string stress_divergence = "energy-consistent";  // | "centred" (paper)
  double mevp_outer_step = 7200.0;                      // s, longest outer step
  int mevp_subcycles = 30;                              // 1, per block
  double mevp_residual_target = 0.01;  // 1, blocks until the global VP residual is below (0: off)
  double mevp_cell_residual_target = 0.04;  // 1, ... and the cells' 95th percentile (0: off)
  double mevp_stagnation_ratio = 0.95;      // 1, 3 blocks without a new best by it end the step
  int mevp_max_subcycles = 20000;           // 1, per outer step, with a residual target
  double mevp_alpha = 1.0;                  // 1, smallest alpha
  double mevp_beta = 1.0;                   // 1, smallest beta
  double mevp_stability_factor = 0.0;       // 1, c in alpha = beta = sqrt(c gamma); 0: the form's
  double position_tolerance = 25.0;         // m, e_x
  double velocity_tolerance = 1.0e-4;       // m/s, e_u
  double full_step = 43200.0;               // s, Delta t = 0.5 day
  double neighbour_update = 86400.0;        // s
  double voronoi_update_interval = 7200.0;  // s, areas retessellated within a full step (0: paper)
  bool adaptive_sph_length = false;         // SPH length follows the local spacing (refinements)
  double stress_point_offset_fraction = 0.25;  // of initial_spacing (paper: 1/4)
  double wall_contact_fraction = 0.25;  // of the local spacing: walls stop cells there (0: paper)
  double initial_substep = 60.0;        // s, first trial step of the adaptive integrator
  long long max_substeps_per_full_step = 200000;  // guard against a stalled integration
};

struct CellParameters {
  std::string management = "full";       // "full" | "none"
  double removal_thickness = 1.0e-4;     // m, cells whose mean thickness falls below are removed
  double merge_distance_fraction = 0.2;  // of initial_spacing
  double creation_distance_fraction = 0.75;  // of initial_spacing: gap that gets a new cell
  std::string creation_mask = "none";  // "none" | "piomas": new cells only where PIOMAS has ice
};

// A region with a finer initial spacing (LS03 "future work": variable number density).
struct Refinement {
  std::string name;
  Polygon region;        // m, model plane
  double spacing = 0.0;  // m
};

struct TracerRegion {
  std::string name;
  int id = 1;
  Polygon region;  // m, model plane
};

struct InitialParameters {
  std::string type = "uniform";  // "uniform" | "hunke2001" | "mehlmann2021" | "piomas"
  double thickness = 2.0;        // m, mean thickness h for uniform
  double compactness = 1.0;      // 1
  double snow_thickness = 0.0;   // m, snow on the ice-covered part
  double u = 0.0, v = 0.0;       // m/s
  Polygon ice_region;            // m; empty = the whole domain
  // "piomas": PIOMAS 1993 monthly mean thickness of the start month, interpolated to the cells.
  std::string piomas_directory;             // "" = data/piomas-1993 in the source tree
  double thickness_scale = 1.0;             // 1, multiplies the PIOMAS thickness
  double minimum_ice_thickness = 0.05;      // m, no cell where PIOMAS is thinner
  double full_compactness_thickness = 0.5;  // m, A = min(1, h / this) (docs/arctic.md)
  double coast_distance_fraction = 0.5;     // of initial_spacing: no cell closer to land
};

struct VectorForcingParameters {
  std::string type = "uniform";   // "uniform" | "hunke2001" | "mehlmann2021" | "zero" | ...
  double u = 0.0, v = 0.0;        // m/s, for uniform
  double period = 4.0 * 86400.0;  // s, for time-periodic analytic fields
  double amplitude = 15.0;        // m/s, for analytic fields with an amplitude
  // "gridded": a CF-NetCDF file (seaice/model/inputs/gridded_field.h).
  std::string file;  // path, relative to the scene file's folder or the source tree
  std::string u_variable = "ug", v_variable = "vg";
  std::string grid_crs = "EPSG:3413";  // "" = a longitude/latitude grid
  double scale = 1.0;                  // 1, multiplies the field
  // "arctic-circulation" (ocean only): peak speeds of the analytic gyre and drift.
  double gyre_speed = 0.03;   // m/s
  double drift_speed = 0.02;  // m/s
};

// The ocean current's defaults, where they are not the wind's (schema: forcing.current.*): no
// current, and a gridded current's variables u, v on a longitude/latitude grid.
VectorForcingParameters currentForcingDefaults();

struct DomainParameters {
  std::string type = "box";  // "box" (idealized) | "coastline" (real coast, map projection)
  // "coastline": the ocean north of min_latitude in the projection's plane, GSHHG coast; the
  // latitude circle is an open boundary (ice crossing it is exported).
  std::string projection = "EPSG:3413";
  double min_latitude = 65.0;  // deg
  std::string coastline_file;  // "" = Debian's gmt-gshhg-low binned file
  double x_min = 0.0, x_max = 1.0e6, y_min = 0.0, y_max = 1.0e6;  // m
  // Per side: "open" (cells leaving are removed and booked as export) or "wall" (a straight coast
  // of fixed cells just outside the side).
  std::string west = "open", east = "open", south = "open", north = "open";
  // Optional constriction for the channel scene: two triangular headlands on the south and north
  // walls, meeting the channel axis at x = constriction_x with the given gap width (0 = none).
  double constriction_x = 0.0;       // m
  double constriction_gap = 0.0;     // m
  double constriction_length = 0.0;  // m, along-channel half length of each headland
  Polygon box() const { return Polygon::rectangle(x_min, y_min, x_max, y_max); }
};

// Frame of the analytic forcing and initial fields (hunke2001, mehlmann2021): their x, y are
// measured from (x0, y0) and scaled by `side`. By default the frame is the domain box (side = its
// shorter side); the Hunke (2001) box sets it to the full 1280 km grid whose outer two rows are
// land.
struct AnalyticFrame {
  double x0 = 0.0, y0 = 0.0;  // m
  double side = 0.0;          // m; 0 = the domain's shorter side, origin the domain's corner
};

struct OutputParameters {
  double interval = 86400.0;      // s between cells.nc records
  double restart_interval = 0.0;  // s between restart files (0 = only at the end)
};

// A flux gate: a line between two points (lon/lat) across which ice area and volume transport
// are booked, positive to the right of the direction from the first to the second point.
struct FluxGate {
  std::string name;
  double lon1 = 0.0, lat1 = 0.0, lon2 = 0.0, lat2 = 0.0;  // deg
};

// A scene key's value: a number, an integer, a text or a flag.
using SceneValue = std::variant<double, long long, std::string, bool>;

struct Scene {
  SceneInfo info;
  PhysicsParameters physics;
  NumericsParameters numerics;
  CellParameters cells;
  InitialParameters initial;
  VectorForcingParameters wind;
  VectorForcingParameters current = currentForcingDefaults();
  AnalyticFrame frame;  // resolved: side > 0 always after parsing
  DomainParameters domain;
  OutputParameters output;
  std::vector<TracerRegion> tracers;
  std::vector<FluxGate> gates;
  std::vector<Refinement> refinements;
  // Initial spacing at a point: the finest refinement containing it, else numerics.initial_spacing.
  double localSpacing(const Point2& p) const;
  // Source-region tracer id at a point: the first [[tracers]] region containing it, else 0.
  int tracerAt(const Point2& p) const;
  // Every schema key's resolved value, by dotted path, in the units of the scene file (what
  // `seaice scene-keys` lists). The structs above are what the model reads; these are for code
  // that addresses parameters by key (assimilation settings, estimable parameters, sweeps).
  std::map<std::string, SceneValue> values;
  // The value of `key` as a number (integers converted), a flag or a text; throws SceneError
  // naming the key when the scene has no such key or it has another type.
  double number(const std::string& key) const;
  bool flag(const std::string& key) const;
  std::string text(const std::string& key) const;
  std::string resolved_toml;  // every key, defaults included, as written to scene.toml
  std::string source_path;    // the file it came from ("" for strings)
};

// Reads `path`, applies `overrides` ("section.key=value"), validates and resolves. Throws
// SceneError naming the file and key for any problem.
Scene loadScene(const std::string& path, const std::vector<std::string>& overrides = {});
Scene parseScene(const std::string& toml_text, const std::string& source_name,
                 const std::vector<std::string>& overrides = {});

struct SceneError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The scene with some keys set anew, in memory, through the same parser and schema as a scene file
// (the --set path): each pair is a key ("physics.air_drag_coefficient") and its value as TOML text
// ("0.0015", "\"corrected\"", "true"; text that is no TOML value is taken as a string). Every
// other key keeps its resolved value; relative data paths resolve as for the original file.
// Throws SceneError naming the key for an unknown key, a wrong type or a value out of range.
using SceneOverrides = std::vector<std::pair<std::string, std::string>>;
Scene withOverrides(const Scene& scene, const SceneOverrides& overrides);

// A data path from a scene: absolute as given; relative ones beside the scene file if they exist
// there, else in the project's source tree (so `data/...` works from any run directory).
std::string resolveDataPath(const std::string& path, const std::string& scene_path);

// The fields of `scene` that keys set, read back in their keys' units, by key (the keys read by
// name, such as the [assimilation] settings, are absent): what a scene file would have to say to
// give these fields.
std::map<std::string, SceneValue> sceneFieldValues(const Scene& scene);

// One line per key: path, type, default, range or choices, units, description (for `seaice
// scene-keys`).
std::string describeSceneKeys();

}  // namespace seaice
