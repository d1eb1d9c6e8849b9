#pragma once
// Which buoys a command uses and which it withholds for scoring (`seaice validate`, `sweep`,
// `assimilate`, `estimate`): `--exclude-buoys FILE|LIST` names buoys that are never used (a file of
// ids, one per line or comma-separated, '#' starts a comment; or a comma-separated list), and
// `--split K/N` uses only the buoys of part K of a deterministic N-way split of the ids (part =
// FNV-1a 64-bit hash of the id text mod N, plus 1), withholding the others. The split does not
// depend on which buoys are present or on their order, so two runs with K = 1/2 and 2/2 are
// complementary on any buoy set.
#include <string>
#include <vector>

namespace seaice {

// The buoys a command uses: `exclude` never, `split_part` of `split_parts` (1-based; 0/0 =
// no split) only; or, with `withhold_part`, every part but `split_part` (a cross-validation
// fold: `seaice reanalysis` withholds one part of K).
struct BuoySelection {
  std::vector<std::string> exclude;
  int split_part = 0;
  int split_parts = 0;
  bool withhold_part = false;
  bool IsValid(std::string* error) const;
  // True when the id is used (not excluded, in the split part); false when withheld.
  bool uses(const std::string& id) const;
};

// Parses `--exclude-buoys`: an existing file of ids, or a comma-separated list. Throws
// std::runtime_error naming the file and line for a file that cannot be read.
std::vector<std::string> parseBuoyList(const std::string& file_or_list);
// Parses `--split K/N` (1 <= K <= N); throws std::invalid_argument naming the text otherwise.
void parseSplit(const std::string& text, BuoySelection& selection);
// The part (1..parts) of the deterministic split that holds the id.
int splitPartOf(const std::string& id, int parts);

}  // namespace seaice
