// The validation's figures (matplotlib, several seconds: labelled long).
#include <gtest/gtest.h>

#include <cstdlib>

#include "validation_case.h"

namespace seaice {
namespace {

TEST_F(ValidateTest, FiguresAreDrawnWhenMatplotlibIsThere) {
  ValidateOptions o = options();
  o.figures = true;
  if (std::system("/usr/bin/python3 -c 'import matplotlib' >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "/usr/bin/python3 has no matplotlib";
  }
  ASSERT_EQ(runValidation(o), 0);
  for (const char* name :
       {"speed_scatter", "angle_histogram", "rms_map", "r2_map", "time_series", "trajectories"}) {
    EXPECT_TRUE(fs::exists(root_ / "out" / "figures" / (std::string(name) + ".png"))) << name;
  }
}

}  // namespace
}  // namespace seaice
