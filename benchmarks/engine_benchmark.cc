// Cost of the engine calls on the pan-Arctic 2024 scene (docs/engine.md): state(), copyStateTo()
// into a reused buffer, restore(), and loading the shared inputs, against one full step.
#include <benchmark/benchmark.h>

#include "seaice/model/engine/model.h"

namespace seaice {
namespace {

const Scene& arcticScene() {
  static const Scene scene = loadScene(SEAICE_SOURCE_DIR "/experiments/scenes/arctic-2024.toml");
  return scene;
}

// After one full step, so that the neighbour lists are part of the state as in a running model.
Model& arcticModel() {
  static Model model = [] {
    Model m(arcticScene(), ModelOptions{1});
    m.step();
    return m;
  }();
  return model;
}

double stateBytes(const ModelState& s) {
  const double cells = static_cast<double>(s.cells.size()) * (9 * sizeof(double) + sizeof(int));
  const double coast = static_cast<double>(s.coast.size()) * 2 * sizeof(double);
  const double lists =
      static_cast<double>(s.neighbours.offsets.size() + s.neighbours.indices.size()) *
      sizeof(std::int32_t);
  return cells + coast + lists;
}

void BM_ArcticState(benchmark::State& s) {
  Model& model = arcticModel();
  for (auto _ : s) benchmark::DoNotOptimize(model.state());
  s.counters["cells"] = static_cast<double>(model.cells().size());
  s.counters["state_bytes"] = stateBytes(model.state());
}
BENCHMARK(BM_ArcticState)->Unit(benchmark::kMicrosecond);

void BM_ArcticCopyStateToReusedBuffer(benchmark::State& s) {
  Model& model = arcticModel();
  ModelState buffer;
  for (auto _ : s) {
    model.copyStateTo(buffer);
    benchmark::DoNotOptimize(buffer.cells.x.data());
  }
}
BENCHMARK(BM_ArcticCopyStateToReusedBuffer)->Unit(benchmark::kMicrosecond);

void BM_ArcticRestore(benchmark::State& s) {
  Model& model = arcticModel();
  const ModelState state = model.state();
  for (auto _ : s) model.restore(state);
}
BENCHMARK(BM_ArcticRestore)->Unit(benchmark::kMicrosecond);

void BM_ArcticLoadInputs(benchmark::State& s) {
  for (auto _ : s) benchmark::DoNotOptimize(ModelInputs::load(arcticScene()));
}
BENCHMARK(BM_ArcticLoadInputs)->Unit(benchmark::kMillisecond)->Iterations(2);

void BM_ArcticModelOnSharedInputs(benchmark::State& s) {
  const auto inputs = ModelInputs::load(arcticScene());
  for (auto _ : s) benchmark::DoNotOptimize(Model(arcticScene(), inputs, ModelOptions{1}));
}
BENCHMARK(BM_ArcticModelOnSharedInputs)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_ArcticFullStep(benchmark::State& s) {
  Model model(arcticScene(), ModelOptions{1});
  const ModelState start = model.state();
  for (auto _ : s) {
    model.step();
    s.PauseTiming();
    model.restore(start);
    s.ResumeTiming();
  }
}
BENCHMARK(BM_ArcticFullStep)->Unit(benchmark::kMillisecond)->Iterations(2);

}  // namespace
}  // namespace seaice
