#pragma once
// How coasts hold the ice (`physics.coast_treatment`), one treatment at a time, chosen by name:
//   wall-contact   a cell closer to a wall than numerics.wall_contact_fraction of its local
//                  spacing is in contact, and the wall takes whatever normal force stops its
//                  motion into the land (a one-sided no-penetration condition, free slip along
//                  the wall; the viscous stress against the coastal cells' zero velocity still
//                  acts). The solvers impose the contact: mEVP in its velocity update, the
//                  explicit solver through the equation's projected rate and stopAtWalls().
//   coastal-force  the paper's repulsive force F_coast exp(-r / L_coast) from the nearest coastal
//                  cell in the list, velocity-independent (both solvers add it with the wind).
// A treatment with nothing to do (a zero contact fraction or force) is absent: the factory returns
// nullptr, and a cell pushed through a wall is put back inside at rest once per full step (the
// paper's rule, engine/model.cc), a sink of momentum and a source of motion at once.
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "seaice/model/processes/particle_set.h"
#include "seaice/model/scene/scene.h"

namespace seaice {

// A wall that an ice cell sees: the unit normal into the land and the gap (m) between the cell and
// the contact band (<= 0: in contact).
struct Wall {
  Eigen::Vector2d normal = Eigen::Vector2d::Zero();
  double gap = 0.0;  // m
  bool touched() const { return gap <= 0.0; }
};

class CoastTreatment {
 public:
  virtual ~CoastTreatment() = default;
  virtual std::string name() const = 0;
  // The particle set of the full step (the coastal cells' positions, the lists, the spacings).
  virtual void setParticles(const ParticleSet& particles) = 0;
  // Finds what the coast does to each ice cell for the ice positions of y = [x0, y0, u0, v0, ...]
  // (m, m/s), the coastal cells' from the particle set.
  virtual void update(const double* y) = 0;
  // After update: the velocity-independent force (N/m^2) of the coast on ice cell i.
  virtual Eigen::Vector2d force(std::size_t i) const = 0;
  // After update: the wall that ice cell i sees, or nullptr.
  virtual const Wall* wall(std::size_t i) const = 0;
  // Whether the treatment has walls at all (wall() can be other than nullptr): a solver's contact
  // projection skips the update otherwise.
  virtual bool hasWalls() const = 0;
};

// The names makeCoastTreatment accepts.
std::vector<std::string> coastTreatmentNames();

// nullptr when the chosen treatment does nothing (wall_contact_fraction or coastal_force 0).
// Throws SceneError for an unknown name.
std::unique_ptr<CoastTreatment> makeCoastTreatment(const Scene& scene);

}  // namespace seaice
