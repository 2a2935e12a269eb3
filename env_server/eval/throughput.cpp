// Timed random-action runs of an EnvPool.
#include "env_server/eval/throughput.hpp"

#include <algorithm>
#include <chrono>

#include "common/util/rng.hpp"
#include "env_server/env/env_pool.hpp"

namespace srmt::env {

ThroughputResult MeasureThroughput(const Grid& grid, const EnvConfig& config,
                                   const ThroughputOptions& options) {
  PoolConfig pc;
  pc.num_envs = options.num_envs;
  pc.num_threads = options.num_threads;
  pc.seed = options.seed;
  pc.auto_reset = true;
  EnvPool pool(pc, {grid}, config);
  const size_t per_step = size_t(pool.num_envs()) * size_t(pool.num_agents());
  constexpr size_t kRing = 64;
  std::vector<int32_t> actions(per_step * kRing);
  util::Rng rng(util::DeriveSeed(options.seed, 0xBE7C));
  for (auto& a : actions) a = int32_t(rng.Below(kNumActions));

  using Clock = std::chrono::steady_clock;
  ThroughputResult result;
  pool.Reset();
  // Warm-up: distance caches, first allocations.
  for (size_t s = 0; s < 20; ++s) {
    pool.Step({actions.data() + (s % kRing) * per_step, per_step});
  }
  for (int rep = 0; rep < std::max(1, options.repeats); ++rep) {
    size_t steps = 0;
    const auto t0 = Clock::now();
    double elapsed = 0.0;
    while (true) {
      for (int k = 0; k < 50; ++k, ++steps) {
        pool.Step({actions.data() + (steps % kRing) * per_step, per_step});
      }
      elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
      if (steps >= size_t(options.min_steps) && elapsed >= options.min_seconds) break;
    }
    result.agent_steps = int64_t(steps * per_step);
    result.seconds = elapsed;
    result.runs.push_back(double(result.agent_steps) / elapsed);
  }
  std::vector<double> sorted = result.runs;
  std::sort(sorted.begin(), sorted.end());
  result.agent_steps_per_s = sorted[sorted.size() / 2];
  return result;
}

}  // namespace srmt::env
