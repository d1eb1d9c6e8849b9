#pragma once
// Calendar arithmetic for model time: seconds since the scene's start date (UTC, proleptic
// Gregorian calendar, as CF's "standard" calendar after 1582).
#include <string>

namespace seaice {

// Days from 1970-01-01 to the civil date y-m-d.
long long daysFromCivil(int year, int month, int day);
// Parses "YYYY-MM-DD" (throws std::invalid_argument naming the text otherwise).
long long daysFromDateString(const std::string& date);
// Seconds since 1970-01-01 00:00 UTC of `seconds` after the start date.
double unixTime(const std::string& start_date, double seconds);
// Seconds since Jan 1 00:00 UTC of the year in which `seconds` after the start date falls.
double secondsSinceYearStart(const std::string& start_date, double seconds);
// "YYYY-MM-DDTHH:MM:SS" of `seconds` after the start date (rounded to the second).
std::string formatDateTime(const std::string& start_date, double seconds);
// "YYYY-MM-DDTHHMMSS": the same, safe for file names.
std::string fileTimeStamp(const std::string& start_date, double seconds);

}  // namespace seaice
