// The engine interface the assimilation layer drives (docs/engine.md): models with different
// parameters run side by side in threads, advanceTo() with a substep observer, state() / restore()
// in place and the rollback of a failed step, shared inputs, parameters by key, the thread count as
// a model option.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "seaice/model/engine/model.h"
#include "seaice/model/engine/model_inputs.h"
#include "seaice/model/geometry/coastline.h"
#include "seaice/model/io/netcdf_file.h"
#include "seaice/model/io/restart.h"
#include "state_checks.h"

namespace seaice {
namespace {

const std::string kScenes = std::string(SEAICE_SOURCE_DIR) + "/experiments/scenes/";

// The Hunke (2001) box at 64 km (a quarter of its resolution) for one day: rheology, walls and
// spatially varying forcing, a few hundred cells.
Scene coarseHunkeBox() {
  return loadScene(kScenes + "hunke2001-box.toml",
                   {"numerics.initial_spacing_km=64", "numerics.sph_length_km=96",
                    "numerics.coast_spacing_km=32", "numerics.smoothing_length_km=64",
                    "physics.coast_cell_area_km2=2048", "scene.duration_days=1"});
}

template <class T>
bool sameBits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}
using testing_support::expectSameState;

const std::vector<double> kAirDrag = {0.0009, 0.0012, 0.0015, 0.0018};

std::vector<Scene> airDragMembers(const Scene& base) {
  std::vector<Scene> members;
  for (const double c : kAirDrag) {
    members.push_back(withOverrides(base, {{"physics.air_drag_coefficient", std::to_string(c)}}));
  }
  return members;
}

// Four members one after another, then the same four two per thread in two threads at once.
void expectThreadedMembersMatchSequential(const Scene& base, double days,
                                          std::shared_ptr<const ModelInputs> shared) {
  const std::vector<Scene> members = airDragMembers(base);
  const double end = days * 86400.0;
  std::vector<ModelState> sequential;
  for (const Scene& scene : members) {
    Model model(scene, ModelOptions{1});  // its own inputs
    model.advanceTo(end);
    sequential.push_back(model.state());
  }
  std::vector<ModelState> threaded(members.size());
  auto run = [&](std::size_t first) {
    for (std::size_t k = first; k < first + 2; ++k) {
      Model model(members[k], shared, ModelOptions{1});
      model.advanceTo(end);
      threaded[k] = model.state();
    }
  };
  std::thread a(run, 0), b(run, 2);
  a.join();
  b.join();
  for (std::size_t k = 0; k < members.size(); ++k) {
    SCOPED_TRACE("air drag " + std::to_string(kAirDrag[k]));
    expectSameState(sequential[k], threaded[k]);
  }
  // The members differ: the parameter reached the physics.
  EXPECT_FALSE(sameBits(sequential[0].cells.x, sequential[3].cells.x));
}

TEST(Engine, FourAirDragMembersInTwoThreadsMatchSequentialRuns) {
  const Scene base = coarseHunkeBox();
  expectThreadedMembersMatchSequential(base, 1.0, ModelInputs::load(base));
}

TEST(Engine, ArcticMembersOnSharedInputsInTwoThreadsMatchSequentialRuns) {
  if (!std::filesystem::exists(kGshhgBinnedLowPath)) {
    GTEST_SKIP() << kGshhgBinnedLowPath << " absent (Debian gmt-gshhg-low)";
  }
  const Scene base = loadScene(kScenes + "arctic-2024.toml");
  expectThreadedMembersMatchSequential(base, 1.0, ModelInputs::load(base));
}

TEST(Engine, ObserverSeesIncreasingTimesEndingAtTheTargetAndTheFinalPositions) {
  const Scene scene = loadScene(kScenes + "free-drift.toml");
  Model model(scene, ModelOptions{1});
  const double target = 2.0 * 86400.0;
  std::vector<double> times;
  std::map<std::int64_t, std::pair<double, double>> last;  // id -> position at the last substep
  model.advanceTo(target, [&](const SubstepView& view) {
    times.push_back(view.time);
    ASSERT_EQ(view.id.size(), view.x.size());
    ASSERT_EQ(view.id.size(), view.v.size());
    for (std::size_t i = 0; i < view.id.size(); ++i) last[view.id[i]] = {view.x[i], view.y[i]};
  });
  ASSERT_GT(times.size(), 4u);  // several substeps per full step
  for (std::size_t k = 1; k < times.size(); ++k) EXPECT_LT(times[k - 1], times[k]);
  EXPECT_GT(times.front(), 0.0);
  EXPECT_EQ(times.back(), target);
  EXPECT_EQ(model.time(), target);
  EXPECT_EQ(model.counters().substeps_accepted, static_cast<long long>(times.size()));
  const IceCells& c = model.cells();
  ASSERT_EQ(last.size(), c.size());
  for (std::size_t i = 0; i < c.size(); ++i) {
    EXPECT_EQ(last.at(c.id[i]).first, c.x[i]);
    EXPECT_EQ(last.at(c.id[i]).second, c.y[i]);
  }
}

TEST(Engine, AdvanceToMatchesStepsAndRefusesPastAndOffGridTimes) {
  const Scene scene = coarseHunkeBox();
  Model stepped(scene, ModelOptions{1}), advanced(scene, ModelOptions{1});
  stepped.step();
  stepped.step();
  advanced.advanceTo(86400.0);
  expectSameState(stepped.state(), advanced.state());
  const ModelState before = advanced.state();
  EXPECT_THROW(advanced.advanceTo(43200.0), std::invalid_argument);           // in the past
  EXPECT_THROW(advanced.advanceTo(86400.0 + 3600.0), std::invalid_argument);  // off the grid
  EXPECT_THROW(advanced.advanceTo(std::nan("")), std::invalid_argument);
  expectSameState(before, advanced.state());
  advanced.advanceTo(86400.0);  // already there: nothing to do
  expectSameState(before, advanced.state());
}

TEST(Engine, StateAndRestoreContinueBitForBit) {
  const Scene scene = coarseHunkeBox();
  Model model(scene, ModelOptions{1});
  model.advanceTo(43200.0);
  const ModelState middle = model.state();
  model.advanceTo(86400.0);
  const ModelState straight = model.state();
  model.restore(middle);
  expectSameState(middle, model.state());
  model.advanceTo(86400.0);
  expectSameState(straight, model.state());
  // Into another model of the same scene, in place.
  Model other(scene, ModelOptions{1});
  other.restore(middle);
  other.advanceTo(86400.0);
  expectSameState(straight, other.state());
}

TEST(Engine, RestoreRefusesAnInconsistentStateAndKeepsItsOwn) {
  Model model(coarseHunkeBox(), ModelOptions{1});
  const ModelState own = model.state();
  ModelState broken = own;
  broken.cells.u.pop_back();
  EXPECT_THROW(model.restore(broken), std::invalid_argument);
  broken = own;
  broken.neighbours.indices = {1000000};
  broken.neighbours.offsets = {0, 1};
  EXPECT_THROW(model.restore(broken), std::invalid_argument);
  broken = own;
  broken.gate_transports.push_back({"nowhere", 1.0, 1.0});
  EXPECT_THROW(model.restore(broken), std::invalid_argument);
  expectSameState(own, model.state());
}

TEST(Engine, AFailedStepLeavesTheStateUnchanged) {
  // Ten substeps per full step are too few for the explicit solver: the integrator throws mid-step,
  // after the neighbour lists, areas and substep size have already changed.
  const Scene scene = withOverrides(
      coarseHunkeBox(),
      {{"numerics.stress_solver", "\"explicit\""}, {"numerics.max_substeps_per_full_step", "10"}});
  Model model(scene, ModelOptions{1});
  const ModelState before = model.state();
  EXPECT_THROW(model.step(), std::runtime_error);
  expectSameState(before, model.state());
  EXPECT_THROW(model.advanceTo(86400.0), std::runtime_error);
  expectSameState(before, model.state());
}

TEST(Engine, ThreadCountIsAModelOptionAndChangesNoResult) {
  const Scene scene = coarseHunkeBox();
  const int process_threads = omp_get_max_threads();
  Model one(scene, ModelOptions{1}), two(scene, ModelOptions{2});
  EXPECT_EQ(one.threads(), 1);
  EXPECT_EQ(two.threads(), 2);
  one.advanceTo(86400.0);
  two.advanceTo(86400.0);
  expectSameState(one.state(), two.state());
  EXPECT_EQ(omp_get_max_threads(), process_threads);  // no process state touched
  EXPECT_THROW(Model(scene, ModelOptions{-1}), std::invalid_argument);
}

TEST(Engine, WithOverridesValidatesLikeTheSceneFile) {
  const Scene base = loadScene(kScenes + "free-drift.toml");
  const Scene same = withOverrides(base, {});
  EXPECT_EQ(same.resolved_toml, base.resolved_toml);
  const Scene changed = withOverrides(
      base, {{"physics.air_drag_coefficient", "0.0015"}, {"numerics.gradient", "\"corrected\""}});
  EXPECT_EQ(changed.physics.air_drag_coefficient, 0.0015);
  EXPECT_EQ(changed.numerics.gradient, "corrected");
  EXPECT_EQ(changed.wind.u, base.wind.u);  // the rest as resolved
  auto expectRefusalNaming = [&](const SceneOverrides& overrides, const std::string& key) {
    try {
      withOverrides(base, overrides);
      ADD_FAILURE() << "accepted " << key;
    } catch (const SceneError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  expectRefusalNaming({{"physics.air_drag_coefficient", "0.5"}}, "physics.air_drag_coefficient");
  expectRefusalNaming({{"physics.air_drag_coefficent", "0.001"}}, "physics.air_drag_coefficent");
  expectRefusalNaming({{"numerics.gradient", "\"sideways\""}}, "numerics.gradient");
  expectRefusalNaming({{"numerics.neighbours", "\"many\""}}, "numerics.neighbours");
  // A model of the unchanged copy runs bit for bit as one of the original.
  Model a(base, ModelOptions{1}), b(same, ModelOptions{1});
  a.advanceTo(86400.0);
  b.advanceTo(86400.0);
  expectSameState(a.state(), b.state());
}

TEST(Engine, SharedInputsRefuseASceneTheyWereNotLoadedFor) {
  const Scene base = coarseHunkeBox();
  const auto inputs = ModelInputs::load(base);
  // Physics may differ freely.
  EXPECT_NO_THROW(Model(withOverrides(base, {{"physics.ice_strength_pstar", "20000"}}), inputs));
  try {
    Model(withOverrides(base, {{"forcing.wind.period_days", "2"}}), inputs);
    ADD_FAILURE() << "accepted a different wind";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("forcing.wind.period_days"), std::string::npos)
        << e.what();
  }
}

TEST(Engine, GateTotalsTravelThroughRestartFiles) {
  const std::string path =
      (std::filesystem::temp_directory_path() / "seaice_engine_gates_restart.nc").string();
  RestartState state;
  state.cells.push_back(7, 1.0, 2.0, 0.1, 0.2, 10.0, 5.0, 8.0, 1.0, 0);
  state.neighbours.offsets = {0, 1};
  state.neighbours.indices = {0};
  state.gate_transports = {{"fram_strait", 1.25e10, -3.5e9}, {"nares_strait", -0.0, 1e-300}};
  writeRestart(path, state);
  const RestartState back = readRestart(path);
  expectSameState(state, back);
  std::filesystem::remove(path);
}

TEST(Engine, VersionTwoRestartFilesAreReadWithoutGateTotals) {
  const std::string path =
      (std::filesystem::temp_directory_path() / "seaice_engine_v2_restart.nc").string();
  RestartState state;
  state.gate_transports = {{"fram_strait", 1.0, 2.0}};
  writeRestart(path, state);
  {
    netcdf::File file(path, netcdf::Mode::kWrite);
    file.redefine();
    file.put("format_version", 2);  // before the gate totals
    file.close();
  }
  EXPECT_TRUE(readRestart(path).gate_transports.empty());
  std::filesystem::remove(path);
}

// The Fram Strait totals continue across a restart file: a run split by writeRestart/readRestart
// ends with the straight run's state, gates included.
TEST(Engine, ArcticGateTotalsContinueAcrossARestartFile) {
  if (!std::filesystem::exists(kGshhgBinnedLowPath)) {
    GTEST_SKIP() << kGshhgBinnedLowPath << " absent (Debian gmt-gshhg-low)";
  }
  const Scene scene = loadScene(kScenes + "arctic-2024.toml");
  const auto inputs = ModelInputs::load(scene);
  Model straight(scene, inputs, ModelOptions{1});
  straight.advanceTo(86400.0);
  Model first(scene, inputs, ModelOptions{1});
  first.advanceTo(43200.0);
  ASSERT_NE(first.gateTransports().at(0).volume, 0.0);  // ice crossed before the restart
  const std::string path =
      (std::filesystem::temp_directory_path() / "seaice_engine_gate_continue.nc").string();
  writeRestart(path, first.restartState());
  Model second(scene, readRestart(path), ModelOptions{1});
  std::filesystem::remove(path);
  second.advanceTo(86400.0);
  ASSERT_EQ(straight.gateTransports().size(), 1u);
  expectSameState(straight.state(), second.state());
}

}  // namespace
}  // namespace seaice
