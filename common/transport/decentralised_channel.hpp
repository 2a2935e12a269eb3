// The decentralised-execution topics (idl/decentralised.idl): an env server publishes each
// step's shared-memory snapshot and observations; each agent process answers with its memory
// and action. Plain structs here; docs/decentralised.md has the protocol and QoS.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/transport/participant.hpp"

namespace srmt::transport {

inline constexpr const char* kEnvObservationsTopic = "srmt/decent/observations";
inline constexpr const char* kMemorySnapshotTopic = "srmt/decent/snapshot";
inline constexpr const char* kAgentActionTopic = "srmt/decent/actions";
inline constexpr const char* kAgentMemoryTopic = "srmt/decent/memory";

struct EnvObservationsMessage {
  std::string server;
  int32_t env_id = 0;
  int64_t episode = 0;
  int32_t step = 0;
  int32_t num_agents = 0, obs_channels = 0, obs_size = 0;
  std::vector<float> observations;  // (A, C, m, m)
  int64_t publish_time_ns = 0;
};

struct MemorySnapshotMessage {
  std::string server;
  int32_t env_id = 0;
  int64_t episode = 0;
  int32_t step = 0;
  int32_t num_agents = 0, hidden_size = 0;
  std::vector<float> memory;   // (A, H)
  std::vector<uint8_t> fresh;  // (A)
};

struct AgentActionMessage {
  std::string server;
  int32_t env_id = 0, agent_id = 0;
  int64_t episode = 0;
  int32_t step = 0;  // -1: hello
  int32_t action = 0;
  int64_t publish_time_ns = 0;
};

struct AgentMemoryMessage {
  std::string server;
  int32_t env_id = 0, agent_id = 0;
  int64_t episode = 0;
  int32_t step = 0;
  std::vector<float> memory;  // (H)
};

// Every topic uses the metrics profiles (RELIABLE, VOLATILE, KEEP_LAST 16 writer / 64 reader):
// a step's samples are small and each is needed once; an agent that falls behind skips to the
// newest step by itself.
struct DecentralisedChannelOptions {
  std::string writer_profile = "srmt_metrics_writer";
  std::string reader_profile = "srmt_metrics_reader";
};

// The env server's side. Readers drop samples of another server name or type version.
class EnvServerChannels {
 public:
  EnvServerChannels(Participant& participant, std::string server,
                    DecentralisedChannelOptions options = {});
  ~EnvServerChannels();
  void PublishSnapshot(MemorySnapshotMessage& snapshot);           // server name filled in
  void PublishObservations(EnvObservationsMessage& observations);  // server, time filled in
  std::optional<AgentActionMessage> TakeAction(std::chrono::nanoseconds timeout);
  std::optional<AgentMemoryMessage> TakeMemory(std::chrono::nanoseconds timeout);
  int matched_agents() const;  // agent processes whose action writer matched

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One agent process's side.
class AgentChannels {
 public:
  AgentChannels(Participant& participant, std::string server,
                DecentralisedChannelOptions options = {});
  ~AgentChannels();
  std::optional<EnvObservationsMessage> TakeObservations(std::chrono::nanoseconds timeout);
  std::optional<MemorySnapshotMessage> TakeSnapshot(std::chrono::nanoseconds timeout);
  void PublishMemory(AgentMemoryMessage& memory);
  void PublishAction(AgentActionMessage& action);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace srmt::transport
