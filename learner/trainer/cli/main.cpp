// srmt_train: learner plus N rollout-worker threads in one process, on an experiment config.
// Every run has a folder (default runs/<experiment>-<time>/); --resume continues it with the
// flags it was started with (options.json there) unless new ones are given.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "actor/eval/bottleneck_eval.hpp"
#include "actor/local_actors.hpp"
#include "common/config/cli_flags.hpp"
#include "common/config/loader.hpp"
#include "common/nn/tensor.hpp"
#include "common/util/cli_checks.hpp"
#include "common/util/stop_signal.hpp"
#include "learner/mpi/mpi_world.hpp"
#include "learner/trainer/local_training.hpp"
#include "learner/trainer/resolve_run.hpp"
#include "learner/trainer/run_flags.hpp"
#include "learner/trainer/run_folder.hpp"
#include "learner/trainer/training_checkpoint.hpp"

namespace {

// The flags a run keeps: --resume without one of them continues with the run's value.
const std::vector<std::string> kKeptFlags = {
    "--max-env-steps", "--max-seconds",        "--actors",
    "--threads",       "--stop-at-csr",        "--eval-seeds",
    "--eval-greedy",   "--checkpoint-every-s", "--rank-workers"};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"SRMT training: PPO learner and rollout workers in one process"};
  srmt::util::StandardCommandLine(app);
  srmt::config::ConfigFlags config_flags;
  std::string run_dir, resume;
  double max_seconds = 0.0, stop_at_csr = 2.0, checkpoint_every_s = -1.0;
  int threads = 0, eval_seeds = 0;
  bool eval_greedy = false;
  srmt::config::AddConfigFlags(app, config_flags, /*resumable=*/true);
  srmt::config::AddConfigKeyFlag(app, config_flags, "--max-env-steps",
                                 "experiment.train_for_env_steps", "agent-step budget")
      ->check(srmt::util::CountUpTo(1000000000000000LL));
  app.add_option("--max-seconds", max_seconds, "time budget (default experiment.train_for_seconds)")
      ->check(srmt::util::kPositiveFinite);
  bool no_run_dir = false;
  app.add_option("--run-dir", run_dir,
                 "run folder: config.yaml, options.json, metrics.jsonl, checkpoints, final "
                 "weights (default runs/<experiment.name>-<time>)");
  app.add_flag("--no-run-dir", no_run_dir, "write no files (no checkpoints, nothing to resume)")
      ->excludes("--run-dir");
  srmt::config::AddConfigKeyFlag(app, config_flags, "--actors", "sampling.num_workers",
                                 "rollout worker threads")
      ->check(srmt::util::CountUpTo(4096));
  app.add_option("--threads", threads, "threads of the model's kernels (default: as built)")
      ->check(srmt::util::CountUpTo(1024));
  app.add_option("--stop-at-csr", stop_at_csr,
                 "stop once the mean training CSR of the last 200 episodes reaches this");
  app.add_option("--eval-seeds", eval_seeds,
                 "after training, evaluate on the Bottleneck training lengths with this many "
                 "seeds each (0: no evaluation)")
      ->check(CLI::Range(0, 10000));
  app.add_flag("--eval-greedy", eval_greedy, "evaluate with argmax actions instead of sampled");
  app.add_option("--resume", resume,
                 "continue the run in this folder from its newest checkpoint that verifies (or "
                 "from this checkpoint folder) with the flags it was started with, unless "
                 "given again; budgets count from the run's start")
      ->excludes("--no-run-dir");
  app.add_option("--checkpoint-every-s", checkpoint_every_s,
                 "seconds between checkpoints (default experiment.save_every_sec; 0: every "
                 "update)");
  double progress_every_s = 5.0;
  app.add_option("--progress-every", progress_every_s, "seconds between progress lines")
      ->check(srmt::util::kPositiveFinite)
      ->capture_default_str();
  std::string init_weights;
  app.add_option("--init-weights", init_weights,
                 "start a new run from these weights (e.g. srmt_bc's behaviour cloning)")
      ->check(CLI::ExistingFile);
  int rank_workers = 0;
  srmt::learner::AddRankWorkersFlag(app, rank_workers);
  std::vector<std::string> args;
  if (const auto status = srmt::learner::ParseTrainingCommandLine(app, argc, argv, config_flags,
                                                                  resume, "srmt_train", args)) {
    return *status;
  }
  // Under mpirun with several ranks: rank 0 is this run (actors, run folder, checkpoints);
  // the others only share its training.
  std::unique_ptr<srmt::learner::MpiWorld> mpi;
  if (const auto status = srmt::learner::JoinMpiRanks(mpi, "srmt_train")) return *status;
  const bool parallel = mpi && mpi->size() > 1;
  try {
    srmt::nn::TuneAllocator();  // large blocks stay in the heap (no page faults per update)
    srmt::learner::LocalTrainingOptions opt;
    srmt::learner::ResolvedRun run = srmt::learner::ResolveRun(app, args, config_flags, resume,
                                                               run_dir, no_run_dir, kKeptFlags, "");
    opt.config = std::move(run.config);
    opt.resume = std::move(run.resume);
    run_dir = run.run_dir;
    if (!run_dir.empty()) std::cout << "run folder: " << run_dir << "\n";
    if (parallel) {
      opt.config =
          srmt::learner::ShareRun(mpi->parallel(), {opt.config, threads, rank_workers}).config;
      opt.parallel = &mpi->parallel();
      opt.rank_workers = rank_workers;
      std::cout << "data parallel: " << mpi->size() << " ranks\n";
    }
    opt.command_flags = std::move(run.command_flags);
    opt.checkpoint_every_s = checkpoint_every_s;
    opt.init_weights = init_weights;
    // SIGINT/SIGTERM end the run like a budget (what was trained so far is written).
    opt.stop = &srmt::util::InstallStopSignals();
    opt.max_seconds = max_seconds;
    opt.stop_at_csr = stop_at_csr;
    opt.run_dir = run_dir;
    opt.progress = &std::cout;
    opt.progress_every_s = progress_every_s;
    if (threads > 0) srmt::nn::SetNumThreads(threads);
    // This program joins the two halves: the actor's workers, the learner's loop.
    opt.make_actors = srmt::actor::LocalActorsFor(opt.config);
    const auto result = srmt::learner::RunLocalTraining(opt);
    if (result.budget_already_reached) return 0;  // said so; nothing to report or evaluate
    srmt::learner::PrintThroughputSplit(std::cout, result);
    if (eval_seeds > 0) {
      const srmt::actor::BottleneckEvalOptions eval{eval_seeds, eval_greedy, 2};
      const srmt::actor::TrainedWeights trained{
          result.model, result.params, result.version, result.received_samples,
          run_dir.empty() ? "" : (std::filesystem::path(run_dir) / "final.safetensors").string()};
      const auto groups = srmt::actor::EvaluateOnBottleneck(trained, opt.config, eval);
      const srmt::env::EvalContext context = srmt::actor::BottleneckEvalContext(trained, eval);
      std::cout << "evaluation, mean and 95% CI over seeds (where n >= 2):\n";
      srmt::env::PrintTable(std::cout, groups, context);
      if (!run_dir.empty()) {
        std::ofstream csv(std::filesystem::path(run_dir) / "eval.csv");
        srmt::env::WriteCsv(csv, groups, context);
        std::ofstream(std::filesystem::path(run_dir) / "eval.json")
            << srmt::env::ToJson(groups, context) << "\n";
      }
    }
    if (!run_dir.empty()) std::cout << "run folder: " << run_dir << "\n";
  } catch (const std::exception& e) {
    std::fprintf(stderr, "srmt_train: %s\n", e.what());
    if (parallel) {
      std::fflush(stderr);
      mpi->Abort(1);  // the other ranks may wait inside a collective
    }
    return 1;
  }
  return 0;
}
