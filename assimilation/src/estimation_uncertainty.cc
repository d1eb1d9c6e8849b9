// The uncertainty of the variational estimation (estimation.h, Uncertainty): the rank check and
// SVD of the whitened data Jacobian, ceres::Covariance of z, the standard errors in key units and
// m/s, and estimate.json's core (estimationJson).
#include <ceres/ceres.h>
#include <spdlog/spdlog.h>

#include <Eigen/Dense>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>

#include "estimation_internal.h"
#include "seaice/assimilation/estimation.h"

namespace seaice {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

void estimateUncertainty(ceres::Problem& ceres_problem, std::vector<double>& z,
                         const DisplacementProblem& problem, const EstimationSettings& settings,
                         const std::vector<double>& initial, const std::vector<double>& jacobian,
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
    }
    result.current_correction = std::move(c);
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
