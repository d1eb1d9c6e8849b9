#pragma once
// Shared by the estimation's translation units (estimation_problem.cc, estimation_solve.cc,
// estimation_uncertainty.cc); not part of the library's interface.
#include <ceres/problem.h>

#include <string>
#include <vector>

#include "seaice/assimilation/estimation.h"
#include "seaice/model/io/text.h"

namespace seaice {

// The uncertainty at the solution z (estimation.h, Uncertainty): the SVD of the whitened data
// Jacobian `jacobian` (row-major m x n, n = problem.controlCount()) with its rank check and null
// space, ceres::Covariance of z on `ceres_problem` (the data and prior residual blocks on
// z.data()) when the problem is regular (`regularised`: a prior makes it so), and from them the
// parameter and current-correction estimates with their standard errors; then the errors
// clustered by trajectory from the data residuals `residuals` and the prior blocks
// `prior_blocks` of `ceres_problem` (clustered_uncertainty.h), and the uncertainty warnings.
// Fills `result`'s parameters, current_correction, controls, singular_values, rank_deficient,
// null_space, correlation, clusters, bootstrap counts and uncertainty_warnings; data_cost_final,
// converged and termination must be set.
void estimateUncertainty(ceres::Problem& ceres_problem,
                         const std::vector<ceres::ResidualBlockId>& prior_blocks,
                         std::vector<double>& z, const DisplacementProblem& problem,
                         const EstimationSettings& settings,
                         const std::vector<double>& initial_values,
                         const std::vector<double>& residuals, const std::vector<double>& jacobian,
                         bool regularised, EstimationResult& result);

}  // namespace seaice
