// Experiment env settings to env_server configs; Bottleneck training episodes.
#include "env_server/env/episodes.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <regex>
#include <stdexcept>

#include "common/util/data_dir.hpp"
#include "common/util/rng.hpp"
#include "env_server/map/bottleneck.hpp"
#include "env_server/map/map_registry.hpp"

namespace srmt::env {

env::EnvConfig EnvConfigFrom(const config::EnvSection& c) {
  env::EnvConfig e;
  e.obs_radius = int(c.obs_radius);
  e.collision_system = env::ParseCollisionSystem(c.collision_system, "env.collision_system");
  e.on_target = env::ParseOnTarget(c.on_target, "env.on_target");
  e.observation_type = env::ParseObservationType(c.observation_type, "env.observation_type");
  e.reward_type = env::ParseRewardType(c.reward, "env.reward");
  e.max_episode_steps = int(c.max_episode_steps);
  e.num_agents = int(c.num_agents);
  e.path_planner = env::ParsePathPlanner(c.path_planner, "env.path_planner");
  e.follower.static_cost = c.follower_static_cost;
  e.follower.dynamic_cost = c.follower_dynamic_cost;
  e.follower.reset_dynamic_cost = c.follower_reset_dynamic_cost;
  return e;
}

std::vector<int> BottleneckTrainingLengths(int min_length, int max_length) {
  static constexpr int kReference[] = {3, 4, 5, 6, 7, 8, 12, 16, 17, 18, 20, 21, 22, 23, 24, 27};
  std::vector<int> out;
  for (int l : kReference)
    if (l >= min_length && l <= max_length) out.push_back(l);
  if (out.empty())
    for (int l = min_length; l <= max_length; ++l) out.push_back(l);
  return out;
}

BottleneckEpisodes::BottleneckEpisodes(std::vector<int> lengths, env::EnvConfig base)
    : lengths_(std::move(lengths)), base_(std::move(base)) {
  if (lengths_.empty()) throw std::invalid_argument("BottleneckEpisodes: no corridor lengths");
  for (int l : lengths_)
    if (l < 1)
      throw std::invalid_argument(fmt::format("BottleneckEpisodes: corridor length {} < 1", l));
  base_.collision_system = env::CollisionSystem::kBlockBoth;
  base_.on_target = env::OnTarget::kFinish;
  base_.num_agents = 2;
}

Episode BottleneckEpisodes::Make(uint64_t seed) const {
  util::Rng rng(util::DeriveSeed(seed, 0));
  const int length = lengths_[rng.Below(lengths_.size())];
  env::BottleneckTask task = env::GenerateBottleneck(length, seed);
  Episode ep{std::move(task.grid), base_};
  ep.config.seed = seed;
  ep.config.agents_xy.assign(task.agents_xy.begin(), task.agents_xy.end());
  ep.config.targets_xy = {{task.targets_xy[0]}, {task.targets_xy[1]}};
  return ep;
}

MapListEpisodes::MapListEpisodes(std::vector<std::pair<std::string, env::Grid>> maps,
                                 env::EnvConfig base)
    : maps_(std::move(maps)), base_(std::move(base)) {
  if (maps_.empty()) throw std::invalid_argument("MapListEpisodes: no maps");
  base_.agents_xy.clear();
  base_.targets_xy.clear();
  for (const auto& [name, grid] : maps_) {
    const auto free = std::count(grid.obstacles().begin(), grid.obstacles().end(), uint8_t{0});
    if (free < base_.num_agents) {
      throw std::invalid_argument(
          fmt::format("MapListEpisodes: map '{}' has {} free cells for {} agents", name, free,
                      base_.num_agents));
    }
  }
}

Episode MapListEpisodes::Make(uint64_t seed) const {
  util::Rng rng(util::DeriveSeed(seed, 0));
  const auto& [name, grid] = maps_[rng.Below(maps_.size())];
  Episode ep{grid, base_};
  ep.config.seed = seed;
  return ep;
}

std::unique_ptr<EpisodeSource> EpisodeSourceFrom(const config::EnvSection& env) {
  if (env.map_source == "map_list") {
    std::filesystem::path file(env.map_list);
    if (file.is_relative()) file = util::DataDir() / file;
    env::MapRegistry registry;
    try {
      registry.LoadFile(file);
    } catch (const std::exception& e) {
      throw std::invalid_argument(fmt::format("env.map_list: {}", e.what()));
    }
    const std::regex pattern(env.map_name_pattern);
    std::vector<std::pair<std::string, env::Grid>> maps;
    for (const std::string& name : registry.Names())
      if (std::regex_match(name, pattern)) maps.emplace_back(name, registry.Get(name));
    if (maps.empty()) {
      throw std::invalid_argument(
          fmt::format("env.map_name_pattern: '{}' matches none of the {} maps of {}",
                      env.map_name_pattern, registry.size(), file.string()));
    }
    return std::make_unique<MapListEpisodes>(std::move(maps), EnvConfigFrom(env));
  }
  if (env.map_source != "bottleneck") {
    throw std::invalid_argument(
        fmt::format("env.map_source: training on '{}' is not supported (bottleneck or map_list)",
                    env.map_source));
  }
  if (env.num_agents != 2) {
    throw std::invalid_argument(
        fmt::format("env.num_agents: the Bottleneck task has 2 agents, got {}", env.num_agents));
  }
  return std::make_unique<BottleneckEpisodes>(
      BottleneckTrainingLengths(int(env.bottleneck_min_length), int(env.bottleneck_max_length)),
      EnvConfigFrom(env));
}

}  // namespace srmt::env
