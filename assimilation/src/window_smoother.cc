// The smoother of the cycled analysis (window_smoother.h).
#include "seaice/assimilation/window_smoother.h"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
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
  if (!(mode_variance_fraction > 0.0 && mode_variance_fraction <= 1.0)) {
    return fail("smoother: mode_variance_fraction must be in (0, 1]");
  }
  return true;
}

namespace {

constexpr int kBlock = 4;  // Re c, Im c, Re w, Im w of one mode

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

// A residual offset + J x over `blocks` (kBlock reals each, in the order of J's columns): J cut
// into one column block per parameter block.
void addDenseResidual(ceres::Problem& problem, Eigen::VectorXd offset,
                      const Eigen::MatrixXd& jacobian, const std::vector<double*>& blocks) {
  std::vector<Eigen::MatrixXd> jacobians;
  for (std::size_t l = 0; l < blocks.size(); ++l) {
    jacobians.push_back(jacobian.middleCols<kBlock>(kBlock * static_cast<Eigen::Index>(l)));
  }
  problem.AddResidualBlock(new LinearCost(std::move(offset), std::move(jacobians)), nullptr,
                           blocks);
}

// The 2 x 2 real matrix of multiplication by q.
Eigen::Matrix2d complexMatrix(std::complex<double> q) {
  Eigen::Matrix2d m;
  m << q.real(), -q.imag(), q.imag(), q.real();
  return m;
}

}  // namespace

std::shared_ptr<const CorrelationModes> correlationModes(const Eigen::MatrixXd& g) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(0.5 * (g + g.transpose()));
  if (eigen.info() != Eigen::Success) {
    throw std::runtime_error("smoother: the eigen-decomposition of B's correlation failed");
  }
  const Eigen::VectorXd& values = eigen.eigenvalues();  // ascending
  const int n = static_cast<int>(values.size());
  const double largest = n > 0 ? values(n - 1) : 0.0;
  int count = 0;
  while (count < n && values(n - 1 - count) > 1e-12 * largest) ++count;
  auto modes = std::make_shared<CorrelationModes>();
  modes->vectors.resize(n, count);
  modes->values.resize(count);
  for (int c = 0; c < count; ++c) {
    modes->vectors.col(c) = eigen.eigenvectors().col(n - 1 - c);
    modes->values(c) = values(n - 1 - c);
  }
  modes->diagonal = g.diagonal();
  return modes;
}

int keptModes(const CorrelationModes& modes, double fraction) {
  int r = 0;
  const double total = modes.values.sum();
  double held = 0.0;
  while (r < modes.values.size() && !(held >= fraction * total)) held += modes.values(r++);
  return r;
}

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
    if (c.modes && c.modes->vectors.rows() != n) {
      throw std::invalid_argument("smoother: a cycle's correlation modes do not fit the grid");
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
  constexpr double kTiny = 1e-30;

  for (std::size_t wi = 0; wi < starts.size(); ++wi) {
    const int k0 = starts[wi], k1 = k0 + w - 1;
    if (own_first[wi] > own_last[wi]) continue;
    // Each cycle's modes: its own, else its neighbour's in the window (an unanalysed cycle
    // carries the last analysed one's). None: nothing of the window was analysed.
    std::vector<const CorrelationModes*> modes_of(w, nullptr);
    for (int i = 0; i < w; ++i) modes_of[i] = cycles[k0 + i].modes.get();
    for (int i = 1; i < w; ++i) {
      if (modes_of[i] == nullptr) modes_of[i] = modes_of[i - 1];
    }
    for (int i = w - 2; i >= 0; --i) {
      if (modes_of[i] == nullptr) modes_of[i] = modes_of[i + 1];
    }
    if (modes_of[0] == nullptr) continue;
    // The modes kept: those that hold mode_variance_fraction of g's trace.
    struct Basis {
      Eigen::MatrixXd u;   // centres x r
      Eigen::VectorXd mu;  // r
      const Eigen::VectorXd* diagonal = nullptr;
    };
    std::map<const CorrelationModes*, Basis> bases;
    for (const CorrelationModes* m : modes_of) {
      if (bases.count(m) != 0) continue;
      const int r = keptModes(*m, settings.mode_variance_fraction);
      bases[m] = {m->vectors.leftCols(r), m->values.head(r), &m->diagonal};
    }
    const auto basis = [&](int k) -> const Basis& { return bases.at(modes_of[k - k0]); };
    const auto size = [&](int k) { return static_cast<int>(basis(k).mu.size()); };
    // A field's coefficients in cycle k's modes: u^T z (u is real).
    const auto inModes = [&](int k, const Eigen::VectorXcd& z, bool wind) -> Eigen::VectorXcd {
      return basis(k).u.transpose() * z.segment(wind ? n : 0, n);
    };

    ceres::Problem::Options problem_options;
    problem_options.cost_function_ownership = ceres::TAKE_OWNERSHIP;
    ceres::Problem problem(problem_options);
    // delta[k - k0][j] = (Re, Im of the current's, Re, Im of the wind's) departure in mode j of
    // cycle k's modes.
    std::vector<std::vector<Eigen::Vector4d>> delta(w);
    std::vector<std::vector<double*>> blocks_of(w);
    for (int k = k0; k <= k1; ++k) {
      delta[k - k0].assign(size(k), Eigen::Vector4d::Zero());
      for (Eigen::Vector4d& block : delta[k - k0]) {
        problem.AddParameterBlock(block.data(), kBlock);
        blocks_of[k - k0].push_back(block.data());
      }
    }
    WindowSolve solve;
    solve.first = k0;
    solve.last = k1;
    solve.modes = size(k0);
    // Observations.
    Eigen::VectorXd phi(n);
    for (int k = k0; k <= k1; ++k) {
      const SmootherCycle& c = cycles[k];
      if (!c.analysed || !(c.observation_variance > 0.0)) continue;
      const double weight = 1.0 / std::sqrt(c.observation_variance);
      for (const SmootherCycle::Misfit& o : c.observations) {
        for (int i = 0; i < n; ++i) phi(i) = o.share * grid.basis(i, o.x, o.y);
        const Eigen::VectorXd h = basis(k).u.transpose() * phi;  // s_b phi_b^T U
        std::vector<Eigen::MatrixXd> jacobians;
        jacobians.reserve(h.size());
        for (int j = 0; j < h.size(); ++j) {
          Eigen::MatrixXd jj(2, kBlock);
          jj.leftCols<2>() = -weight * complexMatrix(c.response * h(j));
          jj.rightCols<2>() = -weight * complexMatrix(c.response * c.wind_response * h(j));
          jacobians.push_back(std::move(jj));
        }
        // r = (d^a - H U delta) / sqrt(R).
        const std::complex<double> offset = weight * o.misfit;
        problem.AddResidualBlock(
            new LinearCost(Eigen::Vector2d(offset.real(), offset.imag()), std::move(jacobians)),
            nullptr, blocks_of[k - k0]);
        ++solve.observations;
      }
    }
    // Time: the AR(1) innovation of each of cycle k's modes over its sd, U_k^T (z_k - a z_{k-1})
    // = U_k^T (z^a_k - a z^a_{k-1}) + delta_k - a U_k^T U_{k-1} delta_{k-1}: per mode where the two
    // cycles share their modes (U_k^T U_{k-1} = I), one dense block where g changed.
    for (int k = k0 + 1; k <= k1; ++k) {
      const SmootherCycle& c = cycles[k];
      const SmootherCycle& before = cycles[k - 1];
      const int r = size(k), r_before = size(k - 1);
      const Eigen::VectorXcd step_c =
          inModes(k, c.analysis, false) - c.a_current * inModes(k, before.analysis, false);
      const Eigen::VectorXcd step_w =
          inModes(k, c.analysis, true) - c.a_wind * inModes(k, before.analysis, true);
      const double keep_c = std::max(1.0 - c.a_current * c.a_current, 1e-6);
      const double keep_w = std::max(1.0 - c.a_wind * c.a_wind, 1e-6);
      const Eigen::Vector4d a(c.a_current, c.a_current, c.a_wind, c.a_wind);
      std::vector<Eigen::Vector4d> inverse(r), offset(r);
      for (int j = 0; j < r; ++j) {
        const double mu = basis(k).mu(j);
        const double inverse_c = 1.0 / std::sqrt(std::max(keep_c * c.current_variance * mu, kTiny));
        const double inverse_w = 1.0 / std::sqrt(std::max(keep_w * c.wind_variance * mu, kTiny));
        inverse[j] = Eigen::Vector4d(inverse_c, inverse_c, inverse_w, inverse_w);
        offset[j] = inverse[j].cwiseProduct(Eigen::Vector4d(step_c(j).real(), step_c(j).imag(),
                                                            step_w(j).real(), step_w(j).imag()));
      }
      if (modes_of[k - k0] == modes_of[k - k0 - 1]) {
        for (int j = 0; j < r; ++j) {
          std::vector<Eigen::MatrixXd> jacobians{
              Eigen::MatrixXd(inverse[j].asDiagonal()),
              Eigen::MatrixXd((-inverse[j].cwiseProduct(a)).asDiagonal())};
          problem.AddResidualBlock(
              new LinearCost(offset[j], std::move(jacobians)), nullptr,
              std::vector<double*>{delta[k - k0][j].data(), delta[k - k0 - 1][j].data()});
        }
        continue;
      }
      const Eigen::MatrixXd turn = basis(k).u.transpose() * basis(k - 1).u;  // r x r_before
      Eigen::MatrixXd jacobian = Eigen::MatrixXd::Zero(kBlock * r, kBlock * (r + r_before));
      for (int j = 0; j < r; ++j) {
        for (int comp = 0; comp < kBlock; ++comp) {
          jacobian(kBlock * j + comp, kBlock * j + comp) = inverse[j](comp);
          for (int l = 0; l < r_before; ++l) {
            jacobian(kBlock * j + comp, kBlock * (r + l) + comp) =
                -a(comp) * inverse[j](comp) * turn(j, l);
          }
        }
      }
      Eigen::VectorXd b(kBlock * r);
      for (int j = 0; j < r; ++j) b.segment<kBlock>(kBlock * j) = offset[j];
      std::vector<double*> blocks = blocks_of[k - k0];
      blocks.insert(blocks.end(), blocks_of[k - k0 - 1].begin(), blocks_of[k - k0 - 1].end());
      addDenseResidual(problem, std::move(b), jacobian, blocks);
    }
    // Background at k0: P^f in the window's modes where the filter kept it, whitened by its
    // Cholesky factor in the real form of a complex covariance, [[Re, -Im], [Im, Re]] per pair
    // of entries (each component with the variance P_ii, as the filter's convention).
    if (const SmootherCycle& c = cycles[k0]; c.forecast_in_modes && c.modes.get() == modes_of[0] &&
                                             c.forecast_in_modes->rows() == 2 * size(k0)) {
      const int r = size(k0);
      const Eigen::MatrixXcd& p = *c.forecast_in_modes;
      const auto index = [r](int a) { return kBlock * (a % r) + 2 * (a / r); };  // Re's row
      Eigen::MatrixXd covariance(kBlock * r, kBlock * r);
      for (int a = 0; a < 2 * r; ++a) {
        for (int b = 0; b < 2 * r; ++b) {
          const int i = index(a), j = index(b);
          covariance(i, j) = covariance(i + 1, j + 1) = p(a, b).real();
          covariance(i, j + 1) = -p(a, b).imag();
          covariance(i + 1, j) = p(a, b).imag();
        }
      }
      const Eigen::LLT<Eigen::MatrixXd> factor(covariance);
      if (factor.info() != Eigen::Success) {
        throw std::runtime_error("smoother: the filter's forecast covariance is not positive");
      }
      const Eigen::MatrixXd whiten =
          factor.matrixL().solve(Eigen::MatrixXd::Identity(kBlock * r, kBlock * r));  // L^-1
      const Eigen::VectorXcd dc = inModes(k0, c.analysis - c.forecast, false);
      const Eigen::VectorXcd dw = inModes(k0, c.analysis - c.forecast, true);
      Eigen::VectorXd departure(kBlock * r);
      for (int j = 0; j < r; ++j) {
        departure.segment<kBlock>(kBlock * j) << dc(j).real(), dc(j).imag(), dw(j).real(),
            dw(j).imag();
      }
      addDenseResidual(problem, whiten * departure, whiten, blocks_of[0]);
    } else {
      // P^f as S g S, whitened by diag(mu)^-1/2 U^T S^-1.
      const Basis& base = basis(k0);
      const int r = size(k0);
      std::array<Eigen::MatrixXd, 2> whiten;  // per field, r x n
      std::array<Eigen::VectorXcd, 2> offset;
      for (int field = 0; field < 2; ++field) {
        Eigen::VectorXd inverse_s(n);
        for (int i = 0; i < n; ++i) {
          inverse_s(i) = std::sqrt(std::max((*base.diagonal)(i), kTiny)) /
                         std::max(c.forecast_sd(field * n + i), 1e-15);
        }
        whiten[field] = base.mu.cwiseMax(kTiny).cwiseSqrt().cwiseInverse().asDiagonal() *
                        base.u.transpose() * inverse_s.asDiagonal();
        offset[field] = whiten[field] * (c.analysis - c.forecast).segment(field * n, n);
      }
      const Eigen::MatrixXd on_current = whiten[0] * base.u, on_wind = whiten[1] * base.u;
      Eigen::MatrixXd jacobian = Eigen::MatrixXd::Zero(kBlock * r, kBlock * r);
      for (int j = 0; j < r; ++j) {
        for (int l = 0; l < r; ++l) {
          jacobian(kBlock * j, kBlock * l) = jacobian(kBlock * j + 1, kBlock * l + 1) =
              on_current(j, l);
          jacobian(kBlock * j + 2, kBlock * l + 2) = jacobian(kBlock * j + 3, kBlock * l + 3) =
              on_wind(j, l);
        }
      }
      Eigen::VectorXd b(kBlock * r);
      for (int j = 0; j < r; ++j) {
        b.segment<kBlock>(kBlock * j) << offset[0](j).real(), offset[0](j).imag(),
            offset[1](j).real(), offset[1](j).imag();
      }
      addDenseResidual(problem, std::move(b), jacobian, blocks_of[0]);
    }
    ceres::Solver::Options options;
    options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    // The problem is linear: an undamped first step (a trust region far beyond any step) is its
    // exact solution, after which the gradient has fallen to the rounding of the factorisation;
    // the gradient test, relative to the gradient at the filter's corrections, then ends the
    // solve without a second factorisation (the linear solve is nearly all of the cost).
    double initial_gradient = 0.0;
    {
      std::vector<double> gradient;
      problem.Evaluate(ceres::Problem::EvaluateOptions(), nullptr, nullptr, &gradient, nullptr);
      for (const double g : gradient) initial_gradient = std::max(initial_gradient, std::abs(g));
    }
    options.initial_trust_region_radius = 1e16;
    options.max_trust_region_radius = 1e32;
    options.max_num_iterations = settings.max_iterations;
    options.function_tolerance = 1e-12;
    options.gradient_tolerance = std::max(1e-9 * initial_gradient, 1e-300);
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
        const int r = size(k);
        Eigen::VectorXcd dc(r), dw(r);
        for (int j = 0; j < r; ++j) {
          const Eigen::Vector4d& v = delta[k - k0][j];
          dc(j) = {v(0), v(1)};
          dw(j) = {v(2), v(3)};
        }
        Eigen::VectorXcd z = cycles[k].analysis;
        z.head(n) += basis(k).u * dc;
        z.tail(n) += basis(k).u * dw;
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
