// End-to-end tests of `seaice sweep`: the same sweep serially, on 2 threads and on 2 MPI ranks
// (mpirun -np 2) gives the same sweep.csv in every column but the wall time; a member that fails
// at run time is reported in its row while the others finish; bad --vary syntax, unknown keys and
// out-of-range values are refused before anything runs.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cli_shell.h"

namespace {

namespace fs = std::filesystem;

using Result = seaice::testing::ShellResult;
using seaice::testing::shell;

using seaice::testing::seaice;

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("seaice_sweep_cli_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

std::string sourcePath(const std::string& relative) {
  return std::string(SEAICE_SOURCE_DIR) + "/" + relative;
}

// The lines of sweep.csv with the wall_seconds column emptied (the only column that may differ).
std::vector<std::string> csvWithoutTimes(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::string> lines;
  std::string line;
  int wall_column = -1;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::stringstream ss(line);
    std::string field;
    while (std::getline(ss, field, ',')) fields.push_back(field);
    if (lines.empty()) {
      const auto it = std::find(fields.begin(), fields.end(), "wall_seconds");
      if (it == fields.end()) return {"no wall_seconds column in " + line};
      wall_column = static_cast<int>(it - fields.begin());
    } else if (wall_column < static_cast<int>(fields.size())) {
      fields[wall_column] = "";
    }
    std::string joined;
    for (std::size_t i = 0; i < fields.size(); ++i) joined += (i ? "," : "") + fields[i];
    lines.push_back(joined);
  }
  return lines;
}

// The pan-Arctic 2024 scene at 300 km spacing (62 ice cells and the full coast) for 2 days,
// three air drag coefficients, validated against 12 of the IABP buoys: about 1 s a member.
class SweepIdentity : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    buoys_ = new fs::path(scratch("buoys"));
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(sourcePath("data/iabp-2024-6h"))) {
      if (e.path().extension() == ".csv") files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    files.resize(std::min<std::size_t>(files.size(), 12));
    for (const auto& f : files) fs::copy_file(f, *buoys_ / f.filename());
  }
  static void TearDownTestSuite() { delete buoys_; }
  static std::string sweepArgs(const fs::path& out) {
    return "sweep " + sourcePath("experiments/scenes/arctic-2024.toml") +
           " --set numerics.initial_spacing_km=300 --days 2"
           " --vary physics.air_drag_coefficient=0.0011,0.0012,0.0013"
           " --validate-buoys " +
           buoys_->string() + " --output " + out.string();
  }
  static fs::path* buoys_;
};
fs::path* SweepIdentity::buoys_ = nullptr;

TEST_F(SweepIdentity, SerialThreadsAndTwoRanksGiveTheSameSweep) {
  const fs::path dir = scratch("identity");
  const Result serial = seaice(sweepArgs(dir / "serial"));
  ASSERT_EQ(serial.exit_code, 0) << serial.output;
  const Result threads = seaice(sweepArgs(dir / "threads") + " --threads 2");
  ASSERT_EQ(threads.exit_code, 0) << threads.output;
  const Result ranks = seaice::testing::seaiceOnRanks(2, sweepArgs(dir / "ranks"));
  ASSERT_EQ(ranks.exit_code, 0) << ranks.output;

  const auto reference = csvWithoutTimes(dir / "serial" / "sweep.csv");
  ASSERT_EQ(reference.size(), 4u);  // header and three members
  EXPECT_EQ(csvWithoutTimes(dir / "threads" / "sweep.csv"), reference);
  EXPECT_EQ(csvWithoutTimes(dir / "ranks" / "sweep.csv"), reference);
  // Only rank 0 wrote sweep.csv (one "sweep of" line), and every member directory exists.
  std::size_t announcements = 0;
  for (std::size_t at = ranks.output.find("sweep of 3 members"); at != std::string::npos;
       at = ranks.output.find("sweep of 3 members", at + 1)) {
    ++announcements;
  }
  EXPECT_EQ(announcements, 1u) << ranks.output;
  for (const char* member : {"0_air_drag_coefficient-0.0011", "1_air_drag_coefficient-0.0012",
                             "2_air_drag_coefficient-0.0013"}) {
    EXPECT_TRUE(fs::exists(dir / "ranks" / "members" / member / "summary.json")) << member;
    EXPECT_TRUE(fs::exists(dir / "ranks" / "members" / member / "validation" / "metrics.json"))
        << member;
  }
  // The rows are validated members: status ok, buoy-days counted, an RMS and a correlation.
  for (std::size_t i = 1; i < reference.size(); ++i) {
    EXPECT_NE(reference[i].find(",ok,"), std::string::npos) << reference[i];
    EXPECT_EQ(reference[i].find(",,,"), std::string::npos) << reference[i];  // no empty statistics
  }
  // A larger drag coefficient drives the ice faster: the speed bias grows with C_g.
  auto fieldsOf = [&](std::size_t row) {
    std::vector<std::string> fields;
    std::stringstream ss(reference[row]);
    std::string field;
    while (std::getline(ss, field, ',')) fields.push_back(field);
    return fields;
  };
  const std::vector<std::string> header = fieldsOf(0);
  const auto column = static_cast<std::size_t>(
      std::find(header.begin(), header.end(), "speed_bias_fraction") - header.begin());
  ASSERT_LT(column, header.size());
  auto speedBias = [&](std::size_t row) { return std::stod(fieldsOf(row).at(column)); };
  EXPECT_LT(speedBias(1), speedBias(2));
  EXPECT_LT(speedBias(2), speedBias(3));
}

TEST(SweepCli, FailedMemberIsReportedWhileTheOthersFinish) {
  const fs::path dir = scratch("failed");
  std::ofstream(dir / "members.csv") << "numerics.max_substeps_per_full_step\n20\n100000\n";
  // The explicit solver at the tightest velocity tolerance needs about 50 substeps in a full step.
  const Result r =
      seaice("sweep " + sourcePath("experiments/scenes/free-drift.toml") +
             " --set numerics.stress_solver=explicit"
             " --set numerics.velocity_tolerance_m_per_s=1e-8 --days 1"
             " --members " +
             (dir / "members.csv").string() + " --threads 2 --output " + (dir / "out").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("1 of 2 members failed"), std::string::npos) << r.output;
  const auto lines = csvWithoutTimes(dir / "out" / "sweep.csv");
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[1].rfind("0,max_substeps_per_full_step-20,20,", 0), 0u) << lines[1];
  EXPECT_NE(lines[1].find("more than 20 substeps"), std::string::npos) << lines[1];
  EXPECT_EQ(lines[2].rfind("1,max_substeps_per_full_step-100000,100000,ok,", 0), 0u) << lines[2];
  EXPECT_TRUE(
      fs::exists(dir / "out" / "members" / "1_max_substeps_per_full_step-100000" / "summary.json"));
}

struct BadSweep {
  std::string name;
  std::string args;      // after the scene
  std::string expected;  // in the error message
};

void PrintTo(const BadSweep& bad, std::ostream* os) { *os << bad.name; }  // test names, not bytes

class SweepCliRefuses : public testing::TestWithParam<BadSweep> {};

TEST_P(SweepCliRefuses, BeforeAnythingRuns) {
  const fs::path dir = scratch("refused_" + GetParam().name);
  const Result r = seaice("sweep " + sourcePath("experiments/scenes/free-drift.toml") + " " +
                          GetParam().args + " --output " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(GetParam().expected), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out" / "sweep.csv"));
  EXPECT_FALSE(fs::exists(dir / "out" / "members"));
}

INSTANTIATE_TEST_SUITE_P(
    Cases, SweepCliRefuses,
    testing::Values(
        BadSweep{"no_equals", "--vary physics.air_drag_coefficient",
                 "--vary 'physics.air_drag_coefficient': expected KEY=V1,V2,..."},
        BadSweep{"empty_value", "--vary physics.air_drag_coefficient=0.001,",
                 "empty value for physics.air_drag_coefficient"},
        BadSweep{"unknown_key", "--vary physics.no_such_key=1,2", "physics.no_such_key"},
        BadSweep{"out_of_range", "--vary physics.air_drag_coefficient=0.001,5",
                 "physics.air_drag_coefficient"},
        BadSweep{"twice", "--vary numerics.neighbours=10 --vary numerics.neighbours=30",
                 "numerics.neighbours: the key is varied twice"},
        BadSweep{"nothing_varied", "", "give --vary KEY=V1,V2,... or --members FILE"},
        BadSweep{"missing_members_file", "--members /nonexistent/members.csv",
                 "/nonexistent/members.csv"},
        BadSweep{"split_without_buoys", "--vary numerics.neighbours=10 --split 1/2",
                 "--exclude-buoys and --split need --validate-buoys"},
        BadSweep{"bad_split", "--vary numerics.neighbours=10 --split 0/2", "--split '0/2'"}),
    [](const testing::TestParamInfo<BadSweep>& info) { return info.param.name; });

}  // namespace
