#pragma once
// Buoy-validation statistics (definitions, formulas and sign conventions in
// docs/validation-methods.md). Velocities are written as complex numbers w = u + i v (m/s) in the
// model plane; b is the buoy, m the model (or a baseline).
//
//  mean speeds           <|b|>, <|m|>
//  speed bias fraction   (<|m|> - <|b|>) / <|b|>
//  angle bias, three ways, each positive counter-clockwise (model turned left of the buoy):
//   unweighted           mean of arg(m / b) in (-180, 180] deg over pairs with both speeds at
//                        least angle_min_speed (the paper's "mean angle bias", Tables 2-3)
//   buoy-speed weighted  sum |b| arg(m / b) / sum |b| over the same pairs
//   vector (complex)     arg(sum conj(b) m) over all pairs: the phase of the uncentred complex
//                        vector correlation, in which each pair counts with |b| |m|
//  RMS vector difference sqrt(<|m - b|^2>)
//  vector correlation    Kundu (1976) complex correlation magnitude
//                        |sum (b - <b>) conj(m - <m>)| / sqrt(sum |b - <b>|^2 sum |m - <m>|^2)
//  median binned R^2     Thomas (1999): pairs binned by 160 km plane squares and calendar month;
//                        per bin with >= 10 pairs a complex least-squares fit b = a + c m, and
//                        R^2 = 1 - sum |b - a - c m|^2 / sum |b - <b>|^2 (= the squared complex
//                        correlation within the bin); the median over bins.
#include <complex>
#include <map>
#include <string>
#include <vector>

namespace seaice {

struct VelocityPair {
  std::string id;
  double time = 0.0;                       // s since epoch
  long day = 0;                            // days since epoch
  double x = 0.0, y = 0.0;                 // m, model plane
  double longitude = 0.0, latitude = 0.0;  // degrees
  double buoy_u = 0.0, buoy_v = 0.0;       // m/s, plane components
  double model_u = 0.0, model_v = 0.0;     // m/s, plane components
};

struct SkillSettings {
  double bin_size = 160e3;         // m, side of the square bins
  int min_bin_count = 10;          // pairs a bin needs to enter the median R^2
  double angle_min_speed = 0.005;  // m/s, both speeds at least this for a pair's angle
  bool IsValid(std::string* error) const;
};

struct SkillMetrics {
  long n_observations = 0;
  double mean_buoy_speed = 0.0;      // m/s
  double mean_model_speed = 0.0;     // m/s
  double speed_bias_fraction = 0.0;  // 1
  double angle_bias_deg = 0.0;       // degrees, unweighted; NaN when no pair has a defined angle
  double angle_bias_speed_weighted_deg = 0.0;  // degrees, weighted by buoy speed; NaN as above
  double angle_bias_vector_deg = 0.0;          // degrees, arg(sum conj(b) m); NaN when the sum is 0
  long n_angles = 0;
  double rms_vector_difference = 0.0;  // m/s
  double vector_correlation = 0.0;     // 1, NaN when either series is constant
  double median_binned_r2 = 0.0;       // 1, NaN when no bin qualifies
  long n_bins = 0;
};

struct BinKey {
  long ix = 0, iy = 0;  // floor(x / bin_size), floor(y / bin_size)
  int year = 0, month = 0;
  auto operator<=>(const BinKey&) const = default;
};
BinKey binOf(const VelocityPair& pair, double bin_size /* m */);

struct ComplexFit {
  std::complex<double> intercept;  // m/s
  std::complex<double> slope;      // 1
  double r2 = 0.0;                 // 1
};
// Least-squares fit response = intercept + slope * predictor over complex numbers (intercept
// fixed at 0 when with_intercept is false; R^2 then uses the uncentred sum of squares). A
// constant predictor gives slope 0 and R^2 0.
ComplexFit complexLinearFit(const std::vector<std::complex<double>>& predictor,
                            const std::vector<std::complex<double>>& response, bool with_intercept);

double vectorCorrelation(const std::vector<std::complex<double>>& buoy,
                         const std::vector<std::complex<double>>& model);

SkillMetrics computeSkill(const std::vector<VelocityPair>& pairs, const SkillSettings& settings);

// Per-bin RMS vector difference and counts for the report's map (bins of any count).
struct BinSummary {
  BinKey key;
  long count = 0;
  double x_centre = 0.0, y_centre = 0.0;  // m
  double rms_vector_difference = 0.0;     // m/s
  double r2 = 0.0;                        // NaN below min_bin_count
};
std::vector<BinSummary> binSummaries(const std::vector<VelocityPair>& pairs,
                                     const SkillSettings& settings);

// Linear geostrophic-wind model (Thorndike and Colony 1982; Thomas 1999): in each bin, buoy =
// c * wind with c complex by least squares (no intercept). `wind_pairs` carry the wind at the buoy
// in model_u/v; the result carries c * wind there. Bins with fewer than min_bin_count pairs use
// the coefficient fitted over their calendar month, and failing that over all pairs.
std::vector<VelocityPair> linearGeostrophicModel(const std::vector<VelocityPair>& wind_pairs,
                                                 const SkillSettings& settings);

// Breakdowns: by calendar month ("2024-03"), by season (DJF, MAM, JJA, SON, labelled with the
// year of the season's last month), and by a coarse Arctic sector (see regionOf).
std::map<std::string, SkillMetrics> skillByMonth(const std::vector<VelocityPair>& pairs,
                                                 const SkillSettings& settings);
std::map<std::string, SkillMetrics> skillBySeason(const std::vector<VelocityPair>& pairs,
                                                  const SkillSettings& settings);
std::map<std::string, SkillMetrics> skillByRegion(const std::vector<VelocityPair>& pairs,
                                                  const SkillSettings& settings);
// Sectors by latitude and longitude: "central_arctic" (lat >= 84 N), and south of that by
// longitude: "beaufort_chukchi" [-180, -100), "canadian_greenland" [-100, -10),
// "fram_barents" [-10, 60), "kara_laptev" [60, 140), "east_siberian" [140, 180).
std::string regionOf(double lon_deg, double lat_deg);

}  // namespace seaice
