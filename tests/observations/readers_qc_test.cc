// Readers (IABP CSV, generic CSV, CF trajectory NetCDF) and the quality-control counts on crafted
// files carrying each known defect.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "seaice/observations/qc.h"
#include "seaice/observations/time.h"
#include "seaice/observations/trajectory.h"

namespace seaice {
namespace {

const char* kIabpHeader =
    "BuoyID,Year,Hour,Min,DOY,POS_DOY,Lat,Lon,BP,Ts,Ta,iIceC,iBP,iTs,iTa_2m,iWindE_0Layer,iWindN_"
    "0Layer\n";

std::string iabpRow(double doy, double lat, double lon, double bp = 1013.0) {
  std::ostringstream row;
  row.precision(10);
  row << "900001,2024,0,0," << doy << ',' << doy << ',' << lat << ',' << lon << ',' << bp
      << ",-999.0,-20.0,0.99,1012.5,-20.1,-20.2,3.0,-4.0\n";
  return row.str();
}

// 48 hourly records of a buoy drifting north at 0.003 deg/h (~93 mm/s), plus one of each defect.
std::string craftedIabp() {
  std::string csv = kIabpHeader;
  auto doy = [](int hour) { return 1.0 + hour / 24.0; };
  auto lat = [](int hour) { return 84.0 + 0.003 * hour; };
  for (int h = 0; h < 48; ++h) {
    csv += iabpRow(doy(h), lat(h), 370.0);                           // 370 E = 10 E
    if (h == 5) csv += iabpRow(doy(h) + 0.5 / 24, 119.715, 370.0);   // latitude sentinel
    if (h == 6) csv += iabpRow(doy(h) + 0.5 / 24, 119.715, -999.0);  // sentinel, lon missing too
    if (h == 9) csv += iabpRow(doy(h) + 0.5 / 24, -999.0, 10.0);     // missing latitude
    if (h == 12) csv += iabpRow(doy(h), lat(h) + 0.0001, 10.0);      // repeated time
    if (h == 15) csv += iabpRow(doy(h - 3), lat(h - 3), 10.0);       // time going backwards
    if (h == 20) csv += iabpRow(doy(h) + 0.5 / 24, lat(h) + 0.5, 10.0);  // 55 km jump in 30 min
    if (h == 30) csv += iabpRow(doy(h) + 0.5 / 24, 72.0, -40.0);         // Greenland ice sheet
    if (h == 33) csv += "900001,2024,garbage\n";                         // unparsable
  }
  return csv;
}

TEST(IabpReader, ParsesColumnsUnitsAndTime) {
  std::istringstream in(std::string(kIabpHeader) + iabpRow(32.5, 85.25, 250.0, 1000.0) +
                        iabpRow(33.0, 85.30, 250.0, -999));
  std::vector<ReadIssue> issues;
  const Trajectory t = parseIabpCsv(in, "x.csv", &issues);
  EXPECT_TRUE(issues.empty());
  EXPECT_EQ(t.id, "900001");
  ASSERT_EQ(t.size(), 2u);
  EXPECT_DOUBLE_EQ(t.time[0], unixTime({2024, 2, 1, 12}));  // DOY 32.5 = Feb 1 12:00
  EXPECT_DOUBLE_EQ(t.latitude[0], 85.25);
  EXPECT_DOUBLE_EQ(t.longitude[0], -110.0);   // 250 E
  EXPECT_DOUBLE_EQ(t.pressure[0], 100000.0);  // Pa
  EXPECT_TRUE(std::isnan(t.pressure[1]));
  EXPECT_DOUBLE_EQ(t.wind_east[0], 3.0);
  EXPECT_DOUBLE_EQ(t.wind_north[0], -4.0);
  EXPECT_EQ(t.source_line[1], 3);
}

// A record that stops before the header's last column is skipped and reported, whichever column
// that is. With iIceC last, the reader used to read past the end of the record (found by
// fuzz_csv_reader; docs/fuzzing.md).
TEST(IabpReader, ARecordShorterThanTheHeaderIsSkippedAndReported) {
  std::istringstream in(
      "BuoyID,Year,DOY,Lat,Lon,BP,iIceC\n"
      "900001,2024,1.0,85.0,10.0,1013.0,0.98\n"
      "900001,2024,1.5,85.1,10.0,1013.0\n"
      "900001,2024,2.0,85.2,10.0,1013.0,0.97\n");
  std::vector<ReadIssue> issues;
  const Trajectory t = parseIabpCsv(in, "short.csv", &issues);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_DOUBLE_EQ(t.ice_concentration[0], 0.98);
  EXPECT_DOUBLE_EQ(t.ice_concentration[1], 0.97);
  EXPECT_EQ(t.source_line[1], 4);
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_EQ(issues[0].line, 3);
  EXPECT_NE(issues[0].message.find("expected at least 7 fields, found 6"), std::string::npos)
      << issues[0].message;
}

TEST(IabpReader, MissingColumnThrowsNamingFileAndColumn) {
  std::istringstream in("BuoyID,Year,DOY,Lat\n1,2024,1.0,80\n");
  try {
    parseIabpCsv(in, "broken.csv", nullptr);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("broken.csv"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("Lon"), std::string::npos);
  }
}

TEST(Qc, CountsEachKnownDefectOnACraftedFile) {
  std::istringstream in(craftedIabp());
  std::vector<ReadIssue> issues;
  Trajectory t = parseIabpCsv(in, "crafted.csv", &issues);
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_EQ(issues[0].file, "crafted.csv");
  EXPECT_EQ(issues[0].line, 1 + 34 + 7 + 1);  // header, 34 good and 7 defect rows, then it
  EXPECT_EQ(t.size(), 48u + 7u);

  QcSettings settings;
  settings.land_mask_path = LandMask::kDefaultPath;
  if (!std::filesystem::exists(settings.land_mask_path)) GTEST_SKIP() << "no GSHHG shapefile";
  const LandMask land(settings.land_mask_path);
  const QcCounts c = qualityControl(t, settings, &land);
  EXPECT_EQ(c.input, 55);
  EXPECT_EQ(c.sentinel, 2);
  EXPECT_EQ(c.missing, 1);
  EXPECT_EQ(c.duplicate_time, 1);
  EXPECT_EQ(c.non_increasing_time, 1);
  EXPECT_EQ(c.on_land, 1);
  EXPECT_EQ(c.spike, 1);
  EXPECT_EQ(c.stationary, 0);
  EXPECT_EQ(c.gaps, 0);
  EXPECT_EQ(c.kept, 48);
  ASSERT_EQ(t.size(), 48u);
  for (std::size_t i = 0; i < t.size(); ++i) {
    EXPECT_NEAR(t.latitude[i], 84.0 + 0.003 * i, 1e-9) << i;
    if (i > 0) {
      EXPECT_GT(t.time[i], t.time[i - 1]);
    }
  }
}

TEST(Qc, SpikeAtTheStartIsRemovedAndGapsCounted) {
  Trajectory t;
  t.id = "s";
  t.append(0.0, 80.5, 0.0);  // 55 km off the rest, an hour before
  for (int h = 1; h < 10; ++h) t.append(h * 3600.0, 80.0 + 0.001 * h, 0.0);
  t.append(40 * 3600.0, 80.02, 0.0);  // a 30 h gap, slow
  QcSettings settings;
  const QcCounts c = qualityControl(t, settings, nullptr);
  EXPECT_EQ(c.spike, 1);
  EXPECT_EQ(c.gaps, 1);
  EXPECT_EQ(c.kept, 10);
  EXPECT_DOUBLE_EQ(t.time.front(), 3600.0);
}

TEST(Qc, StationaryBuoyIsFlaggedAndDropped) {
  Trajectory t;
  t.id = "fast-ice";
  // Four days within 50 m of one place, then two days of drift at ~0.1 m/s.
  for (int h = 0; h < 96; ++h) t.append(h * 3600.0, 71.0 + 1e-4 * std::sin(h), -150.0);
  for (int h = 96; h < 144; ++h) t.append(h * 3600.0, 71.0 + 0.0032 * (h - 95), -150.0);
  QcSettings settings;
  QcCounts c = qualityControl(t, settings, nullptr);
  EXPECT_EQ(c.stationary, 96);
  EXPECT_EQ(c.kept, 48);
  settings.drop_stationary = false;
  Trajectory again;
  for (int h = 0; h < 96; ++h) again.append(h * 3600.0, 71.0, -150.0);
  c = qualityControl(again, settings, nullptr);
  EXPECT_EQ(c.stationary, 96);
  EXPECT_EQ(c.kept, 96);
}

TEST(Qc, TooShortTrajectoryIsDroppedAndSetReportWarnsWithoutLandMask) {
  std::vector<Trajectory> set(2);
  set[0].id = "short";
  set[0].append(0.0, 80.0, 0.0);
  set[0].append(3600.0, 80.001, 0.0);
  set[1].id = "ok";
  for (int h = 0; h < 10; ++h) set[1].append(h * 3600.0, 80.0 + 0.001 * h, 0.0);
  QcSettings settings;
  settings.land_mask_path = "/nonexistent/mask.shp";
  const QcReport report = qualityControl(set, settings);
  ASSERT_EQ(set.size(), 1u);
  EXPECT_EQ(set[0].id, "ok");
  EXPECT_EQ(report.per_trajectory.at("short").too_short, 2);
  EXPECT_EQ(report.total.kept, 10);
  ASSERT_EQ(report.warnings.size(), 1u);
  EXPECT_NE(report.warnings[0].find("/nonexistent/mask.shp"), std::string::npos);
}

TEST(GenericCsv, MappingGroupsByIdWithIsoAndNumericTimes) {
  std::istringstream in(
      "platform;when;latitude;longitude;slp\n"
      "A;2024-03-01T00:00:00Z;80.0;-170.0;1010\n"
      "B;2024-03-01 06:00;81.0;190.0;-999\n"
      "A;2024-03-01T12:00:00;80.1;-170.5;1011\n"
      "A;not-a-time;80.1;-170.5;1011\n");
  CsvColumnMapping mapping;
  mapping.id = "platform";
  mapping.time = "when";
  mapping.latitude = "latitude";
  mapping.longitude = "longitude";
  mapping.pressure = "slp";
  mapping.delimiter = ';';
  std::vector<ReadIssue> issues;
  const auto set = parseGenericCsv(in, "gen.csv", mapping, &issues);
  ASSERT_EQ(set.size(), 2u);
  EXPECT_EQ(set[0].id, "A");
  ASSERT_EQ(set[0].size(), 2u);
  EXPECT_DOUBLE_EQ(set[0].time[1], unixTime({2024, 3, 1, 12}));
  EXPECT_DOUBLE_EQ(set[0].pressure[1], 101100.0);
  EXPECT_DOUBLE_EQ(set[1].longitude[0], -170.0);
  EXPECT_TRUE(std::isnan(set[1].pressure[0]));
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_EQ(issues[0].line, 5);

  std::istringstream numeric("id,t,lat,lon\nX,0,80,0\nX,1.5,80.1,0\n");
  CsvColumnMapping hours;
  hours.time = "t";
  hours.time_units = "hours since 2024-01-01 00:00:00";
  const auto one = parseGenericCsv(numeric, "n.csv", hours, nullptr);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_DOUBLE_EQ(one[0].time[1], unixTime({2024, 1, 1, 1, 30}));
}

TEST(TrajectoryNetcdf, WriteThenReadRoundTripsAndLeavesNoTemporary) {
  const auto dir = std::filesystem::temp_directory_path() / "seaice_obs_nc_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "tracks.nc").string();
  std::vector<Trajectory> set(3);
  set[0].id = "300234060330560";
  set[0].append(unixTime({2024, 1, 1}), 86.0, 104.0, 102000.0, 1.0, 2.0);
  set[0].append(unixTime({2024, 1, 1, 1}), 86.01, 103.9, kMissing, 1.5, 2.5);
  set[1].id = "empty";
  set[2].id = "rgps-17";
  for (int k = 0; k < 4; ++k) set[2].append(unixTime({2024, 1, 1 + 3 * k}), 75.0 + k, -140.0);
  writeTrajectoriesNetcdf(path, set);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  const auto back = readTrajectoriesNetcdf(path);
  ASSERT_EQ(back.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(back[k].id, set[k].id);
    ASSERT_EQ(back[k].size(), set[k].size());
    for (std::size_t i = 0; i < set[k].size(); ++i) {
      EXPECT_DOUBLE_EQ(back[k].time[i], set[k].time[i]);
      EXPECT_DOUBLE_EQ(back[k].latitude[i], set[k].latitude[i]);
      EXPECT_DOUBLE_EQ(back[k].longitude[i], set[k].longitude[i]);
    }
  }
  EXPECT_DOUBLE_EQ(back[0].pressure[0], 102000.0);
  EXPECT_TRUE(std::isnan(back[0].pressure[1]));
  EXPECT_DOUBLE_EQ(back[0].wind_north[1], 2.5);
  std::filesystem::remove_all(dir);
}

TEST(TrajectorySource, UnreadableFileIsReportedAndTheOthersRead) {
  const auto dir = std::filesystem::temp_directory_path() / "seaice_obs_source_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "a.csv") << kIabpHeader << iabpRow(1.0, 80.0, 0.0) << iabpRow(1.5, 80.1, 0.0);
  std::ofstream(dir / "b.csv") << "BuoyID,Year,DOY\n1,2024,1.0\n";  // no Lat/Lon
  std::ofstream(dir / "c.csv") << kIabpHeader << iabpRow(2.0, 81.0, 5.0);
  std::vector<ReadIssue> issues;
  const auto set = readTrajectorySource(dir.string(), CsvColumnMapping{}, &issues);
  EXPECT_EQ(set.size(), 2u);
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_NE(issues[0].file.find("b.csv"), std::string::npos);
  EXPECT_NE(issues[0].message.find("Lat"), std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace seaice

namespace seaice {
namespace {

// Rule 8: records whose iIceC is below the threshold are dropped and counted; records without a
// concentration are kept; the rule can be switched off.
TEST(QualityControl, OpenWaterRecordsAreDroppedAndCounted) {
  Trajectory t;
  t.id = "open-water";
  for (int i = 0; i < 10; ++i) {
    // 1 km a day northward: no spike, not stationary.
    t.append(i * 86400.0, 80.0 + 0.009 * i, 10.0);
    t.ice_concentration.push_back(i < 3 ? 0.05 : (i == 5 ? kMissing : 0.9));
  }
  QcSettings settings;
  settings.land_mask_path.clear();
  Trajectory copy = t;
  const QcCounts counts = qualityControl(copy, settings, nullptr);
  EXPECT_EQ(counts.open_water, 3);
  EXPECT_EQ(counts.kept, 7);
  EXPECT_EQ(copy.ice_concentration.size(), 7u);
  settings.min_ice_concentration = -1.0;
  Trajectory off = t;
  EXPECT_EQ(qualityControl(off, settings, nullptr).kept, 10);
}

}  // namespace
}  // namespace seaice
