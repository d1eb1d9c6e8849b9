#include "seaice/model/engine/interval_velocity.h"

#include <stdexcept>
#include <string>

namespace seaice {

void IntervalVelocityTracker::observe(double time, const IceCells& cells) {
  for (std::size_t i = 0; i < cells.size(); ++i)
    anchors_.try_emplace(cells.id[i], Anchor{cells.x[i], cells.y[i], time});
}

void IntervalVelocityTracker::record(double time, const IceCells& cells,
                                     std::vector<double>& u_mean, std::vector<double>& v_mean,
                                     std::vector<double>& period) {
  observe(time, cells);
  const std::size_t n = cells.size();
  u_mean.assign(n, kMissing);
  v_mean.assign(n, kMissing);
  period.assign(n, kMissing);
  next_.clear();
  next_.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Anchor& a = anchors_.at(cells.id[i]);
    const double dt = time - a.time;
    if (dt > 0.0) {
      u_mean[i] = (cells.x[i] - a.x) / dt;
      v_mean[i] = (cells.y[i] - a.y) / dt;
      period[i] = dt;
    }
    next_.emplace(cells.id[i], Anchor{cells.x[i], cells.y[i], time});
  }
  anchors_.swap(next_);  // cells that are gone are forgotten (ids are never reused)
}

IntervalAnchors IntervalVelocityTracker::anchors(const IceCells& cells) const {
  IntervalAnchors out;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const auto it = anchors_.find(cells.id[i]);
    if (it == anchors_.end()) continue;  // not observed yet: anchored when it is
    out.id.push_back(it->first);
    out.x.push_back(it->second.x);
    out.y.push_back(it->second.y);
    out.time.push_back(it->second.time);
  }
  return out;
}

void IntervalVelocityTracker::restore(const IntervalAnchors& anchors) {
  const std::size_t n = anchors.id.size();
  if (anchors.x.size() != n || anchors.y.size() != n || anchors.time.size() != n)
    throw std::invalid_argument("interval anchors: id, x, y and time differ in length");
  anchors_.clear();
  anchors_.reserve(n);
  for (std::size_t k = 0; k < n; ++k)
    if (!anchors_.emplace(anchors.id[k], Anchor{anchors.x[k], anchors.y[k], anchors.time[k]})
             .second)
      throw std::invalid_argument("interval anchors: cell id " + std::to_string(anchors.id[k]) +
                                  " appears twice");
}

}  // namespace seaice
