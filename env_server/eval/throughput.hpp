// Environment throughput: agent-steps per second (env steps x agents) of an EnvPool driven by
// seeded random actions, as `srmt_env bench` and bench/ report it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "env_server/env/env_config.hpp"
#include "env_server/map/grid.hpp"

namespace srmt::env {

struct ThroughputOptions {
  int num_envs = 16;
  int num_threads = 1;
  int min_steps = 200;       // pool steps at least
  double min_seconds = 1.0;  // and at least this long
  int repeats = 3;           // the median of this many timed runs is reported
  uint64_t seed = 0;
};

struct ThroughputResult {
  double agent_steps_per_s = 0.0;  // median over repeats
  std::vector<double> runs;        // each repeat's figure
  int64_t agent_steps = 0;         // in the last repeat
  double seconds = 0.0;            // of the last repeat
};

// Steps an auto-resetting pool of `options.num_envs` copies of (grid, config) with uniformly
// random actions (a pre-drawn ring, so the timing is the environment's, not the RNG's).
ThroughputResult MeasureThroughput(const Grid& grid, const EnvConfig& config,
                                   const ThroughputOptions& options);

}  // namespace srmt::env
