#include "seaice/model/numerics/neighbours.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <nanoflann.hpp>
#include <stdexcept>
#include <string>
#include <utility>

#include "seaice/model/core/threads.h"

namespace seaice {
namespace {

// The point set as nanoflann sees it (its "dataset adaptor" concept).
struct PointCloud {
  std::vector<double> x;  // m
  std::vector<double> y;  // m

  std::size_t kdtree_get_point_count() const { return x.size(); }
  double kdtree_get_pt(std::uint32_t index, std::size_t dim) const {
    return dim == 0 ? x[index] : y[index];
  }
  template <class BoundingBox>
  bool kdtree_get_bbox(BoundingBox&) const {
    return false;  // let nanoflann compute it
  }
};

using Metric = nanoflann::L2_Simple_Adaptor<double, PointCloud, double, std::uint32_t>;
using Tree = nanoflann::KDTreeSingleIndexAdaptor<Metric, PointCloud, 2, std::uint32_t>;

// Widens a squared distance by a relative 1e-12 so that the tree's pruning (which accumulates
// per-axis distances in a different order than the point distance) can never drop a point that
// lies exactly at the bound; the exact comparison happens afterwards.
double widened(double distance2 /* m^2 */) {
  return distance2 + distance2 * 1e-12 + std::numeric_limits<double>::denorm_min();
}

// A k-nearest result set ordered by (squared distance, index): nanoflann's own KNNResultSet keeps
// an arbitrary one of several points tied at the k-th distance (whichever the traversal meets
// first), which would make the lists depend on the tree layout. This one keeps the k smallest pairs
// lexicographically, so the result is a function of the point set alone.
class LexicographicKnnResultSet {
 public:
  using DistanceType = double;
  using IndexType = std::uint32_t;

  LexicographicKnnResultSet(std::size_t capacity, std::pair<double, std::uint32_t>* storage)
      : capacity_(capacity), items_(storage) {}

  std::size_t size() const { return count_; }
  bool full() const { return count_ == capacity_; }

  bool addPoint(double distance2, std::uint32_t index) {
    const std::pair<double, std::uint32_t> item(distance2, index);
    if (full() && !(item < items_[count_ - 1])) return true;
    std::size_t i = full() ? count_ - 1 : count_++;
    while (i > 0 && item < items_[i - 1]) {
      items_[i] = items_[i - 1];
      --i;
    }
    items_[i] = item;
    return true;  // keep searching
  }

  // The tree calls addPoint only for distances strictly below this, and visits a subtree only if
  // its lower bound is at most this, so it must admit the tie distance itself.
  double worstDist() const {
    return full() ? widened(items_[capacity_ - 1].first) : std::numeric_limits<double>::max();
  }

 private:
  std::size_t capacity_;
  std::size_t count_ = 0;
  std::pair<double, std::uint32_t>* items_;
};

void requireFinite(double value, const char* name) {
  if (!std::isfinite(value)) {
    throw std::invalid_argument(std::string("NeighbourSearch: ") + name + " is not finite");
  }
}

}  // namespace

struct NeighbourSearch::Impl {
  PointCloud cloud;
  Tree tree;

  explicit Impl(PointCloud points)
      : cloud(std::move(points)),
        tree(2, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(/*leaf_max_size=*/16)) {}

  // Writes the min(k, n) nearest of (qx, qy) into out, returns their number.
  std::size_t nearest(double qx, double qy, std::size_t k,
                      std::pair<double, std::uint32_t>* scratch, std::int32_t* out) const {
    const std::size_t count = std::min(k, cloud.x.size());
    if (count == 0) return 0;
    LexicographicKnnResultSet result(count, scratch);
    const double query[2] = {qx, qy};
    tree.findNeighbors(result, query, nanoflann::SearchParams());
    for (std::size_t i = 0; i < count; ++i) out[i] = static_cast<std::int32_t>(scratch[i].second);
    return count;
  }
};

NeighbourSearch::NeighbourSearch(std::span<const double> x, std::span<const double> y) {
  if (x.size() != y.size()) {
    throw std::invalid_argument("NeighbourSearch: x has " + std::to_string(x.size()) +
                                " points but y has " + std::to_string(y.size()));
  }
  if (x.size() > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max())) {
    throw std::invalid_argument("NeighbourSearch: too many points for 32-bit indices");
  }
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i])) {
      throw std::invalid_argument("NeighbourSearch: point " + std::to_string(i) +
                                  " has a non-finite coordinate (x or y)");
    }
  }
  PointCloud cloud{std::vector<double>(x.begin(), x.end()),
                   std::vector<double>(y.begin(), y.end())};
  impl_ = new Impl(std::move(cloud));
}

NeighbourSearch::~NeighbourSearch() { delete impl_; }

std::size_t NeighbourSearch::size() const { return impl_->cloud.x.size(); }

std::vector<std::int32_t> NeighbourSearch::nearest(double qx, double qy, int k) const {
  if (k < 1)
    throw std::invalid_argument("NeighbourSearch::nearest: k must be >= 1, got " +
                                std::to_string(k));
  requireFinite(qx, "query x");
  requireFinite(qy, "query y");
  const std::size_t count = std::min(static_cast<std::size_t>(k), size());
  std::vector<std::pair<double, std::uint32_t>> scratch(count);
  std::vector<std::int32_t> result(count);
  impl_->nearest(qx, qy, count, scratch.data(), result.data());
  return result;
}

std::vector<std::int32_t> NeighbourSearch::withinRadius(double qx, double qy, double radius) const {
  requireFinite(qx, "query x");
  requireFinite(qy, "query y");
  if (!(radius >= 0.0) || !std::isfinite(radius)) {
    throw std::invalid_argument(
        "NeighbourSearch::withinRadius: radius must be finite and >= 0, got " +
        std::to_string(radius) + " m");
  }
  std::vector<std::int32_t> result;
  if (size() == 0) return result;
  const double radius2 = radius * radius;  // m^2; nanoflann 1.4 takes the squared radius
  std::vector<std::pair<std::uint32_t, double>> found;
  const double query[2] = {qx, qy};
  // Unsorted search with a widened bound, then the exact test "distance <= radius" and our order.
  impl_->tree.radiusSearch(query, widened(radius2), found,
                           nanoflann::SearchParams(32, 0.0f, false));
  std::vector<std::pair<double, std::uint32_t>> inside;
  inside.reserve(found.size());
  for (const auto& [index, distance2] : found) {
    if (distance2 <= radius2) inside.emplace_back(distance2, index);
  }
  std::sort(inside.begin(), inside.end());
  result.reserve(inside.size());
  for (const auto& item : inside) result.push_back(static_cast<std::int32_t>(item.second));
  return result;
}

NeighbourLists NeighbourSearch::nearestLists(std::span<const double> qx, std::span<const double> qy,
                                             int k, int threads) const {
  if (k < 1) {
    throw std::invalid_argument("NeighbourSearch::nearestLists: k must be >= 1, got " +
                                std::to_string(k));
  }
  if (qx.size() != qy.size()) {
    throw std::invalid_argument("NeighbourSearch::nearestLists: qx has " +
                                std::to_string(qx.size()) + " queries but qy has " +
                                std::to_string(qy.size()));
  }
  for (std::size_t q = 0; q < qx.size(); ++q) {
    if (!std::isfinite(qx[q]) || !std::isfinite(qy[q])) {
      throw std::invalid_argument("NeighbourSearch::nearestLists: query " + std::to_string(q) +
                                  " has a non-finite coordinate (qx or qy)");
    }
  }
  const std::size_t per_query = std::min(static_cast<std::size_t>(k), size());
  const std::size_t queries = qx.size();
  if (queries * per_query > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max())) {
    throw std::invalid_argument(
        "NeighbourSearch::nearestLists: too many list entries for 32-bit offsets");
  }
  NeighbourLists lists;
  lists.offsets.resize(queries + 1);
  for (std::size_t q = 0; q <= queries; ++q)
    lists.offsets[q] = static_cast<std::int32_t>(q * per_query);
  lists.indices.resize(queries * per_query);
  if (per_query == 0) return lists;

  // Every query writes only its own slot of `indices`, and each result is a function of the point
  // set alone (see LexicographicKnnResultSet), so the lists do not depend on the thread count.
  const std::int64_t query_count = static_cast<std::int64_t>(queries);
  const int team = resolvedThreadCount(threads);
#pragma omp parallel num_threads(team)
  {
    std::vector<std::pair<double, std::uint32_t>> scratch(per_query);
#pragma omp for schedule(static)
    for (std::int64_t q = 0; q < query_count; ++q) {
      impl_->nearest(qx[q], qy[q], per_query, scratch.data(), lists.indices.data() + q * per_query);
    }
  }
  return lists;
}

NeighbourLists symmetricPairs(const NeighbourLists& lists, std::size_t ice_count) {
  std::vector<std::vector<std::int32_t>> rows(ice_count);
  for (std::size_t i = 0; i < ice_count && i < lists.queryCount(); ++i) {
    for (const std::int32_t k : lists.of(i)) {
      const auto j = static_cast<std::size_t>(k);
      if (j >= ice_count || j == i) continue;
      rows[i].push_back(k);
      rows[j].push_back(static_cast<std::int32_t>(i));
    }
  }
  NeighbourLists pairs;
  pairs.offsets.reserve(ice_count + 1);
  pairs.offsets.push_back(0);
  for (auto& row : rows) {
    std::sort(row.begin(), row.end());
    row.erase(std::unique(row.begin(), row.end()), row.end());
    pairs.indices.insert(pairs.indices.end(), row.begin(), row.end());
    pairs.offsets.push_back(static_cast<std::int32_t>(pairs.indices.size()));
  }
  return pairs;
}

}  // namespace seaice
