// The lmapf subcommand.
#include "env_server/cli/lmapf_command.hpp"

#include <iostream>
#include <memory>

#include "common/util/data_dir.hpp"
#include "env_server/env/policies.hpp"

namespace srmt::env {

void AddLmapfSuiteOptions(CLI::App& cmd, LmapfSuiteOptions& o) {
  cmd.add_option("--sets", o.sets,
                 "sets to run: random, mazes, warehouse, movingai, puzzles, pathfinding (default all)")
      ->delimiter(',');
  cmd.add_option("--out", o.out_dir,
                 "results folder: <set>/<name>.json per set (the published layout), tables, "
                 "six-metrics.{txt,json,svg} over every method in it")
      ->capture_default_str();
  cmd.add_option("--name", o.method, "the method's name in files and tables (default: the policy)");
}

void AddLmapfCommand(CLI::App& app) {
  struct Args {
    std::string policy = "pibt";
    bool summarize = false;
    LmapfSuiteOptions suite;
  };
  auto args = std::make_shared<Args>();
  args->suite.out_dir = "runs/lmapf";
  CLI::App* cmd = app.add_subcommand(
      "lmapf", "a baseline on the POGEMA benchmark's LMAPF suite beside the published methods");
  cmd->add_option("--policy", args->policy, "shortest-path, random, pibt or follower-planner")
      ->check(CLI::IsMember(BaselinePolicyNames()))
      ->capture_default_str();
  cmd->add_flag("--summarize", args->summarize,
                "run nothing: the six metrics of the results already in --out");
  AddLmapfSuiteOptions(*cmd, args->suite);
  cmd->add_option("--limit", args->suite.limit, "at most this many instances per agent count (0: all)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--threads", args->suite.num_threads, "evaluation threads")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->callback([args]() {
    LmapfSuiteOptions o = args->suite;
    o.data_dir = util::DataDir();
    if (args->summarize) {
      SummarizeLmapfResults(o.data_dir, o.out_dir, std::cout);
      return;
    }
    if (o.method.empty()) o.method = args->policy;
    RunLmapfSuite(o, BaselinePolicyFactory(args->policy), {}, std::cout);
    std::cout << "wrote " << o.out_dir.string() << "\n";
  });
}

}  // namespace srmt::env
