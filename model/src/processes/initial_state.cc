#include "seaice/model/processes/initial_state.h"

#include <algorithm>
#include <cmath>

#include "seaice/model/scene/named_choice.h"

namespace seaice {

namespace {

class UniformInitialState final : public InitialState {
 public:
  explicit UniformInitialState(const InitialParameters& p) : ice_{p.thickness, p.compactness} {}
  std::string name() const override { return "uniform"; }
  InitialIce iceAt(const Point2&) const override { return ice_; }

 private:
  InitialIce ice_;
};

// CICE box2001 (Hunke 2001): A = x / L from west to east, 2 m floes, h = 2 A.
class Hunke2001InitialState final : public InitialState {
 public:
  explicit Hunke2001InitialState(const AnalyticFrame& frame) : frame_(frame) {}
  std::string name() const override { return "hunke2001"; }
  InitialIce iceAt(const Point2& p) const override {
    const double a = std::clamp((p.x() - frame_.x0) / frame_.side, 0.0, 1.0);
    return {2.0 * a, a};
  }

 private:
  AnalyticFrame frame_;
};

// Mehlmann et al. (2021): h = 0.3 + 0.005 (sin(0.06 x) + sin(0.03 y)), x, y in km; A = 1.
class Mehlmann2021InitialState final : public InitialState {
 public:
  explicit Mehlmann2021InitialState(const AnalyticFrame& frame) : frame_(frame) {}
  std::string name() const override { return "mehlmann2021"; }
  InitialIce iceAt(const Point2& p) const override {
    const double xk = (p.x() - frame_.x0) * 1e-3, yk = (p.y() - frame_.y0) * 1e-3;  // km
    return {0.3 + 0.005 * (std::sin(0.06 * xk) + std::sin(0.03 * yk)), 1.0};
  }

 private:
  AnalyticFrame frame_;
};

// PIOMAS mean thickness of the start month, scaled; A = min(1, h / h_full) (docs/arctic.md).
class PiomasInitialState final : public InitialState {
 public:
  PiomasInitialState(const InitialParameters& p, const PiomasThickness& piomas, int month)
      : parameters_(p), piomas_(piomas), month_(month) {}
  std::string name() const override { return "piomas"; }
  bool hasIce(const Point2& p) const override {
    return thickness(p) >= parameters_.minimum_ice_thickness;
  }
  InitialIce iceAt(const Point2& p) const override {
    const double h = thickness(p);
    return {h, std::min(1.0, h / parameters_.full_compactness_thickness)};
  }

 private:
  double thickness(const Point2& p) const {
    return parameters_.thickness_scale * piomas_.thicknessAt(month_, p);
  }
  InitialParameters parameters_;
  const PiomasThickness& piomas_;
  int month_;
};

using InitialStateMaker = std::unique_ptr<InitialState> (*)(const Scene&, const PiomasThickness*,
                                                            int);

// The one list of initial states: name and how to build it.
constexpr NamedChoice<InitialStateMaker> kInitialStates[] = {
    {"uniform",
     [](const Scene& scene, const PiomasThickness*, int) -> std::unique_ptr<InitialState> {
       return std::make_unique<UniformInitialState>(scene.initial);
     }},
    {"hunke2001",
     [](const Scene& scene, const PiomasThickness*, int) -> std::unique_ptr<InitialState> {
       return std::make_unique<Hunke2001InitialState>(scene.frame);
     }},
    {"mehlmann2021",
     [](const Scene& scene, const PiomasThickness*, int) -> std::unique_ptr<InitialState> {
       return std::make_unique<Mehlmann2021InitialState>(scene.frame);
     }},
    {"piomas",
     [](const Scene& scene, const PiomasThickness* piomas,
        int month) -> std::unique_ptr<InitialState> {
       if (piomas == nullptr) throw SceneError("initial.type = \"piomas\" needs PIOMAS data");
       return std::make_unique<PiomasInitialState>(scene.initial, *piomas, month);
     }},
};

}  // namespace

std::vector<std::string> initialStateNames() { return choiceNames(kInitialStates); }

std::unique_ptr<InitialState> makeInitialState(const Scene& scene, const PiomasThickness* piomas,
                                               int month) {
  if (const auto* make = findChoice(kInitialStates, scene.initial.type)) {
    return (*make)(scene, piomas, month);
  }
  throw SceneError("initial.type = \"" + scene.initial.type + "\" is not an initial state");
}

}  // namespace seaice
