// Where each training episode's map and starts come from: the experiment config's env section
// turned into env_server configs, and the Bottleneck episodes the reference trains on.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "common/config/config.hpp"
#include "env_server/env/env_config.hpp"
#include "env_server/map/grid.hpp"

namespace srmt::actor {

// The env_server settings of an experiment (observation, reward, collisions, on_target,
// radius, agents, episode length). Throws std::invalid_argument naming a bad env.* value.
env::EnvConfig EnvConfigFrom(const config::EnvConfig& env);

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

// The episode source an experiment config names. Only env.map_source bottleneck is built
// here so far; others throw std::invalid_argument naming env.map_source.
std::unique_ptr<EpisodeSource> EpisodeSourceFrom(const config::EnvConfig& env);

}  // namespace srmt::actor
