// The cycled analysis with forcing corrections (cycled_analysis.h).
#include "seaice/assimilation/cycled_analysis.h"

#include <spdlog/spdlog.h>

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "analysis_cycle.h"
#include "seaice/assimilation/passive_points.h"

namespace seaice {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double rmsOf(const std::vector<CycleInnovation>& all, std::size_t first, bool used) {
  double sum = 0.0;
  long n = 0;
  for (std::size_t i = first; i < all.size(); ++i) {
    if (all[i].used != used) continue;
    sum += all[i].u * all[i].u + all[i].v * all[i].v;
    ++n;
  }
  return n > 0 ? std::sqrt(sum / n) : kNaN;
}

}  // namespace

CycledAnalysis::CycledAnalysis(const Scene& scene, const ObservationSet& observations,
                               std::shared_ptr<const ModelInputs> base,
                               const CycledAnalysisSettings& settings, double start, double end,
                               int threads)
    : observations_(observations),
      settings_(settings),
      scene_(scene),
      start_(start),
      end_(end),
      threads_(std::max(1, threads)),
      filter_(std::make_unique<Filter>()) {
  std::string error;
  if (!settings_.IsValid(&error)) throw std::invalid_argument(error);
  if (!base) throw std::invalid_argument("cycled analysis: no model inputs");
  full_step_ = cycleFullStep(scene, settings_.cycle);
  grid_ = analysisCorrectionGrid(observations_, start_, end_, settings_.spacing,
                                 settings_.width_factor);
  current_ = std::make_shared<CycledCorrectionField>("analysed-current-correction", grid_);
  wind_ = std::make_shared<CycledCorrectionField>("analysed-wind-correction", grid_);
  std::shared_ptr<const VectorField> wind_correction = wind_;
  if (settings_.wind_scale_sd > 0.0) {
    base_wind_ = base->sharedWind();
    wind_scale_ = std::make_shared<WindScaleField>(base_wind_);
    wind_correction = std::make_shared<SumField>(wind_, wind_scale_);
  }
  inputs_ = ModelInputs::withForcingCorrections(base, wind_correction, current_);
  filter_->z = Eigen::VectorXcd::Zero(coefficients());
  error_raster_ = analysisErrorRaster(grid_);
}

CycledAnalysis::~CycledAnalysis() = default;

bool CycledAnalysis::isAnalysisTime(double time) const {
  if (time < start_ - 1e-6 || time >= end_ - 1e-6) return false;
  const double k = (time - start_) / settings_.cycle;
  return std::abs(k - std::round(k)) * settings_.cycle < 1.0;
}

void CycledAnalysis::observe(const SubstepView& view) {
  for (CyclePoints* points : {&analysis_points_, &smoothed_points_}) {
    if (points->tracker) points->tracker->observe(view);
  }
  if (carried_points_ && !carried_fixes_.empty()) carried_points_->observe(view);
}

void CycledAnalysis::setForecastCorrections(int cycles_ahead) {
  setCorrectionFields(propagated(std::max(0, cycles_ahead) * settings_.cycle));
}

Eigen::VectorXcd CycledAnalysis::propagated(double time) const {
  const int centres = grid_.centres();
  Eigen::VectorXcd z = filter_->z;
  z.head(centres) *= std::exp(-time / settings_.current_time);
  z.segment(centres, centres) *= std::exp(-time / settings_.wind_time);
  if (wind_scale_) z(2 * centres) *= std::exp(-time / settings_.wind_scale_time);
  return z;
}

void CycledAnalysis::finish() {
  harvestAnalysisCycle();
  forecast_.reset();
  carried_points_.reset();
}

void CycledAnalysis::analyse(const Model& model) {
  harvestAnalysisCycle();
  Cycle cycle = beginCycle(model);
  takeInnovations(cycle, runCycleForecast(cycle, &cycle.gamma));
  const bool analysable = fitCycleCovariance(cycle);
  // The analysis run's passive points over this cycle, from the same observed positions.
  {
    std::vector<std::size_t> rows;
    for (std::size_t row = cycle.first; row < innovations_.size(); ++row) rows.push_back(row);
    startCyclePoints(analysis_points_, std::move(rows), cycle.t0, model);
  }
  // What the smoother needs of this cycle (the misfits after the analysis run, in smooth()).
  SmootherCycle record;
  record.time = cycle.t0;
  record.forecast = cycle.zf.head(2 * grid_.centres());
  record.a_current = cycle.a_current;
  record.a_wind = cycle.a_wind;
  record.response = response_;
  record.wind_response = cycle.gamma;
  if (!analysable) {
    keepUnanalysedCycle(cycle, std::move(record));
    return;
  }
  fitBackground(cycle);
  updateCorrections(cycle);
  keepAnalysedCycle(cycle, std::move(record));
}

void CycledAnalysis::setCorrectionFields(const Eigen::VectorXcd& z) {
  const int centres = grid_.centres();
  std::vector<std::complex<double>> c(z.data(), z.data() + centres);
  std::vector<std::complex<double>> w(z.data() + centres, z.data() + 2 * centres);
  current_->set(c);
  wind_->set(w);
  if (wind_scale_) wind_scale_->set(z(2 * centres));
}

CycledAnalysis::Cycle CycledAnalysis::beginCycle(const Model& model) {
  Cycle c;
  c.t0 = model.time();
  c.t1 = std::min(c.t0 + settings_.cycle, end_);
  c.length = c.t1 - c.t0;
  c.index = static_cast<long>(std::lround((c.t0 - start_) / settings_.cycle));
  c.a_current = std::exp(-c.length / settings_.current_time);
  c.a_wind = std::exp(-c.length / settings_.wind_time);
  c.a_scale = std::exp(-c.length / settings_.wind_scale_time);

  // z^f = A z^a: the corrections the forecast (and, without observations, the cycle) runs with.
  c.zf = propagated(c.length);
  setCorrectionFields(c.zf);

  // The forecast over the cycle, with a passive point at every buoy observed at both ends, and
  // one for every fix interval of (1') that ends in the cycle.
  if (!forecast_) {
    forecast_ = std::make_unique<Model>(scene_, inputs_, ModelOptions{.threads = threads_});
  }
  if (!carried_points_) startCarriedPoints(model);
  for (const CycleDisplacement& o :
       cycleDisplacements(observations_, settings_, carried_fixes_, c.t0, c.t1)) {
    CycleInnovation e;
    e.cycle = c.index;
    e.trajectory = o.trajectory;
    e.used = o.used;
    e.start_time = o.start_time;
    e.start_x = o.start_x;
    e.start_y = o.start_y;
    e.end_time = o.end_time;
    e.end_x = o.end_x;
    e.end_y = o.end_y;
    e.interval = o.interval;
    e.x = 0.5 * (o.start_x + o.end_x);
    e.y = 0.5 * (o.start_y + o.end_y);
    if (o.carried >= 0) {
      // The analysis run's point carried from the first fix, at t0.
      const auto& rec = carried_points_->recorded(static_cast<std::size_t>(o.carried));
      if (rec.empty() || !rec.back().valid || std::abs(rec.back().time - c.t0) > 1.0) continue;
      e.start_time = c.t0;
      e.start_x = rec.back().x;
      e.start_y = rec.back().y;
    }
    if (o.interval != c.length) e.share = (o.end_time - e.start_time) / o.interval;
    c.segments.push_back(e);
  }
  c.state = model.state();
  return c;
}

std::vector<TrackedPosition> CycledAnalysis::runCycleForecast(const Cycle& c,
                                                              std::complex<double>* gamma) {
  forecast_->restore(c.state);
  PassivePointTracker tracker(settings_.model_operator);
  for (const CycleInnovation& e : c.segments) {
    tracker.add({observations_.trajectories[e.trajectory].id,
                 e.start_time,
                 e.start_x,
                 e.start_y,
                 {e.end_time}});
  }
  tracker.start(c.t0, forecast_->cells());
  const VectorField& wind = inputs_->wind();
  const VectorField& current = inputs_->current();
  std::complex<double> gamma_numerator(0.0, 0.0);
  double gamma_denominator = 0.0;
  for (double t = c.t0; t < c.t1 - 1e-6;) {
    t = std::min(t + full_step_, c.t1);
    forecast_->advanceTo(t, tracker.observer());
    if (gamma == nullptr) continue;
    const IceCells& cells = forecast_->cells();
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const Eigen::Vector2d w = wind.at(cells.x[i], cells.y[i], t);
      const Eigen::Vector2d u = current.at(cells.x[i], cells.y[i], t);
      const std::complex<double> wc(w.x(), w.y()), rel(cells.u[i] - u.x(), cells.v[i] - u.y());
      gamma_numerator += std::conj(wc) * rel;
      gamma_denominator += std::norm(wc);
    }
  }
  if (gamma != nullptr) {
    *gamma =
        gamma_denominator > 0.0 ? gamma_numerator / gamma_denominator : std::complex<double>(0.0);
  }
  std::vector<TrackedPosition> out(c.segments.size());
  for (std::size_t q = 0; q < c.segments.size(); ++q) {
    const auto& rec = tracker.recorded(q);
    if (!rec.empty()) out[q] = rec.back();
  }
  return out;
}

void CycledAnalysis::takeInnovations(Cycle& c, const std::vector<TrackedPosition>& forecast_ends) {
  const int centres = grid_.centres();
  // Innovations (1); the used ones also as the forcing error d + H z^f for the covariance fit.
  c.diag.time = c.t0;
  c.diag.wind_response = c.gamma;
  c.diag.response = response_;
  c.first = innovations_.size();
  for (std::size_t q = 0; q < c.segments.size(); ++q) {
    if (!forecast_ends[q].valid) continue;
    CycleInnovation d = c.segments[q];
    d.u = (d.end_x - forecast_ends[q].x) / d.interval;
    d.v = (d.end_y - forecast_ends[q].y) / d.interval;
    innovations_.push_back(d);
    if (d.used) {
      c.used_rows.push_back(innovations_.size() - 1);
      c.point_of_row.push_back(q);
    }
  }
  c.diag.used = static_cast<long>(c.used_rows.size());
  c.diag.withheld = static_cast<long>(innovations_.size() - c.first) - c.diag.used;
  c.diag.forecast_rms_used = rmsOf(innovations_, c.first, true);
  c.diag.forecast_rms_withheld = rmsOf(innovations_, c.first, false);

  const std::size_t m = c.used_rows.size();
  const int n = coefficients();
  c.h.resize(static_cast<Eigen::Index>(m), n);
  c.d.resize(static_cast<Eigen::Index>(m));
  // (1'): what the past cycles' corrections, where they differ from today's, made of a fix
  // interval's misfit (removed from d, so that d observes today's forcing error).
  c.past_offset.assign(m, {0.0, 0.0});
  for (std::size_t r = 0; r < m; ++r) {
    const CycleInnovation& e = innovations_[c.used_rows[r]];
    // The forcing error is taken as persistent over the fix interval: each past cycle j's share
    // s_j of it ran with the corrections z^a_j instead of today's z^f, which moved the point by
    // s_j H (z^a_j - z^f); with that removed, the misfit per time is H (e - z^f) for today's
    // error e, the H of (2). (An AR(1) weighting of the past shares by a^(k - j) instead
    // overshoots by 1 / sum_j s_j a^(k-j) wherever the error lives longer than the filter's
    // tau: measured, the steady wind twin of the tests was made worse than the free run.)
    // 0 for a displacement over the cycle.
    Eigen::VectorXcd past = Eigen::VectorXcd::Zero(n);  // sum_j s_j (z^f - z^a_j)
    const double ta = e.end_time - e.interval;
    for (long j = c.index - 1; j >= 0; --j) {
      const double s0 = start_ + static_cast<double>(j) * settings_.cycle;
      const double s1 = s0 + settings_.cycle;
      if (s1 <= ta + 1e-6) break;
      if (static_cast<std::size_t>(j) >= smoother_cycles_.size()) continue;
      const double sj = (std::min(s1, e.end_time) - std::max(s0, ta)) / e.interval;
      const std::size_t cj = static_cast<std::size_t>(j);
      past.head(2 * centres) += sj * (c.zf.head(2 * centres) - smoother_cycles_[cj].analysis);
      if (wind_scale_) past(2 * centres) += sj * (c.zf(2 * centres) - wind_scales_[cj]);
    }
    std::complex<double> offset(0.0, 0.0);
    for (int k = 0; k < centres; ++k) {
      const double phi = grid_.basis(k, e.x, e.y);
      c.h(r, k) = phi;  // (2)
      c.h(r, centres + k) = c.gamma * phi;
      offset += phi * (past(k) + c.gamma * past(centres + k));
    }
    if (wind_scale_) {
      // The scene's wind at the innovation, averaged over the cycle's full steps: epsilon's row.
      std::complex<double> wind_sum(0.0, 0.0);
      int steps = 0;
      for (double t = c.t0; t < c.t1 - 1e-6; ++steps) {
        t = std::min(t + full_step_, c.t1);
        const Eigen::Vector2d w = base_wind_->at(e.x, e.y, t);
        wind_sum += std::complex<double>(w.x(), w.y());
      }
      c.h(r, 2 * centres) = c.gamma * wind_sum / static_cast<double>(std::max(steps, 1));
      offset += c.h(r, 2 * centres) * past(2 * centres);
    }
    c.past_offset[r] = response_ * offset;
    c.d(r) = std::complex<double>(e.u, e.v) - c.past_offset[r];
    // The forcing error the fields' covariances describe: without epsilon's part.
    const std::complex<double> forcing_error =
        c.d(r) + (c.h.row(r).head(2 * centres) * c.zf.head(2 * centres))(0);
    forcing_innovations_.push_back(
        {c.index, e.trajectory, e.x, e.y, forcing_error.real(), forcing_error.imag()});
  }
  // Only the last `history` of them.
  c.oldest = c.index - static_cast<long>(std::floor(settings_.history / settings_.cycle));
  std::erase_if(forcing_innovations_, [&](const Innovation& e) { return e.cycle <= c.oldest; });
}

}  // namespace seaice
