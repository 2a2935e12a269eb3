// Serving srmt_eval's instances to agent processes.
#include "env_server/dds/serve_eval.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "env_server/eval/eval_sets.hpp"
#include "env_server/render/svg_animation.hpp"

namespace srmt::env {

std::vector<EvalInstance> SrmtEvalInstances(const EvalSetOptions& o) {
  if (o.obs_size % 2 != 1) {
    throw std::invalid_argument(fmt::format("model observation size {} is not odd", o.obs_size));
  }
  EnvConfig base;
  base.observation_type = ObservationType::kSrmt;
  std::vector<EvalInstance> instances =
      o.set == "bottleneck"
          ? BottleneckInstances(o.lengths.empty() ? BottleneckTestLengths() : o.lengths,
                                o.num_seeds, base)
          : InstancesForSet(o.set, o.num_seeds, o.limit, base);
  for (auto& inst : instances) inst.config.obs_radius = o.obs_size / 2;
  return instances;
}

int MaxAgents(const std::vector<EvalInstance>& instances) {
  int n = 0;
  for (const auto& inst : instances) n = std::max(n, inst.config.ResolvedNumAgents());
  return n;
}

ServedEvaluation ServeEvaluation(transport::EnvServerChannels& channels,
                                 const std::vector<EvalInstance>& instances,
                                 const RemoteAgentsOptions& options,
                                 std::chrono::milliseconds wait_agents,
                                 std::function<void(int64_t, int32_t)> on_step) {
  RemoteAgentsPolicy policy(channels, options);
  policy.on_step = std::move(on_step);
  const int n = MaxAgents(instances);
  if (!policy.WaitForAgents(n, wait_agents)) {
    throw std::runtime_error(fmt::format("env server: not all of {} agents said hello within {} ms",
                                         n, wait_agents.count()));
  }
  EvalOptions eval;  // srmt_eval's defaults (learner::EvaluateSrmt), on one thread
  eval.num_threads = 1;
  ServedEvaluation out;
  out.episodes = RunEvaluation(instances, SharedPolicyFactory(policy), eval);
  out.groups = Summarize(instances, out.episodes);
  out.stats = policy.stats();
  return out;
}

namespace {

EpisodeFrame Frame(const Environment& env, const StepOutput& out) {
  EpisodeFrame f;
  f.positions = env.positions();
  f.targets = env.targets();
  f.active.assign(out.active.begin(), out.active.end());
  return f;
}

}  // namespace

std::vector<std::string> RenderServedEpisodes(const std::vector<EvalInstance>& instances,
                                              const ServedEvaluation& served,
                                              const std::string& dir) {
  std::filesystem::create_directories(dir);
  std::vector<std::string> files;
  size_t next = 0;  // into stats.actions: episodes were served one after another, in order
  for (size_t i = 0; i < served.episodes.size(); ++i) {
    const EpisodeResult& ep = served.episodes[i];
    const EvalInstance& inst = instances.at(ep.instance);
    EnvConfig config = inst.config;
    config.seed = ep.seed;
    Environment env(inst.grid, config);
    EnvBuffers buffers(env.num_agents(), env.obs_radius());
    const StepOutput out = buffers.view();
    env.Reset(ep.seed, out);
    EpisodeRecord record{inst.grid, env.obs_radius(), {Frame(env, out)}};
    const size_t A = size_t(env.num_agents());
    while (!env.done()) {
      if (next + A > served.stats.actions.size()) {
        throw std::runtime_error("render: fewer recorded actions than served steps");
      }
      env.Step(std::span<const int32_t>(served.stats.actions.data() + next, A), out);
      next += A;
      record.frames.push_back(Frame(env, out));
    }
    const EpisodeMetrics m = env.metrics();
    if (m.soc != ep.metrics.soc || m.steps != ep.metrics.steps || m.isr != ep.metrics.isr) {
      throw std::runtime_error(fmt::format(
          "render: episode {} replayed to SoC {} in {} steps, served SoC {} in {} steps", i, m.soc,
          m.steps, ep.metrics.soc, ep.metrics.steps));
    }
    const auto path = std::filesystem::path(dir) / fmt::format("episode-{}.svg", i);
    std::ofstream f(path);
    if (!f) throw std::runtime_error(fmt::format("cannot write '{}'", path.string()));
    f << RenderSvg(record);
    files.push_back(path.string());
  }
  return files;
}

std::string DescribeStats(const RemoteAgentsStats& s) {
  std::string text = fmt::format("steps served: {}; missed agent-steps: {}; step inputs resent: {}",
                                 s.steps, s.missed, s.resent);
  std::string by;
  for (size_t i = 0; i < s.missed_by_agent.size(); ++i) {
    if (s.missed_by_agent[i] > 0)
      by += fmt::format("{}agent {}: {}", by.empty() ? "" : ", ", i, s.missed_by_agent[i]);
  }
  if (!by.empty()) text += " (" + by + ")";
  if (!s.step_latency_us.empty()) {
    std::vector<double> v = s.step_latency_us;
    std::sort(v.begin(), v.end());
    text += fmt::format(
        "; step latency (observations out -> all actions in) median {:.0f} us, "
        "p90 {:.0f} us, max {:.0f} us over {} complete steps",
        v[v.size() / 2], v[v.size() * 9 / 10], v.back(), v.size());
  }
  return text;
}

}  // namespace srmt::env
