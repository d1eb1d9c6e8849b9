// The cycled analysis's update (cycled_analysis.h): from one cycle's innovations
// (cycled_analysis.cc) the covariances, the Kalman update of the corrections with its outer
// iterations, and what the cycle keeps for the diagnostics, the error maps and the smoother.
#include <spdlog/spdlog.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "analysis_cycle.h"
#include "seaice/assimilation/analysis_error_map.h"

namespace seaice {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Desroziers' R is kept above this share of the Hollingsworth-Loennberg nugget: where the analysis
// fits the used buoys closely, <d^a . d^f> falls, R with it, and the fit tightens further (the
// estimate's known feedback); a quarter of the nugget (half its sd) stops it there.
constexpr double kDesroziersFloor = 0.25;

}  // namespace

bool CycledAnalysis::fitCycleCovariance(Cycle& c) {
  // The covariances (innovation_covariance.h; analysis_covariance) and the split between the
  // fields. The binned fit's shortest length is the basis's spacing: a shorter error is one the
  // corrections cannot hold, so it belongs to the nugget (R), not to B.
  const bool cross_validated = settings_.covariance == "cross-validation";
  c.fit_settings.min_length = settings_.spacing;
  c.fit_settings.min_observation_variance =
      2.0 * settings_.position_error * settings_.position_error / (c.length * c.length);
  // ... and at least the share analysis_nugget_floor (0.1) of the innovations' variance: a fit that
  // extrapolates the background to all of C(0) leaves no observation error, and with R at the
  // fixes' own error the update fits every buoy exactly with corrections of tens of m/s (measured
  // over the season with 127 used buoys, July: withheld RMS 0.26 m/s against the free run's 0.08).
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
      c.fit_settings.min_observation_variance =
          std::max(c.fit_settings.min_observation_variance, settings_.nugget_floor * c0 / n);
    }
  }
  bool analysable = c.used_rows.size() >= 3 && std::abs(c.gamma) > 0.0;
  if (analysable) {
    try {
      c.diag.covariance =
          cross_validated ? crossValidatedInnovationCovariance(forcing_innovations_, c.fit_settings)
                          : fitInnovationCovariance(forcing_innovations_, c.fit_settings);
      c.diag.covariance.bins.clear();
    } catch (const std::invalid_argument& e) {
      spdlog::warn("analysis at {:.2f} d: no covariances ({}); the corrections carry on",
                   c.t0 / 86400, e.what());
      analysable = false;
    }
  }
  return analysable && c.diag.covariance.background_variance > 0.0;
}

void CycledAnalysis::keepUnanalysedCycle(Cycle& c, SmootherCycle record) {
  const int centres = grid_.centres();
  c.diag.analysed = false;
  c.diag.chi2_per_observation = kNaN;
  filter_->z = c.zf;
  if (wind_scale_) {
    c.diag.wind_scale = 1.0 + c.zf(2 * centres);
    wind_scales_.push_back(c.zf(2 * centres));
  }
  cycles_.push_back(c.diag);
  record.analysis = c.zf.head(2 * centres);
  // The priors alone: the last cycle's variances and modes carried (wide ones before any).
  const SmootherCycle* last = smoother_cycles_.empty() ? nullptr : &smoother_cycles_.back();
  record.current_variance = last ? last->current_variance : std::pow(settings_.current_sd_max, 2);
  record.wind_variance = last ? last->wind_variance : std::pow(settings_.wind_sd_max, 2);
  record.modes = last ? last->modes : nullptr;
  record.forecast_sd = Eigen::VectorXd(2 * centres);
  for (int k = 0; k < 2 * centres; ++k) {
    const bool wind = k >= centres;
    const double ak = wind ? c.a_wind : c.a_current;
    const double prior = (wind ? record.wind_variance : record.current_variance) *
                         (record.modes ? record.modes->diagonal(k % centres) : 1.0);
    const double carried = filter_->p.size() != 0 ? filter_->p(k, k).real() : prior;
    record.forecast_sd(k) = std::sqrt(ak * ak * carried + (1.0 - ak * ak) * prior);
  }
  keepSmootherCycle(std::move(record), nullptr, nullptr, nullptr);
}

void CycledAnalysis::fitBackground(Cycle& c) {
  const int centres = grid_.centres();
  const InnovationCovarianceFit& fit = c.diag.covariance;
  double f = settings_.current_fraction;
  if (f < 0.0) {
    f = std::isfinite(fit.background_lag_correlation)
            ? (fit.background_lag_correlation - c.a_wind) / (c.a_current - c.a_wind)
            : 0.5;
    f = std::clamp(f, 0.05, 0.95);
  }
  c.diag.current_fraction = f;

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
  c.g = Eigen::MatrixXd::Zero(centres, centres);
  const auto addGaussian = [&](double variance, double field_length) {
    if (!(variance > 0.0)) return;
    const CoefficientCorrelation term =
        coefficientCorrelation(grid_, settings_.spacing, field_length);
    c.g += (variance / fit.background_variance / term.centre_variance) * term.term;
  };
  addGaussian(fit.short_variance, fit.short_length);
  addGaussian(fit.background_variance - fit.short_variance - fit.uniform_variance, fit.length);
  c.g.array() += fit.uniform_variance / fit.background_variance / std::pow(phi.sum(), 2);
  c.b = Eigen::MatrixXcd::Zero(coefficients(), coefficients());
  // Each field's variance, at most its largest plausible one.
  c.current_variance =
      std::min(f * fit.background_variance, std::pow(settings_.current_sd_max, 2));  // m^2/s^2
  c.wind_variance = std::min((1.0 - f) * fit.background_variance / std::norm(c.gamma),
                             std::pow(settings_.wind_sd_max, 2));  // m^2/s^2
  c.b.topLeftCorner(centres, centres) = c.current_variance * c.g.cast<std::complex<double>>();
  c.b.block(centres, centres, centres, centres) =
      c.wind_variance * c.g.cast<std::complex<double>>();
  if (wind_scale_) c.b(2 * centres, 2 * centres) = std::pow(settings_.wind_scale_sd, 2);  // 1
}

void CycledAnalysis::updateCorrections(Cycle& c) {
  const int centres = grid_.centres();
  const InnovationCovarianceFit& fit = c.diag.covariance;
  const std::size_t m = c.used_rows.size();
  // P^f = A P^a A + lambda Q, Q = (I - A^2) B (P^a of no cycle yet: 0, so that P^f = lambda B).
  // lambda, the adaptive inflation of the new error, from this cycle's innovations: where they are
  // larger than H P^f H^* + R says, lambda = (d^* d / 2m - sigma_o^2 - tr(H A P^a A H^*) / m) /
  // (tr(H Q H^*) / m), in [1, 10]. Inflating Q, not P^f, keeps the variance of a field no buoy
  // sees bounded by lambda B (an AR(1) process's stationary variance), where a multiplicative
  // inflation of P^f would let it grow without end.
  const int n = coefficients();
  Eigen::VectorXd a(n);
  a.head(centres).setConstant(c.a_current);
  a.segment(centres, centres).setConstant(c.a_wind);
  if (wind_scale_) a(2 * centres) = c.a_scale;
  Eigen::MatrixXcd carried = Eigen::MatrixXcd::Zero(n, n);
  Eigen::VectorXd keep = Eigen::VectorXd::Ones(n);
  if (filter_->p.size() != 0) {
    carried = a.asDiagonal() * filter_->p * a.asDiagonal();
    keep = (1.0 - a.array().square()).sqrt().matrix();
  }
  const Eigen::MatrixXcd q = keep.asDiagonal() * c.b * keep.asDiagonal();
  // sigma_o^2: the cross-validated nugget; or (Hollingsworth-Loennberg) Desroziers et al.
  // (2005)'s <d^a . d^f> / 2 over the cycles of the history window that the analysis run has
  // finished (it needs no shape for the covariance), else the Hollingsworth-Loennberg nugget;
  // never below the fixes' own error.
  c.observation_variance = fit.observation_variance;
  if (settings_.covariance != "cross-validation") {
    double sum = 0.0;
    long n = 0;
    for (const CycleInnovation& e : innovations_) {
      if (!e.used || e.cycle <= c.oldest || !std::isfinite(e.analysis_u)) continue;
      sum += 0.5 * (e.analysis_u * e.u + e.analysis_v * e.v);
      ++n;
    }
    if (n >= 10) {
      c.observation_variance = std::clamp(sum / n,
                                          std::max(c.fit_settings.min_observation_variance,
                                                   kDesroziersFloor * fit.observation_variance),
                                          fit.observation_variance);
    }
  }
  c.diag.observation_variance = c.observation_variance;
  const Eigen::MatrixXcd hb = response_ * c.h;  // (2) with beta
  // H A P^a A and H Q: their traces against H^* give the spreads, and H P^f = H A P^a A + lambda H
  // Q the update needs. H = beta [Phi, gamma Phi] with Phi real, and Q's blocks are k^2 v g (k =
  // sqrt(1 - a^2) per field, 1 before the first cycle), so H Q = beta [k_w^2 v_w Phi g,
  // gamma k_a^2 v_a Phi g]: one real product Phi g instead of a complex one of twice the size.
  const Eigen::MatrixXcd h_carried = hb * carried;  // m x 2n
  Eigen::MatrixXcd h_new(hb.rows(), hb.cols());     // m x 2n
  {
    const Eigen::MatrixXcd phi_g =
        (c.h.leftCols(centres).real() * c.g).cast<std::complex<double>>();
    h_new.leftCols(centres) = (response_ * keep(0) * keep(0) * c.current_variance) * phi_g;
    h_new.middleCols(centres, centres) =
        (response_ * c.gamma * keep(centres) * keep(centres) * c.wind_variance) * phi_g;
    // epsilon is independent of the fields in B: its column is H's times its own Q.
    if (wind_scale_) h_new.col(2 * centres) = hb.col(2 * centres) * q(2 * centres, 2 * centres);
  }
  {
    // Per component (m^2/s^2): a complex innovation holds two. tr(X H^*) = sum(X .* conj(H)).
    const double md = static_cast<double>(m);
    const double spread_carried = h_carried.cwiseProduct(hb.conjugate()).sum().real() / md;
    const double spread_new = h_new.cwiseProduct(hb.conjugate()).sum().real() / md;
    const double seen = 0.5 * c.d.squaredNorm() / md - c.observation_variance - spread_carried;
    c.diag.inflation = spread_new > 0.0 ? std::clamp(seen / spread_new, 1.0, 10.0) : 1.0;
  }
  c.pf = carried + c.diag.inflation * q;

  // The Kalman update.
  c.update =
      kalmanUpdate(c.pf, hb, h_carried + c.diag.inflation * h_new, c.observation_variance, c.d);
  c.diag.chi2_per_observation = c.update.chi2_per_component;
  filter_->z = c.zf + c.update.gain * c.d;
  // Outer iterations (Gauss-Newton, the iterated Kalman filter): the forecast again with the
  // analysed fields gives the model's own response, and z = z^f + K (y - h(z) + H (z - z^f))
  // takes up what the linear operator (2) missed; the same K and P^a.
  // The observation misfit y - h(z) of each iterate (RMS at the used buoys) is reported; one that
  // grows is warned about and counted (the linearisation failed there).
  c.diag.outer_misfit_rms.push_back(std::sqrt(c.d.squaredNorm() / static_cast<double>(m)));
  for (int iteration = 1; iteration < settings_.iterations; ++iteration) {
    setCorrectionFields(filter_->z);
    const std::vector<TrackedPosition> again = runCycleForecast(c, nullptr);
    Eigen::VectorXcd misfit = hb * (filter_->z - c.zf);
    double remaining = 0.0;  // m^2/s^2
    for (std::size_t r = 0; r < m; ++r) {
      const std::size_t q = c.point_of_row[r];
      if (!again[q].valid) {
        misfit(r) += c.d(r) - misfit(r);  // no response seen: the linear prediction stands
        remaining += std::norm(c.d(r));
        continue;
      }
      const CycleInnovation& e = innovations_[c.used_rows[r]];
      const std::complex<double> left = std::complex<double>((e.end_x - again[q].x) / e.interval,
                                                             (e.end_y - again[q].y) / e.interval) -
                                        c.past_offset[r];
      misfit(r) += left;
      remaining += std::norm(left);
    }
    c.diag.outer_misfit_rms.push_back(std::sqrt(remaining / static_cast<double>(m)));
    if (c.diag.outer_misfit_rms.back() > c.diag.outer_misfit_rms.front()) {
      // The linearisation failed: keep the previous iterate, stop iterating.
      ++c.diag.outer_iterations_worse;
      spdlog::warn(
          "analysis at {:.2f} d: outer iteration {} left a misfit of {:.4f} m/s at the used buoys, "
          "more than the forecast's {:.4f}; the previous iterate is kept",
          c.t0 / 86400.0, iteration, c.diag.outer_misfit_rms.back(),
          c.diag.outer_misfit_rms.front());
      if (iteration == 1) filter_->z = c.zf;  // the linear update made it worse than none
      break;
    }
    filter_->z = c.zf + c.update.gain * misfit;
  }
  // The change the analysis run should show at each used buoy: for a fix interval (1') only this
  // cycle's share of it moves (the past is run), so beta is fitted on s_k H.
  const Eigen::VectorXcd predicted = c.h * (filter_->z - c.zf);
  for (std::size_t r = 0; r < m; ++r) {
    CycleInnovation& e = innovations_[c.used_rows[r]];
    e.predicted = e.share * predicted(r);
  }
  filter_->p = c.update.posterior;
  setCorrectionFields(filter_->z);
  if (wind_scale_) {
    c.diag.wind_scale = 1.0 + filter_->z(2 * centres);
    c.diag.wind_scale_sd = std::sqrt(std::max(filter_->p(2 * centres, 2 * centres).real(), 0.0));
  }
}

void CycledAnalysis::keepAnalysedCycle(Cycle& c, SmootherCycle record) {
  const std::size_t m = c.used_rows.size();
  const int fields = 2 * grid_.centres();
  // The error maps and the smoother take the fields' coefficients; the wind scale stays the
  // filter's in the smoother's runs (setSmoothedCorrections).
  Eigen::MatrixXcd pf_fields, posterior_fields, b_fields;
  if (wind_scale_) {
    wind_scales_.push_back(filter_->z(fields));
    pf_fields = c.pf.topLeftCorner(fields, fields);
    posterior_fields = c.update.posterior.topLeftCorner(fields, fields);
    b_fields = c.b.topLeftCorner(fields, fields);
  }
  const Eigen::MatrixXcd& pf = wind_scale_ ? pf_fields : c.pf;
  const Eigen::MatrixXcd& posterior = wind_scale_ ? posterior_fields : c.update.posterior;
  const Eigen::MatrixXcd& b = wind_scale_ ? b_fields : c.b;
  c.diag.analysed = true;
  double sum_current = 0.0, sum_wind = 0.0;
  for (std::size_t r = 0; r < m; ++r) {
    const CycleInnovation& e = innovations_[c.used_rows[r]];
    sum_current += current_->exactAt(e.x, e.y).squaredNorm();
    sum_wind += wind_->exactAt(e.x, e.y).squaredNorm();
  }
  c.diag.current_rms = std::sqrt(sum_current / m);
  c.diag.wind_rms = std::sqrt(sum_wind / m);
  // The error estimate (analysis_error_map.h): on the raster, and at this cycle's innovations.
  {
    const double fix_variance =
        2.0 * settings_.position_error * settings_.position_error / (c.length * c.length);
    const AnalysisErrorModel errors(grid_, posterior, c.diag.inflation * b, c.gamma,
                                    c.diag.covariance.background_variance,
                                    std::max(c.observation_variance - fix_variance, 0.0));
    for (std::size_t row = c.first; row < innovations_.size(); ++row) {
      CycleInnovation& e = innovations_[row];
      e.expected_analysis_variance = errors.variance(e.x, e.y) + fix_variance;
    }
    AnalysisErrorRasters maps = errors.rasters(error_raster_);
    error_maps_.push_back(
        {c.t0, std::move(maps.variance), errors.outsideVariance(), std::move(maps.corrections)});
  }
  record.analysis = filter_->z.head(fields);
  record.forecast_sd = pf.diagonal().real().cwiseMax(0.0).cwiseSqrt();
  // B with this cycle's inflation: the spread the filter let the corrections have.
  record.current_variance = c.diag.inflation * c.current_variance;
  record.wind_variance = c.diag.inflation * c.wind_variance;
  record.observation_variance = c.observation_variance;
  record.analysed = true;
  keepSmootherCycle(std::move(record), &c.g, &c.diag.covariance, &pf);
  cycles_.push_back(c.diag);
}

}  // namespace seaice
