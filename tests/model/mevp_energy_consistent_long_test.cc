// mEVP with the energy-consistent force of the stresses (numerics.stress_divergence) converges to
// the explicit solver's solution on the coarse Hunke box (about 2 min: the explicit reference).
#include <gtest/gtest.h>

#include "hunke_box.h"

namespace seaice {
namespace {

// As Mevp.ResidualFallsWithSubcyclesAndMatchesExplicitReference for the centred form: the
// residual halves at least from 20 to 400 subcycles and falls below 0.05, and the converged mean
// speed is within 10% of the explicit reference's (measured: 2e-5, 0.1243 against 0.1236 m/s).
TEST(MevpLong, EnergyConsistentResidualFallsWithSubcyclesAndMatchesExplicitReference) {
  const hunke_box::Convergence c = hunke_box::convergenceAgainstExplicit("energy-consistent");
  EXPECT_LT(c.residual_many, 0.5 * c.residual_few);
  EXPECT_LT(c.residual_many, 0.05);
  EXPECT_NEAR(c.speed_many / c.speed_reference, 1.0, 0.10);
}

}  // namespace
}  // namespace seaice
