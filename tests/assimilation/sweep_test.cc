// Tests of the sweep library: --vary parsing, the members file, member order and names, and
// runSweep on a small free-drift box (members on 1 and 2 threads give the same rows; a member
// that fails at run time is reported in its row while the others finish; a refused key stops the
// sweep before anything runs).
#include "seaice/assimilation/sweep.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "seaice/model/scene/scene.h"

namespace seaice {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("seaice_sweep_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

fs::path writeFile(const fs::path& path, const std::string& text) {
  std::ofstream(path) << text;
  return path;
}

TEST(SweepAxis, ParsesKeyAndValues) {
  const SweepAxis axis = parseSweepAxis("physics.air_drag_coefficient=0.0011, 0.0013,\"a,b\"");
  EXPECT_EQ(axis.key, "physics.air_drag_coefficient");
  EXPECT_EQ(axis.values, (std::vector<std::string>{"0.0011", "0.0013", "a,b"}));
}

TEST(SweepAxis, RefusesBadSyntaxNamingTheText) {
  for (const std::string text :
       {"physics.air_drag_coefficient", "=1,2", "physics.x=", "physics.x=1,,2", "physics.x=\"1"}) {
    try {
      parseSweepAxis(text);
      ADD_FAILURE() << "accepted " << text;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
  }
}

TEST(SweepMembers, EveryCombinationFirstAxisSlowest) {
  std::vector<std::string> columns;
  const auto members =
      sweepMembers({parseSweepAxis("a.x=1,2"), parseSweepAxis("b.y=p,q,r")}, "", &columns);
  EXPECT_EQ(columns, (std::vector<std::string>{"a.x", "b.y"}));
  ASSERT_EQ(members.size(), 6u);
  const std::vector<std::string> names{"x-1_y-p", "x-1_y-q", "x-1_y-r",
                                       "x-2_y-p", "x-2_y-q", "x-2_y-r"};
  for (std::size_t i = 0; i < members.size(); ++i) {
    EXPECT_EQ(members[i].name, names[i]);
    ASSERT_EQ(members[i].overrides.size(), 2u);
  }
  EXPECT_EQ(members[4].overrides[0], (std::pair<std::string, std::string>{"a.x", "2"}));
  EXPECT_EQ(members[4].overrides[1], (std::pair<std::string, std::string>{"b.y", "q"}));
  EXPECT_THROW(sweepMembers({parseSweepAxis("a.x=1"), parseSweepAxis("a.x=2")}, "", &columns),
               std::invalid_argument);
}

TEST(SweepMembers, MembersFileRowsWithEmptyFieldsTimesAxes) {
  const fs::path dir = scratch("members_file");
  const fs::path file = writeFile(dir / "members.csv",
                                  "# one-at-a-time adjustments\n"
                                  "physics.air_drag_coefficient, numerics.kernel\n"
                                  "\n"
                                  ",\n"
                                  "0.0011,\n"
                                  " , \"wendland-c2\"\n");
  std::vector<std::string> columns;
  const auto members = sweepMembers({parseSweepAxis("numerics.neighbours=10,30")}, file, &columns);
  EXPECT_EQ(columns, (std::vector<std::string>{"physics.air_drag_coefficient", "numerics.kernel",
                                               "numerics.neighbours"}));
  ASSERT_EQ(members.size(), 6u);
  EXPECT_EQ(members[0].name, "neighbours-10");
  EXPECT_EQ(members[0].overrides.size(), 1u);
  EXPECT_EQ(members[3].name, "air_drag_coefficient-0.0011_neighbours-30");
  EXPECT_EQ(members[5].name, "kernel-wendland-c2_neighbours-30");
  // Without --vary, a row without keys is the base scene.
  const auto rows = sweepMembers({}, file, &columns);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].name, "base");
  EXPECT_TRUE(rows[0].overrides.empty());
  // A key in both the file and --vary is refused.
  EXPECT_THROW(sweepMembers({parseSweepAxis("numerics.kernel=gaussian")}, file, &columns),
               std::invalid_argument);
}

TEST(SweepMembers, MembersFileErrorsNameFileAndLine) {
  const fs::path dir = scratch("members_errors");
  struct Case {
    std::string text, expected;
  };
  for (const Case& c :
       {Case{"a.x,b.y\n1,2\n3\n", ":3: 1 fields, the header has 2"},
        Case{"a.x,a.x\n1,2\n", ":1: key a.x appears twice"}, Case{"a.x,\n1,2\n", ":1: empty key"},
        Case{"# only a comment\n", "no header line"}, Case{"a.x\n", "no members"},
        Case{"a.x\n\"1\n", ":2: unclosed quote"}}) {
    const fs::path file = writeFile(dir / "m.csv", c.text);
    try {
      readMembersFile(file.string(), nullptr);
      ADD_FAILURE() << "accepted " << c.text;
    } catch (const std::runtime_error& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find(file.string()), std::string::npos) << message;
      EXPECT_NE(message.find(c.expected), std::string::npos) << message;
    }
  }
  EXPECT_THROW(readMembersFile((dir / "missing.csv").string(), nullptr), std::runtime_error);
}

TEST(SweepNames, ShortNamesAndDirectories) {
  EXPECT_EQ(memberShortName({}), "base");
  EXPECT_EQ(memberShortName({{"numerics.kernel", "\"wendland-c2\""}}), "kernel-_wendland-c2_");
  EXPECT_EQ(memberShortName({{"a.b/c", "1e-3"}}), "b_c-1e-3");
  // Too long as key-value: the values alone, so no value is cut.
  const std::string long_name = memberShortName({{"numerics.max_substeps_per_full_step", "100000"},
                                                 {"physics.air_drag_coefficient", "0.0013"}});
  EXPECT_EQ(long_name, "100000_0.0013");
  EXPECT_EQ(memberShortName({{"k", std::string(80, 'v')}}).size(), 60u);
  EXPECT_EQ(memberDirectoryName(3, 17, "x"), "03_x");
  EXPECT_EQ(memberDirectoryName(3, 10, "x"), "3_x");
  EXPECT_EQ(memberDirectoryName(0, 1, "base"), "0_base");
}

TEST(SweepCsv, QuotesErrorsAndWritesNaNAsEmpty) {
  SweepRow ok;
  ok.index = 0;
  ok.member = {{{"a.x", "1"}}, "x-1"};
  ok.ok = true;
  ok.wall_seconds = 1.23456;
  ok.model_days = 2.0;
  ok.substeps_accepted = 24;
  ok.rhs_evaluations = 0;
  ok.cells_end = 400;
  ok.mevp_residual_mean = 0.25;
  ok.mevp_alpha_max = 1403.5;
  ok.validated = true;
  ok.n_observations = 19;
  ok.speed_bias_fraction = 0.1;
  ok.rms_vector_difference = 0.046896581283382963;
  SweepRow failed;
  failed.index = 1;
  failed.member = {{{"b.y", "p,q"}}, "y-p_q"};
  failed.error = "needed \"more\", then failed";
  const std::string csv = sweepCsv({"a.x", "b.y"}, {ok, failed});
  const std::string expected =
      "index,name,a.x,b.y,status,wall_seconds,model_days,substeps_accepted,substeps_rejected,"
      "rhs_evaluations,cells_end,mevp_residual_mean,mevp_alpha_max,n_observations,"
      "speed_bias_fraction,angle_bias_deg,"
      "angle_bias_speed_weighted_deg,angle_bias_vector_deg,rms_vector_difference_m_per_s,"
      "vector_correlation,median_binned_r2\n"
      "0,x-1,1,,ok,1.235,2,24,0,0,400,0.25,1403.5,19,0.10000000000000001,,,,0.046896581283382963,,"
      "\n"
      "1,y-p_q,,\"p,q\",\"needed \"\"more\"\", then failed\",0.000,,,,,,,,,,,,,,,\n";
  EXPECT_EQ(csv, expected);
}

TEST(SweepOptions, IsValid) {
  SweepOptions options;
  std::string error;
  EXPECT_FALSE(options.IsValid(&error));  // no output
  options.output = "/tmp/x";
  EXPECT_TRUE(options.IsValid(&error)) << error;
  options.threads = 0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("--threads"), std::string::npos);
  options.threads = 1;
  options.selection.exclude = {"1"};
  EXPECT_FALSE(options.IsValid(&error));
  options.validate_buoys = "/nonexistent/buoys";
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("/nonexistent/buoys"), std::string::npos);
}

// A small free-drift box (400 cells) with the explicit solver: 1 day in well under a second.
Scene freeDriftScene() {
  return loadScene(std::string(SEAICE_SOURCE_DIR) + "/experiments/scenes/free-drift.toml",
                   {"numerics.stress_solver=explicit"});
}

// Every column but the wall time.
void expectSameRows(const std::vector<SweepRow>& a, const std::vector<SweepRow>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    SCOPED_TRACE("member " + std::to_string(i));
    EXPECT_EQ(a[i].ok, b[i].ok);
    EXPECT_EQ(a[i].error, b[i].error);
    EXPECT_EQ(a[i].member.name, b[i].member.name);
    EXPECT_EQ(a[i].substeps_accepted, b[i].substeps_accepted);
    EXPECT_EQ(a[i].substeps_rejected, b[i].substeps_rejected);
    EXPECT_EQ(a[i].rhs_evaluations, b[i].rhs_evaluations);
    EXPECT_EQ(a[i].cells_end, b[i].cells_end);
    EXPECT_EQ(a[i].model_days, b[i].model_days);
  }
}

TEST(RunSweep, ThreadsGiveTheSameRowsAndAFailedMemberIsReported) {
  const Scene base = freeDriftScene();
  std::vector<std::string> columns;
  // The default velocity tolerance (1e-4 m/s) takes 29 substeps for the day (39 with the areas
  // retessellated every 2 h), fewer than 30 in a full step; the tightest allowed (1e-8 m/s) 188
  // for the day: a cap of 30 fails at run time with it, 100000 does not.
  const auto members =
      sweepMembers({parseSweepAxis("numerics.velocity_tolerance_m_per_s=1e-4,1e-8"),
                    parseSweepAxis("numerics.max_substeps_per_full_step=30,100000")},
                   "", &columns);
  ASSERT_EQ(members.size(), 4u);
  SweepOptions options;
  options.days = 1.0;
  options.output = scratch("run_serial").string();
  const auto serial = runSweep(base, members, columns, options);
  options.threads = 2;
  options.output = scratch("run_threads").string();
  const auto threaded = runSweep(base, members, columns, options);
  expectSameRows(serial, threaded);

  ASSERT_EQ(serial.size(), 4u);
  EXPECT_TRUE(serial[0].ok) << serial[0].error;
  EXPECT_TRUE(serial[1].ok) << serial[1].error;
  EXPECT_FALSE(serial[2].ok);
  EXPECT_NE(serial[2].error.find("more than 30 substeps"), std::string::npos) << serial[2].error;
  EXPECT_TRUE(serial[3].ok) << serial[3].error;
  EXPECT_GT(serial[3].substeps_accepted, 30 * 2);  // two full steps of more than 30
  EXPECT_DOUBLE_EQ(serial[3].model_days, 1.0);
  EXPECT_EQ(serial[0].substeps_accepted, serial[1].substeps_accepted);  // the cap never bites
  // Each member ran in its own directory; sweep.csv has a row per member in member order.
  EXPECT_TRUE(fs::exists(fs::path(serial[3].directory) / "summary.json"));
  EXPECT_FALSE(fs::exists(fs::path(serial[2].directory) / "summary.json"));
  EXPECT_EQ(fs::path(serial[3].directory).filename(), "3_1e-8_100000");
  // A quiet member says how far it got in its progress file, written after each full step: to the
  // end, or nothing for the member that failed in its first full step.
  {
    std::ifstream progress(fs::path(serial[3].directory) / "progress.txt");
    std::string progress_line;
    std::getline(progress, progress_line);
    EXPECT_EQ(progress_line.rfind("2024-01-02T00:00:00  1.000 of 1.000 days", 0), 0u)
        << progress_line;
    EXPECT_FALSE(fs::exists(fs::path(serial[2].directory) / "progress.txt"));
  }
  std::ifstream csv(fs::path(options.output) / "sweep.csv");
  std::string line;
  std::vector<std::string> lines;
  while (std::getline(csv, line)) lines.push_back(line);
  ASSERT_EQ(lines.size(), 5u);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(lines[i + 1].substr(0, 2), std::to_string(i) + ",");
  EXPECT_FALSE(fs::exists(fs::path(options.output) / "sweep.csv.tmp"));
}

TEST(RunSweep, RefusedKeyOrValueStopsBeforeAnythingRuns) {
  const Scene base = freeDriftScene();
  for (const std::string vary : {"physics.no_such_key=1,2", "physics.air_drag_coefficient=0.001,7",
                                 "numerics.kernel=gaussian,square"}) {
    const fs::path out = scratch("refused");
    std::vector<std::string> columns;
    const auto members = sweepMembers({parseSweepAxis(vary)}, "", &columns);
    SweepOptions options;
    options.output = (out / "sweep").string();
    try {
      runSweep(base, members, columns, options);
      ADD_FAILURE() << "accepted " << vary;
    } catch (const SceneError& e) {
      const std::string key = vary.substr(0, vary.find('='));
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("sweep member "), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(out / "sweep"));
  }
}

// A member whose run length is no whole number of its full steps (here 1 day against a member's
// 0.4-day step) is refused with the others before anything runs, naming the member and the key.
TEST(RunSweep, ARunLengthOffAMembersFullStepGridStopsBeforeAnythingRuns) {
  const fs::path out = scratch("off_grid");
  std::vector<std::string> columns;
  const auto members =
      sweepMembers({parseSweepAxis("numerics.full_step_days=0.5,0.4")}, "", &columns);
  SweepOptions options;
  options.days = 1.0;
  options.output = (out / "sweep").string();
  try {
    runSweep(freeDriftScene(), members, columns, options);
    ADD_FAILURE() << "a 1-day sweep with a 0.4-day full step was accepted";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("sweep member 1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("numerics.full_step_days = 0.4"), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(out / "sweep"));
}

}  // namespace
}  // namespace seaice
