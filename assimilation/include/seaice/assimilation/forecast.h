#pragma once
// Forecasts from the cycled analysis: `seaice forecast SCENE --buoys PATH --output DIR --days D
// --lead-days N [--split K/N | --exclude-buoys ...] [--threads N]` (docs/assimilation.md,
// "Forecasts").
//
// The filter (cycled_analysis.h, with the scene's [assimilation] settings) runs over D days. At
// every analysis time t_k after the first (so that each forecast starts from an analysis that has
// seen the observations up to t_k and none after), a forecast model starts from the analysis
// model's state and runs N days with the analysed corrections propagated as the filter would
// (A^n z^a on day n: they decay with their decorrelation times), and a second one from the free
// run's state at t_k (the same model without corrections and without any observation). Each
// scored buoy with a fix at t_k starts a passive point there in both. On lead day n the buoy's
// observed velocity over [t_k + (n-1) T, t_k + n T] (T = the analysis cycle; displacement over
// time) is compared with
//  - the forecast: its point's displacement over the same day,
//  - the free run: its point's displacement in the free forecast,
//  - persistence: the buoy's own observed velocity over the day before t_k,
//  - climatology: the NSIDC-0116 monthly mean at the buoy's observed position in the middle of
//    the day (zero where it has none; map-projected scenes only),
// on the buoy-days where all exist. Scored buoys: the withheld ones (`--split` or
// `--exclude-buoys`); with none withheld, the used ones (their future is not seen by a forecast
// either), which DIR/forecast.json says.
//
// Outputs: DIR/forecast.json (`leads`: {lead_days, buoy_days, rms_forecast_m_per_s,
// rms_persistence_m_per_s, rms_free_m_per_s, rms_climatology_m_per_s}, the settings, the
// analysis's own diagnostics as in assimilation.json's `analysis`) and DIR/report.md with the
// table and, where /usr/bin/python3 has matplotlib, the figure DIR/forecast_rms.png of RMS
// against lead time. forecast.json is written last through its temporary, so a failed run leaves
// none.
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "seaice/assimilation/observed_trajectories.h"
#include "seaice/model/engine/model_inputs.h"
#include "seaice/model/scene/scene.h"

namespace seaice {

struct ForecastOptions {
  std::string buoys;   // buoy source (for the CLI)
  std::string output;  // DIR
  double days = -1.0;  // D (whole days; < 0: the scene's duration)
  int lead_days = 3;   // N
  BuoySelection selection;
  int threads = 0;  // OpenMP threads of each model (0: half the cores, at least 1)
  bool quiet = true;
  bool figure = true;  // DIR/forecast_rms.png through /usr/bin/python3 and matplotlib
  bool IsValid(std::string* error) const;
};

struct LeadScore {
  int lead_days = 0;
  long buoy_days = 0;
  double rms_forecast = 0.0, rms_persistence = 0.0, rms_free = 0.0;   // m/s
  double rms_climatology = std::numeric_limits<double>::quiet_NaN();  // m/s; NaN: no climatology
};

struct ForecastResult {
  std::vector<LeadScore> leads;  // lead 1..N
  bool scored_withheld = true;   // false: no buoy withheld, the used ones scored
  std::size_t used = 0, withheld = 0;
  double wall_seconds = 0.0;
};

// Throws std::invalid_argument for invalid options or settings, SceneError for scene problems,
// std::runtime_error for failures (naming the file).
ForecastResult runForecasts(const Scene& scene, const ForecastOptions& options);
// The same with the observations given (twins on idealized planes: no climatology).
ForecastResult runForecasts(const Scene& scene, const ObservationSet& observations,
                            const ForecastOptions& options,
                            std::shared_ptr<const ModelInputs> inputs = nullptr);

}  // namespace seaice
