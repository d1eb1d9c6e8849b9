// The uncertainty of the variational estimation (estimation.h, Uncertainty): the rank check and
// SVD of the whitened data Jacobian, ceres::Covariance of z, the standard errors in key units and
// m/s, the errors clustered by trajectory with the warnings on the error bars, and estimate.json's
// core (estimationJson).
#include <ceres/ceres.h>
#include <gsl/gsl_statistics_double.h>
#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

#include <Eigen/Dense>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "estimation_internal.h"
#include "seaice/assimilation/clustered_uncertainty.h"
#include "seaice/assimilation/estimation.h"

namespace seaice {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The data residuals as clusters, one per trajectory (each point's residuals are contiguous, in
// point order: DisplacementProblem::residuals), and the prior blocks' Hessian J_p^T J_p and
// gradient J_p^T r_p at z from Ceres.
ClusteredProblem clusteredProblem(ceres::Problem& ceres_problem,
                                  const std::vector<ceres::ResidualBlockId>& prior_blocks,
                                  const DisplacementProblem& problem,
                                  const std::vector<double>& residuals,
                                  const Eigen::MatrixXd& jacobian) {
  ClusteredProblem clustered;
  clustered.jacobian = jacobian;
  clustered.residuals = Eigen::Map<const Eigen::VectorXd>(
      residuals.data(), static_cast<Eigen::Index>(residuals.size()));
  std::map<std::string, int> index;
  for (const auto& point : problem.points()) {
    const int g = index.emplace(point.trajectory, static_cast<int>(index.size())).first->second;
    clustered.cluster.insert(clustered.cluster.end(), 2 * point.times.size(), g);
  }
  if (!prior_blocks.empty()) {
    ceres::Problem::EvaluateOptions options;
    options.residual_blocks = prior_blocks;
    options.num_threads = 1;
    double cost = 0.0;
    std::vector<double> r;
    ceres::CRSMatrix crs;
    ceres_problem.Evaluate(options, &cost, &r, nullptr, &crs);
    Eigen::MatrixXd j = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
    for (int row = 0; row < crs.num_rows; ++row) {
      for (int k = crs.rows[row]; k < crs.rows[row + 1]; ++k) j(row, crs.cols[k]) = crs.values[k];
    }
    const Eigen::Map<const Eigen::VectorXd> rp(r.data(), static_cast<Eigen::Index>(r.size()));
    clustered.prior_hessian = j.transpose() * j;
    clustered.prior_gradient = j.transpose() * rp;
  }
  return clustered;
}

// The reasons why the error bars of `result` should not be trusted (uncertainty_warnings).
std::vector<std::string> uncertaintyWarnings(const EstimationResult& result, std::size_t controls) {
  std::vector<std::string> warnings;
  if (!result.converged) {
    warnings.push_back("the solve did not converge (" + result.termination +
                       "): the error bars linearise the cost at the last iterate, not at a "
                       "minimum");
  }
  if (result.rank_deficient) {
    warnings.push_back(
        "the data Jacobian is rank-deficient: the combinations listed under "
        "unidentifiable_combinations are not constrained by the observations");
  }
  for (const auto& p : result.parameters) {
    const double margin = 0.01 * (p.upper - p.lower);
    if (p.estimate - p.lower < margin || p.upper - p.estimate < margin) {
      warnings.push_back(p.key +
                         " is at its estimation bound: its error bar does not describe "
                         "the cost's minimum");
    }
    if (std::isfinite(p.std_error_clustered) && p.std_error > 0.0 &&
        p.std_error_clustered > 2.0 * p.std_error) {
      warnings.push_back(p.key + ": the error clustered by trajectory is " +
                         fmt::format("{:.1f}", p.std_error_clustered / p.std_error) +
                         " times the formal one: the residuals of a trajectory are correlated "
                         "(a model error the whitening does not describe); quote "
                         "std_error_clustered");
    }
  }
  for (const auto& p : result.parameters) {
    if (std::isfinite(p.bootstrap_lower) && std::isfinite(p.bootstrap_upper) &&
        (p.estimate < p.bootstrap_lower || p.estimate > p.bootstrap_upper)) {
      warnings.push_back(p.key + " lies outside its bootstrap 95% interval [" +
                         fmt::format("{:.6g}, {:.6g}", p.bootstrap_lower, p.bootstrap_upper) +
                         "]: the Gauss-Newton step from the estimate is larger than the "
                         "resampling spread, so the estimate is not at a minimum of the "
                         "linearised cost");
    }
  }
  if (result.clusters > 0 && result.clusters < 20) {
    warnings.push_back("only " + std::to_string(result.clusters) +
                       " trajectories: the clustered errors and the bootstrap rest on few "
                       "independent clusters and are themselves uncertain");
  }
  const int drawn = result.bootstrap_replicates + result.bootstrap_failed;
  if (drawn > 0 && result.bootstrap_failed > drawn / 20) {
    warnings.push_back(std::to_string(result.bootstrap_failed) + " of " + std::to_string(drawn) +
                       " bootstrap resamples (" +
                       fmt::format("{:.0f}%", 100.0 * result.bootstrap_failed / drawn) +
                       ") left a combination of the " + std::to_string(controls) +
                       " controls unconstrained: the estimate rests on a few trajectories");
  }
  return warnings;
}

}  // namespace

void estimateUncertainty(ceres::Problem& ceres_problem,
                         const std::vector<ceres::ResidualBlockId>& prior_blocks,
                         std::vector<double>& z, const DisplacementProblem& problem,
                         const EstimationSettings& settings, const std::vector<double>& initial,
                         const std::vector<double>& residuals, const std::vector<double>& jacobian,
                         bool regularised, EstimationResult& result) {
  const auto& parameters = problem.parameters();
  const std::size_t keys = parameters.size();
  const std::size_t n = problem.controlCount();
  const std::size_t m = problem.residualCount();
  result.controls = problem.controlNames();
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

  // Covariance of z (only when the problem is regular: the data alone, or with a prior).
  std::vector<double> sd_z(n, kNaN);
  if (!result.rank_deficient || regularised) {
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
  // Clustered by trajectory, where the formal errors exist (the same regularity condition).
  std::vector<double> sd_clustered(n, kNaN);
  ClusteredUncertainty clustered;
  if (!result.rank_deficient || regularised) {
    clustered = clusteredUncertainty(
        clusteredProblem(ceres_problem, prior_blocks, problem, residuals, Eigen::MatrixXd(J)),
        settings.bootstrap_replicates, settings.bootstrap_seed);
    if (clustered.valid) {
      for (std::size_t i = 0; i < n; ++i) {
        const auto k = static_cast<Eigen::Index>(i);
        sd_clustered[i] = std::sqrt(std::max(0.0, clustered.covariance(k, k)));
      }
    }
    result.clusters = clustered.clusters;
    result.bootstrap_replicates = static_cast<int>(clustered.steps.size());
    result.bootstrap_failed = clustered.failed_replicates;
  }
  const double dof = static_cast<double>(m) - static_cast<double>(n);
  const double misfit =
      dof > 0 ? std::sqrt(std::max(1.0, 2.0 * result.data_cost_final / dof)) : kNaN;
  for (std::size_t j = 0; j < keys; ++j) {
    ParameterEstimate e;
    e.key = parameters[j].key;
    e.initial = initial[j];
    e.estimate = parameters[j].fromEstimationSpace(z[j]);
    e.std_error = parameters[j].log_space ? e.estimate * sd_z[j] : sd_z[j];
    e.std_error_scaled = e.std_error * misfit;
    e.std_error_clustered =
        parameters[j].log_space ? e.estimate * sd_clustered[j] : sd_clustered[j];
    // The bootstrap in key units: each replicate's z mapped back, so that a log-space key gets
    // its skewed interval.
    std::vector<double> values;
    for (const auto& step : clustered.steps) {
      values.push_back(
          parameters[j].fromEstimationSpace(z[j] + step[static_cast<Eigen::Index>(j)]));
    }
    std::sort(values.begin(), values.end());
    e.bootstrap_lower = e.bootstrap_upper = e.bootstrap_std_error = kNaN;
    if (values.size() >= 2) {
      // GSL's quantiles interpolate linearly between order statistics; its sd divides by n - 1.
      e.bootstrap_lower =
          gsl_stats_quantile_from_sorted_data(values.data(), 1, values.size(), 0.025);
      e.bootstrap_upper =
          gsl_stats_quantile_from_sorted_data(values.data(), 1, values.size(), 0.975);
      e.bootstrap_std_error = gsl_stats_sd(values.data(), 1, values.size());
    }
    e.lower = parameters[j].lower;
    e.upper = parameters[j].upper;
    result.parameters.push_back(e);
  }
  if (const CurrentCorrectionGrid* grid = problem.currentCorrection()) {
    CurrentCorrectionEstimate c;
    c.grid = *grid;
    for (std::size_t j = keys; j < n; ++j) {
      c.estimate.push_back(z[j]);  // m/s: a coefficient is its own estimation space
      c.std_error.push_back(sd_z[j]);
      c.std_error_scaled.push_back(sd_z[j] * misfit);
      c.std_error_clustered.push_back(sd_clustered[j]);
    }
    result.current_correction = std::move(c);
  }
  result.uncertainty_warnings = uncertaintyWarnings(result, n);
  for (const auto& warning : result.uncertainty_warnings) {
    spdlog::warn("estimation: error bars: {}", warning);
  }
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
                         {"std_error_clustered", number(p.std_error_clustered)},
                         {"bootstrap_std_error", number(p.bootstrap_std_error)},
                         {"bootstrap_lower_95", number(p.bootstrap_lower)},
                         {"bootstrap_upper_95", number(p.bootstrap_upper)},
                         {"lower", p.lower},
                         {"upper", p.upper}};
  }
  out["parameters"] = parameters;
  if (result.current_correction) {
    const auto& c = *result.current_correction;
    const auto& g = c.grid;
    const int centres = g.centres();
    json nodes = json::array();
    double sum = 0.0;
    const RadialBasisCurrent field(g, c.estimate);
    for (int k = 0; k < centres; ++k) {
      const Eigen::Vector2d at = field.at(g.centreX(k), g.centreY(k), 0.0);
      sum += at.squaredNorm();
      nodes.push_back({{"index", k},
                       {"x_m", g.centreX(k)},
                       {"y_m", g.centreY(k)},
                       {"a_m_per_s", c.estimate[k]},
                       {"b_m_per_s", c.estimate[centres + k]},
                       {"a_std_error", number(c.std_error[k])},
                       {"b_std_error", number(c.std_error[centres + k])},
                       {"a_std_error_scaled", number(c.std_error_scaled[k])},
                       {"b_std_error_scaled", number(c.std_error_scaled[centres + k])},
                       {"a_std_error_clustered", number(c.std_error_clustered[k])},
                       {"b_std_error_clustered", number(c.std_error_clustered[centres + k])},
                       {"u_m_per_s", at.x()},
                       {"v_m_per_s", at.y()}});
    }
    out["current_correction"] = {{"grid",
                                  {{"nx", g.nx},
                                   {"ny", g.ny},
                                   {"x_min_m", g.x_min},
                                   {"x_max_m", g.x_max},
                                   {"y_min_m", g.y_min},
                                   {"y_max_m", g.y_max},
                                   {"radius_m", g.radius()},
                                   {"prior_sd_m_per_s", g.sigma_amplitude},
                                   {"prior_difference_sd_m_per_s", g.sigma_difference}}},
                                 {"nodes", nodes},
                                 {"rms_at_nodes_m_per_s", std::sqrt(sum / std::max(1, centres))}};
  }
  out["controls"] = result.controls;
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
  out["uncertainty"] = {{"clusters", result.clusters},
                        {"clustered_by", "trajectory"},
                        {"bootstrap_replicates", result.bootstrap_replicates},
                        {"bootstrap_failed", result.bootstrap_failed},
                        {"warnings", result.uncertainty_warnings}};
  json null_space = json::array();
  for (const auto& v : result.null_space) {
    json combination = json::object();
    for (std::size_t j = 0; j < v.size(); ++j) {
      const std::string name =
          j < result.controls.size() ? result.controls[j] : result.parameters[j].key;
      // The correction's many small entries would bury the keys: only the visible ones.
      if (j >= result.parameters.size() && std::abs(v[j]) < 1e-3) continue;
      combination[name] = v[j];
    }
    null_space.push_back(combination);
  }
  out["unidentifiable_combinations"] = null_space;
  out["estimation_wall_seconds"] = result.wall_seconds;
  return out;
}

}  // namespace seaice
