// The forms of the stresses' force (stress_divergence.h).
#include "seaice/model/processes/stress_divergence.h"

#include <algorithm>

#include "seaice/model/scene/named_choice.h"

namespace seaice {

Eigen::Vector2d centredStressDivergence(const StressTensor s[4], double offset) {
  const double inv2d = 0.5 / offset;
  return {(s[0].xx - s[1].xx) * inv2d + (s[2].xy - s[3].xy) * inv2d,
          (s[0].xy - s[1].xy) * inv2d + (s[2].yy - s[3].yy) * inv2d};
}

void StressDivergence::forces(const StressPointOperator& op, std::span<const StressTensor> stress,
                              std::vector<StressTensor>& parts, std::span<double> fx,
                              std::span<double> fy, int threads) const {
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(fx.size());
  parts.resize(stress.size());
  // Every point's part once: a gathering form reads each from the ~20 cells of its owner's list.
#pragma omp parallel num_threads(threads)
  {
#pragma omp for schedule(static)
    for (std::ptrdiff_t kk = 0; kk < n; ++kk) {
      const std::size_t k = static_cast<std::size_t>(kk);
      cellParts(op, k, &stress[4 * k], &parts[4 * k]);
    }
#pragma omp for schedule(static)
    for (std::ptrdiff_t kk = 0; kk < n; ++kk) {
      const std::size_t k = static_cast<std::size_t>(kk);
      const Eigen::Vector2d f = force(op, parts, k);
      fx[k] = f.x();
      fy[k] = f.y();
    }
  }
}

namespace {

class CentredStressDivergence final : public StressDivergence {
 public:
  std::string name() const override { return "centred"; }
  // viscous_modes_test.cc: gamma_true / gamma_est 0.118-0.122.
  double stabilityFactor() const override { return 0.49; }
  bool gathers() const override { return false; }
  void cellParts(const StressPointOperator&, std::size_t, const StressTensor stress[4],
                 StressTensor parts[4]) const override {
    for (int p = 0; p < 4; ++p) parts[p] = stress[p];
  }
  Eigen::Vector2d force(const StressPointOperator& op, std::span<const StressTensor> parts,
                        std::size_t k) const override {
    return centredStressDivergence(&parts[4 * k], op.offset[k]);
  }
};

class EnergyConsistentStressDivergence final : public StressDivergence {
 public:
  explicit EnergyConsistentStressDivergence(bool replacement_pressure)
      : replacement_pressure_(replacement_pressure) {}
  std::string name() const override { return "energy-consistent"; }
  // viscous_modes_test.cc: gamma_true / gamma_est 0.099-0.108.
  double stabilityFactor() const override { return 0.44; }
  bool gathers() const override { return true; }
  void setParticles(const ParticleSet& particles) override;
  void completeOperator(StressPointOperator& op, int threads) const override;
  void cellParts(const StressPointOperator& op, std::size_t i, const StressTensor stress[4],
                 StressTensor parts[4]) const override {
    // With the replacement pressure the whole stress is dissipative (rheology.h) and goes through
    // the adjoint, pressure included.
    for (int p = 0; p < 4; ++p) {
      const double p_half = replacement_pressure_ ? 0.0 : 0.5 * op.strength[4 * i + p];  // N/m
      parts[p] = {stress[p].xx + p_half, stress[p].yy + p_half, stress[p].xy};
    }
  }
  Eigen::Vector2d force(const StressPointOperator& op, std::span<const StressTensor> parts,
                        std::size_t k) const override;

 private:
  bool replacement_pressure_;
  ParticleSet particles_;
  // For each ice cell k, the (cell i, position of k in i's list) pairs whose stress points k's
  // velocity enters, in increasing i: the gather (fixed order, any thread count).
  std::vector<std::int32_t> incoming_offsets_, incoming_cell_, incoming_slot_;
};

void EnergyConsistentStressDivergence::setParticles(const ParticleSet& particles) {
  particles_ = particles;
  const NeighbourLists& lists = *particles.neighbours;
  const std::size_t n = particles.ice_count;
  incoming_offsets_.assign(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    for (const std::int32_t k : lists.of(i)) {
      if (static_cast<std::size_t>(k) < n) ++incoming_offsets_[static_cast<std::size_t>(k) + 1];
    }
  }
  for (std::size_t k = 0; k < n; ++k) incoming_offsets_[k + 1] += incoming_offsets_[k];
  incoming_cell_.resize(static_cast<std::size_t>(incoming_offsets_[n]));
  incoming_slot_.resize(incoming_cell_.size());
  std::vector<std::int32_t> fill(incoming_offsets_.begin(), incoming_offsets_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) {
    const auto list = lists.of(i);
    for (std::size_t j = 0; j < list.size(); ++j) {
      const auto k = static_cast<std::size_t>(list[j]);
      if (k >= n) continue;  // coastal cells do not move
      const auto at = static_cast<std::size_t>(fill[k]++);
      incoming_cell_[at] = static_cast<std::int32_t>(i);
      incoming_slot_[at] = static_cast<std::int32_t>(j);
    }
  }
}

void EnergyConsistentStressDivergence::completeOperator(StressPointOperator& op,
                                                        int threads) const {
  const NeighbourLists& lists = *particles_.neighbours;
  const std::size_t n = particles_.ice_count;
  const std::span<const double> area = particles_.area;  // m^2
  op.own_x.resize(4 * n);
  op.own_y.resize(4 * n);
  op.gather_x.resize(4 * incoming_cell_.size());
  op.gather_y.resize(4 * incoming_cell_.size());
  const std::ptrdiff_t count = static_cast<std::ptrdiff_t>(n);
#pragma omp parallel for schedule(static) num_threads(threads)
  for (std::ptrdiff_t kk = 0; kk < count; ++kk) {
    const std::size_t k = static_cast<std::size_t>(kk);
    const std::size_t len = lists.of(k).size();
    const std::size_t base = 4 * static_cast<std::size_t>(op.offsets[k]);
    for (int p = 0; p < 4; ++p) {
      double sum_x = 0.0, sum_y = 0.0;  // 1/m
      for (std::size_t j = 0; j < len; ++j) {
        sum_x += op.bx[base + p * len + j];
        sum_y += op.by[base + p * len + j];
      }
      op.own_x[4 * k + p] = -0.25 * area[k] * sum_x;
      op.own_y[4 * k + p] = -0.25 * area[k] * sum_y;
    }
    for (std::int32_t e = incoming_offsets_[k]; e < incoming_offsets_[k + 1]; ++e) {
      const auto at = static_cast<std::size_t>(e);
      const auto i = static_cast<std::size_t>(incoming_cell_[at]);
      const auto j = static_cast<std::size_t>(incoming_slot_[at]);
      const std::size_t len_i = lists.of(i).size();
      const std::size_t base_i = 4 * static_cast<std::size_t>(op.offsets[i]);
      for (int p = 0; p < 4; ++p) {
        op.gather_x[4 * at + p] = 0.25 * area[i] * op.bx[base_i + p * len_i + j];
        op.gather_y[4 * at + p] = 0.25 * area[i] * op.by[base_i + p * len_i + j];
      }
    }
  }
}

Eigen::Vector2d EnergyConsistentStressDivergence::force(const StressPointOperator& op,
                                                        std::span<const StressTensor> viscous,
                                                        std::size_t k) const {
  // Pressure: centred differences of -P/2 I between the points (+d, 0), (-d, 0), (0, +d),
  // (0, -d) (none with the replacement pressure, whose pressure is in the viscous part).
  const double pressure_share = replacement_pressure_ ? 0.0 : 1.0;
  const double* strength = &op.strength[4 * k];  // N/m
  const double quarter_d = 0.25 / op.offset[k];  // 1/m
  const double force_x = -pressure_share * (strength[0] - strength[1]) * quarter_d;
  const double force_y = -pressure_share * (strength[2] - strength[3]) * quarter_d;
  // Viscous part: sum over every stress point whose strain rate k's velocity enters of
  // A_p (sigma_p + P_p/2 I) . dG_p/du_k (N/m), with dG_p/du_k = b_pk for k in the list of the
  // point's cell i, minus sum_j b_pj when i = k (the difference form's own velocity).
  double power_x = 0.0, power_y = 0.0;  // N/m
  auto add = [&](const StressTensor& s, double wx, double wy) {
    power_x += s.xx * wx + s.xy * wy;
    power_y += s.xy * wx + s.yy * wy;
  };
  for (int p = 0; p < 4; ++p) add(viscous[4 * k + p], op.own_x[4 * k + p], op.own_y[4 * k + p]);
  for (std::int32_t e = incoming_offsets_[k]; e < incoming_offsets_[k + 1]; ++e) {
    const auto at = static_cast<std::size_t>(e);
    const StressTensor* s = &viscous[4 * static_cast<std::size_t>(incoming_cell_[at])];
    const double* wx = &op.gather_x[4 * at];
    const double* wy = &op.gather_y[4 * at];
    for (int p = 0; p < 4; ++p) add(s[p], wx[p], wy[p]);
  }
  return {force_x - power_x / particles_.area[k], force_y - power_y / particles_.area[k]};
}

using StressDivergenceMaker = std::unique_ptr<StressDivergence> (*)(const PhysicsParameters&);

// The one list of the stresses' force forms: name and how to build it.
constexpr NamedChoice<StressDivergenceMaker> kStressDivergences[] = {
    {"centred",
     [](const PhysicsParameters&) -> std::unique_ptr<StressDivergence> {
       return std::make_unique<CentredStressDivergence>();
     }},
    {"energy-consistent",
     [](const PhysicsParameters& p) -> std::unique_ptr<StressDivergence> {
       return std::make_unique<EnergyConsistentStressDivergence>(p.replacement_pressure);
     }},
};

}  // namespace

std::vector<std::string> stressDivergenceNames() { return choiceNames(kStressDivergences); }

std::unique_ptr<StressDivergence> makeStressDivergence(const std::string& name,
                                                       const PhysicsParameters& physics) {
  if (const auto* make = findChoice(kStressDivergences, name)) return (*make)(physics);
  throw SceneError("numerics.stress_divergence = \"" + name +
                   "\" is not one of: " + choiceList(kStressDivergences));
}

double calibratedStabilityFactor(const std::string& stress_divergence) {
  return makeStressDivergence(stress_divergence, PhysicsParameters{})->stabilityFactor();
}

}  // namespace seaice
