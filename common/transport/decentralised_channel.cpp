// Writers and readers of the decentralised-execution topics.
#include "common/transport/decentralised_channel.hpp"

#include <fmt/format.h>

#include <stdexcept>

#include "common/transport/dds_entities.hpp"
#include "common/transport/idl_conversions.hpp"
#include "srmt_idl/decentralisedPubSubTypes.h"

namespace srmt::transport {

namespace {

template <class W, class S>
void WriteOrThrow(W& writer, S& sample, const char* what) {
  const auto rc = writer.Write(sample);
  if (rc != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error(fmt::format("dds: writing {} failed (code {})", what, rc()));
  }
}

// Takes the next sample of `server` with the current type version; others are reported.
template <class R, class S>
bool TakeMine(R& reader, S& s, const std::string& server, std::chrono::nanoseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (true) {
    const auto left = deadline - std::chrono::steady_clock::now();
    if (!reader.Take(s, std::max<std::chrono::nanoseconds>(left, {}))) return false;
    if (s.server() != server) continue;
    if (s.type_version() != msg::DECENTRALISED_TYPE_VERSION) {
      reader.events().Report(EventKind::kSampleInvalid, reader.topic(),
                             fmt::format("type version {}, expected {}", s.type_version(),
                                         msg::DECENTRALISED_TYPE_VERSION));
      continue;
    }
    return true;
  }
}

}  // namespace

struct EnvServerChannels::Impl {
  std::string server;
  DdsWriter<msg::MemorySnapshotPubSubType> snapshot;
  DdsWriter<msg::EnvObservationsPubSubType> observations;
  DdsReader<msg::AgentActionPubSubType> actions;
  DdsReader<msg::AgentMemoryPubSubType> memory;
  Impl(Participant& p, std::string name, const DecentralisedChannelOptions& o)
      : server(std::move(name)),
        snapshot(p.impl(), kMemorySnapshotTopic, o.writer_profile),
        observations(p.impl(), kEnvObservationsTopic, o.writer_profile),
        actions(p.impl(), kAgentActionTopic, o.reader_profile),
        memory(p.impl(), kAgentMemoryTopic, o.reader_profile) {}
};

EnvServerChannels::EnvServerChannels(Participant& participant, std::string server,
                                     DecentralisedChannelOptions options)
    : impl_(std::make_unique<Impl>(participant, std::move(server), options)) {}
EnvServerChannels::~EnvServerChannels() = default;

void EnvServerChannels::PublishSnapshot(MemorySnapshotMessage& m) {
  msg::MemorySnapshot s;
  s.type_version(msg::DECENTRALISED_TYPE_VERSION);
  s.server(impl_->server);
  s.env_id(m.env_id);
  s.episode(m.episode);
  s.step(m.step);
  s.num_agents(m.num_agents);
  s.hidden_size(m.hidden_size);
  s.memory(std::move(m.memory));
  s.fresh(std::move(m.fresh));
  WriteOrThrow(impl_->snapshot, s, "memory snapshot");
  m.memory = std::move(s.memory());
  m.fresh = std::move(s.fresh());
}

void EnvServerChannels::PublishObservations(EnvObservationsMessage& m) {
  msg::EnvObservations s;
  s.type_version(msg::DECENTRALISED_TYPE_VERSION);
  s.server(impl_->server);
  s.env_id(m.env_id);
  s.episode(m.episode);
  s.step(m.step);
  s.num_agents(m.num_agents);
  s.obs_channels(m.obs_channels);
  s.obs_size(m.obs_size);
  s.observations(std::move(m.observations));
  m.publish_time_ns = NowNs();
  s.publish_time_ns(m.publish_time_ns);
  WriteOrThrow(impl_->observations, s, "observations");
  m.observations = std::move(s.observations());
}

std::optional<AgentActionMessage> EnvServerChannels::TakeAction(std::chrono::nanoseconds timeout) {
  msg::AgentAction s;
  if (!TakeMine(impl_->actions, s, impl_->server, timeout)) return std::nullopt;
  return AgentActionMessage{s.server(), s.env_id(), s.agent_id(),       s.episode(),
                            s.step(),   s.action(), s.publish_time_ns()};
}

std::optional<AgentMemoryMessage> EnvServerChannels::TakeMemory(std::chrono::nanoseconds timeout) {
  msg::AgentMemory s;
  if (!TakeMine(impl_->memory, s, impl_->server, timeout)) return std::nullopt;
  return AgentMemoryMessage{s.server(),  s.env_id(), s.agent_id(),
                            s.episode(), s.step(),   std::move(s.memory())};
}

int EnvServerChannels::matched_agents() const { return impl_->actions.listener().matched().Get(); }

struct AgentChannels::Impl {
  std::string server;
  DdsReader<msg::EnvObservationsPubSubType> observations;
  DdsReader<msg::MemorySnapshotPubSubType> snapshot;
  DdsWriter<msg::AgentMemoryPubSubType> memory;
  DdsWriter<msg::AgentActionPubSubType> actions;
  Impl(Participant& p, std::string name, const DecentralisedChannelOptions& o)
      : server(std::move(name)),
        observations(p.impl(), kEnvObservationsTopic, o.reader_profile),
        snapshot(p.impl(), kMemorySnapshotTopic, o.reader_profile),
        memory(p.impl(), kAgentMemoryTopic, o.writer_profile),
        actions(p.impl(), kAgentActionTopic, o.writer_profile) {}
};

AgentChannels::AgentChannels(Participant& participant, std::string server,
                             DecentralisedChannelOptions options)
    : impl_(std::make_unique<Impl>(participant, std::move(server), options)) {}
AgentChannels::~AgentChannels() = default;

std::optional<EnvObservationsMessage> AgentChannels::TakeObservations(
    std::chrono::nanoseconds timeout) {
  msg::EnvObservations s;
  if (!TakeMine(impl_->observations, s, impl_->server, timeout)) return std::nullopt;
  EnvObservationsMessage m;
  m.server = s.server();
  m.env_id = s.env_id();
  m.episode = s.episode();
  m.step = s.step();
  m.num_agents = s.num_agents();
  m.obs_channels = s.obs_channels();
  m.obs_size = s.obs_size();
  m.observations = std::move(s.observations());
  m.publish_time_ns = s.publish_time_ns();
  return m;
}

std::optional<MemorySnapshotMessage> AgentChannels::TakeSnapshot(std::chrono::nanoseconds timeout) {
  msg::MemorySnapshot s;
  if (!TakeMine(impl_->snapshot, s, impl_->server, timeout)) return std::nullopt;
  MemorySnapshotMessage m;
  m.server = s.server();
  m.env_id = s.env_id();
  m.episode = s.episode();
  m.step = s.step();
  m.num_agents = s.num_agents();
  m.hidden_size = s.hidden_size();
  m.memory = std::move(s.memory());
  m.fresh = std::move(s.fresh());
  return m;
}

void AgentChannels::PublishMemory(AgentMemoryMessage& m) {
  msg::AgentMemory s;
  s.type_version(msg::DECENTRALISED_TYPE_VERSION);
  s.server(impl_->server);
  s.env_id(m.env_id);
  s.agent_id(m.agent_id);
  s.episode(m.episode);
  s.step(m.step);
  s.memory(std::move(m.memory));
  WriteOrThrow(impl_->memory, s, "agent memory");
  m.memory = std::move(s.memory());
}

void AgentChannels::PublishAction(AgentActionMessage& m) {
  msg::AgentAction s;
  s.type_version(msg::DECENTRALISED_TYPE_VERSION);
  s.server(impl_->server);
  s.env_id(m.env_id);
  s.agent_id(m.agent_id);
  s.episode(m.episode);
  s.step(m.step);
  s.action(m.action);
  m.publish_time_ns = NowNs();
  s.publish_time_ns(m.publish_time_ns);
  WriteOrThrow(impl_->actions, s, "agent action");
}

}  // namespace srmt::transport
