// Spawning the agents, serving the episodes, stopping the agents.
#include "actor/eval/decentralised_eval.hpp"

#include <fmt/format.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <thread>

#include "common/model/checkpoint.hpp"
#include "common/transport/decentralised_channel.hpp"
#include "common/transport/participant.hpp"

extern char** environ;

namespace srmt::actor {

namespace {

std::string FindAgentBinary(const std::string& given) {
  if (!given.empty()) return given;
  if (const char* e = std::getenv("SRMT_AGENT_BINARY"); e && *e) return e;
  const auto self = std::filesystem::read_symlink("/proc/self/exe").parent_path();
  for (const auto& p : {self / "srmt_agent", self / "../../actor/agent/srmt_agent"}) {
    if (std::filesystem::exists(p)) return std::filesystem::weakly_canonical(p).string();
  }
  throw std::runtime_error("srmt_agent not found: give --agent-binary or $SRMT_AGENT_BINARY");
}

std::string FindProfiles(const std::string& given) {
  if (!given.empty()) return given;
  if (const char* e = std::getenv("SRMT_DDS_PROFILES"); e && *e) return e;
  return SRMT_DEFAULT_DDS_PROFILES;
}

pid_t Spawn(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) {
    throw std::runtime_error(fmt::format("cannot start '{}'", args[0]));
  }
  return pid;
}

// SIGTERM, then SIGKILL after 5 s for any agent still running; reaps every one.
void StopAgents(const std::vector<pid_t>& pids) {
  for (pid_t p : pids) ::kill(p, SIGTERM);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  for (pid_t p : pids) {
    int status = 0;
    while (::waitpid(p, &status, WNOHANG) == 0) {
      if (std::chrono::steady_clock::now() > deadline) {
        ::kill(p, SIGKILL);
        ::waitpid(p, &status, 0);
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
}

}  // namespace

DecentralisedEvalResult RunDecentralisedEvaluation(const DecentralisedEvalOptions& o) {
  if (o.eval.checkpoint.empty()) {
    throw std::invalid_argument("--decentralised needs --checkpoint W.safetensors");
  }
  if (o.eval.temperature != 1.0f) {
    throw std::invalid_argument(
        "--temperature is not supported with --decentralised (the agents sample at 1)");
  }
  const auto config = model::LoadCheckpoint<float>(o.eval.checkpoint).config();
  env::EvalSetOptions set;
  set.set = o.eval.set;
  set.lengths = o.eval.lengths;
  set.num_seeds = o.eval.num_seeds;
  set.limit = o.eval.limit;
  set.obs_size = config.obs_size;
  set.path_planner = env::ParsePathPlanner(o.eval.path_planner, "--path-planner");
  const auto instances = o.instances.empty() ? env::SrmtEvalInstances(set) : o.instances;
  const int num_agents = env::MaxAgents(instances);

  const std::string agent = FindAgentBinary(o.agent_binary);
  const std::string profiles = FindProfiles(o.profiles);
  const int domain = o.domain >= 0 ? o.domain : 100 + int(::getpid() % 120);
  const std::string name =
      o.server_name.empty() ? fmt::format("env-server-{}", ::getpid()) : o.server_name;

  transport::Participant participant(transport::DecentralisedParticipant(profiles, domain, name));
  transport::EnvServerChannels channels(participant, name);

  DecentralisedEvalResult result;
  try {
    const int E = std::max(1, std::min(o.num_envs, int(std::max<size_t>(1, instances.size()))));
    for (int k = 0; k < E * num_agents; ++k) {
      const int e = k / num_agents, i = k % num_agents;
      std::vector<std::string> args = {agent,
                                       "--weights",
                                       o.eval.checkpoint,
                                       "--env-server",
                                       name,
                                       "--env-id",
                                       std::to_string(e),
                                       "--agent-id",
                                       std::to_string(i),
                                       "--domain",
                                       std::to_string(domain),
                                       "--profiles",
                                       profiles,
                                       "--seed",
                                       std::to_string(o.eval.seed),
                                       "--idle-exit-s",
                                       "120"};
      if (o.eval.greedy) args.push_back("--greedy");
      if (o.single_row) args.push_back("--single-row");
      result.agents.push_back(Spawn(args));
    }
    env::RemoteAgentsOptions remote;
    remote.agents_gone = [&result, num_agents]() -> std::string {
      for (size_t k = 0; k < result.agents.size(); ++k) {
        int status = 0;
        if (::waitpid(result.agents[k], &status, WNOHANG) == result.agents[k]) {
          return fmt::format(
              "agent process {} (environment {}, agent {}) has exited ({} {}) before it said "
              "hello: see its output above",
              result.agents[k], int(k) / num_agents, int(k) % num_agents,
              WIFEXITED(status) ? "status" : "signal",
              WIFEXITED(status) ? WEXITSTATUS(status) : WTERMSIG(status));
        }
      }
      return "";
    };
    remote.hidden_size = config.hidden_size;
    remote.deadline = std::chrono::milliseconds(o.deadline_ms);
    remote.resend = std::chrono::milliseconds(o.resend_ms);
    remote.record_actions = o.record_actions;
    std::function<void(int64_t, int32_t)> hook;
    if (o.on_step) {
      hook = [&](int64_t e, int32_t s) { o.on_step(e, s, result.agents); };
    }
    result.served = env::ServeEvaluation(channels, instances, remote,
                                         std::chrono::seconds(o.wait_agents_s), E, hook);
  } catch (...) {
    StopAgents(result.agents);
    throw;
  }
  StopAgents(result.agents);
  return result;
}

}  // namespace srmt::actor
