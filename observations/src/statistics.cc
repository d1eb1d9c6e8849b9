#include "seaice/observations/statistics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "seaice/observations/time.h"

namespace seaice {

namespace {
using Complex = std::complex<double>;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Squared spread, relative to the mean square, below which a series is constant to rounding.
constexpr double kConstantSpread = 1e-20;

Complex buoyOf(const VelocityPair& p) { return {p.buoy_u, p.buoy_v}; }
Complex modelOf(const VelocityPair& p) { return {p.model_u, p.model_v}; }

double median(std::vector<double> values) {
  if (values.empty()) return kNaN;
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}
}  // namespace

bool SkillSettings::IsValid(std::string* error) const {
  auto fail = [error](const char* message) {
    if (error) *error = message;
    return false;
  };
  if (!(bin_size > 0.0)) return fail("skill.bin_size must be > 0 m");
  if (min_bin_count < 2) return fail("skill.min_bin_count must be >= 2");
  if (!(angle_min_speed >= 0.0)) return fail("skill.angle_min_speed must be >= 0 m/s");
  return true;
}

BinKey binOf(const VelocityPair& p, double bin_size) {
  const CivilTime c = civilFromUnix(p.time);
  return {static_cast<long>(std::floor(p.x / bin_size)),
          static_cast<long>(std::floor(p.y / bin_size)), c.year, c.month};
}

ComplexFit complexLinearFit(const std::vector<Complex>& m, const std::vector<Complex>& b,
                            bool with_intercept) {
  ComplexFit fit;
  const std::size_t n = std::min(m.size(), b.size());
  if (n == 0) {
    fit.r2 = kNaN;
    return fit;
  }
  Complex m_mean = 0.0, b_mean = 0.0;
  if (with_intercept) {
    for (std::size_t i = 0; i < n; ++i) {
      m_mean += m[i];
      b_mean += b[i];
    }
    m_mean /= static_cast<double>(n);
    b_mean /= static_cast<double>(n);
  }
  Complex cross = 0.0;
  double mm = 0.0, bb = 0.0, m_square = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const Complex dm = m[i] - m_mean, db = b[i] - b_mean;
    cross += std::conj(dm) * db;
    mm += std::norm(dm);
    bb += std::norm(db);
    m_square += std::norm(m[i]);
  }
  // A predictor constant to rounding (spread below 1e-10 of its size) counts as constant.
  if (mm <= kConstantSpread * m_square) mm = 0.0;
  fit.slope = mm > 0.0 ? cross / mm : Complex(0.0);
  fit.intercept = b_mean - fit.slope * m_mean;
  double sse = 0.0;
  for (std::size_t i = 0; i < n; ++i) sse += std::norm(b[i] - fit.intercept - fit.slope * m[i]);
  fit.r2 = bb > 0.0 ? 1.0 - sse / bb : (sse == 0.0 ? 1.0 : 0.0);
  if (mm == 0.0) fit.r2 = 0.0;
  return fit;
}

double vectorCorrelation(const std::vector<Complex>& b, const std::vector<Complex>& m) {
  const std::size_t n = std::min(m.size(), b.size());
  if (n < 2) return kNaN;
  Complex b_mean = 0.0, m_mean = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    b_mean += b[i];
    m_mean += m[i];
  }
  b_mean /= static_cast<double>(n);
  m_mean /= static_cast<double>(n);
  Complex cross = 0.0;
  double bb = 0.0, mm = 0.0, b_square = 0.0, m_square = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    cross += (b[i] - b_mean) * std::conj(m[i] - m_mean);
    bb += std::norm(b[i] - b_mean);
    mm += std::norm(m[i] - m_mean);
    b_square += std::norm(b[i]);
    m_square += std::norm(m[i]);
  }
  if (bb <= kConstantSpread * b_square || mm <= kConstantSpread * m_square) return kNaN;
  return std::abs(cross) / std::sqrt(bb * mm);
}

SkillMetrics computeSkill(const std::vector<VelocityPair>& pairs, const SkillSettings& settings) {
  SkillMetrics s;
  s.n_observations = static_cast<long>(pairs.size());
  if (pairs.empty()) {
    s.mean_buoy_speed = s.mean_model_speed = s.speed_bias_fraction = s.angle_bias_deg = kNaN;
    s.angle_bias_speed_weighted_deg = s.angle_bias_vector_deg = kNaN;
    s.rms_vector_difference = s.vector_correlation = s.median_binned_r2 = kNaN;
    return s;
  }
  std::vector<Complex> b, m;
  double sum_b = 0.0, sum_m = 0.0, sum_d2 = 0.0, sum_angle = 0.0;
  double sum_weighted_angle = 0.0, sum_angle_weight = 0.0;
  Complex cross = 0.0;  // sum conj(b) m
  for (const auto& p : pairs) {
    b.push_back(buoyOf(p));
    m.push_back(modelOf(p));
    const double sb = std::abs(b.back()), sm = std::abs(m.back());
    sum_b += sb;
    sum_m += sm;
    sum_d2 += std::norm(m.back() - b.back());
    if (sb >= settings.angle_min_speed && sm >= settings.angle_min_speed && sb > 0.0 && sm > 0.0) {
      const double angle = std::arg(m.back() / b.back());  // (-pi, pi], counter-clockwise +
      sum_angle += angle;
      sum_weighted_angle += sb * angle;
      sum_angle_weight += sb;
      ++s.n_angles;
    }
    cross += std::conj(b.back()) * m.back();
  }
  const double n = static_cast<double>(pairs.size());
  s.mean_buoy_speed = sum_b / n;
  s.mean_model_speed = sum_m / n;
  s.speed_bias_fraction = sum_b > 0.0 ? (sum_m - sum_b) / sum_b : kNaN;
  constexpr double kDegrees = 180.0 / std::numbers::pi;
  s.angle_bias_deg = s.n_angles ? sum_angle / s.n_angles * kDegrees : kNaN;
  s.angle_bias_speed_weighted_deg =
      sum_angle_weight > 0.0 ? sum_weighted_angle / sum_angle_weight * kDegrees : kNaN;
  s.angle_bias_vector_deg = std::abs(cross) > 0.0 ? std::arg(cross) * kDegrees : kNaN;
  s.rms_vector_difference = std::sqrt(sum_d2 / n);
  s.vector_correlation = vectorCorrelation(b, m);

  std::map<BinKey, std::pair<std::vector<Complex>, std::vector<Complex>>> bins;
  for (const auto& p : pairs) {
    auto& bin = bins[binOf(p, settings.bin_size)];
    bin.first.push_back(modelOf(p));
    bin.second.push_back(buoyOf(p));
  }
  std::vector<double> r2;
  for (const auto& [key, bin] : bins) {
    if (static_cast<int>(bin.first.size()) < settings.min_bin_count) continue;
    r2.push_back(complexLinearFit(bin.first, bin.second, true).r2);
  }
  s.n_bins = static_cast<long>(r2.size());
  s.median_binned_r2 = median(r2);
  return s;
}

std::vector<BinSummary> binSummaries(const std::vector<VelocityPair>& pairs,
                                     const SkillSettings& settings) {
  std::map<BinKey, std::vector<const VelocityPair*>> bins;
  for (const auto& p : pairs) bins[binOf(p, settings.bin_size)].push_back(&p);
  std::vector<BinSummary> out;
  for (const auto& [key, members] : bins) {
    BinSummary s;
    s.key = key;
    s.count = static_cast<long>(members.size());
    s.x_centre = (key.ix + 0.5) * settings.bin_size;
    s.y_centre = (key.iy + 0.5) * settings.bin_size;
    double d2 = 0.0;
    std::vector<Complex> b, m;
    for (const auto* p : members) {
      d2 += std::norm(modelOf(*p) - buoyOf(*p));
      b.push_back(buoyOf(*p));
      m.push_back(modelOf(*p));
    }
    s.rms_vector_difference = std::sqrt(d2 / s.count);
    s.r2 = s.count >= settings.min_bin_count ? complexLinearFit(m, b, true).r2 : kNaN;
    out.push_back(s);
  }
  return out;
}

std::vector<VelocityPair> linearGeostrophicModel(const std::vector<VelocityPair>& wind_pairs,
                                                 const SkillSettings& settings) {
  std::map<BinKey, std::pair<std::vector<Complex>, std::vector<Complex>>> bins;
  std::map<std::pair<int, int>, std::pair<std::vector<Complex>, std::vector<Complex>>> months;
  std::vector<Complex> all_wind, all_buoy;
  for (const auto& p : wind_pairs) {
    const BinKey key = binOf(p, settings.bin_size);
    bins[key].first.push_back(modelOf(p));
    bins[key].second.push_back(buoyOf(p));
    months[{key.year, key.month}].first.push_back(modelOf(p));
    months[{key.year, key.month}].second.push_back(buoyOf(p));
    all_wind.push_back(modelOf(p));
    all_buoy.push_back(buoyOf(p));
  }
  const Complex global = complexLinearFit(all_wind, all_buoy, false).slope;
  std::map<BinKey, Complex> coefficient;
  std::map<std::pair<int, int>, Complex> month_coefficient;
  for (const auto& [key, month] : months) {
    month_coefficient[key] = static_cast<int>(month.first.size()) >= settings.min_bin_count
                                 ? complexLinearFit(month.first, month.second, false).slope
                                 : global;
  }
  for (const auto& [key, bin] : bins) {
    coefficient[key] = static_cast<int>(bin.first.size()) >= settings.min_bin_count
                           ? complexLinearFit(bin.first, bin.second, false).slope
                           : month_coefficient[{key.year, key.month}];
  }
  std::vector<VelocityPair> out = wind_pairs;
  for (auto& p : out) {
    const Complex predicted = coefficient[binOf(p, settings.bin_size)] * modelOf(p);
    p.model_u = predicted.real();
    p.model_v = predicted.imag();
  }
  return out;
}

namespace {
template <typename KeyOf>
std::map<std::string, SkillMetrics> skillBy(const std::vector<VelocityPair>& pairs,
                                            const SkillSettings& settings, KeyOf key_of) {
  std::map<std::string, std::vector<VelocityPair>> groups;
  for (const auto& p : pairs) groups[key_of(p)].push_back(p);
  std::map<std::string, SkillMetrics> out;
  for (const auto& [key, group] : groups) out[key] = computeSkill(group, settings);
  return out;
}
}  // namespace

std::map<std::string, SkillMetrics> skillByMonth(const std::vector<VelocityPair>& pairs,
                                                 const SkillSettings& settings) {
  return skillBy(pairs, settings,
                 [](const VelocityPair& p) { return formatIsoDate(p.time).substr(0, 7); });
}

std::map<std::string, SkillMetrics> skillBySeason(const std::vector<VelocityPair>& pairs,
                                                  const SkillSettings& settings) {
  return skillBy(pairs, settings, [](const VelocityPair& p) {
    const CivilTime c = civilFromUnix(p.time);
    static const char* names[] = {"DJF", "DJF", "MAM", "MAM", "MAM", "JJA",
                                  "JJA", "JJA", "SON", "SON", "SON", "DJF"};
    const int year = c.month == 12 ? c.year + 1 : c.year;
    return std::to_string(year) + "-" + names[c.month - 1];
  });
}

std::string regionOf(double lon, double lat) {
  if (lat >= 84.0) return "central_arctic";
  if (lon < -100.0) return "beaufort_chukchi";
  if (lon < -10.0) return "canadian_greenland";
  if (lon < 60.0) return "fram_barents";
  if (lon < 140.0) return "kara_laptev";
  return "east_siberian";
}

std::map<std::string, SkillMetrics> skillByRegion(const std::vector<VelocityPair>& pairs,
                                                  const SkillSettings& settings) {
  return skillBy(pairs, settings,
                 [](const VelocityPair& p) { return regionOf(p.longitude, p.latitude); });
}

}  // namespace seaice
