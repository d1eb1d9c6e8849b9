// The buoy selection of the commands (buoy_selection.h): exclusion lists and the deterministic
// split.
#include "seaice/observations/buoy_selection.h"
#include "seaice/model/io/text.h"

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace seaice {

namespace {

void appendCommaSeparated(const std::string& text, std::vector<std::string>& ids) {
  std::stringstream stream(text);
  std::string item;
  while (std::getline(stream, item, ',')) {
    item = trimWhitespace(item);
    if (!item.empty()) ids.push_back(item);
  }
}

}  // namespace

bool BuoySelection::IsValid(std::string* error) const {
  const bool no_split = split_part == 0 && split_parts == 0;
  if (!no_split && (split_parts < 1 || split_part < 1 || split_part > split_parts)) {
    if (error) *error = "split part must satisfy 1 <= K <= N";
    return false;
  }
  return true;
}

int splitPartOf(const std::string& id, int parts) {
  // FNV-1a, 64 bit: a fixed, platform-independent hash of the id text, so a buoy's part does not
  // depend on the other buoys, their order or the standard library.
  std::uint64_t hash = 14695981039346656037ull;
  for (unsigned char c : id) {
    hash ^= c;
    hash *= 1099511628211ull;
  }
  return static_cast<int>(hash % static_cast<std::uint64_t>(parts)) + 1;
}

bool BuoySelection::uses(const std::string& id) const {
  if (std::find(exclude.begin(), exclude.end(), id) != exclude.end()) return false;
  if (split_parts > 0) return (splitPartOf(id, split_parts) == split_part) != withhold_part;
  return true;
}

std::vector<std::string> parseBuoyList(const std::string& file_or_list) {
  std::vector<std::string> ids;
  if (std::filesystem::is_regular_file(file_or_list)) {
    std::ifstream in(file_or_list);
    if (!in) throw std::runtime_error(file_or_list + ": cannot read the buoy list");
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
      ++number;
      if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
      const std::size_t before = ids.size();
      appendCommaSeparated(line, ids);
      for (std::size_t k = before; k < ids.size(); ++k) {
        if (ids[k].find_first_of(" \t") != std::string::npos) {
          throw std::runtime_error(file_or_list + ": line " + std::to_string(number) +
                                   ": buoy id '" + ids[k] + "' contains a space");
        }
      }
    }
    return ids;
  }
  if (file_or_list.find('/') != std::string::npos) {
    throw std::runtime_error(file_or_list + ": no such buoy list file");
  }
  appendCommaSeparated(file_or_list, ids);
  return ids;
}

void parseSplit(const std::string& text, BuoySelection& selection) {
  const auto slash = text.find('/');
  std::size_t used_k = 0, used_n = 0;
  int k = 0, n = 0;
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    k = std::stoi(text.substr(0, slash), &used_k);
    n = std::stoi(text.substr(slash + 1), &used_n);
  } catch (const std::exception&) {
    throw std::invalid_argument("--split '" + text + "': expected K/N, e.g. 1/2");
  }
  if (used_k != slash || used_n != text.size() - slash - 1 || n < 1 || k < 1 || k > n) {
    throw std::invalid_argument("--split '" + text + "': expected K/N with 1 <= K <= N");
  }
  selection.split_part = k;
  selection.split_parts = n;
}

}  // namespace seaice
