#pragma once
// Small text helpers shared by the readers of scene, table and list files and by the writers of
// scene overrides, messages and tables.
#include <cstdio>
#include <string>
#include <string_view>

namespace seaice {

// `text` without the whitespace (space, tab, CR, LF) at either end.
inline std::string trimWhitespace(std::string_view text) {
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos) return "";
  const auto last = text.find_last_not_of(" \t\r\n");
  return std::string(text.substr(first, last - first + 1));
}

// `value` with every digit (%.17g), so that reading the text back gives the same double: scene
// overrides (--set KEY=VALUE) built from estimates, messages that quote a value, table cells.
inline std::string exactNumberText(double value) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

}  // namespace seaice
