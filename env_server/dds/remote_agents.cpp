// Serving one environment's steps to agent processes.
#include "env_server/dds/remote_agents.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>

#include "common/util/check.hpp"

namespace srmt::env {

namespace {

using Clock = std::chrono::steady_clock;

// Forwards to a policy owned elsewhere (RunEvaluation owns what its factory makes).
class PolicyRef : public EpisodePolicy {
 public:
  explicit PolicyRef(EpisodePolicy& p) : p_(p) {}
  void BeginEpisode(const Environment& env, uint64_t seed) override { p_.BeginEpisode(env, seed); }
  void Act(const Environment& env, const StepOutput& obs, std::span<int32_t> actions) override {
    p_.Act(env, obs, actions);
  }

 private:
  EpisodePolicy& p_;
};

}  // namespace

RemoteAgentsPolicy::RemoteAgentsPolicy(transport::EnvServerChannels& channels,
                                       RemoteAgentsOptions options)
    : channels_(channels), options_(options) {
  SRMT_CHECK_GT(options_.hidden_size, 0);
}

bool RemoteAgentsPolicy::WaitForAgents(int num_agents, std::chrono::milliseconds timeout) {
  std::vector<uint8_t> seen(size_t(num_agents), 0);
  int count = 0;
  const auto deadline = Clock::now() + timeout;
  while (count < num_agents) {
    const auto left = deadline - Clock::now();
    if (left <= Clock::duration::zero()) {
      std::string missing;
      for (int i = 0; i < num_agents && missing.size() < 200; ++i) {
        if (!seen[size_t(i)]) missing += fmt::format(" {}", i);
      }
      fmt::print(stderr, "env server: {} of {} agents said hello; missing:{}\n", count, num_agents,
                 missing);
      return false;
    }
    auto a = channels_.TakeAction(left);
    if (!a || a->env_id != options_.env_id || a->step != -1) continue;  // stale answers too
    if (a->agent_id >= 0 && a->agent_id < num_agents && !seen[size_t(a->agent_id)]) {
      seen[size_t(a->agent_id)] = 1;
      ++count;
    }
  }
  return true;
}

void RemoteAgentsPolicy::BeginEpisode(const Environment& env, uint64_t) {
  ++episode_;
  step_ = 0;
  const size_t A = size_t(env.num_agents());
  memory_.assign(A * size_t(options_.hidden_size), 0.0f);
  fresh_.assign(A, 1);
  if (stats_.missed_by_agent.size() < A) stats_.missed_by_agent.resize(A, 0);
}

void RemoteAgentsPolicy::Act(const Environment& env, const StepOutput& obs,
                             std::span<int32_t> actions) {
  const int A = env.num_agents();
  const int H = options_.hidden_size;
  SRMT_CHECK_EQ(actions.size(), size_t(A));
  SRMT_CHECK_EQ(memory_.size(), size_t(A) * size_t(H));
  if (on_step) on_step(episode_, step_);

  transport::MemorySnapshotMessage snap;
  snap.env_id = options_.env_id;
  snap.episode = episode_;
  snap.step = step_;
  snap.num_agents = A;
  snap.hidden_size = H;
  snap.memory = memory_;
  snap.fresh = fresh_;
  channels_.PublishSnapshot(snap);
  transport::EnvObservationsMessage om;
  om.env_id = options_.env_id;
  om.episode = episode_;
  om.step = step_;
  om.num_agents = A;
  om.obs_channels = 3;
  om.obs_size = env.window();
  om.observations.assign(obs.observations.begin(), obs.observations.end());
  const auto t0 = Clock::now();
  const auto deadline = t0 + options_.deadline;
  channels_.PublishObservations(om);

  std::vector<uint8_t> acted(size_t(A), 0), remembered(size_t(A), 0);
  std::fill(actions.begin(), actions.end(), 0);
  int n_acted = 0;
  while (n_acted < A) {
    const auto left = deadline - Clock::now();
    if (left <= Clock::duration::zero()) break;
    auto a = channels_.TakeAction(left);
    if (!a || a->env_id != options_.env_id || a->episode != episode_ || a->step != step_) continue;
    if (a->agent_id < 0 || a->agent_id >= A || acted[size_t(a->agent_id)]) continue;
    acted[size_t(a->agent_id)] = 1;
    actions[size_t(a->agent_id)] = (a->action >= 0 && a->action < 5) ? a->action : 0;
    ++n_acted;
  }
  if (n_acted == A) {
    stats_.step_latency_us.push_back(
        std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
  }
  // An agent writes its memory before its action, so the memories of those that acted are
  // (almost always) here already; wait for them within the same deadline.
  int n_remembered = 0;
  while (n_remembered < n_acted) {
    const auto left = deadline - Clock::now();
    auto m = channels_.TakeMemory(std::max<std::chrono::nanoseconds>(left, {}));
    if (!m) break;
    if (m->env_id != options_.env_id || m->episode != episode_ || m->step != step_) continue;
    if (m->agent_id < 0 || m->agent_id >= A || remembered[size_t(m->agent_id)]) continue;
    if (m->memory.size() != size_t(H)) continue;
    remembered[size_t(m->agent_id)] = 1;
    std::copy(m->memory.begin(), m->memory.end(), memory_.begin() + ptrdiff_t(m->agent_id) * H);
    if (acted[size_t(m->agent_id)]) ++n_remembered;
  }
  for (int i = 0; i < A; ++i) {
    fresh_[size_t(i)] = remembered[size_t(i)];
    if (!acted[size_t(i)]) {
      actions[size_t(i)] = 0;  // stays in place
      ++stats_.missed;
      ++stats_.missed_by_agent[size_t(i)];
    }
  }
  if (options_.record_actions)
    stats_.actions.insert(stats_.actions.end(), actions.begin(), actions.end());
  ++stats_.steps;
  ++step_;
}

EpisodePolicyFactory SharedPolicyFactory(RemoteAgentsPolicy& policy) {
  return
      [&policy]() -> std::unique_ptr<EpisodePolicy> { return std::make_unique<PolicyRef>(policy); };
}

}  // namespace srmt::env
