// kd-tree neighbour queries against brute force, with ties (lattice points, duplicates), and the
// thread-count independence of nearestLists.
#include "seaice/model/numerics/neighbours.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <utility>
#include <vector>

namespace seaice {
namespace {

struct Points {
  std::vector<double> x;  // m
  std::vector<double> y;  // m
};

// Random points, a lattice (exact ties in distance from lattice queries) and exact duplicates.
Points mixedPoints() {
  Points p;
  std::mt19937_64 random(42);
  std::uniform_real_distribution<double> coordinate(0.0, 1.0e6);
  for (int i = 0; i < 1500; ++i) {
    p.x.push_back(coordinate(random));
    p.y.push_back(coordinate(random));
  }
  const double spacing = 25.0e3;  // m, exactly representable multiples
  for (int i = 0; i < 30; ++i) {
    for (int j = 0; j < 30; ++j) {
      p.x.push_back(100.0e3 + i * spacing);
      p.y.push_back(200.0e3 + j * spacing);
    }
  }
  for (int i = 0; i < 50; ++i) {  // duplicates of earlier points
    p.x.push_back(p.x[i * 37]);
    p.y.push_back(p.y[i * 37]);
  }
  return p;
}

Points queries(const Points& points) {
  Points q;
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> coordinate(-1.0e5, 1.1e6);
  for (int i = 0; i < 300; ++i) {
    q.x.push_back(coordinate(random));
    q.y.push_back(coordinate(random));
  }
  for (std::size_t i = 1500; i < points.x.size(); i += 7) {  // on lattice points and duplicates
    q.x.push_back(points.x[i]);
    q.y.push_back(points.y[i]);
  }
  for (int i = 0; i < 20; ++i) {  // midway between lattice points: 2- and 4-fold ties
    q.x.push_back(100.0e3 + (i + 0.5) * 25.0e3);
    q.y.push_back(200.0e3 + (i % 2 == 0 ? 0.5 : 1.0) * 25.0e3 * (i % 5 + 1));
  }
  return q;
}

std::vector<std::pair<double, std::int32_t>> bruteForceSorted(const Points& p, double qx,
                                                              double qy) {
  std::vector<std::pair<double, std::int32_t>> all;
  for (std::size_t i = 0; i < p.x.size(); ++i) {
    const double dx = qx - p.x[i];
    const double dy = qy - p.y[i];
    all.emplace_back(dx * dx + dy * dy, static_cast<std::int32_t>(i));
  }
  std::sort(all.begin(), all.end());
  return all;
}

TEST(NeighbourSearchTest, NearestMatchesBruteForceIncludingTies) {
  const Points points = mixedPoints();
  const Points q = queries(points);
  const NeighbourSearch search(points.x, points.y);
  ASSERT_EQ(search.size(), points.x.size());
  int tied_boundaries = 0;  // queries where the k-th and (k+1)-th distances are equal
  for (int k : {1, 4, 5, 8, 20, 57}) {
    for (std::size_t i = 0; i < q.x.size(); ++i) {
      const auto expected = bruteForceSorted(points, q.x[i], q.y[i]);
      std::vector<std::int32_t> expected_indices;
      for (int j = 0; j < k; ++j) expected_indices.push_back(expected[j].second);
      if (expected[k - 1].first == expected[k].first) ++tied_boundaries;
      ASSERT_EQ(search.nearest(q.x[i], q.y[i], k), expected_indices)
          << "k = " << k << ", query " << i;
    }
  }
  EXPECT_GT(tied_boundaries, 50);  // the test does exercise ties at the cut
}

TEST(NeighbourSearchTest, WithinRadiusMatchesBruteForceIncludingBoundary) {
  const Points points = mixedPoints();
  const Points q = queries(points);
  const NeighbourSearch search(points.x, points.y);
  // 25 km and 50 km are lattice distances: points exactly on the circle must be included.
  for (double radius : {0.0, 25.0e3, 50.0e3, 61.0e3, 150.0e3}) {
    for (std::size_t i = 0; i < q.x.size(); ++i) {
      std::vector<std::int32_t> expected;
      for (const auto& [d2, index] : bruteForceSorted(points, q.x[i], q.y[i])) {
        if (d2 <= radius * radius) expected.push_back(index);
      }
      ASSERT_EQ(search.withinRadius(q.x[i], q.y[i], radius), expected)
          << "radius " << radius << ", query " << i;
    }
  }
}

TEST(NeighbourSearchTest, NearestListsEqualSingleQueriesAndAreThreadCountIndependent) {
  const Points points = mixedPoints();
  const NeighbourSearch search(points.x, points.y);
  const int k = 20;
  const int threads_before = omp_get_max_threads();
  omp_set_num_threads(1);
  const NeighbourLists one = search.nearestLists(points.x, points.y, k);
  omp_set_num_threads(2);
  const NeighbourLists two = search.nearestLists(points.x, points.y, k);
  omp_set_num_threads(threads_before);
  EXPECT_EQ(one.offsets, two.offsets);
  EXPECT_EQ(one.indices, two.indices);
  ASSERT_EQ(one.queryCount(), points.x.size());
  for (std::size_t i = 0; i < points.x.size(); i += 13) {
    const auto list = one.of(i);
    EXPECT_EQ(std::vector<std::int32_t>(list.begin(), list.end()),
              search.nearest(points.x[i], points.y[i], k));
  }
}

TEST(NeighbourSearchTest, SmallAndEmptySets) {
  const std::vector<double> x = {0.0, 3.0, 1.0}, y = {0.0, 4.0, 0.0};  // m
  const NeighbourSearch search(x, y);
  EXPECT_EQ(search.nearest(0.0, 0.0, 10), (std::vector<std::int32_t>{0, 2, 1}));  // fewer than k
  const NeighbourLists lists = search.nearestLists(x, y, 5);
  EXPECT_EQ(lists.offsets, (std::vector<std::int32_t>{0, 3, 6, 9}));
  const NeighbourSearch empty(std::vector<double>{}, std::vector<double>{});
  EXPECT_EQ(empty.size(), 0u);
  EXPECT_TRUE(empty.nearest(0.0, 0.0, 3).empty());
  EXPECT_TRUE(empty.withinRadius(0.0, 0.0, 10.0).empty());
  EXPECT_EQ(empty.nearestLists(x, y, 3).queryCount(), 3u);
}

TEST(NeighbourSearchTest, RejectsBadInput) {
  const std::vector<double> x = {0.0, 1.0}, y = {0.0};
  EXPECT_THROW(NeighbourSearch(x, y), std::invalid_argument);
  const std::vector<double> nan_y = {0.0, NAN};
  EXPECT_THROW(NeighbourSearch(x, nan_y), std::invalid_argument);
  const std::vector<double> y2 = {0.0, 1.0};
  const NeighbourSearch search(x, y2);
  EXPECT_THROW(search.nearest(0.0, 0.0, 0), std::invalid_argument);
  EXPECT_THROW(search.nearest(NAN, 0.0, 1), std::invalid_argument);
  EXPECT_THROW(search.withinRadius(0.0, 0.0, -1.0), std::invalid_argument);
  EXPECT_THROW(search.nearestLists(x, y, 2), std::invalid_argument);
  EXPECT_THROW(search.nearestLists(x, y2, 0), std::invalid_argument);
}

}  // namespace
}  // namespace seaice
