// One agent process: hello until the first observations, then per step snapshot + observation
// in, memory + action out.
#include "actor/agent/agent_process.hpp"

#include <fmt/format.h>

#include <chrono>
#include <optional>
#include <stdexcept>

#include "common/srmt/checkpoint.hpp"
#include "common/transport/decentralised_channel.hpp"

namespace srmt::actor {

namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

bool Older(int64_t episode, int32_t step, int64_t e2, int32_t s2) {
  return episode < e2 || (episode == e2 && step < s2);
}

}  // namespace

AgentProcessStats RunAgentProcess(const AgentProcessOptions& o, const std::atomic<bool>& stop) {
  const auto loaded = model::LoadCheckpoint<float>(o.weights);
  SrmtAgent agent(loaded.config(), loaded.params(), o.agent);
  const model::ModelConfig& m = agent.config();
  const int64_t O = int64_t(m.obs_channels) * m.obs_size * m.obs_size;

  transport::ParticipantConfig pc;
  pc.profiles_file = o.profiles;
  pc.domain_id = o.domain;
  pc.name = fmt::format("agent-{}", o.agent.agent_id);
  transport::Participant participant(pc);
  transport::AgentChannels channels(participant, o.env_server);

  AgentProcessStats stats;
  std::optional<transport::MemorySnapshotMessage> pending;
  int64_t episode = -1;
  bool started = false;
  auto last_obs = Clock::now();
  while (!stop.load()) {
    if (!started) {
      transport::AgentActionMessage hello;
      hello.env_id = 0;
      hello.agent_id = o.agent.agent_id;
      hello.episode = -1;
      hello.step = -1;
      channels.PublishAction(hello);
    }
    auto obs = channels.TakeObservations(milliseconds(started ? 100 : 200));
    if (!obs) {
      if (started && Clock::now() - last_obs > std::chrono::seconds(o.idle_exit_s)) break;
      continue;
    }
    // Behind (this agent missed a deadline): answer only the newest step.
    while (auto newer = channels.TakeObservations(std::chrono::nanoseconds(0))) {
      obs = std::move(newer);
      ++stats.skipped;
    }
    started = true;
    last_obs = Clock::now();
    const int a = o.agent.agent_id;
    if (a >= obs->num_agents) continue;  // this episode has fewer agents
    if (obs->obs_channels != m.obs_channels || obs->obs_size != m.obs_size) {
      throw std::runtime_error(fmt::format("agent {}: observation {}x{}x{}, model wants {}x{}x{}",
                                           a, obs->obs_channels, obs->obs_size, obs->obs_size,
                                           m.obs_channels, m.obs_size, m.obs_size));
    }
    if (obs->episode != episode) {
      episode = obs->episode;
      agent.BeginEpisode(uint64_t(episode));
    }
    // The snapshot of this step, written just before its observations.
    const auto deadline = Clock::now() + milliseconds(o.snapshot_wait_ms);
    while (!(pending && pending->episode == obs->episode && pending->step == obs->step)) {
      if (pending && !Older(pending->episode, pending->step, obs->episode, obs->step)) break;
      const auto left = deadline - Clock::now();
      if (left <= Clock::duration::zero()) break;
      pending = channels.TakeSnapshot(left);
    }
    if (!pending || pending->episode != obs->episode || pending->step != obs->step ||
        pending->num_agents != obs->num_agents || pending->hidden_size != m.hidden_size) {
      ++stats.no_snapshot;
      continue;
    }
    const int action =
        agent.Act(std::span<const float>(obs->observations.data() + int64_t(a) * O, size_t(O)),
                  pending->memory, obs->num_agents);
    transport::AgentMemoryMessage mem;
    mem.agent_id = a;
    mem.env_id = obs->env_id;
    mem.episode = obs->episode;
    mem.step = obs->step;
    mem.memory.assign(agent.memory().begin(), agent.memory().end());
    channels.PublishMemory(mem);
    transport::AgentActionMessage act;
    act.agent_id = a;
    act.env_id = obs->env_id;
    act.episode = obs->episode;
    act.step = obs->step;
    act.action = action;
    channels.PublishAction(act);
    ++stats.steps;
    if (o.max_steps > 0 && stats.steps >= o.max_steps) break;
  }
  return stats;
}

}  // namespace srmt::actor
