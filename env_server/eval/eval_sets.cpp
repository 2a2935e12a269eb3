// Building evaluation instances from the Bottleneck generator and the benchmark configs.
#include "env_server/eval/eval_sets.hpp"

#include <fmt/format.h>

#include <iostream>
#include <map>
#include <stdexcept>

#include "common/util/data_dir.hpp"
#include "env_server/map/benchmark_set.hpp"
#include "env_server/map/bottleneck.hpp"
#include "env_server/map/map_registry.hpp"

namespace srmt::env {

std::vector<int> BottleneckTestLengths() {
  std::vector<int> lengths;
  for (int l = 3; l <= 50; ++l) lengths.push_back(l);
  for (int l = 100; l <= 1000; l += 100) lengths.push_back(l);
  return lengths;
}

std::vector<EvalInstance> BottleneckInstances(const std::vector<int>& lengths, int num_seeds,
                                              const EnvConfig& base) {
  std::vector<EvalInstance> out;
  for (int length : lengths) {
    for (int s = 0; s < num_seeds; ++s) {
      const BottleneckTask task = GenerateBottleneck(length, uint64_t(s));
      EvalInstance inst;
      inst.group = fmt::format("L={}", length);
      inst.x = length;
      inst.grid = task.grid;
      inst.config = base;
      inst.config.collision_system = CollisionSystem::kBlockBoth;
      inst.config.on_target = OnTarget::kFinish;
      inst.config.obs_radius = 2;
      inst.config.max_episode_steps = task.max_episode_steps;
      inst.config.seed = uint64_t(s);
      inst.config.agents_xy.assign(task.agents_xy.begin(), task.agents_xy.end());
      inst.config.targets_xy = {{task.targets_xy[0]}, {task.targets_xy[1]}};
      inst.fixed_seed = true;
      out.push_back(std::move(inst));
    }
  }
  return out;
}

std::vector<EvalInstance> BenchmarkInstances(const std::filesystem::path& config, int limit,
                                             const EnvConfig& base) {
  const std::string stem = config.stem().string();
  const size_t dash = stem.rfind('-');
  if (dash == std::string::npos) {
    throw std::invalid_argument(fmt::format(
        "benchmark config '{}': expected a name like NN-set-mapf.yaml", config.string()));
  }
  const std::filesystem::path maps_file =
      config.parent_path() / (stem.substr(0, dash) + "-maps.yaml");
  const MapRegistry maps = MapRegistry::FromFile(maps_file);
  const BenchmarkSet set = BenchmarkSet::Load(config, maps);
  for (const std::string& note : set.notes()) std::cerr << "warning: " << note << "\n";
  std::vector<std::string> grid_search;
  for (const EnvironmentParam& p : set.environment()) {
    if (p.grid_search && (p.key == "map_name" || p.key == "num_agents" || p.key == "seed")) {
      grid_search.push_back(p.key);
    }
  }
  std::vector<EvalInstance> out;
  std::map<int, int> per_group;
  for (size_t i = 0; i < set.size(); ++i) {
    BenchmarkInstance bi = set.Instance(i);
    if (limit > 0 && per_group[bi.num_agents] >= limit) continue;
    ++per_group[bi.num_agents];
    EvalInstance inst;
    inst.group = fmt::format("agents={}", bi.num_agents);
    inst.x = bi.num_agents;
    inst.grid = std::move(bi.grid);
    inst.map_name = bi.map_name;
    inst.grid_search = grid_search;
    inst.config = base;
    inst.config.collision_system = ParseCollisionSystem(bi.collision_system);
    inst.config.on_target = ParseOnTarget(bi.on_target);
    inst.config.max_episode_steps = bi.max_episode_steps;
    inst.config.obs_radius = bi.obs_radius;
    inst.config.episode_obs_radius = bi.obs_radius;  // kept when a policy's view resizes obs_radius
    inst.config.num_agents = bi.num_agents;
    inst.config.agents_xy = std::move(bi.agents_xy);
    inst.config.targets_xy = std::move(bi.targets_xy);
    // The published results ran on POGEMA 1.3.0 (pinned by the benchmark when they were made).
    inst.config.pogema_version = PogemaVersion::k1_3;
    if (bi.seed) {
      inst.config.seed = uint64_t(*bi.seed);
      inst.fixed_seed = true;
    }
    out.push_back(std::move(inst));
  }
  return out;
}

std::vector<EvalInstance> EpisodeInstances(const EpisodeSource& source, uint64_t first_seed, int n,
                                           int obs_radius, const std::string& group) {
  std::vector<EvalInstance> out;
  for (int i = 0; i < n; ++i) {
    Episode ep = source.Make(first_seed + uint64_t(i));
    EvalInstance inst;
    inst.group = group;
    inst.grid = std::move(ep.grid);
    inst.config = ep.config;
    inst.config.obs_radius = obs_radius;
    inst.fixed_seed = true;
    out.push_back(std::move(inst));
  }
  return out;
}

std::vector<EvalInstance> InstancesForSet(const std::string& set, int num_seeds, int limit,
                                          const EnvConfig& base, const std::vector<int>& lengths) {
  if (set == "bottleneck") {
    return BottleneckInstances(lengths.empty() ? BottleneckTestLengths() : lengths, num_seeds,
                               base);
  }
  if (!lengths.empty()) {
    throw std::invalid_argument(fmt::format(
        "--lengths picks Bottleneck corridor lengths; it has no meaning with --set {} (a "
        "benchmark set evaluates its own instances): drop --lengths or use --set bottleneck",
        set));
  }
  // A file, else a path or a bare name in the data folder ("02-mazes-lmapf" ->
  // <data>/pogema-benchmark/02-mazes-lmapf.yaml).
  std::filesystem::path path = util::ResolveDataPath(set);
  if (!std::filesystem::exists(path)) {
    const auto named =
        util::DataDir() / "pogema-benchmark" / (path.has_extension() ? set : set + ".yaml");
    if (std::filesystem::exists(named)) path = named;
  }
  if (!std::filesystem::exists(path)) {
    throw std::invalid_argument(fmt::format(
        "--set: '{}' is neither 'bottleneck' nor a benchmark config (a file, or a name in {})", set,
        (util::DataDir() / "pogema-benchmark").string()));
  }
  return BenchmarkInstances(path, limit, base);
}

}  // namespace srmt::env
