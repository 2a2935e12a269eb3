// The decentralised-execution topics (idl/decentralised.idl): per env step an env server
// publishes one StepInput (shared-memory snapshot + observations) and each agent process answers
// with one AgentOutput (memory + action). Plain structs here; docs/decentralised.md has the
// protocol and QoS.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "common/transport/participant.hpp"
#include "common/transport/topics.hpp"

namespace srmt::transport {

inline constexpr const char* kStepInputTopic = "srmt/decent/step_input";
inline constexpr const char* kAgentOutputTopic = "srmt/decent/agent_output";
inline constexpr const char* kServerRequestTopic = "srmt/decent/request";
inline constexpr const char* kServerReplyTopic = "srmt/decent/reply";

struct StepInputMessage {
  std::string server;
  uint64_t session = 0;  // filled in by PublishStep: the server channel's random run id
  int32_t env_id = 0;
  int64_t episode = 0;
  int32_t step = 0;
  int32_t num_agents = 0, obs_channels = 0, obs_size = 0, hidden_size = 0;
  std::vector<float> observations;  // (A, C, m, m)
  std::vector<float> memory;        // (A, H): the shared-memory snapshot
  std::vector<uint8_t> fresh;       // (A)
  int64_t publish_time_ns = 0;
};

struct AgentOutputMessage {
  std::string server;
  int32_t env_id = 0, agent_id = 0;
  int64_t episode = 0;
  int32_t step = 0;  // -1: hello
  int32_t action = 0;
  std::vector<float> memory;  // (H); empty in a hello
  int64_t publish_time_ns = 0;
};

struct ServerRequestMessage {
  std::string client;
  uint64_t request_id = 0;
  std::string kind;  // "metrics" | "render" | "reset"
  int32_t env_id = 0;
  int64_t episode = -1;
};

struct ServerReplyMessage {
  std::string client;
  uint64_t request_id = 0;
  bool ok = false;
  std::string error;
  std::string body;
};

// Both step topics use the decentralised profiles of deploy/profiles/*.xml (BEST_EFFORT,
// VOLATILE, KEEP_LAST 4 writer / 256 reader, up to 1024 env_id instances): a step's samples
// are small and each is needed once; the server resends a step input while answers are
// missing, and an agent that falls behind skips to the newest step by itself.
struct DecentralisedChannelOptions {
  std::string writer_profile = kDecentWriterProfile;
  std::string reader_profile = kDecentReaderProfile;
};

// The participant of an env server or agent: the small-segment profile where the file has one.
ParticipantConfig DecentralisedParticipant(std::string profiles_file, int domain_id,
                                           std::string name);

// The env server's side. Answers are taken on the DDS thread as they come (samples of another
// server name or type version are dropped and reported) and queued; the server's thread wakes
// once enough of them are there, not once per answer.
class EnvServerChannels {
 public:
  EnvServerChannels(Participant& participant, std::string server,
                    DecentralisedChannelOptions options = {});
  ~EnvServerChannels();
  void PublishStep(StepInputMessage& step);  // server name and time filled in
  // Waits until at least `want` answers of environment `env_id` are queued, an agent is found
  // gone or back (GoneAgents changed), or `deadline`, then returns all its queued answers
  // (empty: none came before the deadline). Several threads may wait, one per environment.
  std::vector<AgentOutputMessage> TakeAnswers(int32_t env_id, size_t want,
                                              std::chrono::steady_clock::time_point deadline);
  int matched_agents() const;  // agent processes whose answer writer matched
  // The agents of environment `env_id` whose answer writer no longer matches or DDS reports
  // not alive (it comes with the removal of the agent's participant when its lease runs out:
  // the process died or hangs; the profiles give these writers no liveliness lease of their
  // own, which cost a timer wake-up per step and did not fire on BEST_EFFORT topics in Fast
  // DDS 2.9.1 anyway); an agent leaves the set when it answers again. Agents that never
  // answered are not in it.
  std::set<int32_t> GoneAgents(int32_t env_id) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One agent process's side. `on_step` runs on the DDS thread for the newest step input of this
// server's environment `env_id` (older ones queued behind it are counted in skipped() and
// dropped; other environments' are ignored): the agent infers and answers from there, so a
// step costs no hand-off to another thread.
class AgentChannels {
 public:
  using StepHandler = std::function<void(StepInputMessage& step)>;
  AgentChannels(Participant& participant, std::string server, int32_t env_id, StepHandler on_step,
                DecentralisedChannelOptions options = {});
  ~AgentChannels();
  void PublishAnswer(AgentOutputMessage& answer);  // server name and time filled in
  int64_t skipped() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The env server's query service: `handler` runs on the DDS thread for each request of this
// server and its reply goes back to the asker (request and reply topics: the metrics profiles,
// RELIABLE).
class EnvServerQueries {
 public:
  using Handler = std::function<ServerReplyMessage(const ServerRequestMessage&)>;
  EnvServerQueries(Participant& participant, std::string server, Handler handler);
  ~EnvServerQueries();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A client of an env server's query service (srmt_env_client).
class EnvServerClient {
 public:
  EnvServerClient(Participant& participant, std::string server, std::string client);
  ~EnvServerClient();
  // Sends the request (client and request_id filled in) until the server has matched and
  // replied, or `timeout`; nullopt: no reply.
  std::optional<ServerReplyMessage> Ask(ServerRequestMessage request,
                                        std::chrono::milliseconds timeout);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace srmt::transport
