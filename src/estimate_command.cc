// `seaice estimate SCENE.toml --buoys PATH [--params NAME[,NAME...]] [--current-correction
// [--correction-spacing-km S] [--correction-extent-km X0,X1,Y0,Y1] [--correction-sd-m-per-s A]
// [--correction-difference-sd-m-per-s D]] --output DIR [--days D] [--window-days W]
// [--exclude-buoys FILE|LIST] [--split K/N] [--set k=v]... [--threads N]` and
// `seaice twin SCENE.toml --truth KEY=VALUE[,...] --start KEY=VALUE[,...] [--params NAME[,...]]
// [--current-correction ...] [--truth-current U,V] --output DIR [--days D] [--noise-m M] [--rgps]`:
// parse, then the assimilation library (estimation.h, twin.h) does the work.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdio>
#include <sstream>
#include <thread>

#include "commands.h"
#include "seaice/assimilation/estimation.h"
#include "seaice/assimilation/twin.h"
#include "seaice/model/io/text.h"

namespace seaice::cli {

namespace {

std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream stream(text);
  std::string item;
  while (std::getline(stream, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

// The estimation settings both commands share.
struct EstimationArgs {
  std::string params;
  double window_days = 3.0;
  double record_hours = 6.0;
  double model_error = 0.0;
  double position_error = 250.0;
  int max_iterations = 15;
  // Members at once: the machine's cores unless told (results do not depend on it).
  int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  bool prior = false;
  int bootstrap = 2000;
  double finite_difference_fraction = 0.05;
};

void addEstimationOptions(CLI::App* cmd, EstimationArgs& a) {
  cmd->add_option("--params", a.params, "estimable scene keys, comma-separated (scene-keys)");
  cmd->add_option("--window-days", a.window_days, "W: displacement window (day, default 3)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--record-hours", a.record_hours,
                  "observation times kept per point at least this apart (h, default 6)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--position-error-m", a.position_error,
                  "observation error of a position fix (m, >= 200, default 250)");
  cmd->add_option("--model-error-m-per-s", a.model_error,
                  "model velocity error held over a window (m/s, default 0: none)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--max-iterations", a.max_iterations, "Levenberg-Marquardt iterations")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--prior", a.prior, "add the registry's Gaussian priors");
  cmd->add_option("--threads", a.threads,
                  "model members run at once (per MPI rank; default: the machine's cores)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--bootstrap", a.bootstrap,
                  "one-step bootstrap replicates over trajectories (default 2000; 0: none)")
      ->check(CLI::Range(0, 1000000));
  cmd->add_option("--finite-difference-fraction", a.finite_difference_fraction,
                  "central-difference step as a fraction of the prior sd (default 0.05; (0, 1])")
      ->check(CLI::Range(1e-6, 1.0));
}

EstimationSettings estimationSettings(const EstimationArgs& a) {
  EstimationSettings s;
  s.parameters = splitList(a.params);
  s.window = a.window_days * 86400.0;
  s.record_interval = a.record_hours * 3600.0;
  s.model_error = a.model_error;
  s.max_iterations = a.max_iterations;
  s.use_prior = a.prior;
  s.threads = a.threads;
  s.bootstrap_replicates = a.bootstrap;
  s.finite_difference_fraction = a.finite_difference_fraction;
  return s;
}

// The current correction's options, shared by both commands. Its settings are the scene keys
// assimilation.correction_*; the flags given are applied as `--set` overrides after every --set
// (so a flag wins), through the scene's range checks.
struct CorrectionArgs {
  bool enabled = false;
  double spacing_km = 0.0, sd = 0.0, difference_sd = 0.0;
  std::string extent;
  CLI::Option *spacing_option = nullptr, *sd_option = nullptr, *difference_option = nullptr;
};

void addCorrectionOptions(CLI::App* cmd, CorrectionArgs& a) {
  cmd->add_flag("--current-correction", a.enabled,
                "also estimate an ocean-current correction: Gaussian radial basis functions on a "
                "coarse grid with a smoothness prior (settings: assimilation.correction_*)");
  a.spacing_option = cmd->add_option("--correction-spacing-km", a.spacing_km,
                                     "= --set assimilation.correction_spacing_km=S (default 500)")
                         ->check(CLI::PositiveNumber);
  cmd->add_option("--correction-extent-km", a.extent,
                  "x_min,x_max,y_min,y_max: = --set assimilation.correction_{x,y}_{min,max}_km "
                  "(default: estimate the used buoys' box, twin the domain box)");
  a.sd_option = cmd->add_option("--correction-sd-m-per-s", a.sd,
                                "= --set assimilation.correction_sd_m_per_s=A (default 0.1)")
                    ->check(CLI::PositiveNumber);
  a.difference_option =
      cmd->add_option("--correction-difference-sd-m-per-s", a.difference_sd,
                      "= --set assimilation.correction_difference_sd_m_per_s=D (default 0.02)")
          ->check(CLI::PositiveNumber);
}

// The comma-separated numbers of `flag`'s value; throws std::invalid_argument naming the flag and
// the item that is no number.
std::vector<double> numberList(const std::string& text, const std::string& flag) {
  std::vector<double> values;
  for (const auto& item : splitList(text)) {
    std::size_t used = 0;
    double value = 0.0;
    try {
      value = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size()) {
      throw std::invalid_argument(flag + ": '" + item + "' is not a number");
    }
    values.push_back(value);
  }
  return values;
}

// Appends the given correction flags to `overrides`; throws std::invalid_argument for a malformed
// extent, naming the flag.
void appendCorrectionOverrides(const CorrectionArgs& a, std::vector<std::string>& overrides) {
  if (a.spacing_option->count() > 0) {
    overrides.push_back("assimilation.correction_spacing_km=" + exactNumberText(a.spacing_km));
  }
  if (a.sd_option->count() > 0) {
    overrides.push_back("assimilation.correction_sd_m_per_s=" + exactNumberText(a.sd));
  }
  if (a.difference_option->count() > 0) {
    overrides.push_back("assimilation.correction_difference_sd_m_per_s=" +
                        exactNumberText(a.difference_sd));
  }
  if (a.extent.empty()) return;
  const std::vector<double> box = numberList(a.extent, "--correction-extent-km");
  if (box.size() != 4) {
    throw std::invalid_argument("--correction-extent-km '" + a.extent +
                                "': give x_min,x_max,y_min,y_max");
  }
  const char* keys[] = {"x_min", "x_max", "y_min", "y_max"};
  for (int k = 0; k < 4; ++k) {
    overrides.push_back(std::string("assimilation.correction_") + keys[k] +
                        "_km=" + exactNumberText(box[k]));
  }
}

// "U,V" (m/s) of --truth-current.
std::vector<double> parseTruthCurrent(const std::string& text) {
  const std::vector<double> uv = numberList(text, "--truth-current");
  if (uv.size() != 2) {
    throw std::invalid_argument("--truth-current '" + text + "': give U,V (m/s, the plane's x, y)");
  }
  return uv;
}

}  // namespace

void addEstimateCommand(CLI::App& app, int& exit_code) {
  struct Args {
    EstimateOptions options;
    EstimationArgs estimation;
    std::string exclude, split;
    CorrectionArgs correction;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "estimate", "estimate parameters from buoy displacements (Ceres), with uncertainties");
  cmd->add_option("scene", args->options.scene_path, "scene file (TOML)")->required();
  cmd->add_option("--buoys", args->options.buoys, "IABP CSV folder or file, or trajectory .nc")
      ->required();
  cmd->add_option("--output,-o", args->options.output, "output directory")->required();
  cmd->add_option("--days", args->options.days, "D: days from the scene start (default: scene's)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--exclude-buoys", args->exclude, "buoys never used: a file of ids or a list");
  cmd->add_option("--split", args->split, "use only part K of an N-way split of the ids: K/N");
  cmd->add_option("--set", args->options.overrides, "override a scene key: section.key=value");
  cmd->add_flag("!--no-validation", args->options.validate,
                "skip the runs and validations with the initial and estimated parameters");
  addEstimationOptions(cmd, args->estimation);
  addCorrectionOptions(cmd, args->correction);
  cmd->callback([args, &exit_code] {
    EstimateOptions options = args->options;
    try {
      if (!args->exclude.empty()) options.selection.exclude = parseBuoyList(args->exclude);
      if (!args->split.empty()) parseSplit(args->split, options.selection);
      options.current_correction = args->correction.enabled;
      appendCorrectionOverrides(args->correction, options.overrides);
    } catch (const std::exception& e) {
      spdlog::error("estimate: {}", e.what());
      exit_code = 2;
      return;
    }
    options.settings = estimationSettings(args->estimation);
    options.errors.position = args->estimation.position_error;
    exit_code = runEstimate(options);
  });
}

void addTwinCommand(CLI::App& app, int& exit_code) {
  struct Args {
    TwinOptions options;
    EstimationArgs estimation;
    std::string truth, start, truth_current;
    double noise = 250.0;
    bool rgps = false;
    CorrectionArgs correction;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "twin",
      "identical twin: synthetic buoys from a truth run, estimation from a perturbed start");
  cmd->add_option("scene", args->options.scene_path, "scene file (TOML)")->required();
  cmd->add_option("--truth", args->truth, "truth parameters: KEY=VALUE[,KEY=VALUE...]");
  cmd->add_option("--start", args->start, "start of the estimation: KEY=VALUE[,KEY=VALUE...]");
  cmd->add_option("--output,-o", args->options.output, "output directory")->required();
  cmd->add_option("--days", args->options.days, "D: days from the scene start (default: scene's)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--noise-m", args->noise,
                  "position noise of the synthetic fixes (m, default 250)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--rgps", args->rgps, "a dense RGPS-like lattice observed every 3 days");
  cmd->add_option("--set", args->options.overrides, "override a scene key: section.key=value");
  addEstimationOptions(cmd, args->estimation);
  addCorrectionOptions(cmd, args->correction);
  cmd->add_option("--ensemble", args->options.settings.ensemble,
                  "N more noise realisations (seeds + 1..N) estimated from the same start: "
                  "ensemble_std in twin.json")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--truth-current", args->truth_current,
                  "U,V: a uniform ocean current (m/s, the plane's x, y) added in the truth run "
                  "only; the estimation does not see it");
  cmd->callback([args, &exit_code] {
    TwinOptions options = args->options;
    try {
      options.settings.truth = parseKeyValueList(args->truth);
      options.settings.start = parseKeyValueList(args->start);
      options.current_correction = args->correction.enabled;
      appendCorrectionOverrides(args->correction, options.overrides);
      if (!args->truth_current.empty()) {
        options.truth_current = parseTruthCurrent(args->truth_current);
      }
    } catch (const std::exception& e) {
      spdlog::error("twin: {}", e.what());
      exit_code = 2;
      return;
    }
    options.settings.estimation = estimationSettings(args->estimation);
    options.settings.buoys.noise = args->noise;
    options.settings.buoys.rgps = args->rgps;
    // The stated error is the noise (not below the 200 m floor of ObservationErrors).
    options.settings.errors.position = std::max(200.0, args->noise);
    exit_code = runTwin(options);
  });
}

}  // namespace seaice::cli
