// mEVP with the energy-consistent force of the stresses (numerics.stress_divergence) converges to
// the explicit solver's solution on the coarse Hunke box (about 2 min: the explicit reference).
#include "hunke_box.h"

namespace seaice {
namespace {

TEST(MevpLong, EnergyConsistentResidualFallsWithSubcyclesAndMatchesExplicitReference) {
  hunke_box::checkConvergenceAgainstExplicit("energy-consistent");
}

}  // namespace
}  // namespace seaice
