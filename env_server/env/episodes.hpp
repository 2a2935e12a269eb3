// Where each training episode's map and starts come from: the experiment config's env section
// turned into env_server configs, and the Bottleneck episodes the reference trains on.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "common/config/config.hpp"
#include "env_server/env/env_config.hpp"
#include "env_server/map/grid.hpp"

namespace srmt::env {

// The env_server settings of an experiment (observation, reward, collisions, on_target,
// radius, agents, episode length). Throws std::invalid_argument naming a bad env.* value.
env::EnvConfig EnvConfigFrom(const config::EnvSection& env);

// The corridor lengths the reference trains on (Aloriosa/srmt env/bottlenecks-9-330.yaml:
// 3..8, 12, 16, 17, 18, 20..24, 27) that lie in [min_length, max_length]; every length of
// the range when none of them does.
std::vector<int> BottleneckTrainingLengths(int min_length, int max_length);

struct Episode {
  env::Grid grid;
  env::EnvConfig config;  // config.seed is the episode seed
};

// Makes a new episode from a seed; deterministic in the seed.
class EpisodeSource {
 public:
  virtual ~EpisodeSource() = default;
  virtual Episode Make(uint64_t seed) const = 0;
};

// The reference's MultiMapWrapper over the Bottleneck maps: a corridor length drawn
// uniformly from `lengths`, then starts and goals drawn in the two rooms (GenerateBottleneck);
// block_both, finish and the base config's observation, reward, radius and episode length.
class BottleneckEpisodes : public EpisodeSource {
 public:
  BottleneckEpisodes(std::vector<int> lengths, env::EnvConfig base);
  Episode Make(uint64_t seed) const override;
  const std::vector<int>& lengths() const { return lengths_; }

 private:
  std::vector<int> lengths_;
  env::EnvConfig base_;
};

// Episodes on named maps (the reference's lifelong training on the learn-to-follow mazes): each
// episode draws one map uniformly, then the environment places the agents and goals from the
// episode seed (POGEMA's placing); the base config's every other setting.
class MapListEpisodes : public EpisodeSource {
 public:
  // `maps` non-empty; every map must have room for base.num_agents agents.
  MapListEpisodes(std::vector<std::pair<std::string, env::Grid>> maps, env::EnvConfig base);
  Episode Make(uint64_t seed) const override;
  size_t num_maps() const { return maps_.size(); }
  const std::string& map_name(size_t i) const { return maps_[i].first; }

 private:
  std::vector<std::pair<std::string, env::Grid>> maps_;
  env::EnvConfig base_;
};

// The episode source an experiment config names: env.map_source bottleneck (the corridor
// task) or map_list (env.map_list's maps whose names match env.map_name_pattern). Throws
// std::invalid_argument naming the env.* key at fault (unknown source, no matching map, a map
// file that cannot be read).
std::unique_ptr<EpisodeSource> EpisodeSourceFrom(const config::EnvSection& env);

}  // namespace srmt::env
