#include "seaice/model/core/cell_state.h"

namespace seaice {

void IceCells::resize(std::size_t n) {
  id.resize(n);
  x.resize(n);
  y.resize(n);
  u.resize(n);
  v.resize(n);
  area.resize(n);
  ice_volume.resize(n);
  ice_area.resize(n);
  snow_volume.resize(n);
  tracer.resize(n);
}

void IceCells::push_back(std::int64_t cell_id, double px, double py, double pu, double pv,
                         double cell_area, double volume, double covered_area, double snow,
                         std::int32_t tracer_id) {
  id.push_back(cell_id);
  x.push_back(px);
  y.push_back(py);
  u.push_back(pu);
  v.push_back(pv);
  area.push_back(cell_area);
  ice_volume.push_back(volume);
  ice_area.push_back(covered_area);
  snow_volume.push_back(snow);
  tracer.push_back(tracer_id);
}

namespace {
template <typename T>
void compact(std::vector<T>& values, const std::vector<char>& remove) {
  std::size_t out = 0;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!remove[i]) values[out++] = values[i];
  }
  values.resize(out);
}
}  // namespace

void IceCells::eraseIf(const std::vector<char>& remove) {
  compact(id, remove);
  compact(x, remove);
  compact(y, remove);
  compact(u, remove);
  compact(v, remove);
  compact(area, remove);
  compact(ice_volume, remove);
  compact(ice_area, remove);
  compact(snow_volume, remove);
  compact(tracer, remove);
}

void IceCells::erase(std::size_t i) {
  std::vector<char> remove(size(), 0);
  remove[i] = 1;
  eraseIf(remove);
}

}  // namespace seaice
