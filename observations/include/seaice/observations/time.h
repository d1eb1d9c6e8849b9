#pragma once
// UTC time as seconds since 1970-01-01 00:00:00 (proleptic Gregorian, no leap seconds), the one
// time axis the observation layer uses inside. Conversions to and from calendar dates and CF
// `units` strings ("seconds since 2024-01-01 00:00:00").
#include <string>

#include "seaice/model/io/time_utils.h"  // daysFromCivil

namespace seaice {

struct CivilTime {
  int year = 1970;
  int month = 1;  // 1..12
  int day = 1;    // 1..31
  int hour = 0;
  int minute = 0;
  double second = 0.0;
};

constexpr double kSecondsPerDay = 86400.0;  // s

double unixTime(const CivilTime& civil);  // s since epoch
CivilTime civilFromUnix(double seconds /* s since epoch */);

// The UTC day (days since epoch) that holds the given time.
long dayIndex(double seconds /* s since epoch */);

// Parses "YYYY-MM-DD", "YYYY-MM-DDTHH:MM[:SS[.fff]]", with ' ' allowed for 'T' and an optional
// trailing 'Z'. Throws std::invalid_argument naming the text otherwise.
double parseIsoTime(const std::string& text);
std::string formatIsoTime(double seconds /* s since epoch */);  // "YYYY-MM-DDTHH:MM:SSZ"
std::string formatIsoDate(double seconds /* s since epoch */);  // "YYYY-MM-DD"

// A CF time `units` attribute "<unit> since <reference>", unit one of seconds, minutes, hours,
// days (and their singular/abbreviated forms). Value v means reference + v * scale.
struct CfTimeUnits {
  double scale = 1.0;      // s per unit
  double reference = 0.0;  // s since epoch
  double toUnix(double value) const { return reference + value * scale; }
};
CfTimeUnits parseCfTimeUnits(const std::string& units);  // throws std::invalid_argument

}  // namespace seaice
