#pragma once
// The ensemble filter's members (ensemble_analysis.h), private to the assimilation library:
// EnsembleAnalysis::Member, the random streams every draw comes from, and the record of a buoy
// observed at both ends of a cycle.
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "seaice/assimilation/ensemble_analysis.h"
#include "seaice/assimilation/passive_points.h"

namespace seaice::ensemble {

// SplitMix64 (Steele, Lea and Flood 2014): decorrelates the seeds of neighbouring members and
// cycles before they seed MT19937.
inline std::uint64_t splitMix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// GSL's MT19937 for one (seed, member, cycle, stream): the same numbers wherever and whenever it
// is drawn.
struct Stream {
  gsl_rng* rng;
  Stream(std::uint64_t seed, std::uint64_t member, long cycle, int stream)
      : rng(gsl_rng_alloc(gsl_rng_mt19937)) {
    std::uint64_t s = splitMix(seed);
    s = splitMix(s ^ member);
    s = splitMix(s ^ static_cast<std::uint64_t>(cycle + 2));
    s = splitMix(s ^ static_cast<std::uint64_t>(stream));
    gsl_rng_set(rng, static_cast<unsigned long>(s));
  }
  ~Stream() { gsl_rng_free(rng); }
  Stream(const Stream&) = delete;
  Stream& operator=(const Stream&) = delete;
  double normal() { return gsl_ran_gaussian_ziggurat(rng, 1.0); }
};

// A buoy observed at both ends of the cycle: its observed positions.
struct ObservedCycle {
  std::size_t trajectory = 0;
  bool used = true;
  double x0 = 0.0, y0 = 0.0, x1 = 0.0, y1 = 0.0;  // m
};

}  // namespace seaice::ensemble

namespace seaice {

struct EnsembleAnalysis::Member {
  Eigen::VectorXcd z;     // m/s, [current; wind] coefficients
  Eigen::VectorXd theta;  // estimation space
  // The cycle's forecast z and theta, kept through the analysis's iterations: the relaxation to
  // prior spread relaxes toward their spread.
  Eigen::VectorXcd z_forecast;
  Eigen::VectorXd theta_forecast;
  std::shared_ptr<CycledCorrectionField> current, wind;
  std::unique_ptr<Model> model;
  ModelState start;  // at t_k
  // The analysis runs' UTC days (one-day cycles only), on every rank (from the members' results).
  std::vector<DailyModelField> daily;
  // The cells that cover the day: position, area, thickness and compactness the mean of the two
  // ends, velocity the displacement over the day (the validation's daily field, model_run.h).
  static DailyModelField dayField(const IceCells& before, const IceCells& after, long day,
                                  double length);

  void setFields(int centres) {
    current->set(std::vector<std::complex<double>>(z.data(), z.data() + centres));
    wind->set(std::vector<std::complex<double>>(z.data() + centres, z.data() + 2 * centres));
  }
  // The model over [t0, t1] from its state (from `start` when `restart`), with a passive point from
  // each buoy's observed t0 position; each point's displacement per time (m/s, u and v; NaN where
  // it left the ice).
  std::vector<double> runCycle(const std::vector<ensemble::ObservedCycle>& buoys,
                               const ObservationSet& observations,
                               const ObservationOperatorSettings& op, double t0, double t1,
                               bool restart, long day = -1, DailyModelField* kept = nullptr) {
    if (restart) {
      model->restore(start);
    } else {
      model->copyStateTo(start);
    }
    PassivePointTracker tracker(op);
    for (const ensemble::ObservedCycle& b : buoys) {
      tracker.add({observations.trajectories[b.trajectory].id, t0, b.x0, b.y0, {t1}});
    }
    tracker.start(t0, model->cells());
    const IceCells before = day >= 0 ? model->cells() : IceCells{};
    model->advanceTo(t1, tracker.observer());
    if (day >= 0 && kept != nullptr) *kept = dayField(before, model->cells(), day, t1 - t0);
    std::vector<double> out(2 * buoys.size(), std::numeric_limits<double>::quiet_NaN());
    for (std::size_t q = 0; q < buoys.size(); ++q) {
      const auto& rec = tracker.recorded(q);
      if (rec.empty() || !rec.back().valid) continue;
      out[2 * q] = (rec.back().x - buoys[q].x0) / (t1 - t0);
      out[2 * q + 1] = (rec.back().y - buoys[q].y0) / (t1 - t0);
    }
    return out;
  }
};

}  // namespace seaice
