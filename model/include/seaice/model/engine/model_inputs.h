#pragma once
// The immutable inputs of a scene, loaded once and shared by any number of Models (ensembles,
// parameter sweeps, finite-difference Jacobians): the map projection, the shore (GSHHG coastline,
// land mask with distance to the coast, coastal cell positions, or the idealized box), PIOMAS
// thickness and the wind and current fields (gridded NetCDF fields read whole into memory).
//
// Hold them by std::shared_ptr<const ModelInputs>; a Model keeps its inputs alive.
//
// Threads: every method is const and may be called from any number of threads at once. Nothing
// here caches on use. PROJ contexts are not thread-safe, so MapProjection gives each thread its
// own context for its CRS (projection.h); fields on longitude/latitude grids, PIOMAS lookups by
// lon/lat and the Coriolis parameter by latitude are therefore safe from several models in
// several threads. Grids in the model plane's CRS (the Arctic scene's wind) need no PROJ at all.
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "seaice/model/geometry/geometry.h"
#include "seaice/model/geometry/projection.h"
#include "seaice/model/inputs/forcing.h"
#include "seaice/model/inputs/piomas.h"
#include "seaice/model/processes/shore.h"
#include "seaice/model/scene/scene.h"

namespace seaice {

class ModelInputs {
 public:
  // Loads what the scene needs; throws SceneError or std::runtime_error naming the file as the
  // readers do.
  explicit ModelInputs(const Scene& scene);
  static std::shared_ptr<const ModelInputs> load(const Scene& scene);
  ~ModelInputs();
  ModelInputs(const ModelInputs&) = delete;
  ModelInputs& operator=(const ModelInputs&) = delete;

  const MapProjection* projection() const { return projection_.get(); }  // map-projected only
  const PiomasThickness* piomas() const { return piomas_.get(); }        // PIOMAS scenes only
  const Shore& shore() const { return *shore_; }
  const VectorField& wind() const { return *wind_; }
  // The wind shared, for a correction that scales it (the cycled analysis's wind scale).
  const std::shared_ptr<const VectorField>& sharedWind() const { return wind_; }
  const VectorField& current() const { return *current_; }
  const std::vector<Point2>& coastalCellPositions() const { return coast_; }  // m

  // Throws SceneError naming the first scene key whose value differs from the scene these inputs
  // were loaded from and changes what they hold (domain, coast spacing, forcing, start date,
  // PIOMAS). Physics and numerics otherwise may differ freely.
  void checkServes(const Scene& scene) const;

  // The same inputs with `correction` (m/s, model plane) added to the ocean current, U_w + dU,
  // sharing everything else (coast, land mask, PIOMAS, wind) with `base`: the hook through which a
  // forcing correction estimated from trajectories (a mean current the scene lacks) enters the
  // model. checkServes() answers as for `base`.
  static std::shared_ptr<const ModelInputs> withCurrentCorrection(
      const std::shared_ptr<const ModelInputs>& base,
      std::shared_ptr<const VectorField> correction);
  // The same for both forcing fields: `wind_correction` (m/s, the 10 m wind, whose stress the
  // model's drag law makes) added to the wind and `current_correction` to the current; a null
  // correction leaves its field as in `base`. The sequential analysis's forcing corrections
  // (cycled_analysis.h) enter the model here.
  static std::shared_ptr<const ModelInputs> withForcingCorrections(
      const std::shared_ptr<const ModelInputs>& base,
      std::shared_ptr<const VectorField> wind_correction,
      std::shared_ptr<const VectorField> current_correction);

 private:
  ModelInputs() = default;
  std::vector<std::pair<std::string, std::string>> defining_values_;  // key, value
  // Shared, so that inputs derived from these (withCurrentCorrection) hold the same objects.
  std::shared_ptr<const MapProjection> projection_;
  std::shared_ptr<const PiomasThickness> piomas_;
  std::shared_ptr<const Shore> shore_;
  std::shared_ptr<const VectorField> wind_, current_;
  std::vector<Point2> coast_;
};

}  // namespace seaice
