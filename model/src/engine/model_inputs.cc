#include "seaice/model/engine/model_inputs.h"

#include <sstream>

namespace seaice {

namespace {

bool needsPiomas(const Scene& scene) {
  return scene.initial.type == "piomas" || scene.cells.creation_mask == "piomas";
}

std::string exact(double value) {
  std::ostringstream out;
  out.precision(17);
  out << value;
  return out.str();
}

// The scene keys the inputs are built from, each with its resolved value (SI units), in a fixed
// order. Two scenes with equal lists load identical inputs.
std::vector<std::pair<std::string, std::string>> definingValues(const Scene& s) {
  std::vector<std::pair<std::string, std::string>> v = {
      {"scene.start_date", s.info.start_date},
      {"domain.type", s.domain.type},
      {"domain.projection", s.domain.projection},
      {"domain.min_latitude_deg", exact(s.domain.min_latitude)},
      {"domain.coastline_file", s.domain.coastline_file},
      {"domain.x_min_km", exact(s.domain.x_min)},
      {"domain.x_max_km", exact(s.domain.x_max)},
      {"domain.y_min_km", exact(s.domain.y_min)},
      {"domain.y_max_km", exact(s.domain.y_max)},
      {"domain.west", s.domain.west},
      {"domain.east", s.domain.east},
      {"domain.south", s.domain.south},
      {"domain.north", s.domain.north},
      {"domain.constriction_x_km", exact(s.domain.constriction_x)},
      {"domain.constriction_gap_km", exact(s.domain.constriction_gap)},
      {"domain.constriction_length_km", exact(s.domain.constriction_length)},
      {"numerics.coast_spacing_km", exact(s.numerics.coast_spacing)},
      {"forcing.frame_x_min_km", exact(s.frame.x0)},
      {"forcing.frame_y_min_km", exact(s.frame.y0)},
      {"forcing.frame_side_km", exact(s.frame.side)},
      {"initial.type / cells.creation_mask (\"piomas\" or not)", needsPiomas(s) ? "yes" : "no"},
      {"initial.piomas_directory", s.initial.piomas_directory},
  };
  auto add_forcing = [&](const std::string& prefix, const VectorForcingParameters& f) {
    v.emplace_back(prefix + ".type", f.type);
    v.emplace_back(prefix + ".u_m_per_s", exact(f.u));
    v.emplace_back(prefix + ".v_m_per_s", exact(f.v));
    v.emplace_back(prefix + ".period_days", exact(f.period));
    v.emplace_back(prefix + ".amplitude_m_per_s", exact(f.amplitude));
    v.emplace_back(prefix + ".file", f.file);
    v.emplace_back(prefix + ".u_variable", f.u_variable);
    v.emplace_back(prefix + ".v_variable", f.v_variable);
    v.emplace_back(prefix + ".grid_crs", f.grid_crs);
    v.emplace_back(prefix + ".scale", exact(f.scale));
    v.emplace_back(prefix + ".gyre_speed_m_per_s", exact(f.gyre_speed));
    v.emplace_back(prefix + ".drift_speed_m_per_s", exact(f.drift_speed));
  };
  add_forcing("forcing.wind", s.wind);
  add_forcing("forcing.current", s.current);
  return v;
}

}  // namespace

ModelInputs::ModelInputs(const Scene& scene) : defining_values_(definingValues(scene)) {
  std::unique_ptr<MapProjection> projection;
  if (scene.domain.type == "coastline") {
    projection = std::make_unique<MapProjection>(scene.domain.projection);
  }
  if (needsPiomas(scene)) {
    if (!projection) {
      throw SceneError(
          "initial.type / cells.creation_mask = \"piomas\" need domain.type = \"coastline\"");
    }
    const std::string dir = scene.initial.piomas_directory.empty()
                                ? PiomasThickness::defaultDirectory()
                                : scene.initial.piomas_directory;
    piomas_ = std::make_shared<PiomasThickness>(dir, *projection);
  }
  shore_ = makeShore(scene, projection.get());
  wind_ = makeWindField(scene, projection.get());
  current_ = makeCurrentField(scene, projection.get());
  coast_ = shore_->coastalCellPositions();
  projection_ = std::move(projection);
}

std::shared_ptr<const ModelInputs> ModelInputs::withCurrentCorrection(
    const std::shared_ptr<const ModelInputs>& base, std::shared_ptr<const VectorField> correction) {
  if (!base || !correction) {
    throw std::invalid_argument("ModelInputs::withCurrentCorrection: null inputs or correction");
  }
  return withForcingCorrections(base, nullptr, std::move(correction));
}

std::shared_ptr<const ModelInputs> ModelInputs::withForcingCorrections(
    const std::shared_ptr<const ModelInputs>& base,
    std::shared_ptr<const VectorField> wind_correction,
    std::shared_ptr<const VectorField> current_correction) {
  if (!base) throw std::invalid_argument("ModelInputs::withForcingCorrections: null inputs");
  // std::make_shared cannot reach the private constructor.
  std::shared_ptr<ModelInputs> derived(new ModelInputs());
  derived->defining_values_ = base->defining_values_;
  derived->projection_ = base->projection_;
  derived->piomas_ = base->piomas_;
  derived->shore_ = base->shore_;
  derived->wind_ = wind_correction
                       ? std::make_shared<SumField>(base->wind_, std::move(wind_correction))
                       : base->wind_;
  derived->current_ =
      current_correction ? std::make_shared<SumField>(base->current_, std::move(current_correction))
                         : base->current_;
  derived->coast_ = base->coast_;
  return derived;
}

ModelInputs::~ModelInputs() = default;

std::shared_ptr<const ModelInputs> ModelInputs::load(const Scene& scene) {
  return std::make_shared<const ModelInputs>(scene);
}

void ModelInputs::checkServes(const Scene& scene) const {
  const auto values = definingValues(scene);
  for (std::size_t k = 0; k < values.size(); ++k) {
    if (values[k].second != defining_values_[k].second) {
      throw SceneError("scene key " + values[k].first +
                       " differs from the scene the shared inputs were loaded for (\"" +
                       values[k].second + "\" against \"" + defining_values_[k].second +
                       "\", SI units): load inputs for this scene");
    }
  }
}

}  // namespace seaice
