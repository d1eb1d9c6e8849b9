#pragma once
// The momentum equation of the ice cells (paper section 2), as the right-hand side of the ODE
// system d[x, y, u, v]/dt integrated by the adaptive Runge-Kutta steppers, and as the pieces the
// mEVP solver treats implicitly (stress_solver.h):
//
//   dx/dt = u
//   m du/dt = -m f k x u + tau_a + tau_w + div(sigma) + F_coast [+ sea-surface tilt]
//
// with m = rho_i max(h, h_min) + rho_s h_snow (kg/m^2),
//   tau_a = rho_a C_g |G| (G cos alpha + k x G sin alpha)                   (air stress)
//   tau_w = rho_w C_w |U_w - u| ((U_w - u) cos beta + k x (U_w - u) sin beta) (water stress)
// and div(sigma) by centred differences of the stress at four points +-d off each cell
// (d = stress_point_offset_fraction x initial spacing). The strain rate there comes from the SPH
// velocity gradient in difference form (paper eq. 5) about the cell's own velocity over its
// neighbours, coastal cells included at velocity 0 (they are the wall), Bonet-Lok corrected by
// default so that linear velocity fields give their exact gradient. h and A at the stress points
// are interpolated from the ice cells with linearly corrected weights (exact for linear fields);
// coastal cells lend no strength unless physics.coast_lends_strength (the paper's choice).
//
// Walls (numerics.wall_contact_fraction > 0): a cell closer to a wall than that fraction of its
// local spacing is in contact, and the wall takes whatever normal force stops its motion into the
// land (a one-sided no-penetration condition, free slip along the wall; the viscous stress against
// the coastal cells' zero velocity still acts). The wall is found from the coastal cells in the
// cell's list, weighted by 1/r^2: where they lie along a line (their weighted spread elongated),
// the normal to its direction (exact for a straight coast wherever the cell is), else (a corner)
// the weighted sum of the unit vectors toward them; the distance is the smallest projection of the
// vectors to them on that normal. Without it (0, the paper) a cell pushed through a wall is put
// back inside at rest once per full step, a sink of momentum and a source of motion at once
// (docs/scenes.md).
//
// Within a full step the neighbour lists and each cell's area, thickness and compactness are fixed
// between accepted substeps; the model updates them from the SPH divergence after each accepted
// substep (`divergence`).
#include <cstdint>
#include <span>
#include <vector>

#include "seaice/model/engine/cell_state.h"
#include "seaice/model/inputs/forcing.h"
#include "seaice/model/numerics/kernel.h"
#include "seaice/model/numerics/neighbours.h"
#include "seaice/model/processes/rheology.h"
#include "seaice/model/processes/velocity_relaxation.h"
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
  // The energy-consistent form only (stress_divergence.cc), the weights of its gather in the order
  // it reads them: per cell k and point p, -(a_k/4) sum_j b_pj (its own velocity's share of the
  // difference form); per entry e of k's incoming list and point p, (a_i/4) b_pk (m).
  std::vector<double> own_x, own_y;
  std::vector<double> gather_x, gather_y;
};

class MomentumEquation {
 public:
  MomentumEquation(const Scene& scene, const Rheology& rheology, const VectorField& wind,
                   const VectorField& current);

  // Loads the particle set for a full step: ice cells then coastal cells, the neighbour lists of
  // the ice cells (indices into [ice..., coast...]), and each ice cell's Coriolis parameter (1/s).
  void setCells(const IceCells& cells, const CoastCells& coast, const NeighbourLists& neighbours,
                std::span<const double> coriolis);
  // Local initial spacing of each ice cell (m; scene refinement regions): the stress points sit a
  // quarter of it off the cell and, with numerics.adaptive_sph_length, the cell's SPH length is
  // L x spacing / Delta x. Empty: every cell has Delta x. Call after setCells.
  void setLocalSpacing(std::span<const double> spacing);
  // Refreshes area, thickness, compactness and mass of the ice cells (after an accepted substep).
  void updateMaterial(const IceCells& cells);
  // Each ice cell's Voronoi face on open water (outward normal x length, m; voronoi.h), for
  // numerics.free_edge_pressure; empty: none. Call after setCells and after every tessellation.
  void setOpenWaterFaces(std::span<const Point2> faces);

  // OpenMP threads of evaluate() and divergence(); 0: OpenMP's default. Results do not depend on
  // it.
  void setThreadCount(int threads) { threads_ = threads; }
  int threadCount() const { return threads_; }  // as set; 0: OpenMP's default

  std::size_t iceCount() const { return ice_count_; }
  std::size_t dimension() const { return 4 * ice_count_; }
  std::size_t particleCount() const { return px_.size(); }  // ice then coastal cells

  // dydt = f(t, y), y = [x0, y0, u0, v0, x1, ...] (m, m, m/s, m/s). Thread-parallel over cells,
  // each writing only its own entries, so results do not depend on the thread count.
  void evaluate(double t, const double* y, double* dydt);
  // SPH velocity divergence (1/s) at each ice cell for state y.
  void divergence(const double* y, std::span<double> divergence);

  // --- Pieces of the equation for solvers that treat some terms implicitly (mevp_solver.h) ---
  // Samples wind and current at time t at the positions of y and returns, per ice cell, the forces
  // that do not depend on the ice velocity (N/m^2): air stress, coastal force and sea-surface tilt.
  void velocityIndependentForces(double t, const double* y, std::span<double> fx,
                                 std::span<double> fy);
  // Ocean current at each ice cell from the last sampling (m/s).
  std::span<const double> currentU() const { return current_u_; }
  std::span<const double> currentV() const { return current_v_; }
  // Inertia m = rho_i max(h, h_min) + rho_s h_s (kg/m^2) and Coriolis parameter (1/s) per cell.
  std::span<const double> mass() const { return mass_; }
  std::span<const double> coriolis() const { return coriolis_; }
  // The water-drag law (paper eq. 1), its one implementation: tau_w = c R_beta (U_w - u), with
  // c = rho_w C_w |U_w - u| (x A when stresses are scaled by compactness), kg/(m^2 s), and R_beta
  // the rotation by the water turning angle. waterStress evaluates it; the mEVP update linearises
  // it about the last iterate and needs the factor and the rotation apart.
  double waterDragFactor(double relative_u, double relative_v, double compactness) const;
  // c for cell i at velocity (u, v) (m/s) in its current from the last sampling.
  double waterDragFactor(std::size_t i, double u, double v) const;
  // (cos beta, sin beta) of R_beta, beta the water turning angle.
  Eigen::Vector2d waterTurning() const;
  // tau_w (N/m^2) on cell i at velocity (u, v) in its current from the last sampling.
  Eigen::Vector2d waterStress(std::size_t i, double u, double v) const;
  // The stress-point operator for the positions of y (velocities of y are not used).
  void buildStressPointOperator(const double* y, StressPointOperator& op);
  // The stress divergence (N/m^2) of cell i from the stresses at its four stress points.
  static Eigen::Vector2d stressDivergence(const StressTensor s[4], double offset);

  // --- The force of the stresses (numerics.stress_divergence; stress_divergence.cc) ---
  // "centred" (the paper): centred differences of the stresses at each cell's four points.
  // "energy-consistent": the pressure part -P/2 I so, and the viscous rest sigma + P/2 I as the
  // negative adjoint of the strain-rate operator G (the force on cell k is -(1/a_k) sum over the
  // stress points p of A_p sigma_p : dG_p/du_k, A_p a quarter of the owner's area). Its viscous
  // power, -sum A_p sigma_p : G_p, is never positive, so no velocity mode can grow from it; the
  // centred form's linearisation has modes growing at 0.13-0.37 x zeta_max / (m dx^2) on a
  // disordered lattice (viscous_modes_test.cc, docs/scenes.md).
  bool energyConsistentStress() const { return energy_consistent_; }
  // Forces (N/m^2) on every ice cell from the stresses (4 per cell, in stress-point order) with
  // op's weights, strengths and offsets.
  void stressForces(const StressPointOperator& op, std::span<const StressTensor> stress,
                    std::span<double> fx, std::span<double> fy) const;
  // The same in pieces, for a solver that fuses its loops: the part of the stress at point
  // `point` (4 i + p) that the energy-consistent form gathers (sigma + P/2 I; all of sigma with
  // the replacement pressure), and the force (N/m^2) on cell k from those parts of every point.
  StressTensor viscousPart(const StressPointOperator& op, std::size_t point,
                           const StressTensor& stress) const;
  Eigen::Vector2d energyConsistentForce(const StressPointOperator& op,
                                        std::span<const StressTensor> viscous, std::size_t k) const;
  const NeighbourLists& neighbourLists() const { return *neighbours_; }
  const Rheology& rheology() const { return rheology_; }
  const PhysicsParameters& physics() const { return physics_; }

  long long evaluations() const { return evaluations_; }

  // The velocity relaxation (velocity_relaxation.h), borrowed; nullptr (the default): none, and
  // nothing of it is evaluated. evaluate() adds r (u* - u) to every cell's acceleration.
  void setVelocityRelaxation(const VelocityRelaxation* relaxation) { relaxation_ = relaxation; }
  bool hasVelocityRelaxation() const { return relaxation_ != nullptr; }
  // Evaluates the relaxation at time t for the positions and velocities of y into rate (1/s) and
  // target (m/s) per ice cell (for the mEVP solver's implicit treatment); throws
  // std::runtime_error for a negative or non-finite rate or a non-finite target.
  void evaluateRelaxation(double t, const double* y, std::vector<double>& rate,
                          std::vector<double>& target_u, std::vector<double>& target_v);

  // --- Walls as contacts (numerics.wall_contact_fraction; wall_contact.cc) ---
  // Finds, for the positions of y, each cell's nearest wall (from the coastal cells in its list):
  // the inward unit normal and the gap between the cell and the contact band.
  void updateWallContacts(const double* y);
  // After updateWallContacts: whether cell i sees a wall at all, the normal into the land, the gap
  // (m) from the cell to the contact band (<= 0: in contact), and whether it is in contact.
  bool seesWall(std::size_t i) const { return !wall_seen_.empty() && wall_seen_[i]; }
  Eigen::Vector2d wallNormal(std::size_t i) const { return {wall_nx_[i], wall_ny_[i]}; }
  double wallGap(std::size_t i) const { return wall_gap_[i]; }
  bool touchesWall(std::size_t i) const { return seesWall(i) && wall_gap_[i] <= 0.0; }
  // Removes from y the velocity into the wall of every cell in contact (for the explicit solver,
  // after each accepted substep); returns the number of cells stopped.
  std::size_t stopAtWalls(double* y);

  // Air stress (N/m^2) on a cell of compactness A moving at u under wind G (all model-plane).
  Eigen::Vector2d airStress(const Eigen::Vector2d& wind, double compactness) const;
  // Water stress tau_w (N/m^2) on a cell of compactness A moving at u in current U_w.
  Eigen::Vector2d waterStress(const Eigen::Vector2d& current, const Eigen::Vector2d& velocity,
                              double compactness) const;

 private:
  void loadPositions(const double* y);
  // For each ice cell k, the (cell i, position of k in i's list) pairs whose stress points k's
  // velocity enters, in increasing i: the gather of stressForces (fixed order, any thread count).
  void buildIncomingLists();
  // The gather weights of op (own_x, ..., gather_y) from its kernel-gradient weights.
  void buildGatherWeights(StressPointOperator& op) const;
  void packParticles();
  // buildStressPointOperator for the positions already loaded and packed.
  void fillStressPointOperator(StressPointOperator& op);
  void sampleForcing(double t);
  Eigen::Vector2d coastalForce(std::size_t i) const;  // N/m^2
  // The free-edge condition (numerics.free_edge_pressure): the pressure P/2 of cell i has no
  // counterpart across its open-water face S, so the cell is pushed outward by P/2 S / a (N/m^2).
  Eigen::Vector2d freeEdgeForce(std::size_t i) const;
  double stressOffset(std::size_t i) const {
    return cell_offsets_.empty() ? stress_offset_ : cell_offsets_[i];
  }
  // SPH velocity gradient at cell i's own position (for the divergence), paper eq. 5 (corrected
  // when numerics.gradient says so).
  Eigen::Matrix2d velocityGradient(std::size_t i) const;
  // The kernel-gradient weights b of cell i's four stress points (+d, 0), (-d, 0), (0, +d),
  // (0, -d), in one pass over its neighbour list, so that G_p = sum_j (u_j - u_i) b[p, j]
  // (bx, by of length 4 x list length, point-major), and the interpolated h and A there.
  template <bool kCorrected, bool kGaussian>
  void stressPointWeights(std::size_t i, double d, double* bx, double* by, double h_at[4],
                          double a_at[4]) const;
  void stressPointWeightsDispatch(std::size_t i, double d, double* bx, double* by, double h_at[4],
                                  double a_at[4]) const;
  // The velocity gradients at the four stress points from their weights.
  void stressPointGradients(std::size_t i, const double* bx, const double* by,
                            Eigen::Matrix2d grad[4]) const;

  // One particle's data packed into one cache line for the neighbour loops (ice then coast).
  struct PackedParticle {
    double x, y;     // m
    double u, v;     // m/s
    double area;     // m^2
    double h;        // m
    double a;        // 1
    double padding;  // to 64 bytes
  };

  const PhysicsParameters physics_;
  // The kernel of cell i's sums: its own length with adaptive lengths, else the scene's.
  const Kernel& cellKernel(std::size_t i) const {
    return cell_kernels_.empty() ? kernel_ : cell_kernels_[i];
  }
  const Kernel kernel_;
  const bool corrected_gradient_;
  const bool linear_interpolation_;      // h and A at stress points with linearly corrected weights
  const bool coast_lends_strength_;      // coastal h and A enter that interpolation (paper)
  const double stress_offset_;           // m
  const double stress_offset_fraction_;  // 1
  const double initial_spacing_;         // m
  const double wall_contact_fraction_;   // 1, of the local spacing (0: no contact)
  const double coastal_force_;           // N/m^2, F_coast (0: none)
  const bool adaptive_length_;
  const bool energy_consistent_;  // numerics.stress_divergence = "energy-consistent"
  std::vector<std::int32_t> incoming_offsets_, incoming_cell_, incoming_slot_;
  StressPointOperator evaluate_operator_;             // evaluate()'s, energy-consistent only
  std::vector<StressTensor> evaluate_stress_;         // N/m, at the stress points
  std::vector<double> stress_fx_, stress_fy_;         // N/m^2
  mutable std::vector<StressTensor> viscous_stress_;  // N/m, stressForces' scratch
  std::vector<Kernel> cell_kernels_;                  // per cell, with adaptive lengths only
  std::vector<double> cell_offsets_;                  // m, per cell, when local spacings are set
  const Rheology& rheology_;
  const VectorField& wind_;
  const VectorField& current_;

  std::size_t ice_count_ = 0;
  // Combined particle arrays: ice cells [0, ice_count_), then coastal cells.
  std::vector<double> px_, py_, pu_, pv_, parea_, ph_, pa_;
  std::vector<double> mass_;                                     // kg/m^2, ice cells
  std::vector<double> coriolis_;                                 // 1/s, ice cells
  std::vector<double> wind_u_, wind_v_, current_u_, current_v_;  // m/s, cached when steady
  bool wind_cached_ = false, current_cached_ = false;
  const NeighbourLists* neighbours_ = nullptr;
  std::vector<PackedParticle> packed_;     // refreshed at each evaluate()
  std::vector<char> has_coast_;            // per ice cell: a coastal cell is in its neighbour list
  std::vector<char> wall_seen_;            // per ice cell, from updateWallContacts
  std::vector<double> wall_nx_, wall_ny_;  // 1, the wall's normal into the land
  std::vector<double> wall_gap_;           // m, distance to the wall minus the contact distance
  std::vector<double> open_face_x_, open_face_y_;  // m, per ice cell; empty: no free-edge force
  long long evaluations_ = 0;
  int threads_ = 0;
  const VelocityRelaxation* relaxation_ = nullptr;
  std::vector<double> relax_rate_, relax_u_,
      relax_v_;  // 1/s, m/s: evaluate()'s buffers  // 0: OpenMP's default
};

}  // namespace seaice
