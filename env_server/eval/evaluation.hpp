// Evaluation of a policy over a set of instances and seeds: episode metrics, grouped, with 95%
// confidence intervals, printed as a table and written as CSV / JSON.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <ostream>
#include <span>
#include <string>
#include <vector>

#include "env_server/env/env_config.hpp"
#include "env_server/env/environment.hpp"
#include "env_server/env/metrics.hpp"
#include "env_server/eval/stats.hpp"
#include "env_server/map/grid.hpp"

namespace srmt::env {

// One environment to evaluate on; `group` labels the row it is aggregated into (e.g. "L=30" or
// "validation-random-seed-000/a=32") and `x` the number a plot puts on its axis (e.g. L).
struct EvalInstance {
  std::string group;
  double x = 0.0;
  Grid grid;
  EnvConfig config;
  // Run once with config.seed (instances whose starts were drawn for that seed) instead of once
  // per evaluation seed.
  bool fixed_seed = false;
  // Benchmark instances: the map's name and the config's grid_search keys in file order (of
  // "map_name", "num_agents", "seed"), the instance's key in the published results.
  std::string map_name;
  std::vector<std::string> grid_search;
};

// Acts in one environment, one episode at a time. Implementations: the baseline policies here,
// the trained SRMT policy in the learner's evaluation.
class EpisodePolicy {
 public:
  virtual ~EpisodePolicy() = default;
  virtual void BeginEpisode(const Environment& env, uint64_t seed) = 0;
  // `obs`: the buffers the last Reset/Step wrote. Writes one action per agent.
  virtual void Act(const Environment& env, const StepOutput& obs, std::span<int32_t> actions) = 0;
  // Asked after every step: true starts the episode again from its seed (the partial episode
  // is dropped; BeginEpisode is called again). A served environment's "reset" request.
  virtual bool RestartEpisode() { return false; }
};

// Creates one policy per evaluation thread.
using EpisodePolicyFactory = std::function<std::unique_ptr<EpisodePolicy>()>;

// A baseline of env/policies.hpp ("shortest-path", "random") as an EpisodePolicy factory.
EpisodePolicyFactory BaselinePolicyFactory(const std::string& name);

// What pogema-benchmark's wrappers add to an episode's metrics (pogema-benchmark
// algorithms/create_env.py CollisionsMetricWrapper, POGEMA 1.3 AgentsDensityWrapper and
// RuntimeMetricWrapper).
struct WrapperMetrics {
  // Move actions (not 0) after which the agent stood where it was: into an obstacle (the map's
  // edge included) or, otherwise, blocked by agents. Episode totals over agents and steps.
  int64_t a_collisions = 0;
  int64_t o_collisions = 0;
  // Per step, the mean over agents of (agents in its window, itself included) / (cells of its
  // window that are not obstacles), averaged over the reset and every step. The window is that
  // of the benchmark's observation radius (5), whatever radius the environment runs with.
  double avg_agents_density = 0.0;
  // Seconds spent choosing actions (BeginEpisode and every Act) in the episode.
  double runtime = 0.0;
};

struct EpisodeResult {
  size_t instance = 0;  // index into the instance list
  uint64_t seed = 0;
  rollout::EpisodeMetrics metrics;
  WrapperMetrics wrapper;
};

// Counts POGEMA's wrapper metrics step by step (collisions and density; runtime is timed by
// RunEvaluation).
class WrapperMetricsTracker {
 public:
  // The benchmark's environments keep POGEMA's default obs_radius, which its density counts in.
  static constexpr int kBenchmarkObsRadius = 5;
  explicit WrapperMetricsTracker(int density_radius = kBenchmarkObsRadius)
      : density_radius_(density_radius) {}

  // After Reset: the starting positions.
  void Begin(const Environment& env);
  // After Step(actions).
  void Record(const Environment& env, std::span<const int32_t> actions);
  WrapperMetrics result() const;

 private:
  void AddDensity(const Environment& env);
  int density_radius_;
  std::vector<Pos> previous_;
  int64_t a_collisions_ = 0, o_collisions_ = 0;
  double density_sum_ = 0.0;
  int64_t density_steps_ = 0;
};

struct GroupResult {
  std::string group;
  double x = 0.0;
  int episodes = 0;
  MeanCi isr, csr, soc, makespan, throughput;
  MeanCi runtime;         // seconds of action choice per episode
  bool lifelong = false;  // on_target restart: throughput is the measure, ISR..makespan say nothing
  // One-shot episodes: each episode's CSR is 0 or 1 (all agents on their goals or not), so the
  // CSR is a success rate over the episode seeds: its 95% Wilson interval (in [0, 1]; the
  // tables print it, csr.ci95 is the t half-width kept for older readers of the CSV/JSON).
  Interval csr_wilson{0.0, 1.0};
};

// What a table was made of, printed above it and stored with its CSV and JSON. Empty fields are
// left out.
struct EvalContext {
  std::string policy;   // "pibt", or the checkpoint's path
  std::string weights;  // a checkpoint's "weights version 60, 1200128 agent-steps"
  std::string actions;  // "sampled", "greedy", "sampled at T = 0.7", "planner"
  std::string set;      // "bottleneck" or the benchmark config
  int seeds = 0;        // episode seeds per instance (0: not said)
  std::string extra;    // anything else worth a word (e.g. "decentralised, 2 envs")

  // "policy pibt | actions planner | set bottleneck | 10 seeds per instance".
  std::string Describe() const;
};

struct EvalOptions {
  // Episode seeds seed_offset + 0..num_seeds-1 for each instance without a fixed seed.
  int num_seeds = 10;
  uint64_t seed_offset = 0;
  int num_threads = 1;
};

// Runs every (instance, seed) episode to its end. Deterministic for the same inputs, whatever
// num_threads is.
std::vector<EpisodeResult> RunEvaluation(std::span<const EvalInstance> instances,
                                         const EpisodePolicyFactory& factory,
                                         const EvalOptions& options);

// Aggregates episodes by instance group (in first-seen order of the instance list).
std::vector<GroupResult> Summarize(std::span<const EvalInstance> instances,
                                   std::span<const EpisodeResult> episodes);

// The table: the context line first (when given), then one row per group; a mean carries its
// 95% CI only where n >= 2; lifelong groups show throughput alone, one-shot groups ISR, CSR,
// SoC and makespan (their throughput is goals / max_episode_steps, nothing new).
void PrintTable(std::ostream& os, std::span<const GroupResult> groups,
                const EvalContext& context = {});
// Every metric of every group (CI columns empty where n < 2), the context in columns of its own.
void WriteCsv(std::ostream& os, std::span<const GroupResult> groups,
              const EvalContext& context = {});
// {"context": {...}, "groups": [one object per group]}.
std::string ToJson(std::span<const GroupResult> groups, const EvalContext& context = {});
// Back from ToJson's text (or an older bare array of groups); `context` gets the context when
// given. Throws std::invalid_argument naming `source` on anything else.
std::vector<GroupResult> GroupsFromJson(const std::string& text, const std::string& source,
                                        EvalContext* context = nullptr);

}  // namespace srmt::env
