#pragma once
// The force of the internal stresses on the ice cells (`numerics.stress_divergence`), from the
// stresses at each cell's four stress points (+d, 0), (-d, 0), (0, +d), (0, -d), chosen by name:
//   centred            centred differences of the stresses about each cell (the paper, "Stress
//                      gradients"): the force on a cell reads its own four points.
//   energy-consistent  the pressure -P/2 I by the same centred differences, the viscous rest
//                      sigma + P/2 I as the negative adjoint of the strain-rate operator G: the
//                      force on cell k is -(1/a_k) sum over the stress points p of
//                      A_p sigma_p : dG_p/du_k, A_p a quarter of the owner's area, so it gathers
//                      the points of every cell whose list holds k.
//
// Why the second form: the strain rate at stress point p of cell i is
//   G_p = sum_j (u_j - u_i) (x) b_pj
// over i's list. In the viscous regime the stress is linear in G, so the velocities obey
// m du/dt = J u. The paper's centred differences of the stresses about each cell make J
// non-symmetric. On a set of cells displaced by up to 0.2 spacings, J has modes that grow at
// 0.13-0.18 zeta_max / (m dx^2) (0.37 with 20 neighbours). At a cap of 1e4 s that is an e-folding
// time of about 40 min, and water drag stops it only near 0.1 m/s: the ridging-1d rest motion
// (docs/scenes.md, open problems). The adjoint makes J = -M^-1 sum_p A_p G_p^T C_p G_p, symmetric
// in the mass-weighted product and never positive: the discrete viscous power -sum_p A_p sigma_p :
// G_p is <= 0 for any eta, zeta >= 0, plastic regime included (viscous_modes_test.cc). The pressure
// -P/2 I keeps the centred differences, which are exact for a linear P (ridging-1d's balance).
// With the replacement pressure (Hunke 2001) the pressure -P_r/2 = -zeta Delta depends on the
// strain rates and the whole stress is dissipative (rheology.h), so all of it takes the adjoint.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "seaice/model/processes/particle_set.h"
#include "seaice/model/processes/rheology.h"
#include "seaice/model/scene/scene.h"

namespace seaice {

// The stress-point velocity gradients as a linear operator of the velocities, for fixed positions:
// at stress point p of cell i, G(r, c) = sum_j (u_r[k_j] - u_r[i]) b_c[i, p, j] over the cell's
// neighbour list k_j (kernel-gradient weights, Bonet-Lok corrected when numerics.gradient says so),
// together with the ice strength there. The mEVP solver builds it once per outer step and applies
// it at every subcycle (kernel weights and strengths cached for the outer step).
struct StressPointOperator {
  std::vector<std::int32_t> offsets;  // per cell: start of its weights / 4 (the neighbour offsets)
  std::vector<double> bx, by;         // 1/m: weight [4 * offsets[i] + p * len_i + j]
  std::vector<double> strength;       // N/m, P at the 4 stress points of each cell
  std::vector<double> offset;         // m, each cell's stress-point offset d
  // The energy-consistent form only, the weights of its gather in the order it reads them: per
  // cell k and point p, -(a_k/4) sum_j b_pj (its own velocity's share of the difference form); per
  // entry e of k's incoming list and point p, (a_i/4) b_pk (m).
  std::vector<double> own_x, own_y;
  std::vector<double> gather_x, gather_y;
};

class StressDivergence {
 public:
  virtual ~StressDivergence() = default;
  virtual std::string name() const = 0;
  // The mEVP stability factor c for this form (numerics.mevp_stability_factor = 0): c* gamma_true /
  // gamma_est with the safety multiple c* = 4 of Kimmritz et al. (2016) (alpha beta = c* gamma, as
  // MITgcm's SEAICEaEVPcStar) and gamma_true / gamma_est the largest eigenvalue of the form's
  // viscous operator over the per-cell estimate zeta w / (m d), measured on perfect and disordered
  // lattices (viscous_modes_test.cc): the estimate is a Gershgorin-type bound, 8-10 times the true
  // stiffness.
  virtual double stabilityFactor() const = 0;
  // Whether the force on a cell gathers other cells' stress points: a solver then needs every
  // point's part (cellParts) before any cell's force.
  virtual bool gathers() const = 0;
  // The particle set of a full step (its lists are fixed until the next).
  virtual void setParticles(const ParticleSet&) {}
  // Adds this form's weights to an operator whose kernel weights, strengths and offsets are built
  // for the particle set (the cells' current areas); `threads` for OpenMP (resolved, > 0).
  virtual void completeOperator(StressPointOperator&, int /*threads*/) const {}
  // The parts of the stresses at ice cell i's four points that the force reads.
  virtual void cellParts(const StressPointOperator& op, std::size_t i, const StressTensor stress[4],
                         StressTensor parts[4]) const = 0;
  // The force (N/m^2) on ice cell k from the parts of the points it reads (indexed by point).
  virtual Eigen::Vector2d force(const StressPointOperator& op, std::span<const StressTensor> parts,
                                std::size_t k) const = 0;
  // Every ice cell's force (N/m^2) from the stresses of every point (4 per cell); `parts` is
  // scratch of the same length.
  void forces(const StressPointOperator& op, std::span<const StressTensor> stress,
              std::vector<StressTensor>& parts, std::span<double> fx, std::span<double> fy,
              int threads) const;
};

// Centred differences of the stresses s[0..3] at (+d, 0), (-d, 0), (0, +d), (0, -d) (N/m^2).
Eigen::Vector2d centredStressDivergence(const StressTensor s[4], double offset);

// The names makeStressDivergence accepts.
std::vector<std::string> stressDivergenceNames();

// Throws SceneError for an unknown name. `physics` supplies the replacement-pressure choice.
std::unique_ptr<StressDivergence> makeStressDivergence(const std::string& name,
                                                       const PhysicsParameters& physics);

// The stability factor of the form of that name (as makeStressDivergence(name, {})).
double calibratedStabilityFactor(const std::string& stress_divergence);

}  // namespace seaice
