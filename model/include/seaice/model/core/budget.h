#pragma once
// The ice-volume budget of a run: every change of the total ice volume is booked to one process, so
// that start + sum of terms = end closes to rounding (checked in tests and reported in
// summary.json).
#include "seaice/model/core/residual_histogram.h"

namespace seaice {

struct VolumeBudget {
  double dynamics = 0.0;        // m^3, change by dynamics and smoothing (zero up to rounding)
  double thermodynamics = 0.0;  // m^3, growth minus melt
  double cells_removed =
      0.0;                   // m^3, (negative) volume of cells removed for holding (almost) no ice
  double left_domain = 0.0;  // m^3, (negative) volume of cells leaving through open boundaries
  double on_land = 0.0;      // m^3, (negative) volume of cells pushed onto land and removed
  double held = 0.0;  // m^3, change by holding h and A (physics.ice_fields = "held-..."; else 0)

  double total() const {
    return dynamics + thermodynamics + cells_removed + left_domain + on_land + held;
  }
};

// Counters of what the run did, for summary.json and the restart file.
struct RunCounters {
  long long full_steps = 0;
  long long substeps_accepted = 0;
  long long substeps_rejected = 0;
  long long rhs_evaluations = 0;
  long long cells_removed = 0;
  long long cells_merged = 0;
  long long cells_created = 0;
  long long cells_left_domain = 0;
  long long cells_on_land = 0;
  double max_speed = 0.0;          // m/s, largest cell speed seen at any full step
  long long mevp_subcycles = 0;    // mEVP pseudo-time subcycles (stress_solver.h)
  double mevp_residual_max = 0.0;  // 1, largest relative VP residual after an mEVP outer step
  double mevp_residual_sum = 0.0;  // 1, sum over the outer steps of that residual
  double mevp_alpha_max = 0.0;     // 1, largest mEVP stress relaxation (StressSolverStats)
  // Every cell's own relative residual after every mEVP outer step, and the largest.
  ResidualHistogram mevp_cell_residuals;
  double mevp_cell_residual_max = 0.0;   // 1
  long long mevp_unconverged_steps = 0;  // outer steps that ended above a residual target
  long long mevp_stagnated_steps = 0;    // ... of them because a block no longer lowered it
};

}  // namespace seaice
