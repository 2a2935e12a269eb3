// Serving srmt_eval's instances to agent processes.
#include "env_server/dds/serve_eval.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>

#include "env_server/eval/eval_sets.hpp"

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

std::string DescribeStats(const RemoteAgentsStats& s) {
  std::string text = fmt::format("steps served: {}; missed agent-steps: {}", s.steps, s.missed);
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
