// One agent process: hello until the first step input, then, per step on the DDS thread that
// delivers it, snapshot + observation in, memory + action out.
#include "actor/agent/agent_process.hpp"

#include <fmt/format.h>

#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>

#include "common/model/checkpoint.hpp"
#include "common/transport/decentralised_channel.hpp"

namespace srmt::actor {

namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

bool Older(int64_t episode, int32_t step, int64_t e2, int32_t s2) {
  return episode < e2 || (episode == e2 && step < s2);
}

// A step input this agent's model cannot read (other observation or memory sizes, or arrays
// of other lengths) is an error that names both.
void CheckStepInput(int a, const transport::StepInputMessage& in, const model::ModelConfig& m) {
  const int64_t O = int64_t(m.obs_channels) * m.obs_size * m.obs_size;
  if (in.obs_channels != m.obs_channels || in.obs_size != m.obs_size ||
      in.hidden_size != m.hidden_size) {
    throw std::runtime_error(
        fmt::format("agent {}: step input has observations {}x{}x{} and memory {}, the model wants "
                    "{}x{}x{} and {}",
                    a, in.obs_channels, in.obs_size, in.obs_size, in.hidden_size, m.obs_channels,
                    m.obs_size, m.obs_size, m.hidden_size));
  }
  if (int64_t(in.observations.size()) != int64_t(in.num_agents) * O ||
      int64_t(in.memory.size()) != int64_t(in.num_agents) * m.hidden_size) {
    throw std::runtime_error(
        fmt::format("agent {}: step input of {} agents carries {} observation and {} memory values",
                    a, in.num_agents, in.observations.size(), in.memory.size()));
  }
}

// The hello an agent sends until its first step input: no episode, no step.
transport::AgentOutputMessage Hello(int a, int env_id) {
  transport::AgentOutputMessage hello;
  hello.agent_id = a;
  hello.env_id = env_id;
  hello.episode = -1;
  hello.step = -1;
  return hello;
}

}  // namespace

AgentProcessStats RunAgentProcess(const AgentProcessOptions& o, const std::atomic<bool>& stop) {
  const auto loaded = model::LoadCheckpoint<float>(o.weights);
  SrmtAgent agent(loaded.config(), loaded.params(), o.agent);
  const model::ModelConfig& m = agent.config();
  const int64_t O = int64_t(m.obs_channels) * m.obs_size * m.obs_size;
  const int a = o.agent.agent_id;

  transport::Participant participant(
      transport::DecentralisedParticipant(o.profiles, o.domain, fmt::format("agent-{}", a)));

  // Shared between the DDS thread (the step handler) and this one.
  std::mutex mutex;
  std::condition_variable changed;
  AgentProcessStats stats;
  bool started = false, done = false;
  std::exception_ptr error;
  Clock::time_point last_step = Clock::now();
  int64_t episode = -1;
  uint64_t session = 0;  // the server run of `episode` and `last`
  transport::AgentChannels* answer_to = nullptr;
  // The last answer: a step input that comes again (the server resends while answers are
  // missing) is answered from it, not inferred again (the memory would advance twice).
  std::optional<transport::AgentOutputMessage> last;

  auto on_step = [&](transport::StepInputMessage& in) {
    transport::AgentChannels* to = nullptr;
    bool finished = false;
    // The main thread is woken only when it has something to do: the first step (no more
    // hellos) and the end (max_steps reached, or an error); a wake-up per step cost a context
    // switch per agent and step.
    bool wake = false;
    {
      std::lock_guard lock(mutex);
      wake = !started;
      started = true;
      last_step = Clock::now();
      to = answer_to;
      finished = done;
    }
    if (!to) return;
    try {
      if (a >= in.num_agents) return;  // this episode has fewer agents
      // Older than the step last answered: a late copy (a resend overtaken by the next step,
      // or reordered on UDP); inferring it would restart or rewind this agent's memory.
      if (last && session == in.session && Older(in.episode, in.step, last->episode, last->step)) {
        std::lock_guard lock(mutex);
        ++stats.stale;
        return;
      }
      if (last && session == in.session && last->episode == in.episode && last->step == in.step) {
        transport::AgentOutputMessage again = *last;
        to->PublishAnswer(again);
        std::lock_guard lock(mutex);
        ++stats.repeated;
        return;
      }
      if (finished) return;  // max_steps reached or failed: only repeats are answered
      CheckStepInput(a, in, m);
      if (in.episode != episode || in.session != session) {  // a new episode or server run
        episode = in.episode;
        session = in.session;
        agent.BeginEpisode(uint64_t(episode));
      }
      const int action =
          agent.Act(std::span<const float>(in.observations.data() + int64_t(a) * O, size_t(O)),
                    in.memory, in.num_agents);
      transport::AgentOutputMessage out;
      out.agent_id = a;
      out.env_id = in.env_id;
      out.episode = in.episode;
      out.step = in.step;
      out.action = action;
      out.memory.assign(agent.memory().begin(), agent.memory().end());
      last = out;
      to->PublishAnswer(out);
      std::lock_guard lock(mutex);
      ++stats.steps;
      if (o.max_steps > 0 && stats.steps >= o.max_steps) {
        done = true;
        wake = true;
      }
    } catch (...) {
      std::lock_guard lock(mutex);
      error = std::current_exception();
      done = true;
      wake = true;
    }
    if (wake) changed.notify_one();
  };
  transport::AgentChannels channels(participant, o.env_server, o.env_id, on_step);
  {
    std::lock_guard lock(mutex);
    answer_to = &channels;
  }

  const auto t_start = Clock::now();
  std::unique_lock lock(mutex);
  while (!stop.load() && !done) {
    if (!started && Clock::now() - t_start > std::chrono::seconds(o.idle_exit_s)) {
      throw std::runtime_error(fmt::format(
          "no observations from env server '{}' (env {}) on DDS domain {} in {} s: is the server "
          "running, and are --env-server and --domain its own?",
          o.env_server, o.env_id, o.domain, o.idle_exit_s));
    }
    if (!started) {
      lock.unlock();
      transport::AgentOutputMessage hello = Hello(a, o.env_id);
      channels.PublishAnswer(hello);
      lock.lock();
      changed.wait_for(lock, milliseconds(200));
      continue;
    }
    if (Clock::now() - last_step > std::chrono::seconds(o.idle_exit_s)) break;
    changed.wait_for(lock, milliseconds(100));
  }
  done = true;  // the handler answers no new steps (repeats of the last one still)
  stats.skipped = channels.skipped();
  if (error) std::rethrow_exception(error);
  return stats;
}

}  // namespace srmt::actor
