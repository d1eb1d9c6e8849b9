// The cycled analysis with forcing corrections (cycled_analysis.h).
#include "seaice/assimilation/cycled_analysis.h"

#include <spdlog/spdlog.h>

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "seaice/assimilation/analysis_error_map.h"
#include "seaice/assimilation/passive_points.h"

namespace seaice {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Desroziers' R is kept above this share of the Hollingsworth-Loennberg nugget: where the analysis
// fits the used buoys closely, <d^a . d^f> falls, R with it, and the fit tightens further (the
// estimate's known feedback); a quarter of the nugget (half its sd) stops it there.
constexpr double kDesroziersFloor = 0.25;
constexpr double kNuggetFloor = 0.1;  // of C(0), the least share of R in the innovations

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

struct CycledAnalysis::Filter {
  Eigen::VectorXcd z;  // m/s, [current coefficients; wind coefficients], z^a of the last cycle
  Eigen::MatrixXcd p;  // m^2/s^2 per component, its covariance (empty before the first cycle)
};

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
  inputs_ = ModelInputs::withForcingCorrections(base, wind_, current_);
  const int n = 2 * grid_.centres();
  filter_->z = Eigen::VectorXcd::Zero(n);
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
  const int centres = grid_.centres();
  const double n = std::max(0, cycles_ahead);
  const double a_current = std::exp(-n * settings_.cycle / settings_.current_time);
  const double a_wind = std::exp(-n * settings_.cycle / settings_.wind_time);
  std::vector<std::complex<double>> c(centres), w(centres);
  for (int k = 0; k < centres; ++k) {
    c[k] = a_current * filter_->z(k);
    w[k] = a_wind * filter_->z(centres + k);
  }
  current_->set(c);
  wind_->set(w);
}

void CycledAnalysis::finish() {
  harvestAnalysisCycle();
  forecast_.reset();
  carried_points_.reset();
}

void CycledAnalysis::analyse(const Model& model) {
  harvestAnalysisCycle();
  const double t0 = model.time();
  const double t1 = std::min(t0 + settings_.cycle, end_);
  const double length = t1 - t0;  // s
  const int centres = grid_.centres();
  const long cycle = static_cast<long>(std::lround((t0 - start_) / settings_.cycle));
  const double a_current = std::exp(-length / settings_.current_time);
  const double a_wind = std::exp(-length / settings_.wind_time);

  // z^f = A z^a: the corrections the forecast (and, without observations, the cycle) runs with.
  Eigen::VectorXcd zf = filter_->z;
  zf.head(centres) *= a_current;
  zf.tail(centres) *= a_wind;
  const auto setFields = [&](const Eigen::VectorXcd& z) {
    std::vector<std::complex<double>> c(z.data(), z.data() + centres);
    std::vector<std::complex<double>> w(z.data() + centres, z.data() + 2 * centres);
    current_->set(c);
    wind_->set(w);
  };
  setFields(zf);

  // The forecast over the cycle, with a passive point at every buoy observed at both ends, and
  // one for every fix interval of (1') that ends in the cycle.
  if (!forecast_) {
    forecast_ = std::make_unique<Model>(scene_, inputs_, ModelOptions{.threads = threads_});
  }
  if (!carried_points_) startCarriedPoints(model);
  std::vector<CycleInnovation> segments;  // the displacements compared (geometry only)
  for (const CycleDisplacement& o :
       cycleDisplacements(observations_, settings_, carried_fixes_, t0, t1)) {
    CycleInnovation e;
    e.cycle = cycle;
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
      if (rec.empty() || !rec.back().valid || std::abs(rec.back().time - t0) > 1.0) continue;
      e.start_time = t0;
      e.start_x = rec.back().x;
      e.start_y = rec.back().y;
    }
    if (o.interval != length) e.share = (o.end_time - e.start_time) / o.interval;
    segments.push_back(e);
  }
  // One forecast over the cycle from the analysis model's state with the fields as set: each
  // point's model position at t1 (valid false where it left the ice), and with `gamma_sums` the
  // sums of the wind factor's regression over the forecast's cells at every full step.
  const ModelState state = model.state();
  const auto runForecast = [&](std::complex<double>* gamma_numerator, double* gamma_denominator) {
    forecast_->restore(state);
    PassivePointTracker tracker(settings_.model_operator);
    for (const CycleInnovation& e : segments) {
      tracker.add({observations_.trajectories[e.trajectory].id,
                   e.start_time,
                   e.start_x,
                   e.start_y,
                   {e.end_time}});
    }
    tracker.start(t0, forecast_->cells());
    const VectorField& wind = inputs_->wind();
    const VectorField& current = inputs_->current();
    for (double t = t0; t < t1 - 1e-6;) {
      t = std::min(t + full_step_, t1);
      forecast_->advanceTo(t, tracker.observer());
      if (gamma_numerator == nullptr) continue;
      const IceCells& cells = forecast_->cells();
      for (std::size_t i = 0; i < cells.size(); ++i) {
        const Eigen::Vector2d w = wind.at(cells.x[i], cells.y[i], t);
        const Eigen::Vector2d c = current.at(cells.x[i], cells.y[i], t);
        const std::complex<double> wc(w.x(), w.y()), rel(cells.u[i] - c.x(), cells.v[i] - c.y());
        *gamma_numerator += std::conj(wc) * rel;
        *gamma_denominator += std::norm(wc);
      }
    }
    std::vector<TrackedPosition> out(segments.size());
    for (std::size_t q = 0; q < segments.size(); ++q) {
      const auto& rec = tracker.recorded(q);
      if (!rec.empty()) out[q] = rec.back();
    }
    return out;
  };
  // gamma: the forecast's wind factor, regressed over its cells at every full step.
  std::complex<double> gamma_numerator(0.0, 0.0);
  double gamma_denominator = 0.0;
  const std::vector<TrackedPosition> forecast_ends =
      runForecast(&gamma_numerator, &gamma_denominator);
  const std::complex<double> gamma =
      gamma_denominator > 0.0 ? gamma_numerator / gamma_denominator : std::complex<double>(0.0);

  // Innovations (1); the used ones also as the forcing error d + H z^f for the covariance fit.
  CycleDiagnostics diag;
  diag.time = t0;
  diag.wind_response = gamma;
  diag.response = response_;
  const std::size_t first = innovations_.size();
  std::vector<std::size_t> used_rows;
  std::vector<std::size_t> point_of_row;  // the forecast point of each used row
  for (std::size_t q = 0; q < segments.size(); ++q) {
    if (!forecast_ends[q].valid) continue;
    CycleInnovation d = segments[q];
    d.u = (d.end_x - forecast_ends[q].x) / d.interval;
    d.v = (d.end_y - forecast_ends[q].y) / d.interval;
    innovations_.push_back(d);
    if (d.used) {
      used_rows.push_back(innovations_.size() - 1);
      point_of_row.push_back(q);
    }
  }
  diag.used = static_cast<long>(used_rows.size());
  diag.withheld = static_cast<long>(innovations_.size() - first) - diag.used;
  diag.forecast_rms_used = rmsOf(innovations_, first, true);
  diag.forecast_rms_withheld = rmsOf(innovations_, first, false);

  const std::size_t m = used_rows.size();
  Eigen::MatrixXcd h(static_cast<Eigen::Index>(m), 2 * centres);
  Eigen::VectorXcd d(static_cast<Eigen::Index>(m));
  // (1'): what the past cycles' corrections, where they differ from today's, made of a fix
  // interval's misfit (removed from d, so that d observes today's forcing error).
  std::vector<std::complex<double>> past_offset(m, {0.0, 0.0});
  for (std::size_t r = 0; r < m; ++r) {
    const CycleInnovation& e = innovations_[used_rows[r]];
    // The forcing error is taken as persistent over the fix interval: each past cycle j's share
    // s_j of it ran with the corrections z^a_j instead of today's z^f, which moved the point by
    // s_j H (z^a_j - z^f); with that removed, the misfit per time is H (e - z^f) for today's
    // error e, the H of (2). (An AR(1) weighting of the past shares by a^(k - j) instead
    // overshoots by 1 / sum_j s_j a^(k-j) wherever the error lives longer than the filter's
    // tau: measured, the steady wind twin of the tests was made worse than the free run.)
    // 0 for a displacement over the cycle.
    Eigen::VectorXcd past = Eigen::VectorXcd::Zero(2 * centres);  // sum_j s_j (z^f - z^a_j)
    const double ta = e.end_time - e.interval;
    for (long j = cycle - 1; j >= 0; --j) {
      const double s0 = start_ + static_cast<double>(j) * settings_.cycle;
      const double s1 = s0 + settings_.cycle;
      if (s1 <= ta + 1e-6) break;
      if (static_cast<std::size_t>(j) >= smoother_cycles_.size()) continue;
      const double sj = (std::min(s1, e.end_time) - std::max(s0, ta)) / e.interval;
      past += sj * (zf - smoother_cycles_[static_cast<std::size_t>(j)].analysis);
    }
    std::complex<double> offset(0.0, 0.0);
    for (int k = 0; k < centres; ++k) {
      const double phi = grid_.basis(k, e.x, e.y);
      h(r, k) = phi;  // (2)
      h(r, centres + k) = gamma * phi;
      offset += phi * (past(k) + gamma * past(centres + k));
    }
    past_offset[r] = response_ * offset;
    d(r) = std::complex<double>(e.u, e.v) - past_offset[r];
    const std::complex<double> forcing_error = d(r) + (h.row(r) * zf)(0);
    forcing_innovations_.push_back(
        {cycle, e.trajectory, e.x, e.y, forcing_error.real(), forcing_error.imag()});
  }
  // Only the last `history` of them.
  const long oldest = cycle - static_cast<long>(std::floor(settings_.history / settings_.cycle));
  std::erase_if(forcing_innovations_, [&](const Innovation& e) { return e.cycle <= oldest; });

  // The covariances (innovation_covariance.h; analysis_covariance) and the split between the
  // fields. The binned fit's shortest length is the basis's spacing: a shorter error is one the
  // corrections cannot hold, so it belongs to the nugget (R), not to B.
  const bool cross_validated = settings_.covariance == "cross-validation";
  InnovationCovarianceSettings fit_settings;
  fit_settings.min_length = settings_.spacing;
  fit_settings.min_observation_variance =
      2.0 * settings_.position_error * settings_.position_error / (length * length);
  // ... and at least a tenth of the innovations' variance: a fit that extrapolates the background
  // to all of C(0) leaves no observation error, and with R at the fixes' own error the update
  // fits every buoy exactly with corrections of tens of m/s (measured over the season with 127
  // used buoys, July: withheld RMS 0.26 m/s against the free run's 0.08).
  {
    double c0 = 0.0;
    long n = 0;
    for (const Innovation& e : forcing_innovations_) {
      c0 += 0.5 * (e.u * e.u + e.v * e.v);
      ++n;
    }
    // The cross-validated nugget needs it too: it is what an interpolation of the innovations
    // leaves, but the analysis also carries the error of its linear response H (measured over the
    // season, split 1/2: without the floor the cross-validated R is 1-3% of C(0) and the withheld
    // RMS 0.0578 m/s, with it 0.0544; the Hollingsworth-Loennberg fit 0.0555).
    if (n > 0) {
      fit_settings.min_observation_variance =
          std::max(fit_settings.min_observation_variance, kNuggetFloor * c0 / n);
    }
  }
  bool analysable = m >= 3 && std::abs(gamma) > 0.0;
  if (analysable) {
    try {
      diag.covariance = cross_validated
                            ? crossValidatedInnovationCovariance(forcing_innovations_, fit_settings)
                            : fitInnovationCovariance(forcing_innovations_, fit_settings);
      diag.covariance.bins.clear();
    } catch (const std::invalid_argument& e) {
      spdlog::warn("analysis at {:.2f} d: no covariances ({}); the corrections carry on",
                   t0 / 86400, e.what());
      analysable = false;
    }
  }
  if (analysable && !(diag.covariance.background_variance > 0.0)) analysable = false;
  // The analysis run's passive points over this cycle, from the same observed positions.
  {
    std::vector<std::size_t> rows;
    for (std::size_t row = first; row < innovations_.size(); ++row) rows.push_back(row);
    startCyclePoints(analysis_points_, std::move(rows), t0, model);
  }
  // What the smoother needs of this cycle (the misfits after the analysis run, in smooth()).
  SmootherCycle record;
  record.time = t0;
  record.forecast = zf;
  record.a_current = a_current;
  record.a_wind = a_wind;
  record.response = response_;
  record.wind_response = gamma;
  if (!analysable) {
    diag.analysed = false;
    diag.chi2_per_observation = kNaN;
    filter_->z = zf;
    cycles_.push_back(diag);
    record.analysis = zf;
    // The priors alone: the last cycle's variances and modes carried (wide ones before any).
    const SmootherCycle* last = smoother_cycles_.empty() ? nullptr : &smoother_cycles_.back();
    record.current_variance = last ? last->current_variance : std::pow(settings_.current_sd_max, 2);
    record.wind_variance = last ? last->wind_variance : std::pow(settings_.wind_sd_max, 2);
    record.modes = last ? last->modes : nullptr;
    record.forecast_sd = Eigen::VectorXd(2 * centres);
    for (int k = 0; k < 2 * centres; ++k) {
      const bool wind = k >= centres;
      const double ak = wind ? a_wind : a_current;
      const double prior = (wind ? record.wind_variance : record.current_variance) *
                           (record.modes ? record.modes->diagonal(k % centres) : 1.0);
      const double carried = filter_->p.size() != 0 ? filter_->p(k, k).real() : prior;
      record.forecast_sd(k) = std::sqrt(ak * ak * carried + (1.0 - ak * ak) * prior);
    }
    keepSmootherCycle(std::move(record), nullptr, nullptr, nullptr);
    return;
  }
  const InnovationCovarianceFit& fit = diag.covariance;
  double f = settings_.current_fraction;
  if (f < 0.0) {
    f = std::isfinite(fit.background_lag_correlation)
            ? (fit.background_lag_correlation - a_wind) / (a_current - a_wind)
            : 0.5;
    f = std::clamp(f, 0.05, 0.95);
  }
  diag.current_fraction = f;

  // B: the coefficients' Gaussian correlation, scaled to a unit field variance at the grid's
  // centre, times each field's variance.
  // Each term of the fitted covariance (innovation_covariance.h) as a coefficient correlation
  // scaled to its variance at the grid's centre: the basis adds 2 R^2 to a correlation's squared
  // length, so the coefficients' length is sqrt(max(L^2 - 2 R^2, (S/2)^2)).
  Eigen::VectorXd phi(centres);
  {
    const double cx = 0.5 * (grid_.x_min + grid_.x_max), cy = 0.5 * (grid_.y_min + grid_.y_max);
    for (int k = 0; k < centres; ++k) phi(k) = grid_.basis(k, cx, cy);
  }
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(centres, centres);
  const auto addGaussian = [&](double variance, double field_length) {
    if (!(variance > 0.0)) return;
    const CoefficientCorrelation c = coefficientCorrelation(grid_, settings_.spacing, field_length);
    g += (variance / fit.background_variance / c.centre_variance) * c.term;
  };
  addGaussian(fit.short_variance, fit.short_length);
  addGaussian(fit.background_variance - fit.short_variance - fit.uniform_variance, fit.length);
  g.array() += fit.uniform_variance / fit.background_variance / std::pow(phi.sum(), 2);
  Eigen::MatrixXcd b = Eigen::MatrixXcd::Zero(2 * centres, 2 * centres);
  // Each field's variance, at most its largest plausible one.
  const double current_variance =
      std::min(f * fit.background_variance, std::pow(settings_.current_sd_max, 2));  // m^2/s^2
  const double wind_variance = std::min((1.0 - f) * fit.background_variance / std::norm(gamma),
                                        std::pow(settings_.wind_sd_max, 2));  // m^2/s^2
  b.topLeftCorner(centres, centres) = current_variance * g.cast<std::complex<double>>();
  b.bottomRightCorner(centres, centres) = wind_variance * g.cast<std::complex<double>>();

  // P^f = A P^a A + lambda Q, Q = (I - A^2) B (P^a of no cycle yet: 0, so that P^f = lambda B).
  // lambda, the adaptive inflation of the new error, from this cycle's innovations: where they are
  // larger than H P^f H^* + R says, lambda = (d^* d / 2m - sigma_o^2 - tr(H A P^a A H^*) / m) /
  // (tr(H Q H^*) / m), in [1, 10]. Inflating Q, not P^f, keeps the variance of a field no buoy
  // sees bounded by lambda B (an AR(1) process's stationary variance), where a multiplicative
  // inflation of P^f would let it grow without end.
  Eigen::VectorXd a(2 * centres);
  a.head(centres).setConstant(a_current);
  a.tail(centres).setConstant(a_wind);
  Eigen::MatrixXcd carried = Eigen::MatrixXcd::Zero(2 * centres, 2 * centres);
  Eigen::VectorXd keep = Eigen::VectorXd::Ones(2 * centres);
  if (filter_->p.size() != 0) {
    carried = a.asDiagonal() * filter_->p * a.asDiagonal();
    keep = (1.0 - a.array().square()).sqrt().matrix();
  }
  const Eigen::MatrixXcd q = keep.asDiagonal() * b * keep.asDiagonal();
  // sigma_o^2: the cross-validated nugget; or (Hollingsworth-Loennberg) Desroziers et al.
  // (2005)'s <d^a . d^f> / 2 over the cycles of the history window that the analysis run has
  // finished (it needs no shape for the covariance), else the Hollingsworth-Loennberg nugget;
  // never below the fixes' own error.
  double observation_variance = fit.observation_variance;
  if (!cross_validated) {
    double sum = 0.0;
    long n = 0;
    for (const CycleInnovation& e : innovations_) {
      if (!e.used || e.cycle <= oldest || !std::isfinite(e.analysis_u)) continue;
      sum += 0.5 * (e.analysis_u * e.u + e.analysis_v * e.v);
      ++n;
    }
    if (n >= 10) {
      observation_variance = std::clamp(sum / n,
                                        std::max(fit_settings.min_observation_variance,
                                                 kDesroziersFloor * fit.observation_variance),
                                        fit.observation_variance);
    }
  }
  diag.observation_variance = observation_variance;
  const Eigen::MatrixXcd hb = response_ * h;  // (2) with beta
  // H A P^a A and H Q: their traces against H^* give the spreads, and H P^f = H A P^a A + lambda H
  // Q the update needs. H = beta [Phi, gamma Phi] with Phi real, and Q's blocks are k^2 v g (k =
  // sqrt(1 - a^2) per field, 1 before the first cycle), so H Q = beta [k_w^2 v_w Phi g,
  // gamma k_a^2 v_a Phi g]: one real product Phi g instead of a complex one of twice the size.
  const Eigen::MatrixXcd h_carried = hb * carried;  // m x 2n
  Eigen::MatrixXcd h_new(hb.rows(), hb.cols());     // m x 2n
  {
    const Eigen::MatrixXcd phi_g = (h.leftCols(centres).real() * g).cast<std::complex<double>>();
    h_new.leftCols(centres) = (response_ * keep(0) * keep(0) * current_variance) * phi_g;
    h_new.rightCols(centres) =
        (response_ * gamma * keep(centres) * keep(centres) * wind_variance) * phi_g;
  }
  {
    // Per component (m^2/s^2): a complex innovation holds two. tr(X H^*) = sum(X .* conj(H)).
    const double md = static_cast<double>(m);
    const double spread_carried = h_carried.cwiseProduct(hb.conjugate()).sum().real() / md;
    const double spread_new = h_new.cwiseProduct(hb.conjugate()).sum().real() / md;
    const double seen = 0.5 * d.squaredNorm() / md - observation_variance - spread_carried;
    diag.inflation = spread_new > 0.0 ? std::clamp(seen / spread_new, 1.0, 10.0) : 1.0;
  }
  Eigen::MatrixXcd pf = carried + diag.inflation * q;

  // The Kalman update.
  const KalmanUpdate update =
      kalmanUpdate(pf, hb, h_carried + diag.inflation * h_new, observation_variance, d);
  diag.chi2_per_observation = update.chi2_per_component;
  filter_->z = zf + update.gain * d;
  // Outer iterations (Gauss-Newton, the iterated Kalman filter): the forecast again with the
  // analysed fields gives the model's own response, and z = z^f + K (y - h(z) + H (z - z^f))
  // takes up what the linear operator (2) missed; the same K and P^a.
  // The observation misfit y - h(z) of each iterate (RMS at the used buoys) is reported; one that
  // grows is warned about and counted (the linearisation failed there).
  diag.outer_misfit_rms.push_back(std::sqrt(d.squaredNorm() / static_cast<double>(m)));
  for (int iteration = 1; iteration < settings_.iterations; ++iteration) {
    setFields(filter_->z);
    const std::vector<TrackedPosition> again = runForecast(nullptr, nullptr);
    Eigen::VectorXcd misfit = hb * (filter_->z - zf);
    double remaining = 0.0;  // m^2/s^2
    for (std::size_t r = 0; r < m; ++r) {
      const std::size_t q = point_of_row[r];
      if (!again[q].valid) {
        misfit(r) += d(r) - misfit(r);  // no response seen: the linear prediction stands
        remaining += std::norm(d(r));
        continue;
      }
      const CycleInnovation& e = innovations_[used_rows[r]];
      const std::complex<double> left = std::complex<double>((e.end_x - again[q].x) / e.interval,
                                                             (e.end_y - again[q].y) / e.interval) -
                                        past_offset[r];
      misfit(r) += left;
      remaining += std::norm(left);
    }
    diag.outer_misfit_rms.push_back(std::sqrt(remaining / static_cast<double>(m)));
    if (diag.outer_misfit_rms.back() > diag.outer_misfit_rms.front()) {
      // The linearisation failed: keep the previous iterate, stop iterating.
      ++diag.outer_iterations_worse;
      spdlog::warn(
          "analysis at {:.2f} d: outer iteration {} left a misfit of {:.4f} m/s at the used buoys, "
          "more than the forecast's {:.4f}; the previous iterate is kept",
          t0 / 86400.0, iteration, diag.outer_misfit_rms.back(), diag.outer_misfit_rms.front());
      if (iteration == 1) filter_->z = zf;  // the linear update made it worse than none
      break;
    }
    filter_->z = zf + update.gain * misfit;
  }
  // The change the analysis run should show at each used buoy: for a fix interval (1') only this
  // cycle's share of it moves (the past is run), so beta is fitted on s_k H.
  const Eigen::VectorXcd predicted = h * (filter_->z - zf);
  for (std::size_t r = 0; r < m; ++r) {
    CycleInnovation& e = innovations_[used_rows[r]];
    e.predicted = e.share * predicted(r);
  }
  filter_->p = update.posterior;
  setFields(filter_->z);
  diag.analysed = true;
  double sum_current = 0.0, sum_wind = 0.0;
  for (std::size_t r = 0; r < m; ++r) {
    const CycleInnovation& e = innovations_[used_rows[r]];
    sum_current += current_->exactAt(e.x, e.y).squaredNorm();
    sum_wind += wind_->exactAt(e.x, e.y).squaredNorm();
  }
  diag.current_rms = std::sqrt(sum_current / m);
  diag.wind_rms = std::sqrt(sum_wind / m);
  // The error estimate (analysis_error_map.h): on the raster, and at this cycle's innovations.
  {
    const double fix_variance =
        2.0 * settings_.position_error * settings_.position_error / (length * length);
    const AnalysisErrorModel errors(grid_, update.posterior, diag.inflation * b, gamma,
                                    fit.background_variance,
                                    std::max(observation_variance - fix_variance, 0.0));
    for (std::size_t row = first; row < innovations_.size(); ++row) {
      CycleInnovation& e = innovations_[row];
      e.expected_analysis_variance = errors.variance(e.x, e.y) + fix_variance;
    }
    AnalysisErrorRasters maps = errors.rasters(error_raster_);
    error_maps_.push_back(
        {t0, std::move(maps.variance), errors.outsideVariance(), std::move(maps.corrections)});
  }
  record.analysis = filter_->z;
  record.forecast_sd = pf.diagonal().real().cwiseMax(0.0).cwiseSqrt();
  // B with this cycle's inflation: the spread the filter let the corrections have.
  record.current_variance = diag.inflation * current_variance;
  record.wind_variance = diag.inflation * wind_variance;
  record.observation_variance = observation_variance;
  record.analysed = true;
  keepSmootherCycle(std::move(record), &g, &fit, &pf);
  cycles_.push_back(diag);
}

}  // namespace seaice
