// The bench subcommand: the three scenarios (or a scenario file), each observation type,
// on the requested thread count.
#include "env_server/cli/bench_command.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>

#include "env_server/cli/scenario.hpp"
#include "env_server/eval/throughput.hpp"
#include "env_server/map/bottleneck.hpp"
#include "env_server/map/map_registry.hpp"
#include "env_server/map/random_map.hpp"

#ifndef SRMT_DATA_DIR
#define SRMT_DATA_DIR ""
#endif

namespace srmt::env {
namespace {

struct BenchScenario {
  std::string name;
  Grid grid;
  EnvConfig config;
};

// (a) Bottleneck L=30, (b) random 20x20 density 0.3, (c) a 65x65 learn-to-follow maze.
std::vector<BenchScenario> DefaultScenarios(const std::string& data_dir) {
  std::vector<BenchScenario> out;
  {
    const BottleneckTask task = GenerateBottleneck(30, 0);
    BenchScenario s{"bottleneck-L30-2a", task.grid, {}};
    s.config.collision_system = CollisionSystem::kBlockBoth;
    s.config.on_target = OnTarget::kFinish;
    s.config.obs_radius = 2;
    s.config.max_episode_steps = task.max_episode_steps;
    s.config.agents_xy.assign(task.agents_xy.begin(), task.agents_xy.end());
    s.config.targets_xy = {{task.targets_xy[0]}, {task.targets_xy[1]}};
    out.push_back(std::move(s));
  }
  {
    BenchScenario s{"random-20x20-d0.3-64a", GenerateRandomGrid(20, 20, 0.3, 0), {}};
    s.config.collision_system = CollisionSystem::kSoft;
    s.config.on_target = OnTarget::kRestart;
    s.config.obs_radius = 5;
    s.config.num_agents = 64;
    out.push_back(std::move(s));
  }
  {
    const auto path = std::filesystem::path(data_dir) / "learn-to-follow" / "training-maps.yaml";
    const MapRegistry maps = MapRegistry::FromFile(path);
    const std::string name = maps.Names().front();
    BenchScenario s{"maze-65x65-64a", maps.Get(name), {}};
    s.config.collision_system = CollisionSystem::kSoft;
    s.config.on_target = OnTarget::kRestart;
    s.config.obs_radius = 5;
    s.config.num_agents = 64;
    out.push_back(std::move(s));
  }
  return out;
}

struct BenchArgs {
  std::string scenario;
  std::string obs = "both";
  std::string data_dir = SRMT_DATA_DIR;
  std::string dump_dir;
  int min_steps = 200;
  double seconds = 1.0;
  int repeats = 3;
  int threads = 1;
  int envs = 16;
  bool json = false;
};

void RunBench(const BenchArgs& args) {
  std::vector<BenchScenario> scenarios;
  if (!args.scenario.empty()) {
    Scenario sc = LoadScenario(args.scenario);
    scenarios.push_back({std::filesystem::path(args.scenario).stem().string(), sc.grid, sc.config});
  } else {
    scenarios = DefaultScenarios(args.data_dir);
  }
  if (!args.dump_dir.empty()) {
    // The same scenarios as files, for measuring other implementations (bench/pogema_env_bench.py).
    std::filesystem::create_directories(args.dump_dir);
    for (const auto& s : scenarios) {
      std::ofstream(std::filesystem::path(args.dump_dir) / (s.name + ".json"))
          << ScenarioToJson(s.grid, s.config).dump() << "\n";
    }
  }
  std::vector<ObservationType> obs_types;
  if (args.obs == "both") {
    obs_types = {ObservationType::kDefault, ObservationType::kSrmt};
  } else {
    obs_types = {ParseObservationType(args.obs, "--obs")};
  }
  if (!args.json) {
    fmt::print("{:<26} {:>8} {:>8} {:>6} {:>16}\n", "scenario", "obs", "threads", "envs",
               "agent-steps/s");
  }
  for (const auto& s : scenarios) {
    for (ObservationType obs : obs_types) {
      EnvConfig config = s.config;
      config.observation_type = obs;
      ThroughputOptions opt;
      opt.num_envs = args.envs;
      opt.num_threads = args.threads;
      opt.min_steps = args.min_steps;
      opt.min_seconds = args.seconds;
      opt.repeats = args.repeats;
      const ThroughputResult r = MeasureThroughput(s.grid, config, opt);
      if (args.json) {
        nlohmann::json j = {{"scenario", s.name},
                            {"obs", std::string(ToString(obs))},
                            {"threads", args.threads},
                            {"envs", args.envs},
                            {"agents", config.ResolvedNumAgents()},
                            {"agent_steps_per_s", r.agent_steps_per_s},
                            {"runs", r.runs}};
        fmt::print("{}\n", j.dump());
      } else {
        fmt::print("{:<26} {:>8} {:>8} {:>6} {:>16.0f}\n", s.name, ToString(obs), args.threads,
                   args.envs, r.agent_steps_per_s);
      }
      std::fflush(stdout);
    }
  }
}

}  // namespace

void AddBenchCommand(CLI::App& app) {
  auto args = std::make_shared<BenchArgs>();
  CLI::App* cmd =
      app.add_subcommand("bench", "agent-steps/s (env steps x agents) with seeded random actions");
  cmd->add_option("--scenario", args->scenario,
                  "scenario JSON (replay format, actions ignored); default: the three built-in "
                  "scenarios")
      ->check(CLI::ExistingFile);
  cmd->add_option("--obs", args->obs, "default, srmt or both")
      ->check(CLI::IsMember({"default", "srmt", "both"}));
  cmd->add_option("--steps", args->min_steps, "pool steps per timed run, at least")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--seconds", args->seconds, "seconds per timed run, at least")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--repeats", args->repeats, "timed runs; the median is reported")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--threads", args->threads, "worker threads of the pool")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--envs", args->envs, "environments in the pool")->check(CLI::PositiveNumber);
  cmd->add_option("--data", args->data_dir, "the shared data folder (maps)");
  cmd->add_option("--dump-scenarios", args->dump_dir,
                  "also write the scenarios as replay-format JSON files into this folder");
  cmd->add_flag("--json", args->json, "one JSON object per line");
  cmd->callback([args]() { RunBench(*args); });
}

}  // namespace srmt::env
