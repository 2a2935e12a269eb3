// LearnerCommand: srmt_learner's command line, resume, MPI ranks, signals, and the run.
#include "learner/fleet/learner_command.hpp"

#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "common/config/cli_flags.hpp"
#include "common/config/loader.hpp"
#include "common/nn/tensor.hpp"
#include "common/util/cli_checks.hpp"
#include "common/util/stop_signal.hpp"
#include "learner/fleet/learner_process.hpp"
#include "learner/mpi/mpi_world.hpp"
#include "learner/trainer/resolve_run.hpp"
#include "learner/trainer/run_flags.hpp"
#include "learner/trainer/run_folder.hpp"
#include "learner/trainer/training_checkpoint.hpp"

namespace srmt::learner {
namespace {

// The flags a run keeps: --resume without one of them continues with the run's value.
const std::vector<std::string> kKeptFlags = {"--max-env-steps",  "--max-seconds",
                                             "--stop-at-csr",    "--threads",
                                             "--progress-every", "--rank-workers"};
}  // namespace

int LearnerCommand(int argc, char** argv, const LearnerCommandHooks& hooks) {
  CLI::App app{"SRMT learner: PPO over trajectories from srmt_actor processes (DDS)"};
  srmt::util::StandardCommandLine(app);
  srmt::config::ConfigFlags config_flags;
  srmt::learner::LearnerProcessOptions o;
  int threads = 0;
  std::string resume;
  srmt::config::AddConfigFlags(app, config_flags, /*resumable=*/true);
  app.add_option("--experiment", o.experiment, "experiment name (default experiment.name)");
  app.add_option("--domain", o.domain_id, "DDS domain id (one per experiment, 0..232)");
  app.add_option("--profile", o.profiles_file,
                 "Fast DDS XML profiles (deploy/profiles/local.xml; default $SRMT_DDS_PROFILES)");
  srmt::config::AddConfigKeyFlag(app, config_flags, "--max-env-steps",
                                 "experiment.train_for_env_steps",
                                 "agent-step budget, counted as chunks arrive")
      ->check(srmt::util::CountUpTo(1000000000000000LL));
  app.add_option("--max-seconds", o.max_seconds,
                 "time budget (default experiment.train_for_seconds)")
      ->check(srmt::util::kPositiveFinite);
  bool no_run_dir = false;
  app.add_option("--run-dir", o.run_dir,
                 "run folder: config.yaml, options.json, metrics.jsonl, checkpoints/, "
                 "final.safetensors, summary.json, fleet.json (default "
                 "runs/<experiment>-<time>)");
  app.add_flag("--no-run-dir", no_run_dir, "write no files (no checkpoints, nothing to resume)")
      ->excludes("--run-dir");
  app.add_option("--resume", resume,
                 "continue the run of this run folder (its newest checkpoint that verifies) or "
                 "checkpoint folder, with the flags it was started with unless given again; "
                 "--run-dir defaults to the run's")
      ->excludes("--no-run-dir");
  app.add_option("--stop-at-csr", o.stop_at_csr,
                 "stop once the mean training CSR of the last 200 episodes reaches this");
  app.add_option("--threads", threads, "threads of the model's kernels (default: as built)")
      ->check(srmt::util::CountUpTo(1024));
  app.add_option("--progress-every", o.progress_every_s, "seconds between progress lines")
      ->check(srmt::util::kPositiveFinite)
      ->capture_default_str();
  app.add_option("--heal-deaf-after", o.heal_deaf_after_s,
                 "seconds without a delivered chunk, while the actors say they collect, before "
                 "the trajectory reader is replaced on a new participant (0: never)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--dds-statistics", o.dds_statistics,
                 "publish Fast DDS statistics topics: all, or a ;-separated list such as "
                 "HISTORY_LATENCY_TOPIC;PUBLICATION_THROUGHPUT_TOPIC (default none)");
  int rank_workers = 0;
  srmt::learner::AddRankWorkersFlag(app, rank_workers);
  std::vector<std::string> args;
  if (const auto status = srmt::learner::ParseTrainingCommandLine(app, argc, argv, config_flags,
                                                                  resume, "srmt_learner", args)) {
    return *status;
  }
  // Under mpirun with several ranks: rank 0 is the learner the fleet sees (DDS, run folder,
  // checkpoints); the others only share its training and never touch DDS.
  std::unique_ptr<srmt::learner::MpiWorld> mpi;
  if (const auto status = srmt::learner::JoinMpiRanks(mpi, "srmt_learner")) return *status;
  const bool parallel = mpi && mpi->size() > 1;
  // SIGINT/SIGTERM: the first stops the run as a budget does; a repeat 2 s or more later kills.
  std::atomic<bool>& stop = srmt::util::InstallStopSignals();
  std::signal(SIGPIPE, SIG_IGN);  // a closed progress pipe must not kill the run
  try {
    srmt::nn::TuneAllocator();
    srmt::learner::ResolvedRun run = srmt::learner::ResolveRun(
        app, args, config_flags, resume, o.run_dir, no_run_dir, kKeptFlags, o.experiment);
    o.config = std::move(run.config);
    o.resume = std::move(run.resume);
    o.run_dir = run.run_dir;
    o.command_flags = std::move(run.command_flags);
    if (threads > 0) srmt::nn::SetNumThreads(threads);  // after the run's own --threads
    if (parallel) {
      o.config = srmt::learner::ShareRun(mpi->parallel(), {o.config, threads, rank_workers}).config;
      o.parallel = &mpi->parallel();
      o.rank_workers = rank_workers;
      std::cout << "data parallel: " << mpi->size() << " ranks\n";
    }
    if (!o.run_dir.empty()) std::cout << "run folder: " << o.run_dir << "\n";
    o.progress = &std::cout;
    o.stop = &stop;
    o.on_chunk_source = hooks.on_chunk_source;
    const auto r = srmt::learner::RunLearnerProcess(o);
    const auto& l = r.loop;
    std::cout << "learner done" << (stop.load() ? " (stopped by signal)" : "") << ": "
              << l.received_samples << " agent-steps in " << l.seconds << " s ("
              << (l.seconds > 0 ? double(l.received_samples) / l.seconds : 0.0)
              << " agent-steps/s), " << l.version << " updates, " << r.chunks.accepted
              << " chunks accepted, " << r.chunks.rejected << " rejected, " << l.dropped_chunks
              << " dropped for policy lag, policy lag mean " << r.chunks.lag_mean() << "\n";
    if (!o.run_dir.empty()) std::cout << "final weights: " << o.run_dir << "/final.safetensors\n";
  } catch (const std::exception& e) {
    std::fprintf(stderr, "srmt_learner: %s\n", e.what());
    if (parallel) {
      std::fflush(stderr);
      mpi->Abort(1);  // the other ranks may wait inside a collective
    }
    return 1;
  }
  return 0;
}

}  // namespace srmt::learner
