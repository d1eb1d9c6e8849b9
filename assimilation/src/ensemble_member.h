#pragma once
// The ensemble filter's members (ensemble_analysis.h), private to the assimilation library:
// EnsembleAnalysis::Member and the random streams every draw comes from.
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
  // The member's points carried from the first fix of each fix interval that began before the
  // cycle it ends in (cycled_analysis.h (1'), EnsembleAnalysis::carried_), advanced by the
  // member's analysis run of each cycle only.
  std::unique_ptr<PassivePointTracker> carried;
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
  // The model over [t0, t1] from its state (from `start` when `restart`), with a passive point for
  // each observed displacement: from its observed start, or for a carried fix interval from the
  // member's carried point at t0; each point's displacement from the observed start per time
  // over the observed interval (m/s, u and v; NaN where it left the ice or its carried point
  // did). `advance_carried`: the member's analysis run, which carries its points on to t1.
  std::vector<double> runCycle(const std::vector<CycleDisplacement>& buoys,
                               const ObservationSet& observations,
                               const ObservationOperatorSettings& op, double t0, double t1,
                               bool restart, bool advance_carried, long day = -1,
                               DailyModelField* kept = nullptr) {
    if (restart) {
      model->restore(start);
    } else {
      model->copyStateTo(start);
    }
    PassivePointTracker tracker(op);
    std::vector<bool> started(buoys.size(), true);
    for (std::size_t q = 0; q < buoys.size(); ++q) {
      const CycleDisplacement& b = buoys[q];
      PassivePoint p{observations.trajectories[b.trajectory].id,
                     b.start_time,
                     b.start_x,
                     b.start_y,
                     {b.end_time}};
      if (b.carried >= 0) {
        const TrackedPosition at = carried->current(static_cast<std::size_t>(b.carried));
        started[q] = at.valid && std::abs(at.time - t0) < 1.0;
        p = {p.label, t0, at.x, at.y, {b.end_time}};
      }
      tracker.add(std::move(p));
    }
    tracker.start(t0, model->cells());
    const IceCells before = day >= 0 ? model->cells() : IceCells{};
    const bool carry = advance_carried && carried && carried->size() > 0;
    if (carry) {
      carried->start(t0, model->cells());
      model->advanceTo(t1, [&](const SubstepView& view) {
        tracker.observe(view);
        carried->observe(view);
      });
    } else {
      model->advanceTo(t1, tracker.observer());
    }
    if (day >= 0 && kept != nullptr) *kept = dayField(before, model->cells(), day, t1 - t0);
    std::vector<double> out(2 * buoys.size(), std::numeric_limits<double>::quiet_NaN());
    for (std::size_t q = 0; q < buoys.size(); ++q) {
      const auto& rec = tracker.recorded(q);
      if (!started[q] || rec.empty() || !rec.back().valid) continue;
      out[2 * q] = (rec.back().x - buoys[q].start_x) / buoys[q].interval;
      out[2 * q + 1] = (rec.back().y - buoys[q].start_y) / buoys[q].interval;
    }
    return out;
  }
};

}  // namespace seaice
