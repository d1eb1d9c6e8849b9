// The ensemble filter (ensemble_analysis.h).
#include "seaice/assimilation/ensemble_analysis.h"

#include <spdlog/spdlog.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include "ensemble_member.h"
#include "seaice/assimilation/letkf.h"
#include "seaice/assimilation/member_runner.h"
#include "seaice/assimilation/passive_points.h"
#include "seaice/model/engine/model_inputs.h"
#include "seaice/model/io/time_utils.h"

namespace seaice {

namespace {

using ensemble::Stream;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<std::string> splitKeys(const std::string& list) {
  std::vector<std::string> keys;
  std::stringstream in(list);
  std::string key;
  while (std::getline(in, key, ',')) {
    const auto first = key.find_first_not_of(" \t");
    if (first == std::string::npos) continue;
    keys.push_back(key.substr(first, key.find_last_not_of(" \t") - first + 1));
  }
  return keys;
}

double sampleSd(const Eigen::VectorXd& v) {
  const double k = static_cast<double>(v.size());
  return std::sqrt((v.array() - v.mean()).square().sum() / (k - 1.0));
}

}  // namespace

bool EnsembleSettings::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = "ensemble: " + m;
    return false;
  };
  if (members < 2) return fail("at least 2 members");
  if (!(wind_sd >= 0.0) || !(current_sd >= 0.0)) return fail("perturbation sds must be >= 0");
  if (!(perturbation_length > 0.0)) return fail("the perturbation length must be > 0");
  if (!(thickness_sd_fraction >= 0.0 && thickness_sd_fraction < 1.0)) {
    return fail("the thickness sd fraction must be in [0, 1)");
  }
  if (!(localisation >= 0.0)) return fail("the localisation must be >= 0");
  if (!(inflation >= 1.0)) return fail("the inflation must be >= 1");
  if (adaptive_inflation != "off" && adaptive_inflation != "global") {
    return fail("adaptive inflation " + adaptive_inflation + ": off or global");
  }
  if (!(adaptive_inflation_sd > 0.0) || !(adaptive_inflation_max >= 1.0)) {
    return fail("the adaptive inflation's sd must be > 0 and its largest value >= 1");
  }
  if (!(relaxation >= 0.0 && relaxation <= 1.0) ||
      !(parameter_relaxation >= 0.0 && parameter_relaxation <= 1.0)) {
    return fail("the relaxations must be in [0, 1]");
  }
  if (!(observation_sd > 0.0)) return fail("the observation sd must be > 0");
  if (iterations < 1) return fail("at least one analysis per cycle (iterations >= 1)");
  if (!(spinup >= 0.0)) return fail("the spin-up must be >= 0");
  if (!(parameter_sd_floor >= 0.0 && parameter_sd_floor < 1.0)) {
    return fail("the parameters' sd floor must be in [0, 1)");
  }
  if (parameter_analysis != "local-mean" && parameter_analysis != "global") {
    return fail("parameter analysis " + parameter_analysis + ": local-mean or global");
  }
  for (const std::string& key : parameters) {
    if (key.rfind("physics.", 0) != 0) return fail(key + " is no physics parameter");
  }
  return cycling.IsValid(error);
}

EnsembleSettings EnsembleSettings::fromScene(const Scene& scene) {
  EnsembleSettings s;
  s.members = static_cast<int>(std::lround(scene.number("ensemble.members")));
  s.seed = static_cast<std::uint64_t>(std::llround(scene.number("ensemble.seed")));
  s.parameters = splitKeys(scene.text("ensemble.parameters"));
  s.wind_sd = scene.number("ensemble.wind_sd_m_per_s");
  s.current_sd = scene.number("ensemble.current_sd_m_per_s");
  s.perturbation_length = scene.number("ensemble.perturbation_length_km") * 1e3;
  s.thickness_sd_fraction = scene.number("ensemble.thickness_sd_fraction");
  s.localisation = scene.number("ensemble.localisation_km") * 1e3;
  s.inflation = scene.number("ensemble.inflation");
  s.adaptive_inflation = scene.text("ensemble.adaptive_inflation");
  s.adaptive_inflation_sd = scene.number("ensemble.adaptive_inflation_sd");
  s.adaptive_inflation_max = scene.number("ensemble.adaptive_inflation_max");
  s.relaxation = scene.number("ensemble.relaxation_to_prior_spread");
  s.parameter_relaxation = scene.number("ensemble.parameter_relaxation_to_prior_spread");
  s.parameter_analysis = scene.text("ensemble.parameter_analysis");
  s.parameter_sd_floor = scene.number("ensemble.parameter_sd_floor");
  s.observation_sd = scene.number("ensemble.observation_sd_m_per_s");
  s.iterations = static_cast<int>(std::lround(scene.number("ensemble.iterations")));
  s.spinup = scene.number("ensemble.diagnostics_spinup_days") * 86400.0;
  s.cycling = CycledAnalysisSettings::fromScene(scene);
  return s;
}

EnsembleAnalysis::EnsembleAnalysis(const Scene& scene, const ObservationSet& observations,
                                   std::shared_ptr<const ModelInputs> base,
                                   const EnsembleSettings& settings, double start, double end,
                                   int threads)
    : scene_(scene),
      observations_(observations),
      settings_(settings),
      start_(start),
      end_(end),
      threads_(std::max(1, threads)),
      base_(std::move(base)) {
  std::string error;
  if (!settings_.IsValid(&error)) throw std::invalid_argument(error);
  if (!base_) throw std::invalid_argument("ensemble: no model inputs");
  full_step_ = cycleFullStep(scene, settings_.cycling.cycle);
  start_epoch_day_ = static_cast<long>(daysFromDateString(scene.info.start_date));
  for (const std::string& key : settings_.parameters) {
    parameters_.push_back(estimableParameter(key));  // SceneError naming a key that is not
    centre_.push_back(scene.number(key));
    const EstimableParameter& p = parameters_.back();
    if (centre_.back() < p.lower || centre_.back() > p.upper) {
      throw SceneError(key + " = " + std::to_string(centre_.back()) +
                       " lies outside its estimation bounds [" + std::to_string(p.lower) + ", " +
                       std::to_string(p.upper) + "]");
    }
    mean_theta_.push_back(p.toEstimationSpace(centre_.back()));
  }
  grid_ = analysisCorrectionGrid(observations_, start_, end_, settings_.cycling.spacing,
                                 settings_.cycling.width_factor);
  draw_factor_ =
      coefficientDrawFactor(grid_, settings_.cycling.spacing, settings_.perturbation_length);
  mean_current_ =
      std::make_shared<CycledCorrectionField>("ensemble-mean-current-correction", grid_);
  mean_wind_ = std::make_shared<CycledCorrectionField>("ensemble-mean-wind-correction", grid_);
  inputs_ = ModelInputs::withForcingCorrections(base_, mean_wind_, mean_current_);
  rank_used_.assign(static_cast<std::size_t>(settings_.members) + 1, 0);
  rank_withheld_ = rank_used_;
}

EnsembleAnalysis::~EnsembleAnalysis() = default;

bool EnsembleAnalysis::isAnalysisTime(double time) const {
  if (time < start_ - 1e-6 || time >= end_ - 1e-6) return false;
  const double k = (time - start_) / settings_.cycling.cycle;
  return std::abs(k - std::round(k)) * settings_.cycling.cycle < 1.0;
}

double EnsembleAnalysis::spreadSkillRatio(bool used, bool ensemble_only) const {
  double spread2 = 0.0, error2 = 0.0;
  long n = 0;
  const double r2 = ensemble_only ? 0.0 : 2.0 * settings_.observation_sd * settings_.observation_sd;
  for (const EnsembleCycle& c : cycles_) {
    if (c.time < start_ + settings_.spinup - 1.0) continue;
    const EnsembleScores& s = used ? c.forecast_used : c.forecast_withheld;
    if (s.count == 0) continue;
    spread2 += s.count * (s.spread * s.spread + r2);
    error2 += s.count * s.rmse * s.rmse;
    n += s.count;
  }
  return n > 0 && error2 > 0.0 ? std::sqrt(spread2 / error2) : kNaN;
}

// The LETKF's update of every member's coefficients and parameters (ensemble_analysis.h,
// "Analysis"): each basis centre's local transform, the parameters' mean of them (or the global
// one), the relaxation to prior spread, the parameters' bounds.
void EnsembleAnalysis::updateMembers(const Eigen::MatrixXd& y_perturbations,
                                     const Eigen::VectorXd& departure,
                                     const std::vector<std::array<double, 2>>& where,
                                     EnsembleCycle& diag, double variance_factor, bool last) {
  const int k = settings_.members;
  const int centres = grid_.centres();
  const std::size_t np = parameters_.size();
  const Eigen::Index m = departure.size();
  const double inverse_variance =
      1.0 / (variance_factor * settings_.observation_sd * settings_.observation_sd);
  const Eigen::MatrixXd global =
      letkfTransform(y_perturbations, departure, Eigen::VectorXd::Constant(m, inverse_variance),
                     settings_.inflation);
  // One variable's members: the prior (this step's) transformed, and after the last step relaxed
  // toward the forecast's spread.
  const auto transformed = [&](const Eigen::VectorXd& prior, const Eigen::VectorXd& forecast,
                               const Eigen::MatrixXd& t, double alpha) {
    const Eigen::VectorXd a = applyTransform(prior, t);
    return last ? relaxToPriorSpread(forecast, a, alpha) : a;
  };
  diag.local_regions = 0;
  // The fields: each centre's four real coefficients by its local transform.
  Eigen::MatrixXd local_sum = Eigen::MatrixXd::Zero(k, k);  // over the regions with observations
  for (int c = 0; c < centres; ++c) {
    Eigen::MatrixXd local = global;
    if (settings_.localisation > 0.0) {
      Eigen::VectorXd weights(m);
      bool any = false;
      for (std::size_t r = 0; r < where.size(); ++r) {
        const double w =
            gaspariCohn(std::hypot(where[r][0] - grid_.centreX(c), where[r][1] - grid_.centreY(c)),
                        settings_.localisation);
        weights(static_cast<Eigen::Index>(2 * r)) = weights(static_cast<Eigen::Index>(2 * r + 1)) =
            w * inverse_variance;
        any = any || w > 0.0;
      }
      local = letkfTransform(y_perturbations, departure, weights, settings_.inflation);
      if (any) {
        ++diag.local_regions;
        local_sum += local;
      }
    } else {
      ++diag.local_regions;
      local_sum += local;
    }
    for (const int index : {c, centres + c}) {
      Eigen::VectorXd re(k), im(k), re_f(k), im_f(k);
      for (int i = 0; i < k; ++i) {
        re(i) = members_[i]->z(index).real();
        im(i) = members_[i]->z(index).imag();
        re_f(i) = members_[i]->z_forecast(index).real();
        im_f(i) = members_[i]->z_forecast(index).imag();
      }
      const Eigen::VectorXd re_a = transformed(re, re_f, local, settings_.relaxation);
      const Eigen::VectorXd im_a = transformed(im, im_f, local, settings_.relaxation);
      for (int i = 0; i < k; ++i) members_[i]->z(index) = {re_a(i), im_a(i)};
    }
  }
  // The parameters, within their bounds: by the mean of the local transforms (the average of
  // the local analyses of each parameter, Kang et al. 2011's spatially averaged estimate: each
  // region sees the parameter only through nearby observations, so distant observations' chance
  // correlations with it do not move it), or by one global transform.
  const Eigen::MatrixXd parameter_transform =
      settings_.parameter_analysis == "global" || diag.local_regions == 0
          ? global
          : Eigen::MatrixXd(local_sum / diag.local_regions);
  for (std::size_t j = 0; j < np; ++j) {
    const auto jj = static_cast<Eigen::Index>(j);
    Eigen::VectorXd prior(k), f(k);
    for (int i = 0; i < k; ++i) {
      prior(i) = members_[i]->theta(jj);
      f(i) = members_[i]->theta_forecast(jj);
    }
    Eigen::VectorXd a = transformed(prior, f, parameter_transform, settings_.parameter_relaxation);
    const EstimableParameter& p = parameters_[j];
    // A persistent parameter's spread shrinks every cycle, and over a season to nothing (measured:
    // C_a's sd 0.02% after 244 cycles, its error several percent): below a floor, a share of its
    // prior sd, the perturbations are scaled up to it (Aksoy et al. 2006's minimum spread).
    const double floor = settings_.parameter_sd_floor * p.prior_sd;
    const double sd = std::sqrt((a.array() - a.mean()).square().sum() / (k - 1.0));
    if (sd > 0.0 && sd < floor) a = ((a.array() - a.mean()) * (floor / sd) + a.mean()).matrix();
    for (int i = 0; i < k; ++i) {
      members_[i]->theta(jj) =
          std::clamp(a(i), p.toEstimationSpace(p.lower), p.toEstimationSpace(p.upper));
    }
  }
}

void EnsembleAnalysis::analyse(const Model& mean_run) {
  const auto wall_start = std::chrono::steady_clock::now();
  const double t0 = mean_run.time();
  const double t1 = std::min(t0 + settings_.cycling.cycle, end_);
  const double length = t1 - t0;  // s
  const long cycle = std::lround((t0 - start_) / settings_.cycling.cycle);
  // The UTC day the cycle is, when it is one (the members' daily fields for gridded_daily.nc).
  const bool whole_day =
      std::abs(length - 86400.0) < 1.0 && std::abs(std::remainder(t0, 86400.0)) < 1.0;
  const long day = whole_day ? start_epoch_day_ + std::lround(t0 / 86400.0) : -1;
  const int k = settings_.members;
  const int centres = grid_.centres();
  const std::size_t np = parameters_.size();
  if (members_.empty()) {
    createMembers(mean_run);
  } else {
    // The forecast step: z^f = A z^a + sqrt(1 - A^2) sqrt(lambda) sigma L xi (lambda the
    // adaptive inflation of the perturbations' variance, 1 without it); the parameters persist.
    const double a_current = std::exp(-length / settings_.cycling.current_time);
    const double a_wind = std::exp(-length / settings_.cycling.wind_time);
    const double scale = std::sqrt(inflation_);
    for (int i = 0; i < k; ++i) {
      Member& m = *members_[i];
      const auto ii = static_cast<std::size_t>(i);
      m.z.head(centres) =
          a_current * m.z.head(centres) +
          std::sqrt(1.0 - a_current * a_current) * draw(ii, cycle, 0, scale * settings_.current_sd);
      m.z.tail(centres) =
          a_wind * m.z.tail(centres) +
          std::sqrt(1.0 - a_wind * a_wind) * draw(ii, cycle, 1, scale * settings_.wind_sd);
    }
  }

  // The buoys observed at both ends of the cycle, and the fix intervals that end in it
  // (cycled_analysis.h (1'): each member's value is its own displacement over the whole interval,
  // from its carried point, so the ensemble's covariances relate the past part to today's state).
  const std::vector<CycleDisplacement> buoys =
      cycleDisplacements(observations_, settings_.cycling, carried_, t0, t1);

  // Every member's run over the cycle, side by side on the threads and across MPI ranks; each
  // member's result (its points' displacements, then in the analysis run its daily field: the
  // cell count and seven arrays) reaches every rank in member order.
  const MemberRunner runner(MemberRunnerOptions{.threads = threads_, .use_mpi = settings_.use_mpi});
  // `rerun`: from the cycle's start with the member's updated state; `last`: the analysis run,
  // whose daily fields are kept.
  const auto runMembers = [&](bool rerun, bool last) {
    const bool daily = last && day >= 0;
    const std::vector<MemberResult> results =
        runner.run(static_cast<std::size_t>(k), [&](std::size_t i) {
          Member& m = *members_[i];
          if (rerun) m.model->setPhysicsParameters(overridesOf(m.theta));
          m.setFields(centres);
          DailyModelField field;
          std::vector<double> out =
              m.runCycle(buoys, observations_, settings_.cycling.model_operator, t0, t1, rerun,
                         last, daily ? day : -1, &field);
          if (daily) {
            out.push_back(static_cast<double>(field.size()));
            for (const std::vector<double>* a : {&field.x, &field.y, &field.area, &field.u,
                                                 &field.v, &field.thickness, &field.compactness}) {
              out.insert(out.end(), a->begin(), a->end());
            }
          }
          return packDoubles(out);
        });
    Eigen::MatrixXd values(static_cast<Eigen::Index>(2 * buoys.size()), k);
    for (int i = 0; i < k; ++i) {
      if (!results[i].ok) {
        throw std::runtime_error("ensemble member " + std::to_string(i) + " at " +
                                 std::to_string(t0 / 86400.0) + " d: " + results[i].error);
      }
      const std::vector<double> v = unpackDoubles(results[i].payload);
      values.col(i) = Eigen::Map<const Eigen::VectorXd>(v.data(), values.rows());
      if (!daily) continue;
      const std::size_t rows = static_cast<std::size_t>(values.rows());
      const auto n = static_cast<std::size_t>(v.at(rows));
      if (v.size() != rows + 1 + 7 * n) throw std::runtime_error("ensemble: bad member result");
      DailyModelField field;
      field.day = day;
      std::size_t at = rows + 1;
      for (std::vector<double>* a : {&field.x, &field.y, &field.area, &field.u, &field.v,
                                     &field.thickness, &field.compactness}) {
        a->assign(v.begin() + static_cast<std::ptrdiff_t>(at),
                  v.begin() + static_cast<std::ptrdiff_t>(at + n));
        at += n;
      }
      field.cell_id.assign(n, 0);  // not carried: the gridding needs none
      members_[i]->daily.push_back(std::move(field));
    }
    return values;
  };
  const Eigen::MatrixXd forecast = runMembers(false, false);

  // Buoys every member followed; their observations.
  std::vector<std::size_t> rows;  // into buoys
  for (std::size_t q = 0; q < buoys.size(); ++q) {
    if (forecast.row(2 * q).allFinite() && forecast.row(2 * q + 1).allFinite()) rows.push_back(q);
  }
  const auto observed = [&](std::size_t q, int component) {
    const CycleDisplacement& b = buoys[q];
    return component == 0 ? (b.end_x - b.start_x) / b.interval : (b.end_y - b.start_y) / b.interval;
  };
  const auto scores = [&](const Eigen::MatrixXd& values, bool used) {
    EnsembleScores s;
    double e2 = 0.0, v2 = 0.0;
    for (const std::size_t q : rows) {
      if (buoys[q].used != used) continue;
      if (!values.row(2 * q).allFinite() || !values.row(2 * q + 1).allFinite()) continue;
      for (int c = 0; c < 2; ++c) {
        const Eigen::VectorXd y = values.row(2 * q + c).transpose();
        e2 += std::pow(y.mean() - observed(q, c), 2);
        v2 += std::pow(sampleSd(y), 2);
      }
      ++s.count;
    }
    if (s.count > 0) {
      s.rmse = std::sqrt(e2 / s.count);
      s.spread = std::sqrt(v2 / s.count);
    }
    return s;
  };
  EnsembleCycle diag;
  diag.time = t0;
  diag.forecast_used = scores(forecast, true);
  diag.forecast_withheld = scores(forecast, false);
  {
    // Rank histograms: the observation among the members' values plus observation-error draws.
    Stream rng(settings_.seed, static_cast<std::uint64_t>(k), cycle, 4);
    for (const std::size_t q : rows) {
      for (int c = 0; c < 2; ++c) {
        long rank = 0;
        for (int i = 0; i < k; ++i) {
          const double y = forecast(static_cast<Eigen::Index>(2 * q + c), i) +
                           settings_.observation_sd * rng.normal();
          if (y < observed(q, c)) ++rank;
        }
        ++(buoys[q].used ? rank_used_ : rank_withheld_)[static_cast<std::size_t>(rank)];
      }
    }
  }
  const auto parameterStats = [&](std::vector<double>& mean, std::vector<double>& sd) {
    mean.assign(np, 0.0);
    sd.assign(np, 0.0);
    for (std::size_t j = 0; j < np; ++j) {
      Eigen::VectorXd v(k);
      for (int i = 0; i < k; ++i) {
        v(i) = parameters_[j].fromEstimationSpace(members_[i]->theta(static_cast<Eigen::Index>(j)));
      }
      mean[j] = v.mean();
      sd[j] = sampleSd(v);
    }
  };
  parameterStats(diag.parameter_forecast_mean, diag.parameter_forecast_sd);

  // The analysis at the used buoys every member followed, from the forecast and (iterations)
  // from each rerun: the perturbations Y, the departures y^o - ybar and the buoys' positions.
  std::vector<std::size_t> used_rows;
  for (const std::size_t q : rows) {
    if (buoys[q].used) used_rows.push_back(q);
  }
  Eigen::MatrixXd y_perturbations;
  Eigen::VectorXd departure;
  std::vector<std::array<double, 2>> where;  // m, each buoy's position
  const auto observe = [&](const Eigen::MatrixXd& values) {
    std::vector<std::size_t> at;
    for (const std::size_t q : used_rows) {
      if (values.row(2 * q).allFinite() && values.row(2 * q + 1).allFinite()) at.push_back(q);
    }
    const auto m = static_cast<Eigen::Index>(2 * at.size());
    y_perturbations.resize(m, k);
    departure.resize(m);
    where.assign(at.size(), {0.0, 0.0});
    for (std::size_t r = 0; r < at.size(); ++r) {
      const std::size_t q = at[r];
      for (int c = 0; c < 2; ++c) {
        const auto row = static_cast<Eigen::Index>(2 * r + c);
        const Eigen::VectorXd y = values.row(static_cast<Eigen::Index>(2 * q + c)).transpose();
        y_perturbations.row(row) = (y.array() - y.mean()).matrix().transpose();
        departure(row) = observed(q, c) - y.mean();
      }
      where[r] = {0.5 * (buoys[q].start_x + buoys[q].end_x),
                  0.5 * (buoys[q].start_y + buoys[q].end_y)};
    }
  };
  observe(forecast);
  const Eigen::Index m = departure.size();
  diag.inflation = inflation_;
  if (settings_.adaptive_inflation == "global") {
    double forecast_variance = 0.0;  // tr(Y Y^T) / (k - 1)
    for (Eigen::Index r = 0; r < m; ++r) {
      forecast_variance += y_perturbations.row(r).squaredNorm() / (k - 1.0);
    }
    const InflationUpdate u = updateInflation(
        inflation_, std::pow(settings_.adaptive_inflation_sd, 2), departure.squaredNorm(),
        forecast_variance, static_cast<double>(m) * std::pow(settings_.observation_sd, 2), m, 1.0,
        settings_.adaptive_inflation_max);
    diag.inflation_observed = u.observed;
    inflation_ = u.updated;
  }
  diag.inflation_updated = inflation_;
  diag.analysed = m > 0;
  for (const auto& member : members_) {
    member->z_forecast = member->z;
    member->theta_forecast = member->theta;
  }
  const int steps = settings_.iterations;
  for (int step = 0; step < steps && diag.analysed; ++step) {
    if (step > 0) {
      const Eigen::MatrixXd rerun = runMembers(true, false);
      diag.iteration_used_rmse.push_back(scores(rerun, true).rmse);
      observe(rerun);
      if (departure.size() == 0) break;  // every used buoy's point left the ice in some member
    }
    updateMembers(y_perturbations, departure, where, diag, static_cast<double>(steps),
                  step + 1 == steps);
  }
  // The ensemble means for the mean run.
  Eigen::VectorXcd z_mean = Eigen::VectorXcd::Zero(2 * centres);
  for (const auto& member : members_) z_mean += member->z / static_cast<double>(k);
  mean_current_->set(std::vector<std::complex<double>>(z_mean.data(), z_mean.data() + centres));
  mean_wind_->set(
      std::vector<std::complex<double>>(z_mean.data() + centres, z_mean.data() + 2 * centres));
  for (std::size_t j = 0; j < np; ++j) {
    double sum = 0.0;
    for (const auto& member : members_) sum += member->theta(static_cast<Eigen::Index>(j));
    mean_theta_[j] = sum / k;
  }
  parameterStats(diag.parameter_mean, diag.parameter_sd);
  for (int i = 0; i < k; ++i) {
    std::vector<double> values(np);
    for (std::size_t j = 0; j < np; ++j) {
      values[j] =
          parameters_[j].fromEstimationSpace(members_[i]->theta(static_cast<Eigen::Index>(j)));
    }
    diag.member_parameters.push_back(std::move(values));
  }
  // The analysed corrections at the used buoys: the mean's size and the members' spread.
  {
    double current2 = 0.0, wind2 = 0.0, current_var = 0.0, wind_var = 0.0;
    for (std::size_t r = 0; r < where.size(); ++r) {
      current2 += mean_current_->exactAt(where[r][0], where[r][1]).squaredNorm();
      wind2 += mean_wind_->exactAt(where[r][0], where[r][1]).squaredNorm();
      Eigen::VectorXd cu(k), cv(k), wu(k), wv(k);
      for (int i = 0; i < k; ++i) {
        // The members' fields hold their forecast coefficients until the rerun sets them: the
        // analysed ones are evaluated from z directly.
        Eigen::Vector2d c = Eigen::Vector2d::Zero(), w = Eigen::Vector2d::Zero();
        for (int q = 0; q < centres; ++q) {
          const double phi = grid_.basis(q, where[r][0], where[r][1]);
          c += phi * Eigen::Vector2d(members_[i]->z(q).real(), members_[i]->z(q).imag());
          w += phi * Eigen::Vector2d(members_[i]->z(centres + q).real(),
                                     members_[i]->z(centres + q).imag());
        }
        cu(i) = c.x();
        cv(i) = c.y();
        wu(i) = w.x();
        wv(i) = w.y();
      }
      current_var += std::pow(sampleSd(cu), 2) + std::pow(sampleSd(cv), 2);
      wind_var += std::pow(sampleSd(wu), 2) + std::pow(sampleSd(wv), 2);
    }
    if (!where.empty()) {
      const double n = static_cast<double>(where.size());
      diag.current_rms = std::sqrt(current2 / n);
      diag.wind_rms = std::sqrt(wind2 / n);
      diag.current_spread = std::sqrt(current_var / n);
      diag.wind_spread = std::sqrt(wind_var / n);
    }
  }

  // The members run the cycle again with their analyses: the analysis ensemble.
  const Eigen::MatrixXd analysis = runMembers(true, true);
  diag.analysis_used = scores(analysis, true);
  if (diag.analysed) diag.iteration_used_rmse.push_back(diag.analysis_used.rmse);
  diag.analysis_withheld = scores(analysis, false);
  {
    double sum = 0.0;
    long n = 0;
    for (const std::size_t q : used_rows) {
      if (!analysis.row(2 * q).allFinite() || !analysis.row(2 * q + 1).allFinite()) continue;
      for (int c = 0; c < 2; ++c) {
        const auto row = static_cast<Eigen::Index>(2 * q + c);
        sum += (observed(q, c) - analysis.row(row).mean()) *
               (observed(q, c) - forecast.row(row).mean());
      }
      ++n;
    }
    if (n > 0) diag.desroziers_observation_sd = std::sqrt(std::max(0.0, sum / (2.0 * n)));
  }
  diag.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  spdlog::debug("ensemble at {:.2f} d: forecast RMSE {:.4f} spread {:.4f} (used)", t0 / 86400.0,
                diag.forecast_used.rmse, diag.forecast_used.spread);
  cycles_.push_back(std::move(diag));
}

}  // namespace seaice
