#pragma once
// `seaice sweep`: a scene run as many independent members, each with some scene keys set anew,
// through the MemberRunner (serially, on std::threads, or across MPI ranks with identical
// results), each member optionally validated against buoys, one row per member in sweep.csv.
//
// Members come from `--vary KEY=V1,V2,...` axes (every combination; the first axis varies
// slowest) and/or a members file (a CSV, below); with both, every members-file row is combined
// with every --vary combination. A member's scene is withOverrides(base, its keys): the values go
// through the scene schema, so an unknown key, a wrong type or a value out of range is refused,
// naming the key, before any member runs.
//
// Members file: CSV, first non-comment line a header of scene keys, then one member per row with
// one field per key. Lines starting with '#' and blank lines are skipped; fields are trimmed and
// may be double-quoted (a quoted field may hold commas; "" inside quotes is one quote). An empty
// field leaves that key at the scene's value, so one file can list one-at-a-time adjustments
// (the sensitivity study) as well as full combinations.
//
// Outputs in DIR: members/<index>_<short name>/ (the member's run: cells.nc, summary.json, ...;
// validation/ with metrics.json when buoys are given), written by the rank that ran the member;
// sweep.csv (rank 0 only, under a temporary name then renamed), one row per member in member
// order: index, name, the keys, status ("ok" or the error), wall time, substeps, RHS
// evaluations (summary.json) and the validation statistics (metrics.json's "model" block).
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "seaice/model/scene/scene.h"
#include "seaice/observations/buoy_selection.h"

namespace seaice {

// One --vary axis: a key and its values (as TOML text or bare strings, as for --set).
struct SweepAxis {
  std::string key;
  std::vector<std::string> values;
};

// Parses "KEY=V1,V2,...". Throws std::invalid_argument naming the text when there is no '=', the
// key or a value is empty, or there are no values.
SweepAxis parseSweepAxis(const std::string& text);

struct SweepMember {
  // The keys this member sets, in column order (keys left at the scene's value are absent).
  SceneOverrides overrides;
  std::string name;  // short name for its directory: "key-value_key-value" or "base"
};

// The members of a sweep: the rows of the members file (none: one member without keys) times
// every combination of the axes (none: one combination without keys); the axes' keys and the
// file's must differ (std::invalid_argument naming the key otherwise). `columns` receives the
// varied keys in sweep.csv column order (the file's, then the axes').
std::vector<SweepMember> sweepMembers(const std::vector<SweepAxis>& axes,
                                      const std::string& members_file,
                                      std::vector<std::string>* columns);

// Reads a members file (format above). Throws std::runtime_error naming the file and line for an
// unreadable file, an empty or duplicated header key, a wrong field count or an unclosed quote.
std::vector<SweepMember> readMembersFile(const std::string& path, std::vector<std::string>* keys);

// The short name of a member: "key-value" for each key (its last component), joined by '_', or
// the values alone when that is longer than 60 characters (then cut at 60); characters other
// than [A-Za-z0-9.+-] replaced by '_'; "base" without keys.
std::string memberShortName(const SceneOverrides& overrides);

// "<index>_<name>" with the index zero-padded to the width of the largest index.
std::string memberDirectoryName(std::size_t index, std::size_t count, const std::string& name);

struct SweepOptions {
  std::string output;  // DIR (created)
  double days = -1.0;  // run length (day); < 0: the scene's duration
  // Buoys to validate every member against (as `seaice validate --buoys`); "" = no validation.
  std::string validate_buoys;
  BuoySelection selection;  // the buoys the validation scores (--exclude-buoys, --split)
  int threads = 1;          // members at once on each rank (std::threads)
  int model_threads = 1;    // OpenMP threads inside each member's model
  bool use_mpi = true;      // distribute members over ranks when launched by mpirun
  bool IsValid(std::string* error) const;
};

// One member's outcome (one row of sweep.csv). Everything but wall_seconds and rank is the same
// wherever the member ran.
struct SweepRow {
  std::size_t index = 0;
  SweepMember member;
  std::string directory;  // DIR/members/<index>_<name>
  bool ok = false;
  std::string error;          // when !ok: the run's or the validation's error
  double wall_seconds = 0.0;  // s, run and validation, on the rank that ran it
  int rank = 0;
  // From summary.json.
  double model_days = 0.0;
  long long substeps_accepted = 0, substeps_rejected = 0, rhs_evaluations = 0;
  long long cells_end = 0;
  // The mEVP convergence check (0 for the explicit solver): a member above 0.5 is not the VP
  // solution (simulation.h kMevpUnconvergedResidual), and alpha says how many subcycles it needed.
  double mevp_residual_mean = 0.0;  // 1
  double mevp_alpha_max = 0.0;      // 1
  // From the validation's metrics.json "model" block (NaN without validation or when undefined).
  bool validated = false;
  long long n_observations = 0;
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  double speed_bias_fraction = kNaN;            // 1
  double angle_bias_deg = kNaN;                 // deg, unweighted (the paper's tables)
  double angle_bias_speed_weighted_deg = kNaN;  // deg
  double angle_bias_vector_deg = kNaN;          // deg
  double rms_vector_difference = kNaN;          // m/s
  double vector_correlation = kNaN;             // 1
  double median_binned_r2 = kNaN;               // 1
};

// Runs the members of a sweep over the MemberRunner (collective under MPI: every rank calls it
// with the same arguments) and returns every row, in member order, on every rank; rank 0 writes
// DIR/sweep.csv. Throws SceneError naming the key (and the member) for a refused value and
// std::invalid_argument for invalid options, both before any member runs. A member that fails
// is reported in its row; the others finish.
std::vector<SweepRow> runSweep(const Scene& base, const std::vector<SweepMember>& members,
                               const std::vector<std::string>& columns,
                               const SweepOptions& options);

// sweep.csv's text: a header line, then one line per row (fields quoted where they need it,
// numbers with 17 significant digits, NaN as empty).
std::string sweepCsv(const std::vector<std::string>& columns, const std::vector<SweepRow>& rows);

}  // namespace seaice
