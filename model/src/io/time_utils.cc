#include "seaice/model/io/time_utils.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace seaice {

namespace {
// Civil date of a day count since 1970-01-01 (Hinnant's algorithm, exact for all int dates).
void civilFromDays(long long z, int& y, int& m, int& d) {
  z += 719468;
  const long long era = (z >= 0 ? z : z - 146096) / 146097;
  const unsigned doe = static_cast<unsigned>(z - era * 146097);
  const unsigned yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const unsigned doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const unsigned mp = (5 * doy + 2) / 153;
  d = static_cast<int>(doy - (153 * mp + 2) / 5 + 1);
  m = static_cast<int>(mp < 10 ? mp + 3 : mp - 9);
  y = static_cast<int>(static_cast<long long>(yoe) + era * 400 + (m <= 2));
}
}  // namespace

long long daysFromCivil(int y, int m, int d) {
  y -= m <= 2;
  const long long era = (y >= 0 ? y : y - 399) / 400;
  const unsigned yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<long long>(doe) - 719468;
}

long long daysFromDateString(const std::string& date) {
  int y = 0, m = 0, d = 0;
  char tail = 0;
  if (std::sscanf(date.c_str(), "%4d-%2d-%2d%c", &y, &m, &d, &tail) != 3 || m < 1 || m > 12 ||
      d < 1 || d > 31) {
    throw std::invalid_argument("date \"" + date + "\": expected YYYY-MM-DD");
  }
  return daysFromCivil(y, m, d);
}

double unixTime(const std::string& start_date, double seconds) {
  return static_cast<double>(daysFromDateString(start_date)) * 86400.0 + seconds;
}

double secondsSinceYearStart(const std::string& start_date, double seconds) {
  const double now = unixTime(start_date, seconds);
  int y, m, d;
  civilFromDays(static_cast<long long>(std::floor(now / 86400.0)), y, m, d);
  return now - static_cast<double>(daysFromCivil(y, 1, 1)) * 86400.0;
}

namespace {
std::string format(const std::string& start_date, double seconds, const char* pattern) {
  const long long total = static_cast<long long>(std::llround(unixTime(start_date, seconds)));
  long long days = total / 86400, rest = total % 86400;
  if (rest < 0) {
    rest += 86400;
    --days;
  }
  int y, m, d;
  civilFromDays(days, y, m, d);
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, pattern, y, m, d, static_cast<int>(rest / 3600),
                static_cast<int>((rest / 60) % 60), static_cast<int>(rest % 60));
  return buffer;
}
}  // namespace

std::string formatDateTime(const std::string& start_date, double seconds) {
  return format(start_date, seconds, "%04d-%02d-%02dT%02d:%02d:%02d");
}

std::string fileTimeStamp(const std::string& start_date, double seconds) {
  return format(start_date, seconds, "%04d-%02d-%02dT%02d%02d%02d");
}

}  // namespace seaice
