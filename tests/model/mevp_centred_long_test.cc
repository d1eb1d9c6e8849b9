// mEVP with the paper's centred force of the stresses (numerics.stress_divergence = "centred")
// against the explicit solver's solution on the coarse Hunke box (about 2 min: the explicit
// reference over 2 days).
#include <gtest/gtest.h>

#include "hunke_box.h"

namespace seaice {
namespace {

// As Mevp.ResidualFallsWithSubcyclesAndMatchesExplicitReferenceCellByCell for the default
// (energy-consistent) form: with a fixed 400 subcycles the centred form's residual falls to 1e-4
// on this coarse box, and its mean speed is within 10% of the explicit reference (measured 0.1105
// against 0.1108 m/s). Cell by cell it stays 13% (default targets) to 17% (400 subcycles) of the
// RMS speed from the explicit solution after 2 days, measured, where the energy-consistent form
// is within 1.4% after a day: the centred force's grid-scale modes (docs/physics.md), the reason
// it is not the default. The bound of 25% catches a centred solution that stops converging.
TEST(MevpLong, CentredResidualFallsWithSubcyclesAndMatchesExplicitReference) {
  const hunke_box::Convergence c = hunke_box::convergenceAgainstExplicit("centred", 2.0);
  EXPECT_LT(c.residual_many, 0.5 * c.residual_few);
  EXPECT_LT(c.residual_many, 1e-3);
  EXPECT_LT(c.rms_difference_many, 0.25 * c.rms_speed_reference);
  EXPECT_NEAR(c.speed_adaptive / c.speed_reference, 1.0, 0.10);
}

}  // namespace
}  // namespace seaice
