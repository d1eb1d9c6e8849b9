// The Ceres solve of the variational estimation (estimation.h): the cost functions (the whitened
// displacements, the Gaussian prior of the keys, the current correction's smoothness prior on its
// slice of z) and Levenberg-Marquardt. The uncertainty at the solution is
// estimation_uncertainty.cc.
#include <ceres/ceres.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "estimation_internal.h"
#include "seaice/assimilation/current_correction.h"
#include "seaice/assimilation/estimation.h"

namespace seaice {

namespace {

// The whitened displacement residuals; a point outside the estimation bounds is refused (Ceres
// then shortens the step).
class DisplacementCost final : public ceres::CostFunction {
 public:
  DisplacementCost(const DisplacementProblem& problem, bool enforce_bounds)
      : problem_(problem), enforce_bounds_(enforce_bounds) {
    set_num_residuals(static_cast<int>(problem.residualCount()));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(problem.controlCount()));
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const std::size_t n = problem_.controlCount();
    const std::size_t keys = problem_.parameters().size();
    const std::vector<double> z(parameters[0], parameters[0] + n);
    for (std::size_t j = 0; j < keys; ++j) {
      const auto& p = problem_.parameters()[j];
      const double value = p.fromEstimationSpace(z[j]);
      if (enforce_bounds_ && !(value >= p.lower && value <= p.upper)) return false;
    }
    for (std::size_t j = keys; j < n; ++j) {
      if (enforce_bounds_ && !(std::abs(z[j]) <= kMaxCurrentCoefficient)) return false;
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

// A cost on the slice [offset, offset + size) of the one block z of n controls (the keys' prior,
// the correction's smoothness prior): the inner cost's residuals, its Jacobian in the slice's
// columns and zero elsewhere.
class SliceCost final : public ceres::CostFunction {
 public:
  SliceCost(std::unique_ptr<ceres::CostFunction> inner, int n, int offset)
      : inner_(std::move(inner)), n_(n), offset_(offset) {
    size_ = inner_->parameter_block_sizes().at(0);
    set_num_residuals(inner_->num_residuals());
    mutable_parameter_block_sizes()->push_back(n_);
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const double* slice[] = {parameters[0] + offset_};
    const bool want_jacobian = jacobians != nullptr && jacobians[0] != nullptr;
    std::vector<double> inner_jacobian(want_jacobian ? num_residuals() * size_ : 0);
    double* inner_jacobians[] = {inner_jacobian.data()};
    if (!inner_->Evaluate(slice, residuals, want_jacobian ? inner_jacobians : nullptr)) {
      return false;
    }
    if (want_jacobian) {
      std::fill(jacobians[0], jacobians[0] + num_residuals() * n_, 0.0);
      for (int i = 0; i < num_residuals(); ++i) {
        for (int q = 0; q < size_; ++q) {
          jacobians[0][i * n_ + offset_ + q] = inner_jacobian[i * size_ + q];
        }
      }
    }
    return true;
  }

 private:
  std::unique_ptr<ceres::CostFunction> inner_;
  int n_, offset_, size_ = 0;
};

// Progress: one line per iteration, with the parameters in key units (and the correction's RMS
// coefficient).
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
    if (z_.size() > parameters_.size()) {
      double sum = 0.0;
      for (std::size_t j = parameters_.size(); j < z_.size(); ++j) sum += z_[j] * z_[j];
      values +=
          " current correction RMS coefficient " +
          std::to_string(std::sqrt(sum / static_cast<double>(z_.size() - parameters_.size())));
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

EstimationResult estimateParameters(const DisplacementProblem& problem,
                                    const EstimationSettings& settings) {
  const auto wall_start = std::chrono::steady_clock::now();
  const auto& parameters = problem.parameters();
  const std::size_t keys = parameters.size();
  const std::size_t n = problem.controlCount();
  const CurrentCorrectionGrid* grid = problem.currentCorrection();
  const std::vector<double> initial = problem.sceneValues();
  // z: the keys in their estimation space, then the correction's coefficients from zero.
  std::vector<double> z(n, 0.0), prior_mean(keys), prior_sd(keys);
  for (std::size_t j = 0; j < keys; ++j) {
    const auto& p = parameters[j];
    if (!(initial[j] >= p.lower && initial[j] <= p.upper)) {
      throw std::invalid_argument("initial value " + exactNumberText(initial[j]) + " of '" + p.key +
                                  "' is outside its estimation bounds [" +
                                  exactNumberText(p.lower) + ", " + exactNumberText(p.upper) + "]");
    }
    z[j] = p.toEstimationSpace(initial[j]);
    prior_mean[j] = p.toEstimationSpace(p.prior_mean);
    prior_sd[j] = p.prior_sd;
  }
  const std::vector<double> z_initial = z;

  ceres::Problem ceres_problem;
  ceres_problem.AddResidualBlock(makeDisplacementCost(problem, true).release(), nullptr, z.data());
  // The priors on their slices of z (the whole of z when there are only keys, as before the
  // correction existed: one block, the same arithmetic).
  std::vector<std::unique_ptr<ceres::CostFunction>> priors;
  if (settings.use_prior && keys > 0) {
    auto cost = makePriorCost(prior_mean, prior_sd);
    if (n == keys) {
      priors.push_back(std::move(cost));
    } else {
      priors.push_back(std::make_unique<SliceCost>(std::move(cost), static_cast<int>(n), 0));
    }
  }
  if (grid) {
    priors.push_back(
        std::make_unique<SliceCost>(std::unique_ptr<ceres::CostFunction>(newSmoothnessPrior(*grid)),
                                    static_cast<int>(n), static_cast<int>(keys)));
  }
  // The priors' cost at the start (Ceres' initial cost holds it; the data cost does not).
  double prior_cost_initial = 0.0;
  if (settings.use_prior) {
    for (std::size_t j = 0; j < keys; ++j) {
      const double d = (z_initial[j] - prior_mean[j]) / prior_sd[j];
      prior_cost_initial += 0.5 * d * d;
    }
  }
  if (grid) {
    std::unique_ptr<ceres::CostFunction> smoothness(newSmoothnessPrior(*grid));
    std::vector<double> r(smoothness->num_residuals());
    const double* blocks[] = {z_initial.data() + keys};
    smoothness->Evaluate(blocks, r.data(), nullptr);
    prior_cost_initial += halfSumOfSquares(r);
  }
  std::vector<ceres::ResidualBlockId> prior_blocks;
  for (auto& cost : priors) {
    prior_blocks.push_back(ceres_problem.AddResidualBlock(cost.release(), nullptr, z.data()));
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

  // Data residuals and Jacobian at the solution (cached), the start's data cost from Ceres'
  // initial cost minus the priors at the start.
  std::vector<double> r, jacobian;
  problem.evaluate(z, r, &jacobian);
  result.data_cost_final = halfSumOfSquares(r);
  result.data_cost_initial = summary.initial_cost - prior_cost_initial;
  estimateUncertainty(ceres_problem, prior_blocks, z, problem, settings, initial, r, jacobian,
                      settings.use_prior || grid != nullptr, result);
  result.model_runs = problem.modelRuns();
  result.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return result;
}

}  // namespace seaice
