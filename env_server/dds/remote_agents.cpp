// Serving one environment's steps to agent processes.
#include "env_server/dds/remote_agents.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <set>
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
  bool RestartEpisode() override { return p_.RestartEpisode(); }

 private:
  EpisodePolicy& p_;
};

}  // namespace

void ServingLog::Begin(int32_t env_id, int64_t episode, const Environment& env, uint64_t seed) {
  std::lock_guard lock(mutex_);
  current_[env_id] = episodes_.size();
  running_.insert(env_id);
  episodes_.push_back(
      Episode{env_id, episode, env.grid(), env.config(), seed, env.num_agents(), {}, false});
}

void ServingLog::Step(int32_t env_id, std::span<const int32_t> actions) {
  std::lock_guard lock(mutex_);
  const auto it = current_.find(env_id);
  if (it == current_.end()) return;
  auto& a = episodes_[it->second].actions;
  a.insert(a.end(), actions.begin(), actions.end());
}

void ServingLog::RequestReset(int32_t env_id) {
  std::lock_guard lock(mutex_);
  if (env_id < 0 || env_id >= num_envs_) {
    throw std::invalid_argument(
        fmt::format("reset: no environment {} (this server has {})", env_id, num_envs_));
  }
  if (!running_.count(env_id)) {
    throw std::invalid_argument(fmt::format(
        "reset: environment {} has no episode running (not started yet, or served to the end)",
        env_id));
  }
  resets_.insert(env_id);
}

void ServingLog::EndServing() {
  std::lock_guard lock(mutex_);
  running_.clear();
  resets_.clear();
}

bool ServingLog::TakeReset(int32_t env_id) {
  std::lock_guard lock(mutex_);
  if (!resets_.erase(env_id)) return false;
  const auto it = current_.find(env_id);
  if (it != current_.end()) episodes_[it->second].restarted = true;
  return true;
}

std::vector<ServingLog::Episode> ServingLog::Episodes() const {
  std::lock_guard lock(mutex_);
  return episodes_;
}

void ServingLog::SetNumEnvs(int n) {
  std::lock_guard lock(mutex_);
  num_envs_ = n;
}

int ServingLog::num_envs() const {
  std::lock_guard lock(mutex_);
  return num_envs_;
}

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
    if (Clock::now() >= deadline) {
      std::string missing;
      for (int i = 0; i < num_agents && missing.size() < 200; ++i) {
        if (!seen[size_t(i)]) missing += fmt::format(" {}", i);
      }
      fmt::print(stderr, "env server: {} of {} agents said hello; missing:{}\n", count, num_agents,
                 missing);
      return false;
    }
    if (options_.agents_gone) {
      if (const std::string gone = options_.agents_gone(); !gone.empty()) {
        throw std::runtime_error(
            fmt::format("env server: {} of {} agents of environment {} said hello, and {}", count,
                        num_agents, options_.env_id, gone));
      }
    }
    const auto until = std::min(deadline, Clock::now() + std::chrono::milliseconds(200));
    for (const auto& a : channels_.TakeAnswers(options_.env_id, 1, until)) {
      if (a.env_id != options_.env_id || a.step != -1) continue;  // stale answers too
      if (a.agent_id >= 0 && a.agent_id < num_agents && !seen[size_t(a.agent_id)]) {
        seen[size_t(a.agent_id)] = 1;
        ++count;
      }
    }
  }
  return true;
}

void RemoteAgentsPolicy::BeginEpisode(const Environment& env, uint64_t seed) {
  ++episode_;
  step_ = 0;
  episode_actions_at_ = stats_.actions.size();
  if (options_.log) options_.log->Begin(options_.env_id, episode_, env, seed);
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

  transport::StepInputMessage& in = step_input_;  // reused: its vectors keep their capacity
  in.env_id = options_.env_id;
  in.episode = episode_;
  in.step = step_;
  in.num_agents = A;
  in.obs_channels = 3;
  in.obs_size = env.window();
  in.hidden_size = H;
  in.observations.assign(obs.observations.begin(), obs.observations.end());
  in.memory.assign(memory_.begin(), memory_.end());
  in.fresh.assign(fresh_.begin(), fresh_.end());
  const auto t0 = Clock::now();
  const auto deadline = t0 + options_.deadline;
  const bool resends = options_.resend.count() > 0;
  auto interval = std::chrono::duration_cast<Clock::duration>(options_.resend);
  auto resend_at = t0 + interval;
  channels_.PublishStep(in);

  // Each answer carries the agent's action and its new memory. Agents whose answer writer DDS
  // reports gone (a dead or hung process) are not waited for.
  std::vector<uint8_t> acted(size_t(A), 0);
  std::fill(actions.begin(), actions.end(), 0);
  int n_acted = 0;
  std::set<int32_t> gone = channels_.GoneAgents(options_.env_id);
  auto waiting_for = [&] {
    int n = 0;
    for (int i = 0; i < A; ++i) n += !acted[size_t(i)] && !gone.count(i);
    return n;
  };
  for (int want = waiting_for(); want > 0; want = waiting_for()) {
    const auto now = Clock::now();
    if (now >= deadline) break;
    if (resends && now >= resend_at) {  // a step input or some answers were lost
      channels_.PublishStep(in);
      ++stats_.resent;
      interval *= 2;
      resend_at = now + interval;
    }
    const auto until = resends ? std::min(deadline, resend_at) : deadline;
    for (auto& a : channels_.TakeAnswers(options_.env_id, size_t(want), until)) {
      if (a.env_id != options_.env_id || a.episode != episode_ || a.step != step_) continue;
      if (a.agent_id < 0 || a.agent_id >= A || acted[size_t(a.agent_id)]) continue;
      if (a.memory.size() != size_t(H)) continue;
      acted[size_t(a.agent_id)] = 1;
      actions[size_t(a.agent_id)] = (a.action >= 0 && a.action < 5) ? a.action : 0;
      std::copy(a.memory.begin(), a.memory.end(), memory_.begin() + ptrdiff_t(a.agent_id) * H);
      ++n_acted;
    }
    gone = channels_.GoneAgents(options_.env_id);
  }
  if (n_acted == A) {
    stats_.step_latency_us.push_back(
        std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
  }
  for (int i = 0; i < A; ++i) {
    fresh_[size_t(i)] = acted[size_t(i)];
    if (!acted[size_t(i)]) {
      actions[size_t(i)] = 0;  // stays in place; its last memory stays in the snapshot
      ++stats_.missed;
      ++stats_.missed_by_agent[size_t(i)];
      stats_.missed_gone += gone.count(i);
    }
  }
  if (options_.record_actions)
    stats_.actions.insert(stats_.actions.end(), actions.begin(), actions.end());
  if (options_.log) options_.log->Step(options_.env_id, actions);
  ++stats_.steps;
  ++step_;
}

bool RemoteAgentsPolicy::RestartEpisode() {
  if (!options_.log || !options_.log->TakeReset(options_.env_id)) return false;
  // The dropped episode's actions leave the record (it replays episode by episode).
  stats_.actions.resize(episode_actions_at_);
  ++stats_.restarts;
  return true;
}

EpisodePolicyFactory SharedPolicyFactory(RemoteAgentsPolicy& policy) {
  return
      [&policy]() -> std::unique_ptr<EpisodePolicy> { return std::make_unique<PolicyRef>(policy); };
}

}  // namespace srmt::env
