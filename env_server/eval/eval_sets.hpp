// The instance sets `srmt_env eval` and `srmt_eval` evaluate on: the Bottleneck corridor lengths
// and the pogema-benchmark configs.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "env_server/env/env_config.hpp"
#include "env_server/env/episodes.hpp"
#include "env_server/eval/evaluation.hpp"

namespace srmt::env {

// The paper's test lengths: 3..50 and 100, 200, ..., 1000.
std::vector<int> BottleneckTestLengths();

// One instance per (corridor length, seed): starts and goals are drawn per seed in the rooms as
// the reference does; block_both, finish, obs_radius 2, max_episode_steps 2L + 100. Grouped by
// length ("L=30", x = 30). `base` supplies the observation and reward types.
std::vector<EvalInstance> BottleneckInstances(const std::vector<int>& lengths, int num_seeds,
                                              const EnvConfig& base = {});

// Every instance of a pogema-benchmark config (`NN-name-mapf.yaml` / `-lmapf.yaml`), with its
// maps read from `NN-name-maps.yaml` beside it: the episodes of the published results, generated
// from (map, num_agents, seed) as POGEMA 1.3.0 generates them (BenchmarkEpisodes::kGenerated).
// Instances with a seed of their own run once with it. Grouped by agent count ("agents=32",
// x = 32). `limit` > 0 keeps only the first `limit` instances of each group (quick runs).
// `base` supplies observation and reward types.
std::vector<EvalInstance> BenchmarkInstances(const std::filesystem::path& config, int limit = 0,
                                             const EnvConfig& base = {});

// `n` episodes of a training config's source with the seeds first_seed, first_seed + 1, ...
// (seeds its training never draws, for a held-out check), each run once with its seed, at
// `obs_radius`, in one group.
std::vector<EvalInstance> EpisodeInstances(const EpisodeSource& source, uint64_t first_seed, int n,
                                           int obs_radius, const std::string& group = "held-out");

// "bottleneck" (at `lengths`, default BottleneckTestLengths()), or a path to a benchmark config
// or a name in the data folder; throws std::invalid_argument otherwise, and when `lengths` is
// given with a benchmark config (whose instances are its own).
std::vector<EvalInstance> InstancesForSet(const std::string& set, int num_seeds, int limit = 0,
                                          const EnvConfig& base = {},
                                          const std::vector<int>& lengths = {});

}  // namespace srmt::env
