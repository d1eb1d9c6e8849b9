#pragma once
// The local ensemble transform Kalman filter's analysis in ensemble space (Hunt, Kostelich and
// Szunyogh 2007, "Efficient data assimilation for spatiotemporal chaos: a local ensemble transform
// Kalman filter", Physica D 230, 112; their steps 3-8), Gaspari-Cohn localisation and relaxation
// to prior spread. No model, no geometry beyond distances: ensemble_analysis.h applies it.
//
// With k members, the forecast ensemble's observation-space values Y^b (p x k; mean ybar, the
// perturbations Y = Y^b - ybar 1^T), the observations y^o and a diagonal inverse observation
// error covariance R^-1 (already localised: each observation's 1/sigma_o^2 times its Gaspari-Cohn
// weight at the analysed point), the analysis in ensemble space is
//   Ptilde = [(k - 1) I / rho + Y^T R^-1 Y]^-1                         (Hunt et al. eq. 21)
//   wbar   = Ptilde Y^T R^-1 (y^o - ybar)                              (eq. 22)
//   W      = [(k - 1) Ptilde]^(1/2)   (the symmetric square root)      (eq. 24)
// and member i's analysis is x^a_i = xbar^b + X^b (wbar + W e_i) for any state variable whose
// forecast perturbations are X^b (eq. 25): one k x k transform T = wbar 1^T + W per local region.
// rho >= 1 is the multiplicative prior inflation. The symmetric square root keeps the analysis
// perturbations' mean zero, so the analysis mean is xbar^b + X^b wbar.
#include <Eigen/Core>

namespace seaice {

// Gaspari and Cohn (1999, QJRMS 125, 723), eq. 4.10: the compactly supported fifth-order
// piecewise rational function of r = distance / half_width, 1 at 0, 5/24 at r = 1, 0 from r = 2 on
// (a correlation function, so localised covariances stay positive semi-definite).
double gaspariCohn(double distance, double half_width);

// The k x k transform T of a local analysis (above): column i holds wbar + W e_i. `perturbations`
// is Y (p x k, rows are observations), `departure` y^o - ybar (p), `inverse_variance` the
// localised diagonal of R^-1 (p, >= 0; a zero drops the observation). Without observations (p = 0
// or every weight zero) T = sqrt(rho) I: the forecast, its perturbations inflated. Throws
// std::invalid_argument for inconsistent sizes, k < 2 or rho < 1.
Eigen::MatrixXd letkfTransform(const Eigen::MatrixXd& perturbations,
                               const Eigen::VectorXd& departure,
                               const Eigen::VectorXd& inverse_variance, double inflation);

// Applies a transform to one state variable's forecast members (k values): the analysis members
// xbar + sum_j (x_j - xbar) T(j, i).
Eigen::VectorXd applyTransform(const Eigen::VectorXd& forecast, const Eigen::MatrixXd& transform);

// Whitaker and Hamill (2012, MWR 140, 3078)'s relaxation to prior spread: the analysis
// perturbations of one variable scaled by alpha (sigma^b - sigma^a) / sigma^a + 1, so that the
// analysis spread is (1 - alpha) sigma^a + alpha sigma^b. Returns the relaxed members (the mean
// unchanged); a variable without analysis spread is returned as it is.
Eigen::VectorXd relaxToPriorSpread(const Eigen::VectorXd& forecast, const Eigen::VectorXd& analysis,
                                   double alpha);

// Adaptive multiplicative inflation of the forecast ensemble from its innovations (Li, Kalnay and
// Miyoshi 2009, QJRMS 135, 523; in the Gaussian form of Miyoshi 2011, MWR 139, 1519). For p
// observations with innovations d = y^o - ybar, the forecast's observation-space variance
// T = tr(Y Y^T) / (k - 1) of an ensemble whose perturbations were inflated by lambda_b (variance)
// and the observation error variance tr R, E[d^T d] = tr R + lambda T / lambda_b for the inflation
// lambda the ensemble should have had, so one cycle observes
//   lambda^o = lambda_b (d^T d - tr R) / T
// with variance v^o = (2 / p) [lambda_b (T + tr R) / T]^2 (d Gaussian). The update combines it with
// the carried value as two Gaussian estimates, lambda^a = (v^o lambda_b + v_b lambda^o) /
// (v^o + v_b), v_b the carried value's variance (held fixed: it sets how fast the inflation
// follows a change of the error, about v^o / v_b cycles), clipped to [lower, upper]. The fixed
// point is E[d^T d] = T + tr R whether or not the forecast responds linearly to the inflation.
struct InflationUpdate {
  double observed = 0.0;           // lambda^o (NaN without observations)
  double observed_variance = 0.0;  // v^o
  double updated = 1.0;            // lambda^a, the inflation of the next forecast
};
// Without observations (p = 0) or forecast spread (T = 0) the carried value is kept. Throws
// std::invalid_argument for a carried value outside [lower, upper], v_b <= 0, tr R < 0 or
// lower < 0 or upper < lower.
InflationUpdate updateInflation(double carried, double carried_variance, double innovation_energy,
                                double forecast_variance, double observation_variance,
                                long observations, double lower, double upper);

}  // namespace seaice
