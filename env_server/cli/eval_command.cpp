// The eval and render subcommands.
#include "env_server/cli/eval_command.hpp"

#include <fmt/format.h>

#include <fstream>
#include <iostream>
#include <memory>

#include "env_server/cli/scenario.hpp"
#include "env_server/env/environment.hpp"
#include "env_server/env/policies.hpp"
#include "env_server/eval/eval_sets.hpp"
#include "env_server/eval/evaluation.hpp"
#include "env_server/map/bottleneck.hpp"
#include "env_server/render/svg_animation.hpp"

namespace srmt::env {
namespace {

struct EvalArgs {
  std::string policy = "shortest-path";
  std::string set = "bottleneck";
  std::string csv, json;
  int seeds = 10;
  int threads = 2;
  int limit = 0;
};

void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(fmt::format("cannot write '{}'", path));
  out << text;
}

void RunEval(const EvalArgs& args) {
  const auto factory = BaselinePolicyFactory(args.policy);
  const auto instances = InstancesForSet(args.set, args.seeds, args.limit);
  EvalOptions opt;
  opt.num_seeds = args.seeds;
  opt.num_threads = args.threads;
  const auto episodes = RunEvaluation(instances, factory, opt);
  const auto groups = Summarize(instances, episodes);
  EvalContext context;
  context.policy = args.policy;
  context.set = args.set;
  context.seeds = args.seeds;
  fmt::print("{} episodes, mean and 95% CI over episodes (where n >= 2)\n", episodes.size());
  PrintTable(std::cout, groups, context);
  if (!args.csv.empty()) {
    std::ofstream out(args.csv);
    if (!out) throw std::runtime_error(fmt::format("cannot write '{}'", args.csv));
    WriteCsv(out, groups, context);
  }
  if (!args.json.empty()) WriteFile(args.json, ToJson(groups, context) + "\n");
}

struct RenderArgs {
  std::string scenario;
  int bottleneck = 0;
  uint64_t seed = 0;
  std::string policy;
  std::string out = "episode.svg";
  bool view = false;
};

void RunRender(const RenderArgs& args) {
  Grid grid;
  EnvConfig config;
  std::vector<std::vector<int32_t>> actions;
  if (!args.scenario.empty()) {
    Scenario sc = LoadScenario(args.scenario);
    grid = std::move(sc.grid);
    config = std::move(sc.config);
    actions = std::move(sc.actions);
  } else if (args.bottleneck > 0) {
    const BottleneckTask task = GenerateBottleneck(args.bottleneck, args.seed);
    grid = task.grid;
    config.collision_system = CollisionSystem::kBlockBoth;
    config.on_target = OnTarget::kFinish;
    config.obs_radius = 2;
    config.max_episode_steps = task.max_episode_steps;
    config.seed = args.seed;
    config.agents_xy.assign(task.agents_xy.begin(), task.agents_xy.end());
    config.targets_xy = {{task.targets_xy[0]}, {task.targets_xy[1]}};
  } else {
    throw std::invalid_argument("render: give --scenario FILE or --bottleneck LENGTH");
  }
  // Replay the scenario's actions, unless a policy is asked for (or there are none).
  std::unique_ptr<Policy> policy;
  if (!args.policy.empty() || actions.empty()) {
    policy = MakePolicy(args.policy.empty() ? "shortest-path" : args.policy, args.seed);
  }
  Environment env(grid, config);
  EnvBuffers buffers(env.num_agents(), env.obs_radius());
  const StepOutput out = buffers.view();
  env.Reset(out);
  EpisodeRecord record;
  record.grid = grid;
  record.obs_radius = env.obs_radius();
  auto capture = [&]() {
    EpisodeFrame f;
    f.positions = env.positions();
    f.targets = env.targets();
    for (int i = 0; i < env.num_agents(); ++i) f.active.push_back(env.is_active(i));
    record.frames.push_back(std::move(f));
  };
  capture();
  std::vector<int32_t> step_actions(size_t(env.num_agents()), 0);
  PolicyView view;
  for (size_t t = 0; !env.done(); ++t) {
    if (policy) {
      policy->Act(view.Read(env), step_actions);
    } else {
      if (t >= actions.size()) break;
      step_actions = actions[t];
    }
    env.Step(step_actions, out);
    capture();
  }
  SvgOptions opt;
  opt.draw_view = args.view;
  WriteFile(args.out, RenderSvg(record, opt));
  fmt::print("wrote {} ({} agents, {} steps, ISR {:.3f})\n", args.out, env.num_agents(),
             record.frames.size() - 1, env.metrics().isr);
}

}  // namespace

void AddEvalCommand(CLI::App& app) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* cmd = app.add_subcommand(
      "eval", "baseline policy metrics (ISR, CSR, SoC, makespan, throughput) with 95% CIs");
  cmd->add_option("--policy", args->policy,
                  "a baseline: shortest-path, random, pibt or follower-planner")
      ->check(CLI::IsMember(BaselinePolicyNames()));
  cmd->add_option("--set", args->set, "'bottleneck' or a pogema-benchmark config yaml");
  cmd->add_option("--seeds", args->seeds, "episode seeds per instance (instances without a seed)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--threads", args->threads, "evaluation threads")->check(CLI::PositiveNumber);
  cmd->add_option("--limit", args->limit, "at most this many instances per group (0: all)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--csv", args->csv, "also write the table as CSV");
  cmd->add_option("--json", args->json, "also write the table as JSON");
  cmd->callback([args]() { RunEval(*args); });
}

void AddRenderCommand(CLI::App& app) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* cmd = app.add_subcommand("render", "an SVG animation of an episode (POGEMA-style)");
  auto* scenario =
      cmd->add_option("--scenario", args->scenario, "scenario JSON; its actions are replayed")
          ->check(CLI::ExistingFile);
  cmd->add_option("--bottleneck", args->bottleneck, "a Bottleneck episode of this corridor length")
      ->check(CLI::PositiveNumber)
      ->excludes(scenario);
  cmd->add_option("--seed", args->seed, "episode seed (Bottleneck starts, random policy)");
  cmd->add_option("--policy", args->policy,
                  "act with a baseline instead (shortest-path, random, pibt, follower-planner)")
      ->check(CLI::IsMember(BaselinePolicyNames()));
  cmd->add_option("--out", args->out, "output SVG file");
  cmd->add_flag("--view", args->view, "draw each agent's observation window");
  cmd->callback([args]() { RunRender(*args); });
}

}  // namespace srmt::env
