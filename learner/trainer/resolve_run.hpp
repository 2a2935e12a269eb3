// What a training command (srmt_train, srmt_learner) resolves once from its command line and
// --resume, before anything runs: the config (the checkpoint's unless --config is given), the
// resume point, the run folder and the flags the run keeps. Header-only, as run_flags.hpp.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "common/config/cli_flags.hpp"
#include "common/util/cli_checks.hpp"
#include "learner/trainer/run_flags.hpp"
#include "learner/trainer/run_folder.hpp"
#include "learner/trainer/training_checkpoint.hpp"

namespace srmt::learner {

// --rank-workers: a rank's share of every minibatch under mpirun (ShareRun).
inline CLI::Option* AddRankWorkersFlag(CLI::App& app, int& rank_workers) {
  return app
      .add_option("--rank-workers", rank_workers,
                  "under mpirun: this rank's share of every minibatch, in workers (default "
                  "--threads); N ranks train bit for bit as one process with the sum as threads")
      ->check(util::CountUpTo(1024));
}

// Parses a training command's line into `args` (ParseCommandLine). nullopt: go on; else the
// exit status: a bad command line as CLI11 ends it, neither --config nor --resume a usage
// error (2).
inline std::optional<int> ParseTrainingCommandLine(CLI::App& app, int argc, char** argv,
                                                   const config::ConfigFlags& config_flags,
                                                   const std::string& resume, const char* program,
                                                   std::vector<std::string>& args) {
  try {
    args = ParseCommandLine(app, argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (config_flags.path.empty() && resume.empty()) {
    std::fprintf(stderr, "%s: --config is required (or --resume RUN_DIR)\n", program);
    return 2;
  }
  return std::nullopt;
}

struct ResolvedRun {
  config::Config config;
  std::shared_ptr<ResumePoint> resume;  // null for a new run
  std::string run_dir;                  // empty: no run folder (--no-run-dir)
  nlohmann::json command_flags;         // the kept flags in force (options.json)
};

// `args`: the command line ParseCommandLine returned. A resumed run: its newest checkpoint that
// verifies (said on stdout), its folder unless --run-dir, its kept flags unless given again
// (ParseWithStoredFlags re-parses `app`), its config unless --config. A new run: the config
// file, runs/<experiment>-<time> unless --run-dir or --no-run-dir (`experiment` empty: the
// config's experiment.name).
inline ResolvedRun ResolveRun(CLI::App& app, const std::vector<std::string>& args,
                              const config::ConfigFlags& config_flags, const std::string& resume,
                              const std::string& run_dir, bool no_run_dir,
                              std::span<const std::string> kept, const std::string& experiment) {
  ResolvedRun r;
  r.run_dir = run_dir;
  if (!resume.empty()) {
    auto point = std::make_shared<ResumePoint>(FindResumePoint(resume, &std::cerr));
    std::cout << "resuming " << point->checkpoint_dir.string() << " (weights version "
              << point->checkpoint.learner.version << ")\n";
    if (r.run_dir.empty()) r.run_dir = point->run_dir.string();
    // The run's own flags first, those given now over them.
    r.command_flags =
        ParseWithStoredFlags(app, args, ReadCommandFlags(point->run_dir.string()), kept,
                             (point->run_dir / "options.json").string(), std::cout);
    r.config = config::LoadConfig(config_flags, &point->checkpoint.config_yaml);
    r.resume = std::move(point);
  } else {
    r.command_flags = GivenFlags(app, kept);
    r.config = config::LoadConfig(config_flags);
    if (r.run_dir.empty() && !no_run_dir) {
      r.run_dir = DefaultRunDir(experiment.empty() ? r.config.experiment.name : experiment);
    }
  }
  return r;
}

}  // namespace srmt::learner
