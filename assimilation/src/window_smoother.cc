// The smoother of the cycled analysis (window_smoother.h).
#include "seaice/assimilation/window_smoother.h"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <stdexcept>

namespace seaice {

bool WindowSmootherSettings::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (window_cycles < 2) return fail("smoother: a window needs at least 2 cycles");
  if (stride_cycles < 1 || stride_cycles > window_cycles) {
    return fail("smoother: the stride must be 1..window cycles");
  }
  if (max_iterations < 1) return fail("smoother: max_iterations must be >= 1");
  if (outer_iterations < 1) return fail("smoother: at least one outer iteration");
  return true;
}

namespace {

constexpr int kBlock = 4;  // Re c, Im c, Re w, Im w of one centre

// r = b + sum_j J_j x_j: every residual of the smoother is linear in the coefficients.
class LinearCost final : public ceres::CostFunction {
 public:
  LinearCost(Eigen::VectorXd offset, std::vector<Eigen::MatrixXd> jacobians)
      : offset_(std::move(offset)), jacobians_(std::move(jacobians)) {
    set_num_residuals(static_cast<int>(offset_.size()));
    for (std::size_t j = 0; j < jacobians_.size(); ++j) {
      mutable_parameter_block_sizes()->push_back(kBlock);
    }
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    Eigen::Map<Eigen::VectorXd> r(residuals, offset_.size());
    r = offset_;
    for (std::size_t j = 0; j < jacobians_.size(); ++j) {
      r += jacobians_[j] * Eigen::Map<const Eigen::Vector4d>(parameters[j]);
      if (jacobians != nullptr && jacobians[j] != nullptr) {
        Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, kBlock, Eigen::RowMajor>>(
            jacobians[j], offset_.size(), kBlock) = jacobians_[j];
      }
    }
    return true;
  }

 private:
  Eigen::VectorXd offset_;
  std::vector<Eigen::MatrixXd> jacobians_;
};

// The 2 x 2 real matrix of multiplication by q.
Eigen::Matrix2d complexMatrix(std::complex<double> q) {
  Eigen::Matrix2d m;
  m << q.real(), -q.imag(), q.imag(), q.real();
  return m;
}

}  // namespace

SmootherResult smoothCorrections(const CurrentCorrectionGrid& grid,
                                 const std::vector<SmootherCycle>& cycles,
                                 const WindowSmootherSettings& settings) {
  std::string error;
  if (!settings.IsValid(&error)) throw std::invalid_argument(error);
  const int n = grid.centres();
  for (const SmootherCycle& c : cycles) {
    if (c.analysis.size() != 2 * n || c.forecast.size() != 2 * n || c.forecast_sd.size() != 2 * n) {
      throw std::invalid_argument("smoother: a cycle's coefficients do not fit the grid");
    }
  }
  SmootherResult result;
  const int k_count = static_cast<int>(cycles.size());
  for (const SmootherCycle& c : cycles) result.smoothed.push_back(c.analysis);
  if (k_count == 0) return result;
  // Window starts 0, s, 2s, ... and the last window ending at the last cycle.
  std::vector<int> starts;
  const int w = std::min(settings.window_cycles, k_count);
  for (int k0 = 0; k0 + w <= k_count; k0 += settings.stride_cycles) starts.push_back(k0);
  if (starts.empty() || starts.back() + w < k_count) starts.push_back(k_count - w);
  // The cycles each window owns: from the middle of the overlap with the previous window to the
  // middle of the overlap with the next.
  std::vector<int> own_first(starts.size()), own_last(starts.size());
  for (std::size_t i = 0; i < starts.size(); ++i) {
    own_first[i] = i == 0 ? 0 : own_last[i - 1] + 1;
    own_last[i] = i + 1 == starts.size()
                      ? k_count - 1
                      : std::max(own_first[i] - 1, (starts[i + 1] + starts[i] + w - 1) / 2);
  }
  // Neighbours on the grid (x then y).
  std::vector<std::pair<int, int>> neighbours;
  for (int j = 0; j < grid.ny; ++j) {
    for (int i = 0; i < grid.nx; ++i) {
      if (i + 1 < grid.nx) neighbours.emplace_back(j * grid.nx + i, j * grid.nx + i + 1);
      if (j + 1 < grid.ny) neighbours.emplace_back(j * grid.nx + i, (j + 1) * grid.nx + i);
    }
  }
  const double support2 = std::pow(5.0 * grid.radius(), 2);  // m^2, basis functions that matter

  for (std::size_t wi = 0; wi < starts.size(); ++wi) {
    const int k0 = starts[wi], k1 = k0 + w - 1;
    if (own_first[wi] > own_last[wi]) continue;
    ceres::Problem::Options problem_options;
    problem_options.cost_function_ownership = ceres::TAKE_OWNERSHIP;
    ceres::Problem problem(problem_options);
    // x[part][k - k0][centre] = (Re c, Im c, Re w, Im w) of the long (0) and short (1) part,
    // started at z^a (all in the long part).
    std::array<std::vector<std::vector<Eigen::Vector4d>>, 2> x;
    for (int part = 0; part < 2; ++part) {
      x[part].assign(w, std::vector<Eigen::Vector4d>(n, Eigen::Vector4d::Zero()));
    }
    for (int k = k0; k <= k1; ++k) {
      const Eigen::VectorXcd& z = cycles[k].analysis;
      for (int i = 0; i < n; ++i) {
        x[0][k - k0][i] << z(i).real(), z(i).imag(), z(n + i).real(), z(n + i).imag();
        for (int part = 0; part < 2; ++part) {
          problem.AddParameterBlock(x[part][k - k0][i].data(), kBlock);
        }
      }
    }
    WindowSolve solve;
    solve.first = k0;
    solve.last = k1;
    // Observations (on the sum of the parts).
    for (int k = k0; k <= k1; ++k) {
      const SmootherCycle& c = cycles[k];
      if (!c.analysed || !(c.observation_variance > 0.0)) continue;
      const double weight = 1.0 / std::sqrt(c.observation_variance);
      for (const SmootherCycle::Misfit& o : c.observations) {
        std::vector<Eigen::MatrixXd> jacobians;
        std::vector<double*> blocks;
        std::complex<double> predicted_at_analysis(0.0, 0.0);
        for (int i = 0; i < n; ++i) {
          const double dx = o.x - grid.centreX(i), dy = o.y - grid.centreY(i);
          if (dx * dx + dy * dy > support2) continue;
          const double phi = o.share * grid.basis(i, o.x, o.y);
          const std::complex<double> on_current = c.response * phi;
          const std::complex<double> on_wind = c.response * c.wind_response * phi;
          Eigen::MatrixXd j(2, kBlock);
          j.leftCols<2>() = -weight * complexMatrix(on_current);
          j.rightCols<2>() = -weight * complexMatrix(on_wind);
          for (int part = 0; part < 2; ++part) {
            jacobians.push_back(j);
            blocks.push_back(x[part][k - k0][i].data());
          }
          predicted_at_analysis += on_current * c.analysis(i) + on_wind * c.analysis(n + i);
        }
        if (blocks.empty()) continue;
        // r = (d^a - H (z - z^a)) / sqrt(R) = (d^a + H z^a) / sqrt(R) - H z / sqrt(R).
        const std::complex<double> offset = weight * (o.misfit + predicted_at_analysis);
        problem.AddResidualBlock(
            new LinearCost(Eigen::Vector2d(offset.real(), offset.imag()), std::move(jacobians)),
            nullptr, blocks);
        ++solve.observations;
      }
    }
    // A residual sum_j sign_j (part_j of cycle k at centre i_j, minus a times cycle k - 1's when
    // `step`), each field over its scale, plus `offset`.
    struct Term {
      int part, centre;
      double sign;
    };
    const auto addTerm = [&](int k, const std::vector<Term>& terms, bool step, double a_current,
                             double a_wind, double scale_c, double scale_w,
                             const Eigen::Vector4d& offset) {
      std::vector<Eigen::MatrixXd> jacobians;
      std::vector<double*> blocks;
      const Eigen::Vector4d inverse(1.0 / scale_c, 1.0 / scale_c, 1.0 / scale_w, 1.0 / scale_w);
      const Eigen::Vector4d a(a_current, a_current, a_wind, a_wind);
      for (const Term& t : terms) {
        jacobians.push_back(Eigen::MatrixXd(t.sign * inverse.asDiagonal()));
        blocks.push_back(x[t.part][k - k0][t.centre].data());
        if (step) {
          jacobians.push_back(Eigen::MatrixXd(-t.sign * inverse.cwiseProduct(a).asDiagonal()));
          blocks.push_back(x[t.part][k - k0 - 1][t.centre].data());
        }
      }
      problem.AddResidualBlock(new LinearCost(inverse.cwiseProduct(offset), std::move(jacobians)),
                               nullptr, blocks);
    };
    for (int k = k0; k <= k1; ++k) {
      const SmootherCycle& c = cycles[k];
      const bool start = k == k0;
      const double f_short = std::clamp(c.short_share, 0.0, 1.0);
      const double difference = std::sqrt(std::max(2.0 * (1.0 - c.neighbour_correlation), 1e-6));
      // The AR(1) innovation's share of the stationary sd (1 at the start: the stationary prior).
      const double keep_c =
          start ? 1.0 : std::sqrt(std::max(1.0 - c.a_current * c.a_current, 1e-6));
      const double keep_w = start ? 1.0 : std::sqrt(std::max(1.0 - c.a_wind * c.a_wind, 1e-6));
      const double long_c = std::max(keep_c * c.current_sd * std::sqrt(1.0 - f_short), 1e-12);
      const double long_w = std::max(keep_w * c.wind_sd * std::sqrt(1.0 - f_short), 1e-12);
      const double short_c = std::max(keep_c * c.current_sd * std::sqrt(f_short), 1e-12);
      const double short_w = std::max(keep_w * c.wind_sd * std::sqrt(f_short), 1e-12);
      // sd^f of each coefficient split between the parts at the window's start.
      const auto startSd = [&](int i, bool wind, double share) {
        return std::max(c.forecast_sd(wind ? n + i : i) * std::sqrt(share), 1e-12);
      };
      const auto forecastOf = [&](int i) {
        const Eigen::VectorXcd& f = c.forecast;
        return Eigen::Vector4d(f(i).real(), f(i).imag(), f(n + i).real(), f(n + i).imag());
      };
      for (int i = 0; i < n; ++i) {
        if (start) {
          // Background: the long part against the filter's forecast, the short part against 0,
          // their sds splitting sd^f (so the sum has the forecast's variance).
          addTerm(k, {{0, i, 1.0}}, false, 0.0, 0.0, startSd(i, false, 1.0 - f_short),
                  startSd(i, true, 1.0 - f_short), -forecastOf(i));
          addTerm(k, {{1, i, 1.0}}, false, 0.0, 0.0,
                  f_short > 0.0 ? startSd(i, false, f_short) : 1e-9,
                  f_short > 0.0 ? startSd(i, true, f_short) : 1e-9, Eigen::Vector4d::Zero());
          continue;
        }
        addTerm(k, {{0, i, 1.0}}, true, c.a_current, c.a_wind, long_c, long_w,
                Eigen::Vector4d::Zero());
        if (f_short > 0.0) {
          addTerm(k, {{1, i, 1.0}}, true, c.a_current, c.a_wind, short_c, short_w,
                  Eigen::Vector4d::Zero());
        } else {
          addTerm(k, {{1, i, 1.0}}, false, 0.0, 0.0, 1e-9, 1e-9, Eigen::Vector4d::Zero());
        }
      }
      for (const auto& [i, j] : neighbours) {
        if (start) {
          const auto scale = [&](bool wind) {
            return difference * 0.5 *
                   (startSd(i, wind, 1.0 - f_short) + startSd(j, wind, 1.0 - f_short));
          };
          addTerm(k, {{0, i, 1.0}, {0, j, -1.0}}, false, 0.0, 0.0, scale(false), scale(true),
                  forecastOf(j) - forecastOf(i));
        } else {
          addTerm(k, {{0, i, 1.0}, {0, j, -1.0}}, true, c.a_current, c.a_wind, difference * long_c,
                  difference * long_w, Eigen::Vector4d::Zero());
        }
      }
    }
    ceres::Solver::Options options;
    options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    // The problem is linear: an undamped first step (a trust region far beyond any step) is its
    // exact solution, and the second iteration confirms it.
    options.initial_trust_region_radius = 1e16;
    options.max_trust_region_radius = 1e32;
    options.max_num_iterations = settings.max_iterations;
    options.function_tolerance = 1e-12;
    options.gradient_tolerance = 1e-12;
    options.parameter_tolerance = 1e-10;
    options.num_threads = 1;
    options.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    solve.converged = summary.termination_type == ceres::CONVERGENCE;
    solve.termination = summary.message;
    solve.iterations = static_cast<int>(summary.iterations.size()) - 1;
    solve.cost_initial = summary.initial_cost;
    solve.cost_final = summary.final_cost;
    if (solve.converged) {
      for (int k = own_first[wi]; k <= own_last[wi]; ++k) {
        Eigen::VectorXcd z(2 * n);
        for (int i = 0; i < n; ++i) {
          const Eigen::Vector4d v = x[0][k - k0][i] + x[1][k - k0][i];
          z(i) = {v(0), v(1)};
          z(n + i) = {v(2), v(3)};
        }
        result.smoothed[k] = z;
      }
    } else {
      ++result.unconverged;
    }
    result.windows.push_back(solve);
  }
  return result;
}

}  // namespace seaice
