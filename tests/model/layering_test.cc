// The layering of the project (DESIGN.md, CONTRIBUTING.md) checked on its sources: libraries
// depend one way, src -> assimilation -> observations -> model; inside the model, numerics and
// geometry include no process or engine header and processes no engine header (but the data all
// share: kSharedEngineData); the assimilation
// layer reaches the model through the engine (runs, restarts, cell fields), its scene, inputs,
// geometry and file utilities, not through the numerics or the processes (the nudging's velocity
// relaxation interface excepted: it is what the model offers the nudging). Each violation is
// reported as file:line and the include.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

namespace seaice {
namespace {

namespace fs = std::filesystem;

struct Include {
  std::string file;  // relative to the source root
  int line = 0;
  std::string header;  // "seaice/..."
};

// The project includes ("seaice/...") of every .h and .cc under `folder` (relative to the root).
std::vector<Include> includesUnder(const std::string& folder) {
  std::vector<Include> out;
  const fs::path root(SEAICE_SOURCE_DIR);
  const std::regex include_line(R"re(^\s*#\s*include\s*"(seaice/[^"]+)")re");
  for (const auto& entry : fs::recursive_directory_iterator(root / folder)) {
    const std::string ext = entry.path().extension().string();
    if (!entry.is_regular_file() || (ext != ".h" && ext != ".cc")) continue;
    std::ifstream in(entry.path());
    std::string text;
    int number = 0;
    while (std::getline(in, text)) {
      ++number;
      std::smatch match;
      if (std::regex_search(text, match, include_line)) {
        out.push_back({fs::relative(entry.path(), root).string(), number, match[1].str()});
      }
    }
  }
  return out;
}

bool startsWith(const std::string& s, const std::string& prefix) {
  return s.compare(0, prefix.size(), prefix) == 0;
}

// Every include under the folders whose header starts with one of `forbidden` and is not in
// `allowed`, as "file:line: header" lines.
std::string violations(const std::vector<std::string>& folders,
                       const std::vector<std::string>& forbidden,
                       const std::vector<std::string>& allowed = {}) {
  std::string out;
  for (const std::string& folder : folders) {
    for (const Include& i : includesUnder(folder)) {
      bool bad = false;
      for (const std::string& f : forbidden) bad = bad || startsWith(i.header, f);
      for (const std::string& a : allowed) bad = bad && i.header != a;
      if (bad) out += i.file + ":" + std::to_string(i.line) + ": " + i.header + "\n";
    }
  }
  return out;
}

TEST(Layering, TheSourcesAreFoundAndParsed) {
  // A rule checked on no files passes whatever the code does: the scan must see the includes.
  EXPECT_GT(includesUnder("model").size(), 100u);
  EXPECT_GT(includesUnder("assimilation").size(), 100u);
  EXPECT_FALSE(violations({"assimilation"}, {"seaice/model/engine/"}).empty());
}

TEST(Layering, LibrariesDependOneWay) {
  EXPECT_EQ(violations({"model"}, {"seaice/observations/", "seaice/assimilation/"}), "");
  EXPECT_EQ(violations({"observations"}, {"seaice/assimilation/"}), "");
}

// core/ holds what every layer of the model shares (the cells, thread counts, the run's counters)
// and includes no other folder of the model; numerics and geometry include no process and no
// engine, the processes no engine.
TEST(Layering, CoreNumericsProcessesEngineInThatOrder) {
  EXPECT_EQ(violations({"model/include/seaice/model/core", "model/src/core"},
                       {"seaice/model/engine/", "seaice/model/processes/", "seaice/model/numerics/",
                        "seaice/model/geometry/", "seaice/model/io/", "seaice/model/inputs/",
                        "seaice/model/scene/"}),
            "");
  EXPECT_EQ(violations({"model/include/seaice/model/numerics", "model/src/numerics",
                        "model/include/seaice/model/geometry", "model/src/geometry"},
                       {"seaice/model/processes/", "seaice/model/engine/"}),
            "");
  EXPECT_EQ(violations({"model/include/seaice/model/processes", "model/src/processes"},
                       {"seaice/model/engine/"}),
            "");
}

TEST(Layering, TheAssimilationReachesTheModelThroughTheEngine) {
  EXPECT_EQ(
      violations({"assimilation"},
                 {"seaice/model/numerics/", "seaice/model/processes/", "seaice/model/io/restart.h"},
                 {"seaice/model/processes/velocity_relaxation.h"}),
      "");
}

}  // namespace
}  // namespace seaice
