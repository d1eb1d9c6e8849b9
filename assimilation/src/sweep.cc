#include "seaice/assimilation/sweep.h"
#include "seaice/model/io/text.h"

#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>

#include "seaice/assimilation/member_runner.h"
#include "seaice/model/engine/simulation.h"
#include "seaice/model/io/atomic_file.h"
#include "seaice/observations/validate.h"

namespace seaice {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Splits one CSV line into trimmed fields; a double-quoted field may hold commas and "" for a
// quote. Returns false for an unclosed quote.
bool splitCsvLine(const std::string& line, std::vector<std::string>& fields) {
  fields.clear();
  std::string field;
  bool quoted = false;      // inside quotes
  bool was_quoted = false;  // this field was quoted (then it is not trimmed)
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        field += c;
      }
    } else if (c == '"' && trimWhitespace(field).empty()) {
      quoted = true;
      was_quoted = true;
      field.clear();
    } else if (c == ',') {
      fields.push_back(was_quoted ? field : trimWhitespace(field));
      field.clear();
      was_quoted = false;
    } else {
      field += c;
    }
  }
  if (quoted) return false;
  fields.push_back(was_quoted ? field : trimWhitespace(field));
  return true;
}

// A field for sweep.csv, quoted when it holds a comma, a quote or a line break.
std::string csvField(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string quoted = "\"";
  for (const char c : text) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + "\"";
}

// An empty cell for a value that does not exist (NaN, infinite).
std::string number17(double value) { return std::isfinite(value) ? exactNumberText(value) : ""; }

std::string fixed3(double value) {
  char buffer[40];
  std::snprintf(buffer, sizeof(buffer), "%.3f", value);
  return buffer;
}

double jsonNumber(const json& object, const char* key) {
  if (!object.contains(key) || object[key].is_null()) return SweepRow::kNaN;
  return object[key].get<double>();
}

json readJson(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path.string() + ": cannot be read");
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw std::runtime_error(path.string() + ": " + e.what());
  }
}

// The payload of a member: the columns that do not depend on where it ran, as doubles (counts
// below 2^53 are exact).
constexpr std::size_t kPayloadSize = 16;

std::vector<double> payloadOf(const SweepRow& row) {
  return {row.model_days,
          static_cast<double>(row.substeps_accepted),
          static_cast<double>(row.substeps_rejected),
          static_cast<double>(row.rhs_evaluations),
          static_cast<double>(row.cells_end),
          row.mevp_residual_mean,
          row.mevp_alpha_max,
          row.validated ? 1.0 : 0.0,
          static_cast<double>(row.n_observations),
          row.speed_bias_fraction,
          row.angle_bias_deg,
          row.angle_bias_speed_weighted_deg,
          row.angle_bias_vector_deg,
          row.rms_vector_difference,
          row.vector_correlation,
          row.median_binned_r2};
}

void fillFromPayload(const std::vector<double>& p, SweepRow& row) {
  if (p.size() != kPayloadSize) {
    throw std::runtime_error("sweep: member payload has " + std::to_string(p.size()) +
                             " values, expected " + std::to_string(kPayloadSize));
  }
  row.model_days = p[0];
  row.substeps_accepted = static_cast<long long>(p[1]);
  row.substeps_rejected = static_cast<long long>(p[2]);
  row.rhs_evaluations = static_cast<long long>(p[3]);
  row.cells_end = static_cast<long long>(p[4]);
  row.mevp_residual_mean = p[5];
  row.mevp_alpha_max = p[6];
  row.validated = p[7] != 0.0;
  row.n_observations = static_cast<long long>(p[8]);
  row.speed_bias_fraction = p[9];
  row.angle_bias_deg = p[10];
  row.angle_bias_speed_weighted_deg = p[11];
  row.angle_bias_vector_deg = p[12];
  row.rms_vector_difference = p[13];
  row.vector_correlation = p[14];
  row.median_binned_r2 = p[15];
}

// One member: run, read its summary, validate. Throws on any failure (the runner reports it).
SweepRow runMember(const Scene& scene, const fs::path& dir, const SweepOptions& options) {
  fs::remove_all(dir);  // a member directory holds only this sweep's run
  SimulationOptions run_options;
  run_options.output_dir = dir.string();
  run_options.days = options.days;
  run_options.threads = options.model_threads;
  run_options.quiet = true;
  run_options.progress_file = (dir / "progress.txt").string();
  runSimulation(scene, run_options);

  SweepRow row;
  const json summary = readJson(dir / "summary.json");
  row.model_days = summary.at("model_days").get<double>();
  row.substeps_accepted = summary.at("substeps_accepted").get<long long>();
  row.substeps_rejected = summary.at("substeps_rejected").get<long long>();
  row.rhs_evaluations = summary.at("rhs_evaluations").get<long long>();
  row.cells_end = summary.at("cells_end").get<long long>();
  row.mevp_residual_mean = summary.at("mevp_residual_mean").get<double>();
  row.mevp_alpha_max = summary.at("mevp_alpha_max").get<double>();

  if (!options.validate_buoys.empty()) {
    ValidateOptions validate;
    validate.runs = {dir.string()};
    validate.buoys = options.validate_buoys;
    validate.output = (dir / "validation").string();
    validate.selection = options.selection;
    validate.climatology_directory = "";  // the members are compared with each other
    validate.figures = false;
    validate.projection = scene.domain.projection;
    runValidationOrThrow(validate);
    const json metrics = readJson(dir / "validation" / "metrics.json");
    const json& model = metrics.at("model");
    row.validated = true;
    row.n_observations = model.at("n_observations").get<long long>();
    row.speed_bias_fraction = jsonNumber(model, "speed_bias_fraction");
    row.angle_bias_deg = jsonNumber(model, "angle_bias_deg");
    row.angle_bias_speed_weighted_deg = jsonNumber(model, "angle_bias_speed_weighted_deg");
    row.angle_bias_vector_deg = jsonNumber(model, "angle_bias_vector_deg");
    row.rms_vector_difference = jsonNumber(model, "rms_vector_difference_m_per_s");
    row.vector_correlation = jsonNumber(model, "vector_correlation");
    row.median_binned_r2 = jsonNumber(model, "median_binned_r2");
  }
  return row;
}

}  // namespace

SweepAxis parseSweepAxis(const std::string& text) {
  const auto equals = text.find('=');
  if (equals == std::string::npos) {
    throw std::invalid_argument("--vary '" + text + "': expected KEY=V1,V2,...");
  }
  SweepAxis axis;
  axis.key = trimWhitespace(text.substr(0, equals));
  if (axis.key.empty()) throw std::invalid_argument("--vary '" + text + "': the key is empty");
  std::vector<std::string> fields;
  if (!splitCsvLine(text.substr(equals + 1), fields)) {
    throw std::invalid_argument("--vary '" + text + "': unclosed quote");
  }
  for (const auto& value : fields) {
    if (value.empty()) {
      throw std::invalid_argument("--vary '" + text + "': empty value for " + axis.key);
    }
    axis.values.push_back(value);
  }
  return axis;
}

std::vector<SweepMember> readMembersFile(const std::string& path, std::vector<std::string>* keys) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("members file " + path + ": cannot be read");
  std::vector<std::string> header;
  std::vector<SweepMember> members;
  std::string line;
  std::vector<std::string> fields;
  for (int number = 1; std::getline(in, line); ++number) {
    const std::string where = "members file " + path + ":" + std::to_string(number);
    const std::string content = trimWhitespace(line);
    if (content.empty() || content[0] == '#') continue;
    if (!splitCsvLine(line, fields)) throw std::runtime_error(where + ": unclosed quote");
    if (header.empty()) {
      std::set<std::string> seen;
      for (const auto& key : fields) {
        if (key.empty()) throw std::runtime_error(where + ": empty key in the header");
        if (!seen.insert(key).second) {
          throw std::runtime_error(where + ": key " + key + " appears twice in the header");
        }
      }
      header = fields;
      continue;
    }
    if (fields.size() != header.size()) {
      throw std::runtime_error(where + ": " + std::to_string(fields.size()) +
                               " fields, the header has " + std::to_string(header.size()));
    }
    SweepMember member;
    for (std::size_t k = 0; k < header.size(); ++k) {
      if (!fields[k].empty()) member.overrides.emplace_back(header[k], fields[k]);
    }
    member.name = memberShortName(member.overrides);
    members.push_back(std::move(member));
  }
  if (header.empty()) throw std::runtime_error("members file " + path + ": no header line");
  if (members.empty()) throw std::runtime_error("members file " + path + ": no members");
  if (keys) *keys = header;
  return members;
}

std::vector<SweepMember> sweepMembers(const std::vector<SweepAxis>& axes,
                                      const std::string& members_file,
                                      std::vector<std::string>* columns) {
  std::vector<std::string> keys;
  std::vector<SweepMember> rows(1);  // one member without keys when there is no file
  if (!members_file.empty()) rows = readMembersFile(members_file, &keys);
  std::set<std::string> seen(keys.begin(), keys.end());
  for (const auto& axis : axes) {
    if (axis.values.empty()) throw std::invalid_argument("--vary " + axis.key + ": no values");
    if (!seen.insert(axis.key).second) {
      throw std::invalid_argument("--vary " + axis.key +
                                  ": the key is varied twice (in two --vary or the members file)");
    }
    keys.push_back(axis.key);
  }
  // Every combination, the first axis slowest (members-file rows slowest of all).
  std::vector<SweepMember> members;
  for (const auto& row : rows) {
    std::vector<SweepMember> partial{row};
    for (const auto& axis : axes) {
      std::vector<SweepMember> next;
      for (const auto& m : partial) {
        for (const auto& value : axis.values) {
          SweepMember extended = m;
          extended.overrides.emplace_back(axis.key, value);
          next.push_back(std::move(extended));
        }
      }
      partial = std::move(next);
    }
    for (auto& m : partial) {
      m.name = memberShortName(m.overrides);
      members.push_back(std::move(m));
    }
  }
  if (columns) *columns = keys;
  return members;
}

std::string memberShortName(const SceneOverrides& overrides) {
  if (overrides.empty()) return "base";
  // "key-value" per key when that fits, else the values alone (cut at the end if even they do not
  // fit: the index in front of the name keeps directories apart).
  constexpr std::size_t kMaxLength = 60;
  std::string name, values;
  for (const auto& [key, value] : overrides) {
    const auto dot = key.rfind('.');
    if (!name.empty()) name += '_';
    if (!values.empty()) values += '_';
    name += (dot == std::string::npos ? key : key.substr(dot + 1)) + "-" + value;
    values += value;
  }
  if (name.size() > kMaxLength) name = values;
  for (char& c : name) {
    const bool keep = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                      c == '.' || c == '+' || c == '-';
    if (!keep) c = '_';
  }
  if (name.size() > kMaxLength) name.resize(kMaxLength);
  return name;
}

std::string memberDirectoryName(std::size_t index, std::size_t count, const std::string& name) {
  const std::size_t width = std::to_string(count > 0 ? count - 1 : 0).size();
  std::string digits = std::to_string(index);
  if (digits.size() < width) digits.insert(0, width - digits.size(), '0');
  return digits + "_" + name;
}

bool SweepOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (output.empty()) return fail("sweep: --output is needed");
  if (threads < 1) return fail("sweep: --threads must be >= 1, got " + std::to_string(threads));
  if (model_threads < 1) {
    return fail("sweep: --model-threads must be >= 1, got " + std::to_string(model_threads));
  }
  if (!std::isfinite(days)) return fail("sweep: --days must be finite");
  if (!validate_buoys.empty() && !fs::exists(validate_buoys)) {
    return fail("sweep: --validate-buoys " + validate_buoys + " not found");
  }
  if (validate_buoys.empty() && (!selection.exclude.empty() || selection.split_parts > 0)) {
    return fail("sweep: --exclude-buoys and --split need --validate-buoys");
  }
  std::string inner;
  if (!selection.IsValid(&inner)) return fail("sweep: " + inner);
  return true;
}

std::vector<SweepRow> runSweep(const Scene& base, const std::vector<SweepMember>& members,
                               const std::vector<std::string>& columns,
                               const SweepOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  if (members.empty()) throw std::invalid_argument("sweep: no members");

  // Every member's scene first, so a refused key or value stops the sweep before anything runs.
  std::vector<Scene> scenes;
  scenes.reserve(members.size());
  for (std::size_t i = 0; i < members.size(); ++i) {
    try {
      scenes.push_back(members[i].overrides.empty() ? base
                                                    : withOverrides(base, members[i].overrides));
      runLengthDays(scenes.back(), options.days);  // a member may vary the full step
    } catch (const SceneError& e) {
      throw SceneError("sweep member " + std::to_string(i) + " (" + members[i].name +
                       "): " + e.what());
    }
  }

  const fs::path out(options.output);
  const fs::path members_dir = out / "members";
  fs::create_directories(members_dir);
  std::vector<std::string> directories;
  for (std::size_t i = 0; i < members.size(); ++i) {
    directories.push_back(
        (members_dir / memberDirectoryName(i, members.size(), members[i].name)).string());
  }

  MemberRunnerOptions runner_options;
  runner_options.threads = options.threads;
  runner_options.use_mpi = options.use_mpi;
  const MemberRunner runner(runner_options);
  const std::vector<MemberResult> results =
      runner.run(members.size(), [&](std::size_t i) -> std::string {
        const SweepRow row = runMember(scenes[i], directories[i], options);
        spdlog::info("sweep: member {} ({}) done: {} substeps{}", i, members[i].name,
                     row.substeps_accepted,
                     row.validated ? ", RMS " + number17(row.rms_vector_difference) + " m/s" : "");
        return packDoubles(payloadOf(row));
      });

  std::vector<SweepRow> rows(members.size());
  for (std::size_t i = 0; i < members.size(); ++i) {
    SweepRow& row = rows[i];
    row.index = i;
    row.member = members[i];
    row.directory = directories[i];
    row.wall_seconds = results[i].wall_seconds;
    row.rank = results[i].rank;
    row.ok = results[i].ok;
    row.error = results[i].error;
    if (row.ok) {
      try {
        fillFromPayload(unpackDoubles(results[i].payload), row);
      } catch (const std::exception& e) {
        row.ok = false;
        row.error = e.what();
      }
    }
    if (!row.ok && MpiSession::rank() == 0) {
      spdlog::warn("sweep: member {} ({}) failed: {}", i, members[i].name, row.error);
    }
  }

  if (MpiSession::rank() == 0) {
    writeFileAtomically(out / "sweep.csv", sweepCsv(columns, rows));
  }
  return rows;
}

std::string sweepCsv(const std::vector<std::string>& columns, const std::vector<SweepRow>& rows) {
  std::ostringstream csv;
  csv << "index,name";
  for (const auto& key : columns) csv << ',' << csvField(key);
  csv << ",status,wall_seconds,model_days,substeps_accepted,substeps_rejected,"
         "rhs_evaluations,cells_end,mevp_residual_mean,mevp_alpha_max,n_observations,"
         "speed_bias_fraction,angle_bias_deg,"
         "angle_bias_speed_weighted_deg,angle_bias_vector_deg,rms_vector_difference_m_per_s,"
         "vector_correlation,median_binned_r2\n";
  for (const auto& row : rows) {
    std::map<std::string, std::string> values(row.member.overrides.begin(),
                                              row.member.overrides.end());
    csv << row.index << ',' << csvField(row.member.name);
    for (const auto& key : columns) {
      const auto it = values.find(key);
      csv << ',' << csvField(it == values.end() ? "" : it->second);
    }
    csv << ',' << csvField(row.ok ? "ok" : row.error) << ',' << fixed3(row.wall_seconds);
    if (row.ok) {
      csv << ',' << number17(row.model_days) << ',' << row.substeps_accepted << ','
          << row.substeps_rejected << ',' << row.rhs_evaluations << ',' << row.cells_end << ','
          << number17(row.mevp_residual_mean) << ',' << number17(row.mevp_alpha_max) << ',';
      if (row.validated) csv << row.n_observations;
      for (const double v :
           {row.speed_bias_fraction, row.angle_bias_deg, row.angle_bias_speed_weighted_deg,
            row.angle_bias_vector_deg, row.rms_vector_difference, row.vector_correlation,
            row.median_binned_r2}) {
        csv << ',' << number17(v);
      }
    } else {
      csv << ",,,,,,,,,,,,,,,";
    }
    csv << '\n';
  }
  return csv.str();
}

}  // namespace seaice
