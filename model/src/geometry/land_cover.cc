#include "seaice/model/geometry/land_cover.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace seaice {
namespace {

// Keeps the part of a convex polygon where coordinate `axis` (0: x, 1: y) is >= value (`upper`
// false) or <= value (`upper` true): one Sutherland-Hodgman pass against an axis-parallel line.
void clipAxis(std::vector<Point2>& polygon, int axis, double value, bool upper,
              std::vector<Point2>& scratch) {
  struct Side {
    int axis;
    double line;  // m
    bool upper;
    double value(const Point2& p) const { return upper ? line - p[axis] : p[axis] - line; }
    Point2 crossing(const Point2& p, const Point2& q, double, double) const {
      const double t = (line - p[axis]) / (q[axis] - p[axis]);
      Point2 point = p + t * (q - p);
      point[axis] = line;  // exactly on the line
      return point;
    }
  };
  clipToHalfPlane(polygon, Side{axis, value, upper}, scratch);
}

double absoluteArea(const std::vector<Point2>& polygon) { return std::abs(signedArea(polygon)); }

// The x-interval of a convex polygon on the line at height y; false when the line misses it.
bool spanAt(const std::vector<Point2>& polygon, double y, double& lo, double& hi) {
  lo = std::numeric_limits<double>::infinity();
  hi = -lo;
  const std::size_t n = polygon.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Point2& p = polygon[i];
    const Point2& q = polygon[(i + 1) % n];
    if ((p.y() - y) * (q.y() - y) > 0.0) continue;  // edge wholly above or below
    if (p.y() == q.y()) {
      lo = std::min({lo, p.x(), q.x()});
      hi = std::max({hi, p.x(), q.x()});
    } else {
      const double x = p.x() + (y - p.y()) * (q.x() - p.x()) / (q.y() - p.y());
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
  }
  return lo <= hi;
}

}  // namespace

LandCover::LandCover(const std::function<bool(const Point2&)>& is_land,
                     const Eigen::AlignedBox2d& bounds, double resolution, int boundary_samples)
    : bounds_(bounds), resolution_(resolution) {
  if (bounds.isEmpty() || !(bounds.volume() > 0.0)) {
    throw std::invalid_argument("LandCover: the raster bounds are empty");
  }
  if (!(resolution > 0.0) || !std::isfinite(resolution)) {
    throw std::invalid_argument("LandCover: resolution " + std::to_string(resolution) +
                                " m is not positive and finite");
  }
  if (boundary_samples < 1) throw std::invalid_argument("LandCover: boundary_samples must be >= 1");
  const Eigen::Vector2d size = bounds.sizes() / resolution;
  if (size.x() * size.y() > 1.0e8) {
    throw std::invalid_argument("LandCover: more than 1e8 pixels at resolution " +
                                std::to_string(resolution) + " m");
  }
  columns_ = std::max(1L, static_cast<long>(std::ceil(size.x())));
  rows_ = std::max(1L, static_cast<long>(std::ceil(size.y())));
  const double x0 = bounds.min().x(), y0 = bounds.min().y();
  const std::size_t pixels = static_cast<std::size_t>(columns_ * rows_);
  std::vector<unsigned char> centre(pixels);
  for (long j = 0; j < rows_; ++j) {
    for (long i = 0; i < columns_; ++i) {
      const Point2 p(x0 + (i + 0.5) * resolution, y0 + (j + 0.5) * resolution);
      centre[static_cast<std::size_t>(j * columns_ + i)] = is_land(p) ? 1 : 0;
    }
  }
  fraction_.assign(pixels, 0.0f);
  const double inverse_samples = 1.0 / (boundary_samples * boundary_samples);
  for (long j = 0; j < rows_; ++j) {
    for (long i = 0; i < columns_; ++i) {
      const unsigned char c = centre[static_cast<std::size_t>(j * columns_ + i)];
      bool uniform = true;
      for (long dj = -1; dj <= 1 && uniform; ++dj) {
        for (long di = -1; di <= 1; ++di) {
          const long jj = j + dj, ii = i + di;
          if (jj < 0 || jj >= rows_ || ii < 0 || ii >= columns_) continue;
          if (centre[static_cast<std::size_t>(jj * columns_ + ii)] != c) {
            uniform = false;
            break;
          }
        }
      }
      double f = c;
      if (!uniform) {
        int land = 0;
        for (int b = 0; b < boundary_samples; ++b) {
          for (int a = 0; a < boundary_samples; ++a) {
            const Point2 p(x0 + (i + (a + 0.5) / boundary_samples) * resolution,
                           y0 + (j + (b + 0.5) / boundary_samples) * resolution);
            land += is_land(p) ? 1 : 0;
          }
        }
        f = land * inverse_samples;
      }
      fraction_[static_cast<std::size_t>(j * columns_ + i)] = static_cast<float>(f);
      if (f > 0.0) ++land_pixels_;
    }
  }
  row_prefix_.assign(static_cast<std::size_t>(rows_ * (columns_ + 1)), 0.0);
  for (long j = 0; j < rows_; ++j) {
    double* prefix = &row_prefix_[static_cast<std::size_t>(j * (columns_ + 1))];
    for (long i = 0; i < columns_; ++i) prefix[i + 1] = prefix[i] + fraction(i, j);
  }
  const long stride = columns_ + 1;
  land_count_.assign(static_cast<std::size_t>((rows_ + 1) * stride), 0);
  for (long j = 0; j < rows_; ++j) {
    for (long i = 0; i < columns_; ++i) {
      const auto at = [&](long jj, long ii) -> std::int32_t& {
        return land_count_[static_cast<std::size_t>(jj * stride + ii)];
      };
      at(j + 1, i + 1) = at(j, i + 1) + at(j + 1, i) - at(j, i) + (fraction(i, j) > 0.0f ? 1 : 0);
    }
  }
}

double LandCover::totalLandArea() const {
  double sum = 0.0;
  for (long j = 0; j < rows_; ++j) {
    sum += row_prefix_[static_cast<std::size_t>(j * (columns_ + 1) + columns_)];
  }
  return sum * resolution_ * resolution_;
}

double LandCover::landFractionAt(const Point2& p) const {
  if (land_pixels_ == 0) return 0.0;
  const double column = std::floor((p.x() - bounds_.min().x()) / resolution_);
  const double row = std::floor((p.y() - bounds_.min().y()) / resolution_);
  if (!(column >= 0.0 && row >= 0.0 && column < static_cast<double>(columns_) &&
        row < static_cast<double>(rows_))) {
    return 0.0;
  }
  return fraction(static_cast<long>(column), static_cast<long>(row));
}

double LandCover::landAreaIn(const std::vector<Point2>& convex_polygon) const {
  if (land_pixels_ == 0 || convex_polygon.size() < 3) return 0.0;
  Eigen::AlignedBox2d box;
  for (const Point2& p : convex_polygon) box.extend(p);
  const double x0 = bounds_.min().x(), y0 = bounds_.min().y(), r = resolution_;
  const long row_first = std::max(0L, static_cast<long>(std::floor((box.min().y() - y0) / r)));
  const long row_last =
      std::min(rows_ - 1, static_cast<long>(std::floor((box.max().y() - y0) / r)));
  const long column_first = std::max(0L, static_cast<long>(std::floor((box.min().x() - x0) / r)));
  const long column_last =
      std::min(columns_ - 1, static_cast<long>(std::floor((box.max().x() - x0) / r)));
  if (row_first > row_last || column_first > column_last) return 0.0;
  {
    const long stride = columns_ + 1;
    auto count = [&](long jj, long ii) {
      return land_count_[static_cast<std::size_t>(jj * stride + ii)];
    };
    const std::int32_t in_box = count(row_last + 1, column_last + 1) -
                                count(row_first, column_last + 1) -
                                count(row_last + 1, column_first) + count(row_first, column_first);
    if (in_box == 0) return 0.0;  // no land pixel under the polygon's bounding box
  }

  double land = 0.0;  // in pixel areas (fraction-weighted count)
  std::vector<Point2> piece, column_piece, scratch;
  for (long j = row_first; j <= row_last; ++j) {
    const double bottom = y0 + j * r, top = bottom + r;  // m
    // Columns wholly inside the polygon over the whole row: for a convex polygon the left edge
    // x_L(y) is convex and the right edge x_R(y) concave, so their extremes over the row are at
    // its bottom and top.
    long full_first = 1, full_last = 0;  // empty
    double lo_b, hi_b, lo_t, hi_t;
    if (box.min().y() <= bottom && box.max().y() >= top &&
        spanAt(convex_polygon, bottom, lo_b, hi_b) && spanAt(convex_polygon, top, lo_t, hi_t)) {
      const double lo = std::max(lo_b, lo_t), hi = std::min(hi_b, hi_t);
      full_first = std::max(column_first, static_cast<long>(std::ceil((lo - x0) / r)));
      full_last = std::min(column_last, static_cast<long>(std::floor((hi - x0) / r)) - 1);
    }
    const double* prefix = &row_prefix_[static_cast<std::size_t>(j * (columns_ + 1))];
    if (full_first <= full_last) land += prefix[full_last + 1] - prefix[full_first];

    // The others: the polygon's part in this row, clipped to each pixel.
    bool row_has_partial_land = false;
    for (long i = column_first; i <= column_last; ++i) {
      if (i >= full_first && i <= full_last) continue;
      if (fraction(i, j) > 0.0f) {
        row_has_partial_land = true;
        break;
      }
    }
    if (!row_has_partial_land) continue;
    piece = convex_polygon;
    clipAxis(piece, 1, bottom, false, scratch);
    clipAxis(piece, 1, top, true, scratch);
    if (piece.size() < 3) continue;
    for (long i = column_first; i <= column_last; ++i) {
      if (i >= full_first && i <= full_last) continue;
      const float f = fraction(i, j);
      if (f <= 0.0f) continue;
      const double left = x0 + i * r;
      column_piece = piece;
      clipAxis(column_piece, 0, left, false, scratch);
      clipAxis(column_piece, 0, left + r, true, scratch);
      land += f * absoluteArea(column_piece) / (r * r);
    }
  }
  return land * r * r;
}

}  // namespace seaice
