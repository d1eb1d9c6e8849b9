#pragma once
// Small text helpers shared by the readers of scene, table and list files.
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

}  // namespace seaice
