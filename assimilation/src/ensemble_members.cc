// The ensemble filter's members (ensemble_member.h): their draws, their parameters as scene
// keys, their creation from the mean run's state and their daily fields.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <unordered_map>

#include "ensemble_member.h"
#include "seaice/assimilation/member_runner.h"
#include "seaice/model/engine/model_inputs.h"

namespace seaice {

using ensemble::Stream;

DailyModelField EnsembleAnalysis::Member::dayField(const IceCells& before, const IceCells& after,
                                                   long day, double length) {
  std::unordered_map<std::int64_t, std::size_t> index;
  for (std::size_t i = 0; i < before.size(); ++i) index[before.id[i]] = i;
  DailyModelField field;
  field.day = day;
  for (std::size_t j = 0; j < after.size(); ++j) {
    const auto found = index.find(after.id[j]);
    if (found == index.end()) continue;
    const std::size_t i = found->second;
    field.cell_id.push_back(after.id[j]);
    field.x.push_back(0.5 * (before.x[i] + after.x[j]));
    field.y.push_back(0.5 * (before.y[i] + after.y[j]));
    field.area.push_back(0.5 * (before.area[i] + after.area[j]));
    field.u.push_back((after.x[j] - before.x[i]) / length);
    field.v.push_back((after.y[j] - before.y[i]) / length);
    field.thickness.push_back(0.5 * (before.thickness(i) + after.thickness(j)));
    field.compactness.push_back(0.5 * (before.compactness(i) + after.compactness(j)));
  }
  return field;
}

bool EnsembleAnalysis::ownsMember(std::size_t member) const {
  return !settings_.use_mpi || !MpiSession::active() ||
         member % static_cast<std::size_t>(MpiSession::size()) ==
             static_cast<std::size_t>(MpiSession::rank());
}

EnsembleDailyFields EnsembleAnalysis::memberDailyFields() const {
  EnsembleDailyFields out;
  for (const auto& member : members_) {
    for (const DailyModelField& field : member->daily) out.days[field.day].push_back(field);
  }
  return out;
}

Eigen::VectorXcd EnsembleAnalysis::draw(std::size_t member, long cycle, int stream,
                                        double sigma) const {
  Stream rng(settings_.seed, member, cycle, stream);
  const Eigen::Index n = draw_factor_.rows();
  Eigen::VectorXd re(n), im(n);
  for (Eigen::Index k = 0; k < n; ++k) re(k) = rng.normal();
  for (Eigen::Index k = 0; k < n; ++k) im(k) = rng.normal();
  Eigen::VectorXcd out(n);
  out.real() = sigma * (draw_factor_ * re);
  out.imag() = sigma * (draw_factor_ * im);
  return out;
}

SceneOverrides EnsembleAnalysis::overridesOf(const Eigen::VectorXd& theta) const {
  SceneOverrides out;
  for (std::size_t j = 0; j < parameters_.size(); ++j) {
    char text[40];
    std::snprintf(text, sizeof text, "%.17g",
                  parameters_[j].fromEstimationSpace(theta(static_cast<Eigen::Index>(j))));
    out.emplace_back(parameters_[j].key, text);
  }
  return out;
}

SceneOverrides EnsembleAnalysis::meanParameters() const {
  return overridesOf(Eigen::Map<const Eigen::VectorXd>(
      mean_theta_.data(), static_cast<Eigen::Index>(mean_theta_.size())));
}

void EnsembleAnalysis::createMembers(const Model& mean_run) {
  const int k = settings_.members;
  const int centres = grid_.centres();
  const std::size_t np = parameters_.size();
  members_.clear();
  for (int i = 0; i < k; ++i) members_.push_back(std::make_unique<Member>());
  // Parameters from the priors, recentred on the scene's values; the fields stationary, recentred
  // on zero (so that the ensemble mean starts as the scene's model).
  for (int i = 0; i < k; ++i) {
    Member& m = *members_[i];
    m.theta.resize(static_cast<Eigen::Index>(np));
    Stream rng(settings_.seed, static_cast<std::uint64_t>(i), -1, 3);
    for (std::size_t j = 0; j < np; ++j) {
      m.theta(static_cast<Eigen::Index>(j)) =
          mean_theta_[j] + parameters_[j].prior_sd * rng.normal();
    }
    m.z.resize(2 * centres);
    m.z.head(centres) = draw(static_cast<std::size_t>(i), -1, 0, settings_.current_sd);
    m.z.tail(centres) = draw(static_cast<std::size_t>(i), -1, 1, settings_.wind_sd);
  }
  Eigen::VectorXcd z_mean = Eigen::VectorXcd::Zero(2 * centres);
  Eigen::VectorXd theta_mean = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(np));
  for (const auto& m : members_) {
    z_mean += m->z / static_cast<double>(k);
    theta_mean += m->theta / static_cast<double>(k);
  }
  const ModelState initial = mean_run.state();
  carried_ = carriedFixIntervals(observations_, settings_.cycling, start_, mean_run.time(), end_);
  for (int i = 0; i < k; ++i) {
    Member& m = *members_[i];
    m.z -= z_mean;
    for (std::size_t j = 0; j < np; ++j) {
      const auto jj = static_cast<Eigen::Index>(j);
      const EstimableParameter& p = parameters_[j];
      m.theta(jj) = std::clamp(m.theta(jj) - theta_mean(jj) + mean_theta_[j],
                               p.toEstimationSpace(p.lower), p.toEstimationSpace(p.upper));
    }
    m.current = std::make_shared<CycledCorrectionField>("ensemble-current-perturbation", grid_);
    m.wind = std::make_shared<CycledCorrectionField>("ensemble-wind-perturbation", grid_);
    // Under MPI a member's model lives on the rank that runs it (MemberRunner: member i on rank
    // i % size); every rank keeps every member's coefficients and parameters.
    if (!ownsMember(static_cast<std::size_t>(i))) continue;
    const auto inputs = ModelInputs::withForcingCorrections(base_, m.wind, m.current);
    m.model = std::make_unique<Model>(withOverrides(scene_, overridesOf(m.theta)), inputs,
                                      ModelOptions{.threads = 1});
    ModelState state = initial;
    if (settings_.thickness_sd_fraction > 0.0) {
      // The initial thickness times 1 + f eps(x, y), at least a tenth of it: volume scaled at the
      // cells' ice area, the run's starting volume with it (so that the budget closes).
      const Eigen::VectorXcd eps = draw(static_cast<std::size_t>(i), -1, 2, 1.0);
      double change = 0.0;  // m^3
      for (std::size_t c = 0; c < state.cells.size(); ++c) {
        double e = 0.0;
        for (int q = 0; q < centres; ++q) {
          e += eps(q).real() * grid_.basis(q, state.cells.x[c], state.cells.y[c]);
        }
        const double factor = std::max(0.1, 1.0 + settings_.thickness_sd_fraction * e);
        change += (factor - 1.0) * state.cells.ice_volume[c];
        state.cells.ice_volume[c] *= factor;
      }
      state.ice_volume_start += change;
    }
    m.model->restore(state);
    m.carried = std::make_unique<PassivePointTracker>(settings_.cycling.model_operator);
    for (const CarriedFixInterval& c : carried_) {
      const ObservedTrajectory& t = observations_.trajectories[c.trajectory];
      m.carried->add({t.id, t.time[c.fix - 1], t.x[c.fix - 1], t.y[c.fix - 1], {c.cycle_start}});
    }
  }
}

}  // namespace seaice
