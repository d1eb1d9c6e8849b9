#include "seaice/assimilation/observations_output.h"

#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>
#include <stdexcept>

#include "seaice/model/io/atomic_file.h"
#include "seaice/model/io/netcdf_file.h"
#include "seaice/observations/cf_trajectory_file.h"

namespace seaice {

void writeObservationsNetcdf(const std::string& path, const ObservationSet& observations,
                             const std::vector<ModelCounterpart>& model, const Scene& scene,
                             const MapProjection* projection) {
  using netcdf::Type;
  const auto& set = observations.trajectories;
  if (model.size() != set.size()) {
    throw std::invalid_argument(path + ": one model counterpart per trajectory expected");
  }
  std::size_t total = 0;
  for (std::size_t k = 0; k < set.size(); ++k) {
    if (model[k].x.size() != set[k].size() || model[k].y.size() != set[k].size()) {
      throw std::invalid_argument(path + ": model counterpart of '" + set[k].id +
                                  "' differs in length from its observations");
    }
    total += set[k].size();
  }
  constexpr double kFill = 9.96921e36;  // NetCDF's default double fill
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> time, x, y, lat, lon, mx, my, mlat, mlon;
  for (std::size_t k = 0; k < set.size(); ++k) {
    const ObservedTrajectory& t = set[k];
    for (std::size_t j = 0; j < t.size(); ++j) {
      time.push_back(t.time[j]);
      x.push_back(t.x[j]);
      y.push_back(t.y[j]);
      lat.push_back(t.latitude.size() == t.size() ? t.latitude[j] : nan);
      lon.push_back(t.longitude.size() == t.size() ? t.longitude[j] : nan);
      const double px = model[k].x[j], py = model[k].y[j];
      mx.push_back(px);
      my.push_back(py);
      if (projection != nullptr && std::isfinite(px) && std::isfinite(py)) {
        const LonLat ll = projection->inverse(Point2(px, py));
        mlat.push_back(ll.lat_deg);
        mlon.push_back(ll.lon_deg);
      } else {
        mlat.push_back(nan);
        mlon.push_back(nan);
      }
    }
  }
  for (auto* values : {&lat, &lon, &mx, &my, &mlat, &mlon}) {
    for (double& v : *values)
      if (!std::isfinite(v)) v = kFill;
  }

  // A failed write removes the temporary (atomic_file.h).
  writeFileAtomically(path, [&](const std::filesystem::path& temporary) {
    const std::string tmp = temporary.string();
    netcdf::File file(tmp, netcdf::Mode::kCreate);
    const CfTrajectoryFrame frame = defineCfTrajectoryFrame(
        file, set.size(), total, "seconds since " + scene.info.start_date + " 00:00:00");
    file.putText("title", "observed trajectories and their model counterparts");
    file.putText("scene", scene.info.name);
    file.putText("projection", projection ? scene.domain.projection : "cartesian");
    frame.trajectory_id.putText("long_name", "observed platform id (buoy id)");
    const netcdf::Variable v_used = file.defineVariable("used", Type::kByte, {frame.trajectory});
    v_used.putText("long_name", "1: assimilated, 0: withheld (scored only)");
    struct Field {
      const char* name;
      const char* standard_name;
      const char* long_name;
      const char* units;
      const std::vector<double>* values;
      std::optional<netcdf::Variable> var = std::nullopt;
    };
    std::vector<Field> fields = {
        {"lat", "latitude", "observed latitude", "degrees_north", &lat},
        {"lon", "longitude", "observed longitude", "degrees_east", &lon},
        {"x", "projection_x_coordinate", "observed x in the model plane", "m", &x},
        {"y", "projection_y_coordinate", "observed y in the model plane", "m", &y},
        {"model_lat", "", "latitude of the model's passive point at the observation time",
         "degrees_north", &mlat},
        {"model_lon", "", "longitude of the model's passive point at the observation time",
         "degrees_east", &mlon},
        {"model_x", "", "x of the model's passive point at the observation time", "m", &mx},
        {"model_y", "", "y of the model's passive point at the observation time", "m", &my},
    };
    for (Field& f : fields) {
      f.var = file.defineVariable(f.name, Type::kDouble, {frame.obs});
      if (*f.standard_name) f.var->putText("standard_name", f.standard_name);
      f.var->putText("long_name", f.long_name);
      f.var->putText("units", f.units);
      f.var->setFill(kFill);
    }
    frame.time.putText("coordinates", "time lat lon");
    file.endDefinitions();
    std::vector<std::string> ids;
    std::vector<signed char> used;
    std::vector<int> rows;
    for (const auto& t : set) {
      ids.push_back(t.id);
      used.push_back(t.used ? 1 : 0);
      rows.push_back(static_cast<int>(t.size()));
    }
    frame.trajectory_id.writeStrings(ids);
    v_used.write(used);
    frame.row_size.write(rows);
    frame.time.write(time);
    for (const Field& f : fields) f.var->write(*f.values);
    file.close();
  });
}

// The passive points of every trajectory (used and withheld) from its first observation in
// [0, end] to its last one there. A trajectory without one there gets a point that never starts
// (start after the end), so point k is trajectory k (BuoyNudging's position relaxation).
PassivePointTracker observationTracker(const ObservationSet& observations,
                                       const ObservationOperatorSettings& settings, double end,
                                       double begin) {
  PassivePointTracker tracker(settings);
  for (const ObservedTrajectory& t : observations.trajectories) {
    PassivePoint point;
    point.label = t.id;
    std::size_t first = t.size();
    for (std::size_t j = 0; j < t.size(); ++j) {
      if (t.time[j] >= begin && t.time[j] <= end) {
        if (first == t.size()) first = j;
        point.times.push_back(t.time[j]);
      }
    }
    if (first < t.size()) {
      point.start_time = t.time[first];
      point.start_x = t.x[first];
      point.start_y = t.y[first];
    } else {
      point.start_time = end + 86400.0;  // never reached
      point.start_x = t.size() > 0 ? t.x[0] : 0.0;
      point.start_y = t.size() > 0 ? t.y[0] : 0.0;
    }
    tracker.add(std::move(point));
  }
  return tracker;
}

// The model positions of the passive points at each observation time (NaN where none).
std::vector<ModelCounterpart> modelCounterparts(const ObservationSet& observations,
                                                const PassivePointTracker& tracker) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<ModelCounterpart> out(observations.trajectories.size());
  for (std::size_t k = 0; k < out.size(); ++k) {
    const ObservedTrajectory& t = observations.trajectories[k];
    out[k].x.assign(t.size(), nan);
    out[k].y.assign(t.size(), nan);
    const auto& recorded = tracker.recorded(k);
    std::size_t j = 0;
    for (const TrackedPosition& p : recorded) {
      while (j < t.size() && t.time[j] < p.time - 1e-6) ++j;
      if (j == t.size()) break;
      if (std::abs(t.time[j] - p.time) <= 1e-6 && p.valid) {
        out[k].x[j] = p.x;
        out[k].y[j] = p.y;
      }
    }
  }
  return out;
}

}  // namespace seaice
