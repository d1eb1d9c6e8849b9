// Variational parameter estimation (estimation.h). Ceres lives here and in no other translation
// unit of the library (it compiles slowly).
#include "seaice/assimilation/estimation.h"

#include <ceres/ceres.h>
#include <spdlog/spdlog.h>

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <Eigen/SVD>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <mutex>
#include <stdexcept>

#include "seaice/assimilation/passive_points.h"
#include "seaice/model/model.h"

namespace seaice {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string valueText(double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

}  // namespace

bool EstimationSettings::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (parameters.empty()) return fail("no parameters to estimate (--params)");
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (parameters[i] == parameters[j]) return fail("parameter '" + parameters[i] + "' twice");
    }
  }
  if (!(duration > 0.0)) return fail("duration must be > 0");
  if (!(window > 0.0)) return fail("window must be > 0");
  if (!(record_interval >= 0.0)) return fail("record_interval must be >= 0");
  if (!(max_start_gap >= 0.0)) return fail("max_start_gap must be >= 0");
  if (!(model_error >= 0.0)) return fail("model_error must be >= 0");
  if (!(finite_difference_fraction > 0.0 && finite_difference_fraction <= 1.0)) {
    return fail("finite_difference_fraction must be in (0, 1]");
  }
  if (max_iterations < 0) return fail("max_iterations must be >= 0");
  if (!(function_tolerance > 0.0) || !(parameter_tolerance > 0.0)) {
    return fail("tolerances must be > 0");
  }
  if (!(rank_tolerance > 0.0 && rank_tolerance < 1.0)) return fail("rank_tolerance in (0, 1)");
  if (threads < 1) return fail("threads must be >= 1");
  return point_operator.IsValid(error);
}

// ---------------------------------------------------------------------------------------------
// DisplacementProblem

struct DisplacementProblem::Impl {
  Scene scene;
  std::shared_ptr<const ModelInputs> inputs;
  EstimationSettings settings;
  std::vector<EstimableParameter> parameters;
  std::vector<EstimationPoint> points;
  std::vector<std::size_t> offsets;  // first packed position index (x) of each point
  // The inverse Cholesky factor L^-1 of each point's displacement covariance (one component).
  std::vector<Eigen::MatrixXd> whitening;
  MemberRunner runner;
  mutable std::atomic<int> runs{0};
  // The cache of the last evaluation.
  mutable std::mutex mutex;
  mutable std::vector<double> cached_z, cached_r, cached_jacobian;
  mutable bool cached_has_jacobian = false;

  explicit Impl(MemberRunnerOptions runner_options) : runner(runner_options) {}

  std::vector<double> values(const std::vector<double>& z) const {
    std::vector<double> v(z.size());
    for (std::size_t j = 0; j < z.size(); ++j) v[j] = parameters[j].fromEstimationSpace(z[j]);
    return v;
  }

  // One forward run: the recorded positions of `run_points` and their validity.
  std::vector<double> run(const std::vector<EstimationPoint>& run_points,
                          const std::vector<double>& values, std::vector<char>* valid) const {
    SceneOverrides overrides;
    for (std::size_t j = 0; j < parameters.size(); ++j) {
      overrides.emplace_back(parameters[j].key, valueText(values[j]));
    }
    const Scene member_scene = withOverrides(scene, overrides);
    Model model(member_scene, inputs, ModelOptions{.threads = 1});
    PassivePointTracker tracker(settings.point_operator);
    for (const auto& p : run_points) {
      PassivePoint point;
      point.label = p.trajectory + "#w" + std::to_string(p.window);
      point.start_time = p.start_time;
      point.start_x = p.start_x;
      point.start_y = p.start_y;
      point.times = p.times;
      tracker.add(std::move(point));
    }
    tracker.start(model.time(), model.cells());
    model.advanceTo(settings.duration, tracker.observer());
    ++runs;
    std::vector<double> positions;
    if (valid) valid->clear();
    for (std::size_t i = 0; i < run_points.size(); ++i) {
      const auto& recorded = tracker.recorded(i);
      const std::size_t k_count = run_points[i].times.size();
      for (std::size_t k = 0; k < k_count; ++k) {
        // A point that is no longer covered stops (passive_points.h); a time it never reached is
        // its last position.
        TrackedPosition at = k < recorded.size() ? recorded[k] : tracker.current(i);
        if (k >= recorded.size()) at.valid = false;
        positions.push_back(at.x);
        positions.push_back(at.y);
        if (valid) valid->push_back(at.valid ? 1 : 0);
      }
    }
    return positions;
  }

  std::vector<double> residuals(const std::vector<double>& positions) const {
    std::vector<double> r(positions.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      const auto& p = points[i];
      const std::size_t k_count = p.times.size();
      Eigen::VectorXd dx(k_count), dy(k_count);
      for (std::size_t k = 0; k < k_count; ++k) {
        dx[k] = positions[offsets[i] + 2 * k] - p.observed_x[k];
        dy[k] = positions[offsets[i] + 2 * k + 1] - p.observed_y[k];
      }
      const Eigen::VectorXd wx = whitening[i] * dx, wy = whitening[i] * dy;
      for (std::size_t k = 0; k < k_count; ++k) {
        r[offsets[i] + 2 * k] = wx[k];
        r[offsets[i] + 2 * k + 1] = wy[k];
      }
    }
    return r;
  }

  void buildWhitening(double position_error) {
    whitening.clear();
    offsets.clear();
    std::size_t offset = 0;
    const double s2 = position_error * position_error;
    const double q2 = settings.model_error * settings.model_error;
    for (const auto& p : points) {
      const Eigen::Index k_count = static_cast<Eigen::Index>(p.times.size());
      Eigen::MatrixXd c(k_count, k_count);
      for (Eigen::Index a = 0; a < k_count; ++a) {
        for (Eigen::Index b = 0; b < k_count; ++b) {
          const double ta = p.times[a] - p.start_time, tb = p.times[b] - p.start_time;
          c(a, b) = s2 * (a == b ? 2.0 : 1.0) + q2 * ta * tb;
        }
      }
      const Eigen::LLT<Eigen::MatrixXd> llt(c);
      if (llt.info() != Eigen::Success) {
        throw std::runtime_error("estimation: displacement covariance not positive definite");
      }
      Eigen::MatrixXd l_inverse = Eigen::MatrixXd::Identity(k_count, k_count);
      llt.matrixL().solveInPlace(l_inverse);
      whitening.push_back(std::move(l_inverse));
      offsets.push_back(offset);
      offset += 2 * static_cast<std::size_t>(k_count);
    }
  }
};

DisplacementProblem::DisplacementProblem(const Scene& scene,
                                         std::shared_ptr<const ModelInputs> inputs,
                                         const ObservationSet& observations,
                                         const EstimationSettings& settings)
    : impl_(std::make_unique<Impl>(MemberRunnerOptions{.threads = settings.threads})) {
  std::string error;
  if (!settings.IsValid(&error)) throw std::invalid_argument("estimation settings: " + error);
  if (!observations.errors.IsValid(&error)) {
    throw std::invalid_argument("observation errors: " + error);
  }
  impl_->scene = scene;
  impl_->inputs = std::move(inputs);
  impl_->settings = settings;
  for (const auto& key : settings.parameters) {
    try {
      impl_->parameters.push_back(estimableParameter(key));
    } catch (const SceneError& e) {
      throw std::invalid_argument(e.what());
    }
  }
  // The start inside the estimation bounds.
  for (const auto& p : impl_->parameters) {
    const double value = scene.number(p.key);
    if (!(value >= p.lower && value <= p.upper)) {
      throw std::invalid_argument("initial value " + valueText(value) + " of '" + p.key +
                                  "' is outside its estimation bounds [" + valueText(p.lower) +
                                  ", " + valueText(p.upper) + "]");
    }
  }
  // D on the full-step grid (Model::advanceTo).
  const double step = scene.numerics.full_step;
  const double steps = settings.duration / step;
  if (std::abs(steps - std::round(steps)) > 1e-6) {
    throw std::invalid_argument("estimation: the duration " + valueText(settings.duration / 86400) +
                                " days is not a whole number of full steps (" +
                                valueText(step / 86400) + " day)");
  }
  const double end = settings.duration;
  // Candidate points: every used trajectory in every window it covers.
  std::vector<EstimationPoint> candidates;
  int window = 0;
  for (double t_w = 0.0; t_w < end - 1e-6; t_w += settings.window, ++window) {
    const double t_end = std::min(t_w + settings.window, end);
    for (const auto& trajectory : observations.trajectories) {
      if (!trajectory.used) continue;
      EstimationPoint p;
      p.trajectory = trajectory.id;
      p.window = window;
      p.start_time = t_w;
      if (!trajectory.positionAt(t_w, settings.max_start_gap, p.start_x, p.start_y)) continue;
      double last = t_w;
      for (std::size_t k = 0; k < trajectory.size(); ++k) {
        const double t = trajectory.time[k];
        if (t <= t_w + 1e-6 || t > t_end + 1e-6) continue;
        if (t - last < settings.record_interval - 1e-6) continue;
        p.times.push_back(t);
        p.observed_x.push_back(trajectory.x[k]);
        p.observed_y.push_back(trajectory.y[k]);
        last = t;
      }
      if (!p.times.empty()) candidates.push_back(std::move(p));
    }
  }
  if (candidates.empty()) {
    throw std::runtime_error(
        "estimation: no used trajectory has a position at a window start and a fix in the window "
        "(" +
        std::to_string(observations.usedCount()) + " used trajectories, windows of " +
        valueText(settings.window / 86400) + " days over " + valueText(end / 86400) + " days)");
  }
  // Screening run at the scene's values: keep each point's times up to its first uncovered one
  // (a buoy that the model's ice does not cover has no model position to compare).
  const std::vector<double> start_values = sceneValues();
  std::vector<char> valid;
  const std::vector<double> positions = impl_->run(candidates, start_values, &valid);
  std::vector<double> kept_positions;
  std::size_t index = 0;
  std::size_t dropped_records = 0;
  for (auto& p : candidates) {
    std::size_t keep = 0;
    while (keep < p.times.size() && valid[index + keep]) ++keep;
    dropped_records += p.times.size() - keep;
    if (keep > 0) {
      for (std::size_t k = 0; k < keep; ++k) {
        kept_positions.push_back(positions[2 * (index + k)]);
        kept_positions.push_back(positions[2 * (index + k) + 1]);
      }
      EstimationPoint kept = p;
      kept.times.resize(keep);
      kept.observed_x.resize(keep);
      kept.observed_y.resize(keep);
      impl_->points.push_back(std::move(kept));
    }
    index += p.times.size();
  }
  if (impl_->points.empty()) {
    throw std::runtime_error(
        "estimation: no observed point is covered by the model's ice at its "
        "window start (" +
        std::to_string(candidates.size()) + " candidate points)");
  }
  if (dropped_records > 0) {
    spdlog::info("estimation: {} recorded times outside the model's ice cover dropped",
                 dropped_records);
  }
  impl_->buildWhitening(observations.errors.position);
  // The screening run is the first evaluation.
  std::vector<double> z(impl_->parameters.size());
  for (std::size_t j = 0; j < z.size(); ++j) {
    z[j] = impl_->parameters[j].toEstimationSpace(start_values[j]);
  }
  impl_->cached_z = z;
  impl_->cached_r = impl_->residuals(kept_positions);
  impl_->cached_has_jacobian = false;
}

DisplacementProblem::~DisplacementProblem() = default;

const std::vector<EstimableParameter>& DisplacementProblem::parameters() const {
  return impl_->parameters;
}
const std::vector<EstimationPoint>& DisplacementProblem::points() const { return impl_->points; }
std::size_t DisplacementProblem::residualCount() const {
  return impl_->offsets.back() + 2 * impl_->points.back().times.size();
}
int DisplacementProblem::modelRuns() const { return impl_->runs.load(); }

std::vector<double> DisplacementProblem::sceneValues() const {
  std::vector<double> v;
  for (const auto& p : impl_->parameters) v.push_back(impl_->scene.number(p.key));
  return v;
}

std::vector<double> DisplacementProblem::modelPositions(const std::vector<double>& values) const {
  return impl_->run(impl_->points, values, nullptr);
}

std::vector<double> DisplacementProblem::residuals(const std::vector<double>& positions) const {
  return impl_->residuals(positions);
}

void DisplacementProblem::evaluate(const std::vector<double>& z, std::vector<double>& residuals,
                                   std::vector<double>* jacobian) const {
  Impl& s = *impl_;
  const std::lock_guard<std::mutex> lock(s.mutex);
  const std::size_t n = s.parameters.size();
  const bool same = z == s.cached_z;
  if (same && (jacobian == nullptr || s.cached_has_jacobian)) {
    residuals = s.cached_r;
    if (jacobian) *jacobian = s.cached_jacobian;
    return;
  }
  // Members: the base run (unless cached), then z + h_j e_j and z - h_j e_j.
  std::vector<std::vector<double>> member_z;
  if (!same) member_z.push_back(z);
  std::vector<double> steps(n);
  if (jacobian) {
    for (std::size_t j = 0; j < n; ++j) {
      steps[j] = s.settings.finite_difference_fraction * s.parameters[j].prior_sd;
      for (const double sign : {1.0, -1.0}) {
        std::vector<double> zp = z;
        zp[j] += sign * steps[j];
        member_z.push_back(zp);
      }
    }
  }
  const auto results = s.runner.run(member_z.size(), [&](std::size_t i) {
    return packDoubles(s.run(s.points, s.values(member_z[i]), nullptr));
  });
  for (const auto& result : results) {
    if (!result.ok) throw std::runtime_error("estimation member failed: " + result.error);
  }
  std::size_t next = 0;
  if (!same) {
    s.cached_r = s.residuals(unpackDoubles(results[next++].payload));
    s.cached_z = z;
  }
  s.cached_has_jacobian = false;
  if (jacobian) {
    const std::size_t m = s.cached_r.size();
    s.cached_jacobian.assign(m * n, 0.0);
    for (std::size_t j = 0; j < n; ++j) {
      const auto plus = s.residuals(unpackDoubles(results[next++].payload));
      const auto minus = s.residuals(unpackDoubles(results[next++].payload));
      for (std::size_t i = 0; i < m; ++i) {
        s.cached_jacobian[i * n + j] = (plus[i] - minus[i]) / (2.0 * steps[j]);
      }
    }
    s.cached_has_jacobian = true;
    *jacobian = s.cached_jacobian;
  }
  residuals = s.cached_r;
}

// ---------------------------------------------------------------------------------------------
// Cost functions

namespace {

// The whitened displacement residuals; a point outside the estimation bounds is refused (Ceres
// then shortens the step).
class DisplacementCost final : public ceres::CostFunction {
 public:
  DisplacementCost(const DisplacementProblem& problem, bool enforce_bounds)
      : problem_(problem), enforce_bounds_(enforce_bounds) {
    set_num_residuals(static_cast<int>(problem.residualCount()));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(problem.parameters().size()));
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const std::size_t n = problem_.parameters().size();
    const std::vector<double> z(parameters[0], parameters[0] + n);
    for (std::size_t j = 0; j < n; ++j) {
      const auto& p = problem_.parameters()[j];
      const double value = p.fromEstimationSpace(z[j]);
      if (enforce_bounds_ && !(value >= p.lower && value <= p.upper)) return false;
    }
    std::vector<double> r, jacobian;
    const bool want_jacobian = jacobians != nullptr && jacobians[0] != nullptr;
    try {
      problem_.evaluate(z, r, want_jacobian ? &jacobian : nullptr);
    } catch (const std::exception& e) {
      // A model that fails at these parameters: Ceres rejects the step.
      spdlog::warn("estimation: evaluation failed ({}); step rejected", e.what());
      return false;
    }
    std::copy(r.begin(), r.end(), residuals);
    if (want_jacobian) std::copy(jacobian.begin(), jacobian.end(), jacobians[0]);
    return true;
  }

 private:
  const DisplacementProblem& problem_;
  bool enforce_bounds_;
};

// The Gaussian prior in z: r_j = (z_j - mean_j) / sd_j, Jacobian diag(1 / sd).
class PriorCost final : public ceres::CostFunction {
 public:
  PriorCost(std::vector<double> mean, std::vector<double> sd)
      : mean_(std::move(mean)), sd_(std::move(sd)) {
    set_num_residuals(static_cast<int>(mean_.size()));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(mean_.size()));
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const std::size_t n = mean_.size();
    for (std::size_t j = 0; j < n; ++j) residuals[j] = (parameters[0][j] - mean_[j]) / sd_[j];
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t j = 0; j < n; ++j) jacobians[0][i * n + j] = i == j ? 1.0 / sd_[j] : 0.0;
      }
    }
    return true;
  }

 private:
  std::vector<double> mean_, sd_;
};

// Progress: one line per iteration, with the parameters in key units.
class ProgressLog final : public ceres::IterationCallback {
 public:
  ProgressLog(const std::vector<EstimableParameter>& parameters, const std::vector<double>& z,
              const DisplacementProblem& problem)
      : parameters_(parameters), z_(z), problem_(problem) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& summary) override {
    std::string values;
    for (std::size_t j = 0; j < parameters_.size(); ++j) {
      values += " " + parameters_[j].key + "=" +
                std::to_string(parameters_[j].fromEstimationSpace(z_[j]));
    }
    spdlog::info("estimation: iteration {} cost {:.6g}{} ({}),{} ({} model runs)",
                 summary.iteration, summary.cost, summary.step_is_successful ? "" : " rejected",
                 summary.iteration == 0 ? "start" : "step", values, problem_.modelRuns());
    return ceres::SOLVER_CONTINUE;
  }

 private:
  const std::vector<EstimableParameter>& parameters_;
  const std::vector<double>& z_;
  const DisplacementProblem& problem_;
};

double halfSumOfSquares(const std::vector<double>& r) {
  double sum = 0.0;
  for (const double v : r) sum += v * v;
  return 0.5 * sum;
}

}  // namespace

std::unique_ptr<ceres::CostFunction> makeDisplacementCost(const DisplacementProblem& problem,
                                                          bool enforce_bounds) {
  return std::make_unique<DisplacementCost>(problem, enforce_bounds);
}

std::unique_ptr<ceres::CostFunction> makePriorCost(const std::vector<double>& mean,
                                                   const std::vector<double>& sd) {
  if (mean.size() != sd.size() || mean.empty()) {
    throw std::invalid_argument("prior: mean and sd must have the same, non-zero length");
  }
  for (const double v : sd) {
    if (!(v > 0.0)) throw std::invalid_argument("prior: standard deviations must be > 0");
  }
  return std::make_unique<PriorCost>(mean, sd);
}

// ---------------------------------------------------------------------------------------------
// The solve

EstimationResult estimateParameters(const DisplacementProblem& problem,
                                    const EstimationSettings& settings) {
  const auto wall_start = std::chrono::steady_clock::now();
  const auto& parameters = problem.parameters();
  const std::size_t n = parameters.size();
  const std::vector<double> initial = problem.sceneValues();
  std::vector<double> z(n), prior_mean(n), prior_sd(n);
  for (std::size_t j = 0; j < n; ++j) {
    const auto& p = parameters[j];
    if (!(initial[j] >= p.lower && initial[j] <= p.upper)) {
      throw std::invalid_argument("initial value " + valueText(initial[j]) + " of '" + p.key +
                                  "' is outside its estimation bounds [" + valueText(p.lower) +
                                  ", " + valueText(p.upper) + "]");
    }
    z[j] = p.toEstimationSpace(initial[j]);
    prior_mean[j] = p.toEstimationSpace(p.prior_mean);
    prior_sd[j] = p.prior_sd;
  }

  ceres::Problem ceres_problem;
  ceres_problem.AddResidualBlock(makeDisplacementCost(problem, true).release(), nullptr, z.data());
  if (settings.use_prior) {
    ceres_problem.AddResidualBlock(makePriorCost(prior_mean, prior_sd).release(), nullptr,
                                   z.data());
  }
  // The estimation bounds are not given to Ceres as bounds: a bounded problem makes its trust
  // region evaluate every candidate with the Jacobian (a projected line search), 2n + 1 model
  // runs where one would do. DisplacementCost instead refuses a point outside them, which the
  // Levenberg-Marquardt loop treats as a failed step and retries with a smaller trust region.
  ceres::Solver::Options options;
  options.minimizer_type = ceres::TRUST_REGION;
  options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = settings.max_iterations;
  options.function_tolerance = settings.function_tolerance;
  options.parameter_tolerance = settings.parameter_tolerance;
  options.gradient_tolerance = 1e-10;
  options.num_threads = 1;  // the members are the parallel part
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  ProgressLog progress(parameters, z, problem);
  options.callbacks.push_back(&progress);
  options.update_state_every_iteration = true;  // so that the log shows the current values
  ceres::Solver::Summary summary;
  ceres::Solve(options, &ceres_problem, &summary);

  EstimationResult result;
  result.iterations = static_cast<int>(summary.iterations.size()) - 1;  // iteration 0 is the start
  result.converged = summary.termination_type == ceres::CONVERGENCE;
  result.termination = summary.message;
  result.cost_initial = summary.initial_cost;
  result.cost_final = summary.final_cost;
  result.residual_evaluations = summary.num_residual_evaluations;
  result.jacobian_evaluations = summary.num_jacobian_evaluations;
  result.point_count = problem.points().size();
  result.residual_count = problem.residualCount();
  {
    std::vector<std::string> ids;
    for (const auto& p : problem.points()) ids.push_back(p.trajectory);
    std::sort(ids.begin(), ids.end());
    result.trajectory_count =
        static_cast<std::size_t>(std::unique(ids.begin(), ids.end()) - ids.begin());
  }

  // Data residuals and Jacobian at the start (cached costs) and at the solution.
  std::vector<double> r, jacobian;
  std::vector<double> z_initial(n);
  for (std::size_t j = 0; j < n; ++j) z_initial[j] = parameters[j].toEstimationSpace(initial[j]);
  problem.evaluate(z, r, &jacobian);
  result.data_cost_final = halfSumOfSquares(r);
  {
    // The start's data cost from Ceres' initial cost minus the prior at the start.
    double prior = 0.0;
    if (settings.use_prior) {
      for (std::size_t j = 0; j < n; ++j) {
        const double d = (z_initial[j] - prior_mean[j]) / prior_sd[j];
        prior += 0.5 * d * d;
      }
    }
    result.data_cost_initial = summary.initial_cost - prior;
  }
  const std::size_t m = r.size();
  const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> J(
      jacobian.data(), static_cast<Eigen::Index>(m), static_cast<Eigen::Index>(n));
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Eigen::MatrixXd(J), Eigen::ComputeFullV);
  const Eigen::VectorXd sv = svd.singularValues();
  for (Eigen::Index i = 0; i < sv.size(); ++i) result.singular_values.push_back(sv[i]);
  const double largest = sv.size() > 0 ? sv[0] : 0.0;
  for (Eigen::Index i = 0; i < static_cast<Eigen::Index>(n); ++i) {
    const double value = i < sv.size() ? sv[i] : 0.0;
    if (!(value > settings.rank_tolerance * largest) || largest == 0.0) {
      result.rank_deficient = true;
      std::vector<double> v(n);
      for (std::size_t j = 0; j < n; ++j) v[j] = svd.matrixV()(static_cast<Eigen::Index>(j), i);
      result.null_space.push_back(v);
    }
  }

  // Covariance of z (only when the problem is regular: the data alone, or with the prior).
  std::vector<double> sd_z(n, kNaN);
  if (!result.rank_deficient || settings.use_prior) {
    ceres::Covariance::Options covariance_options;
    covariance_options.algorithm_type = ceres::DENSE_SVD;
    covariance_options.num_threads = 1;
    ceres::Covariance covariance(covariance_options);
    const std::vector<std::pair<const double*, const double*>> blocks = {{z.data(), z.data()}};
    if (covariance.Compute(blocks, &ceres_problem)) {
      std::vector<double> c(n * n);
      covariance.GetCovarianceBlock(z.data(), z.data(), c.data());
      result.correlation.assign(n, std::vector<double>(n, 0.0));
      for (std::size_t i = 0; i < n; ++i) sd_z[i] = std::sqrt(std::max(0.0, c[i * n + i]));
      for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t j = 0; j < n; ++j) {
          result.correlation[i][j] = c[i * n + j] / (sd_z[i] * sd_z[j]);
        }
      }
    } else {
      spdlog::warn("estimation: ceres::Covariance failed; no standard errors");
    }
  }
  const double dof = static_cast<double>(m) - static_cast<double>(n);
  const double misfit =
      dof > 0 ? std::sqrt(std::max(1.0, 2.0 * result.data_cost_final / dof)) : kNaN;
  for (std::size_t j = 0; j < n; ++j) {
    ParameterEstimate e;
    e.key = parameters[j].key;
    e.initial = initial[j];
    e.estimate = parameters[j].fromEstimationSpace(z[j]);
    e.std_error = parameters[j].log_space ? e.estimate * sd_z[j] : sd_z[j];
    e.std_error_scaled = e.std_error * misfit;
    e.lower = parameters[j].lower;
    e.upper = parameters[j].upper;
    result.parameters.push_back(e);
  }
  result.model_runs = problem.modelRuns();
  result.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return result;
}

nlohmann::json estimationJson(const EstimationResult& result) {
  using nlohmann::json;
  auto number = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  json out;
  json parameters = json::object();
  for (const auto& p : result.parameters) {
    parameters[p.key] = {{"initial", p.initial},
                         {"estimate", p.estimate},
                         {"std_error", number(p.std_error)},
                         {"std_error_scaled", number(p.std_error_scaled)},
                         {"lower", p.lower},
                         {"upper", p.upper}};
  }
  out["parameters"] = parameters;
  out["cost_initial"] = result.cost_initial;
  out["cost_final"] = result.cost_final;
  out["data_cost_initial"] = result.data_cost_initial;
  out["data_cost_final"] = result.data_cost_final;
  out["iterations"] = result.iterations;
  out["converged"] = result.converged;
  out["termination"] = result.termination;
  out["residuals"] = result.residual_count;
  out["points"] = result.point_count;
  out["trajectories"] = result.trajectory_count;
  out["model_runs"] = result.model_runs;
  out["residual_evaluations"] = result.residual_evaluations;
  out["jacobian_evaluations"] = result.jacobian_evaluations;
  out["correlation"] = result.correlation.empty() ? json(nullptr) : json(result.correlation);
  out["singular_values"] = result.singular_values;
  out["rank_deficient"] = result.rank_deficient;
  json null_space = json::array();
  for (const auto& v : result.null_space) {
    json combination = json::object();
    for (std::size_t j = 0; j < v.size(); ++j) combination[result.parameters[j].key] = v[j];
    null_space.push_back(combination);
  }
  out["unidentifiable_combinations"] = null_space;
  out["estimation_wall_seconds"] = result.wall_seconds;
  return out;
}

}  // namespace seaice
