// The cycled analysis's Kalman update, error maps and smoother (cycled_analysis.h): the parts that
// work on what the cycles left, apart from the cycle itself (cycled_analysis.cc).
#include <spdlog/spdlog.h>

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "seaice/assimilation/cycled_analysis.h"

namespace seaice {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

void CycledAnalysis::startCyclePoints(CyclePoints& points, std::vector<std::size_t> rows, double t0,
                                      const Model& model) const {
  // Each row's point starts where the forecast's did (a fix interval begun before the cycle: at
  // the analysis run's carried point at t0; the smoothed run takes the same start).
  points.tracker = std::make_unique<PassivePointTracker>(settings_.model_operator);
  points.rows = std::move(rows);
  for (std::size_t row : points.rows) {
    const CycleInnovation& e = innovations_[row];
    points.tracker->add({observations_.trajectories[e.trajectory].id,
                         e.start_time,
                         e.start_x,
                         e.start_y,
                         {e.end_time}});
  }
  points.tracker->start(t0, model.cells());
}

std::vector<std::complex<double>> CycledAnalysis::harvestCyclePoints(CyclePoints& points) const {
  std::vector<std::complex<double>> misfit(points.rows.size(), {kNaN, kNaN});
  if (!points.tracker) return misfit;
  for (std::size_t q = 0; q < points.rows.size(); ++q) {
    const auto& rec = points.tracker->recorded(q);
    if (rec.empty() || !rec.back().valid) continue;
    const CycleInnovation& e = innovations_[points.rows[q]];
    misfit[q] = {(e.end_x - rec.back().x) / e.interval, (e.end_y - rec.back().y) / e.interval};
  }
  points.tracker.reset();
  return misfit;
}

void CycledAnalysis::harvestAnalysisCycle() {
  if (!analysis_points_.tracker) return;
  const std::vector<std::complex<double>> misfit = harvestCyclePoints(analysis_points_);
  for (std::size_t q = 0; q < misfit.size(); ++q) {
    if (!std::isfinite(misfit[q].real())) continue;
    CycleInnovation& e = innovations_[analysis_points_.rows[q]];
    e.analysis_u = misfit[q].real();
    e.analysis_v = misfit[q].imag();
  }
  if (cycles_.empty()) return;
  CycleDiagnostics& diag = cycles_.back();
  double sum_used = 0.0, sum_withheld = 0.0, desroziers = 0.0;
  long n_used = 0, n_withheld = 0;
  for (std::size_t row : analysis_points_.rows) {
    const CycleInnovation& e = innovations_[row];
    if (!std::isfinite(e.analysis_u)) continue;
    const double a2 = e.analysis_u * e.analysis_u + e.analysis_v * e.analysis_v;
    if (e.used) {
      sum_used += a2;
      desroziers += 0.5 * (e.analysis_u * e.u + e.analysis_v * e.v);
      ++n_used;
    } else {
      sum_withheld += a2;
      ++n_withheld;
    }
  }
  if (n_used > 0) {
    diag.analysis_rms_used = std::sqrt(sum_used / n_used);
    diag.desroziers_observation_variance = desroziers / n_used;
  }
  if (n_withheld > 0) diag.analysis_rms_withheld = std::sqrt(sum_withheld / n_withheld);
  // beta: the realised change d^f - d^a regressed on the predicted one over the history window.
  const long oldest = diag.time > 0.0
                          ? static_cast<long>(std::lround((diag.time - start_) / settings_.cycle)) -
                                static_cast<long>(settings_.history / settings_.cycle)
                          : -1;
  std::complex<double> numerator(0.0, 0.0);
  double denominator = 0.0;
  for (const CycleInnovation& e : innovations_) {
    if (!e.used || e.cycle <= oldest || !std::isfinite(e.analysis_u) ||
        e.predicted == std::complex<double>(0.0, 0.0)) {
      continue;
    }
    const std::complex<double> realised(e.u - e.analysis_u, e.v - e.analysis_v);
    numerator += std::conj(e.predicted) * realised;
    denominator += std::norm(e.predicted);
  }
  if (denominator > 0.0) {
    std::complex<double> beta = numerator / denominator;
    const double size = std::clamp(std::abs(beta), 0.2, 1.5);
    response_ = std::polar(size, std::arg(beta));
  }
}

KalmanUpdate kalmanUpdate(const Eigen::MatrixXcd& prior, const Eigen::MatrixXcd& h,
                          double observation_variance, const Eigen::VectorXcd& d) {
  if (h.cols() != prior.rows()) throw std::invalid_argument("kalmanUpdate: inconsistent sizes");
  return kalmanUpdate(prior, h, h * prior, observation_variance, d);
}

KalmanUpdate kalmanUpdate(const Eigen::MatrixXcd& prior, const Eigen::MatrixXcd& h,
                          const Eigen::MatrixXcd& hp, double observation_variance,
                          const Eigen::VectorXcd& d) {
  if (h.cols() != prior.rows() || prior.rows() != prior.cols() || d.size() != h.rows() ||
      hp.rows() != h.rows() || hp.cols() != prior.cols() || !(observation_variance > 0.0)) {
    throw std::invalid_argument("kalmanUpdate: inconsistent sizes or a non-positive R");
  }
  Eigen::MatrixXcd s = hp * h.adjoint();
  s.diagonal().array() += observation_variance;
  const Eigen::LLT<Eigen::MatrixXcd> llt(s);
  if (llt.info() != Eigen::Success) {
    throw std::runtime_error("cycled analysis: the innovation covariance is not positive definite");
  }
  // S = L L^*: with W = L^{-1} H P^f, K = (L^{-*} W)^* and P^a = P^f - W^* W, a rank-m update of
  // the lower triangle (half the products of P^f - (H P^f)^* S^{-1} H P^f), mirrored, so that
  // P^a is Hermitian exactly.
  const Eigen::MatrixXcd w = llt.matrixL().solve(hp);  // m x n
  KalmanUpdate out;
  out.gain = llt.matrixU().solve(w).adjoint();  // P H^* S^{-1} (P and S Hermitian)
  out.posterior = prior;
  out.posterior.selfadjointView<Eigen::Lower>().rankUpdate(w.adjoint(), -1.0);
  const Eigen::Index n = prior.rows();
  for (Eigen::Index j = 0; j < n; ++j) {
    out.posterior(j, j) = out.posterior(j, j).real();
    for (Eigen::Index i = 0; i < j; ++i) out.posterior(i, j) = std::conj(out.posterior(j, i));
  }
  // Per component: a complex innovation holds two.
  out.chi2_per_component = d.dot(llt.solve(d)).real() / (2.0 * static_cast<double>(d.size()));
  return out;
}

VelocityErrorMaps CycledAnalysis::errorMaps(long start_epoch_day) const {
  VelocityErrorMaps maps;
  maps.raster = error_raster_;
  for (const ErrorMap& e : error_maps_) {
    // The UTC days whose noon lies in [t_k, t_k + T).
    const double first_noon = std::ceil((e.time - 43200.0) / 86400.0 - 1e-9);
    for (double d = first_noon; d * 86400.0 + 43200.0 < e.time + settings_.cycle - 1e-6; ++d) {
      const long day = start_epoch_day + static_cast<long>(d);
      maps.variance[day] = e.variance;
      maps.outside[day] = e.outside;
    }
  }
  return maps;
}

CorrectionFields CycledAnalysis::correctionFields(bool smoothed) const {
  if (smoothed && !smoothed_ready_) {
    throw std::logic_error("cycled analysis: the smoothed corrections before smooth()");
  }
  CorrectionFields out;
  out.grid = grid_;
  out.raster = error_raster_;
  out.cycle = settings_.cycle;
  out.mode = smoothed ? "smoother" : "filter";
  out.wind_scaled = wind_scale_ != nullptr;
  std::size_t next_map = 0;  // error_maps_ holds the analysed cycles, in time order
  for (std::size_t k = 0; k < smoother_cycles_.size(); ++k) {
    const SmootherCycle& cycle = smoother_cycles_[k];
    CorrectionFieldsCycle c;
    c.time = cycle.time;
    c.coefficients = smoothed ? smoothed_.smoothed[k] : cycle.analysis;
    if (wind_scale_ && k < wind_scales_.size()) c.wind_scale = 1.0 + wind_scales_[k];
    if (next_map < error_maps_.size() && error_maps_[next_map].time == cycle.time) {
      c.analysed = true;
      c.variances = error_maps_[next_map++].corrections;
    }
    out.cycles.push_back(std::move(c));
  }
  return out;
}

void CycledAnalysis::keepSmootherCycle(SmootherCycle record, const Eigen::MatrixXd* g,
                                       const InnovationCovarianceFit* fit,
                                       const Eigen::MatrixXcd* forecast_covariance) {
  if (settings_.mode == "smoother" && g != nullptr && fit != nullptr) {
    const double variance = fit->background_variance;
    const std::array<double, 4> shape{fit->short_variance / variance, fit->short_length,
                                      fit->length, fit->uniform_variance / variance};
    std::weak_ptr<const CorrelationModes>& known = correlation_modes_[shape];
    record.modes = known.lock();
    if (!record.modes) {
      record.modes = correlationModes(*g);
      known = record.modes;
    }
    // P^f in the kept modes, where a window can start (every stride-th cycle), up to a size
    // (2 r complex squared per start) that the season's nearly white g would exceed.
    const int r = keptModes(*record.modes, settings_.smoother.mode_variance_fraction);
    const auto k = static_cast<int>(smoother_cycles_.size());
    if (forecast_covariance != nullptr && k % settings_.smoother.stride_cycles == 0 &&
        r <= kMaxBackgroundModes) {
      const int n = grid_.centres();
      Eigen::MatrixXd u = Eigen::MatrixXd::Zero(2 * n, 2 * r);  // both fields' modes
      u.topLeftCorner(n, r) = record.modes->vectors.leftCols(r);
      u.bottomRightCorner(n, r) = record.modes->vectors.leftCols(r);
      const Eigen::MatrixXcd uc = u.cast<std::complex<double>>();
      record.forecast_in_modes =
          std::make_shared<const Eigen::MatrixXcd>(uc.adjoint() * *forecast_covariance * uc);
    }
  }
  smoother_cycles_.push_back(std::move(record));
}

const SmootherResult& CycledAnalysis::smooth() {
  // The misfits at the used buoys of each analysed cycle: the analysis run's d^a, or after a
  // smoothed run its own, with the corrections it ran with as the linearisation point.
  std::vector<SmootherCycle> cycles = smoother_cycles_;
  if (relinearise_) {
    for (std::size_t k = 0; k < cycles.size() && k < smoothed_.smoothed.size(); ++k) {
      cycles[k].analysis = smoothed_.smoothed[k];
    }
  }
  for (std::size_t row = 0; row < innovations_.size(); ++row) {
    const CycleInnovation& e = innovations_[row];
    if (!e.used || e.cycle < 0 || e.cycle >= static_cast<long>(cycles.size())) continue;
    SmootherCycle& c = cycles[static_cast<std::size_t>(e.cycle)];
    if (!c.analysed) continue;
    if (relinearise_) {
      const std::complex<double> m = smoothed_misfit_[row];
      if (std::isfinite(m.real())) c.observations.push_back({e.x, e.y, m, e.share});
    } else if (std::isfinite(e.analysis_u)) {
      c.observations.push_back({e.x, e.y, {e.analysis_u, e.analysis_v}, e.share});
    }
  }
  smoothed_ = smoothCorrections(grid_, cycles, settings_.smoother);
  smoothed_ready_ = true;
  for (const WindowSolve& w : smoothed_.windows) {
    if (!w.converged) {
      spdlog::warn(
          "smoother: the window of cycles {}-{} did not converge ({}); its cycles keep "
          "the filter's corrections",
          w.first, w.last, w.termination);
    }
  }
  return smoothed_;
}

void CycledAnalysis::setSmoothedCorrections(double time) {
  if (!smoothed_ready_) throw std::logic_error("setSmoothedCorrections before smooth()");
  const long k = static_cast<long>(std::lround((time - start_) / settings_.cycle));
  if (k < 0 || k >= static_cast<long>(smoothed_.smoothed.size())) return;
  const Eigen::VectorXcd& z = smoothed_.smoothed[static_cast<std::size_t>(k)];
  const int centres = grid_.centres();
  current_->set(std::vector<std::complex<double>>(z.data(), z.data() + centres));
  wind_->set(std::vector<std::complex<double>>(z.data() + centres, z.data() + 2 * centres));
  if (wind_scale_ && static_cast<std::size_t>(k) < wind_scales_.size()) {
    wind_scale_->set(wind_scales_[static_cast<std::size_t>(k)]);
  }
}

void CycledAnalysis::beginSmoothedCycle(const Model& model) {
  harvestSmoothedCycle();
  const double t0 = model.time();
  if (smoothed_misfit_.size() != innovations_.size() || t0 <= start_ + 1e-6) {
    smoothed_misfit_.assign(innovations_.size(), {kNaN, kNaN});
  }
  setSmoothedCorrections(t0);
  const long k = static_cast<long>(std::lround((t0 - start_) / settings_.cycle));
  std::vector<std::size_t> rows;
  for (std::size_t row = 0; row < innovations_.size(); ++row) {
    if (innovations_[row].cycle == k && innovations_[row].used) rows.push_back(row);
  }
  startCyclePoints(smoothed_points_, std::move(rows), t0, model);
}

void CycledAnalysis::harvestSmoothedCycle() {
  if (!smoothed_points_.tracker) return;
  const std::vector<std::complex<double>> misfit = harvestCyclePoints(smoothed_points_);
  for (std::size_t q = 0; q < misfit.size(); ++q) {
    smoothed_misfit_[smoothed_points_.rows[q]] = misfit[q];
  }
}

void CycledAnalysis::finishSmoothedRun() {
  harvestSmoothedCycle();
  double sum = 0.0;
  long n = 0;
  for (const std::complex<double>& m : smoothed_misfit_) {
    if (!std::isfinite(m.real())) continue;
    sum += std::norm(m);
    ++n;
  }
  smoothed_misfit_rms_.push_back(n > 0 ? std::sqrt(sum / n) : kNaN);
  relinearise_ = true;
}

}  // namespace seaice
