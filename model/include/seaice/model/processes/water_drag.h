#pragma once
// The ocean's drag on the ice (paper eq. 1), `physics.water_drag`, chosen by name:
//   quadratic  tau_w = rho_w C_w |U_w - u| R_beta (U_w - u)   (McPhee 1975; the paper)
//   none       no drag: absent (makeWaterDrag returns nullptr), for the analytic free-drift
//              cases (the inertial circle, coriolis_test.cc)
// with R_beta the rotation by the water turning angle beta, and x A when
// physics.stresses_scaled_by_compactness. The momentum equation (dynamics.h) evaluates it; the
// mEVP solver linearises it about its last iterate, tau_w = c R_beta (U_w - u) with c frozen, so
// the law is given as that factor c and the rotation apart.
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "seaice/model/scene/scene.h"

namespace seaice {

class WaterDrag {
 public:
  virtual ~WaterDrag() = default;
  virtual std::string name() const = 0;
  // c (kg/(m^2 s)) of tau_w = c R_beta (U_w - u) at the relative velocity U_w - u (m/s) of a cell
  // of compactness A.
  virtual double factor(double relative_u, double relative_v, double compactness) const = 0;
  // (cos beta, sin beta) of R_beta.
  const Eigen::Vector2d& turning() const { return turning_; }
  // tau_w (N/m^2) on a cell of compactness A moving at `velocity` in `current` (m/s).
  Eigen::Vector2d stress(const Eigen::Vector2d& current, const Eigen::Vector2d& velocity,
                         double compactness) const;

 protected:
  explicit WaterDrag(double turning_angle);  // rad, beta

 private:
  Eigen::Vector2d turning_;
};

// The names makeWaterDrag accepts.
std::vector<std::string> waterDragNames();

// nullptr for "none". Throws SceneError for an unknown name.
std::unique_ptr<WaterDrag> makeWaterDrag(const PhysicsParameters& physics);

}  // namespace seaice
