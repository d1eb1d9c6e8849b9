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
// and div(sigma) from the stresses at four points +-d off each cell (d =
// stress_point_offset_fraction x initial spacing; the form in stress_divergence.h). The strain rate
// there comes from the SPH
// velocity gradient in difference form (paper eq. 5) about the cell's own velocity over its
// neighbours, coastal cells included at velocity 0 (they are the wall), Bonet-Lok corrected by
// default so that linear velocity fields give their exact gradient. h and A at the stress points
// are interpolated from the ice cells with linearly corrected weights (exact for linear fields);
// coastal cells lend no strength unless physics.coast_lends_strength (the paper's choice).
//
// The equation is the assembly of its terms, each a process chosen in the scene and absent when
// off: the rheology (rheology.h), the water drag (water_drag.h), the coastal treatment (walls as
// contacts or the paper's coastal force, coast_treatment.h), the force of the stresses
// (stress_divergence.h), the free edge (free_edge.h) and the Coriolis parameter (coriolis.h, set
// per cell with the particles). The terms read the particle set through particle_set.h.
//
// Within a full step the neighbour lists and each cell's area, thickness and compactness are fixed
// between accepted substeps; the model updates them from the SPH divergence after each accepted
// substep (`divergence`).
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "seaice/model/core/cell_state.h"
#include "seaice/model/inputs/forcing.h"
#include "seaice/model/numerics/kernel.h"
#include "seaice/model/numerics/neighbours.h"
#include "seaice/model/processes/coast_treatment.h"
#include "seaice/model/processes/free_edge.h"
#include "seaice/model/processes/particle_set.h"
#include "seaice/model/processes/rheology.h"
#include "seaice/model/processes/stress_divergence.h"
#include "seaice/model/processes/velocity_relaxation.h"
#include "seaice/model/processes/water_drag.h"
#include "seaice/model/scene/scene.h"

namespace seaice {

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
  // Each ice cell's Voronoi face on open water (outward normal x length, m; voronoi.h), for the
  // free edge (free_edge.h; ignored when it is absent); empty: none. Call after setCells and after
  // every tessellation.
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
  // that do not depend on the ice velocity (N/m^2): air stress, coastal force, free edge and
  // sea-surface tilt. Updates the coastal treatment for the positions of y (`wall`).
  void velocityIndependentForces(double t, const double* y, std::span<double> fx,
                                 std::span<double> fy);
  // Ocean current at each ice cell from the last sampling (m/s).
  std::span<const double> currentU() const { return current_u_; }
  std::span<const double> currentV() const { return current_v_; }
  // Inertia m = rho_i max(h, h_min) + rho_s h_s (kg/m^2) and Coriolis parameter (1/s) per cell.
  std::span<const double> mass() const { return mass_; }
  std::span<const double> coriolis() const { return coriolis_; }
  // The water drag (water_drag.h): tau_w = c R_beta (U_w - u). The mEVP update linearises it
  // about the last iterate and needs the factor c (kg/(m^2 s)) and the rotation R_beta apart;
  // without drag (physics.water_drag = "none") c is 0.
  Eigen::Vector2d waterTurning() const {
    return water_drag_ ? water_drag_->turning() : Eigen::Vector2d(1.0, 0.0);
  }
  // c for cell i at velocity (u, v) (m/s) in its current from the last sampling.
  double waterDragFactor(std::size_t i, double u, double v) const {
    return water_drag_ ? water_drag_->factor(current_u_[i] - u, current_v_[i] - v, pa_[i]) : 0.0;
  }
  // tau_w (N/m^2) on cell i at velocity (u, v) in its current from the last sampling.
  Eigen::Vector2d waterStress(std::size_t i, double u, double v) const;
  // The stress-point operator for the positions of y (velocities of y are not used), completed
  // for the stresses' force form.
  void buildStressPointOperator(const double* y, StressPointOperator& op);

  // The force of the stresses (stress_divergence.h).
  const StressDivergence& stressForm() const { return *stress_form_; }
  // Forces (N/m^2) on every ice cell from the stresses (4 per cell, in stress-point order) with
  // op's weights, strengths and offsets.
  void stressForces(const StressPointOperator& op, std::span<const StressTensor> stress,
                    std::span<double> fx, std::span<double> fy) const;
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

  // --- The coast (coast_treatment.h) ---
  // After evaluate() or velocityIndependentForces(): the wall that ice cell i sees (its normal into
  // the land and the gap to the contact band), or nullptr (none, or no treatment with walls).
  const Wall* wall(std::size_t i) const { return coast_ ? coast_->wall(i) : nullptr; }
  // Removes from y the velocity into the wall of every cell in contact (for the explicit solver,
  // after each accepted substep); returns the number of cells stopped.
  std::size_t stopAtWalls(double* y);

  // Air stress (N/m^2) on a cell of compactness A moving at u under wind G (all model-plane).
  Eigen::Vector2d airStress(const Eigen::Vector2d& wind, double compactness) const;
  // Water stress tau_w (N/m^2) on a cell of compactness A moving at u in current U_w.
  Eigen::Vector2d waterStress(const Eigen::Vector2d& current, const Eigen::Vector2d& velocity,
                              double compactness) const {
    return water_drag_ ? water_drag_->stress(current, velocity, compactness)
                       : Eigen::Vector2d::Zero();
  }

 private:
  void loadPositions(const double* y);
  void packParticles();
  // buildStressPointOperator for the positions already loaded and packed.
  void fillStressPointOperator(StressPointOperator& op);
  void sampleForcing(double t);
  // The terms' view of the particle set.
  ParticleSet particleSet() const {
    return {ice_count_, px_, py_, parea_, neighbours_, has_coast_, spacing_};
  }
  // The local spacings and the coast's view of them (after setCells or setLocalSpacing).
  void shareSpacing();
  // The coast's and the free edge's velocity-independent forces on ice cell i (N/m^2), after
  // coast_->update for the current positions.
  Eigen::Vector2d coastForce(std::size_t i) const {
    return coast_ ? coast_->force(i) : Eigen::Vector2d::Zero();
  }
  Eigen::Vector2d freeEdgeForce(std::size_t i) const {
    return free_edge_ ? free_edge_->force(i, rheology_.strength(ph_[i], pa_[i]), parea_[i])
                      : Eigen::Vector2d::Zero();
  }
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
  const bool adaptive_length_;
  StressPointOperator evaluate_operator_;             // evaluate()'s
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
  std::vector<PackedParticle> packed_;  // refreshed at each evaluate()
  std::vector<char> has_coast_;         // per ice cell: a coastal cell is in its neighbour list
  std::vector<double> spacing_;         // m, per ice cell: its local initial spacing
  // The terms (nullptr: absent).
  const std::unique_ptr<WaterDrag> water_drag_;
  const std::unique_ptr<CoastTreatment> coast_;
  const std::unique_ptr<FreeEdge> free_edge_;
  const std::unique_ptr<StressDivergence> stress_form_;
  long long evaluations_ = 0;
  int threads_ = 0;
  const VelocityRelaxation* relaxation_ = nullptr;
  std::vector<double> relax_rate_, relax_u_,
      relax_v_;  // 1/s, m/s: evaluate()'s buffers  // 0: OpenMP's default
};

}  // namespace seaice
