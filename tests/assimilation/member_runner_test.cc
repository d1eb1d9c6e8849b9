// The member runner (member_runner.h) within one process: results in member order whatever thread
// ran them, failures reported while the others finish. Two MPI ranks are tested through the CLI
// (tests/cli), since a test binary is not started by mpirun.
#include "seaice/assimilation/member_runner.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace seaice {
namespace {

TEST(MemberRunner, ResultsInMemberOrderIndependentOfThreads) {
  auto member = [](std::size_t i) {
    std::vector<double> values(i + 1);
    for (std::size_t k = 0; k <= i; ++k) values[k] = std::sqrt(static_cast<double>(i * 100 + k));
    return packDoubles(values);
  };
  const auto serial = MemberRunner({.threads = 1}).run(7, member);
  const auto threaded = MemberRunner({.threads = 3}).run(7, member);
  ASSERT_EQ(serial.size(), 7u);
  for (std::size_t i = 0; i < 7; ++i) {
    EXPECT_TRUE(serial[i].ok);
    EXPECT_EQ(serial[i].payload, threaded[i].payload);
    const std::vector<double> values = unpackDoubles(threaded[i].payload);
    ASSERT_EQ(values.size(), i + 1);
    EXPECT_DOUBLE_EQ(values[i], std::sqrt(static_cast<double>(i * 100 + i)));
    EXPECT_EQ(threaded[i].rank, 0);
  }
  EXPECT_FALSE(MpiSession::active());
  EXPECT_EQ(MpiSession::size(), 1);
}

TEST(MemberRunner, AFailedMemberIsReportedAndTheOthersFinish) {
  const auto results = MemberRunner({.threads = 2}).run(5, [](std::size_t i) -> std::string {
    if (i == 2) throw std::runtime_error("member 2 diverged");
    return "ok" + std::to_string(i);
  });
  for (std::size_t i = 0; i < 5; ++i) {
    if (i == 2) {
      EXPECT_FALSE(results[i].ok);
      EXPECT_EQ(results[i].error, "member 2 diverged");
    } else {
      EXPECT_TRUE(results[i].ok);
      EXPECT_EQ(results[i].payload, "ok" + std::to_string(i));
    }
  }
  EXPECT_THROW(MemberRunner({.threads = 0}), std::invalid_argument);
  EXPECT_THROW(unpackDoubles("abc"), std::runtime_error);
  EXPECT_TRUE(MemberRunner().run(0, [](std::size_t) { return std::string(); }).empty());
}

}  // namespace
}  // namespace seaice
