// Writers and readers of the decentralised-execution topics.
#include "common/transport/decentralised_channel.hpp"

#include <fmt/format.h>

#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <stdexcept>
#include <thread>
#include <tuple>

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

// Whether a taken sample is this server's and of the current type version; a wrong version is
// reported (another server's samples share the domain legitimately and are dropped silently).
template <class S>
bool Mine(const S& s, const std::string& server, TransportEvents& events,
          const std::string& topic) {
  if (s.server() != server) return false;
  if (s.type_version() != msg::DECENTRALISED_TYPE_VERSION) {
    events.Report(EventKind::kSampleInvalid, topic,
                  fmt::format("type version {}, expected {}", s.type_version(),
                              msg::DECENTRALISED_TYPE_VERSION));
    return false;
  }
  return true;
}

}  // namespace

ParticipantConfig DecentralisedParticipant(std::string profiles_file, int domain_id,
                                           std::string name) {
  ParticipantConfig pc;
  pc.profiles_file = std::move(profiles_file);
  pc.domain_id = domain_id;
  pc.name = std::move(name);
  pc.participant_profile = kSmallParticipantProfile;
  pc.participant_profile_fallback = kParticipantProfile;
  return pc;
}

struct EnvServerChannels::Impl {
  using Guid = EndpointGuid;
  std::string server;
  uint64_t session = std::random_device{}() * 0x9E3779B97F4A7C15ull ^ uint64_t(NowNs());
  // Declared before the reader: its callback uses them until the reader is deleted.
  std::mutex mutex;
  std::condition_variable answered;
  struct Queue {
    std::deque<AgentOutputMessage> answers;
    size_t wake_at = 1;
  };
  std::map<int32_t, Queue> queues;  // by env_id
  // Which (env_id, agent_id) each answer writer has answered for, and the agents whose writer
  // DDS reports no longer alive (GoneAgents).
  std::map<Guid, std::set<std::pair<int32_t, int32_t>>> agents_of;
  std::map<int32_t, std::set<int32_t>> gone;  // by env_id
  uint64_t gone_changes = 0;
  TransportEvents* events = nullptr;
  DdsWriter<msg::StepInputPubSubType> steps;
  DdsReader<msg::AgentOutputPubSubType> answers;

  Impl(Participant& p, std::string name, const DecentralisedChannelOptions& o)
      : server(std::move(name)),
        events(&p.impl()->events()),
        steps(p.impl(), kStepInputTopic, o.writer_profile),
        answers(p.impl(), kAgentOutputTopic, o.reader_profile,
                [this](eprosima::fastdds::dds::DataReader* r) { OnData(r); }) {
    // An agent's answer writer is lost when its participant is removed (its lease ran out:
    // the process died or hangs), reported as the writer no longer matching; profiles that give
    // the writer a liveliness lease of its own also report it through liveliness.
    answers.mutable_listener().set_on_writer_liveliness(
        [this](const Guid& guid, bool alive) { OnLiveliness(guid, alive); });
    answers.mutable_listener().set_on_writer_unmatched(
        [this](const Guid& guid) { OnLiveliness(guid, false); });
  }
  ~Impl() {
    answers.mutable_listener().set_on_writer_liveliness(nullptr);
    answers.mutable_listener().set_on_writer_unmatched(nullptr);
  }

  void OnLiveliness(const Guid& guid, bool alive) {
    {
      std::lock_guard lock(mutex);
      const auto it = agents_of.find(guid);
      if (it == agents_of.end()) return;  // a writer that has not answered yet
      for (const auto& [env, agent] : it->second) {
        if (alive) {
          gone[env].erase(agent);
        } else {
          gone[env].insert(agent);
        }
      }
      ++gone_changes;
    }
    answered.notify_all();  // a waiting step stops waiting for the gone agents
  }

  void OnData(eprosima::fastdds::dds::DataReader* reader) {
    msg::AgentOutput s;
    eprosima::fastdds::dds::SampleInfo info;
    bool notify = false;
    while (DdsReader<msg::AgentOutputPubSubType>::TakeNowFrom(reader, s, &info)) {
      if (!Mine(s, server, *events, kAgentOutputTopic)) continue;
      const Guid guid = GuidOf(info.publication_handle);
      std::lock_guard lock(mutex);
      agents_of[guid].emplace(s.env_id(), s.agent_id());
      if (auto g = gone.find(s.env_id()); g != gone.end() && g->second.erase(s.agent_id())) {
        ++gone_changes;  // it answers again
      }
      Queue& q = queues[s.env_id()];
      q.answers.push_back(AgentOutputMessage{s.server(), s.env_id(), s.agent_id(), s.episode(),
                                             s.step(), s.action(), std::move(s.memory()),
                                             s.publish_time_ns()});
      notify = notify || q.answers.size() >= q.wake_at;
    }
    if (notify) answered.notify_all();
  }
};

EnvServerChannels::EnvServerChannels(Participant& participant, std::string server,
                                     DecentralisedChannelOptions options)
    : impl_(std::make_unique<Impl>(participant, std::move(server), options)) {}
EnvServerChannels::~EnvServerChannels() = default;

void EnvServerChannels::PublishStep(StepInputMessage& m) {
  msg::StepInput s;
  s.type_version(msg::DECENTRALISED_TYPE_VERSION);
  s.server(impl_->server);
  m.session = impl_->session;
  s.session(m.session);
  s.env_id(m.env_id);
  s.episode(m.episode);
  s.step(m.step);
  s.num_agents(m.num_agents);
  s.obs_channels(m.obs_channels);
  s.obs_size(m.obs_size);
  s.hidden_size(m.hidden_size);
  s.observations(std::move(m.observations));
  s.memory(std::move(m.memory));
  s.fresh(std::move(m.fresh));
  m.publish_time_ns = NowNs();
  s.publish_time_ns(m.publish_time_ns);
  WriteOrThrow(impl_->steps, s, "step input");
  m.observations = std::move(s.observations());
  m.memory = std::move(s.memory());
  m.fresh = std::move(s.fresh());
}

std::vector<AgentOutputMessage> EnvServerChannels::TakeAnswers(
    int32_t env_id, size_t want, std::chrono::steady_clock::time_point deadline) {
  std::unique_lock lock(impl_->mutex);
  Impl::Queue& q = impl_->queues[env_id];  // std::map: stays put while others are added
  q.wake_at = std::max<size_t>(want, 1);
  const uint64_t changes = impl_->gone_changes;
  impl_->answered.wait_until(lock, deadline, [&] {
    return q.answers.size() >= q.wake_at || impl_->gone_changes != changes;
  });
  q.wake_at = 1;
  std::vector<AgentOutputMessage> out(std::make_move_iterator(q.answers.begin()),
                                      std::make_move_iterator(q.answers.end()));
  q.answers.clear();
  return out;
}

int EnvServerChannels::matched_agents() const { return impl_->answers.listener().matched().Get(); }

std::set<int32_t> EnvServerChannels::GoneAgents(int32_t env_id) const {
  std::lock_guard lock(impl_->mutex);
  const auto it = impl_->gone.find(env_id);
  return it == impl_->gone.end() ? std::set<int32_t>{} : it->second;
}

struct AgentChannels::Impl {
  std::string server;
  int32_t env_id = 0;
  StepHandler on_step;
  TransportEvents* events = nullptr;
  std::mutex handling;  // one step at a time, whichever DDS thread delivers it
  std::atomic<int64_t> skipped{0};
  // The writer before the reader: the reader's callback answers through it.
  DdsWriter<msg::AgentOutputPubSubType> answers;
  DdsReader<msg::StepInputPubSubType> steps;

  Impl(Participant& p, std::string name, int32_t env, StepHandler handler,
       const DecentralisedChannelOptions& o)
      : server(std::move(name)),
        env_id(env),
        on_step(std::move(handler)),
        events(&p.impl()->events()),
        answers(p.impl(), kAgentOutputTopic, o.writer_profile),
        steps(p.impl(), kStepInputTopic, o.reader_profile,
              [this](eprosima::fastdds::dds::DataReader* r) { OnData(r); }) {}

  void OnData(eprosima::fastdds::dds::DataReader* reader) {
    std::lock_guard lock(handling);
    msg::StepInput s, newest;
    bool have = false;
    while (DdsReader<msg::StepInputPubSubType>::TakeNowFrom(reader, s)) {
      if (!Mine(s, server, *events, kStepInputTopic) || s.env_id() != env_id) continue;
      if (have) skipped.fetch_add(1);
      newest = std::move(s);
      have = true;
    }
    if (!have) return;
    StepInputMessage m;
    m.server = newest.server();
    m.session = newest.session();
    m.env_id = newest.env_id();
    m.episode = newest.episode();
    m.step = newest.step();
    m.num_agents = newest.num_agents();
    m.obs_channels = newest.obs_channels();
    m.obs_size = newest.obs_size();
    m.hidden_size = newest.hidden_size();
    m.observations = std::move(newest.observations());
    m.memory = std::move(newest.memory());
    m.fresh = std::move(newest.fresh());
    m.publish_time_ns = newest.publish_time_ns();
    on_step(m);
  }
};

AgentChannels::AgentChannels(Participant& participant, std::string server, int32_t env_id,
                             StepHandler on_step, DecentralisedChannelOptions options)
    : impl_(std::make_unique<Impl>(participant, std::move(server), env_id, std::move(on_step),
                                   options)) {}
AgentChannels::~AgentChannels() = default;

int64_t AgentChannels::skipped() const { return impl_->skipped.load(); }

void AgentChannels::PublishAnswer(AgentOutputMessage& m) {
  msg::AgentOutput s;
  s.type_version(msg::DECENTRALISED_TYPE_VERSION);
  s.server(impl_->server);
  s.env_id(m.env_id);
  s.agent_id(m.agent_id);
  s.episode(m.episode);
  s.step(m.step);
  s.action(m.action);
  s.memory(std::move(m.memory));
  m.publish_time_ns = NowNs();
  s.publish_time_ns(m.publish_time_ns);
  WriteOrThrow(impl_->answers, s, "agent output");
  m.memory = std::move(s.memory());
}

struct EnvServerQueries::Impl {
  std::string server;
  Handler handler;
  TransportEvents* events = nullptr;
  // Requests are answered on a thread of their own: a metrics replay or a rendering on the DDS
  // thread would hold up the agents' answers that share it.
  std::mutex mutex;
  std::condition_variable queued;
  std::deque<msg::ServerRequest> requests_in;
  bool stopping = false;
  // A client sends a request again until it has a reply: a repeat gets the first reply (a reset
  // is done once). Only the worker thread touches it.
  std::deque<std::pair<std::tuple<std::string, uint64_t, std::string>, ServerReplyMessage>> recent;
  DdsWriter<msg::ServerReplyPubSubType> replies;
  DdsReader<msg::ServerRequestPubSubType> requests;
  std::thread worker;

  Impl(Participant& p, std::string name, Handler h)
      : server(std::move(name)),
        handler(std::move(h)),
        events(&p.impl()->events()),
        replies(p.impl(), kServerReplyTopic, kMetricsWriterProfile),
        requests(p.impl(), kServerRequestTopic, kMetricsReaderProfile,
                 [this](eprosima::fastdds::dds::DataReader* r) { OnData(r); }),
        worker([this] { Serve(); }) {}
  ~Impl() {
    {
      std::lock_guard lock(mutex);
      stopping = true;
    }
    queued.notify_all();
    worker.join();
  }

  void OnData(eprosima::fastdds::dds::DataReader* reader) {
    msg::ServerRequest s;
    while (DdsReader<msg::ServerRequestPubSubType>::TakeNowFrom(reader, s)) {
      if (!Mine(s, server, *events, kServerRequestTopic)) continue;
      {
        std::lock_guard lock(mutex);
        requests_in.push_back(s);
      }
      queued.notify_one();
    }
  }

  void Serve() {
    while (true) {
      msg::ServerRequest s;
      {
        std::unique_lock lock(mutex);
        queued.wait(lock, [&] { return stopping || !requests_in.empty(); });
        if (stopping) return;
        s = std::move(requests_in.front());
        requests_in.pop_front();
      }
      const auto key = std::make_tuple(s.client(), s.request_id(), s.kind());
      ServerReplyMessage r;
      bool repeat = false;
      for (const auto& [k, reply] : recent) {
        if (k == key) {
          r = reply;
          repeat = true;
          break;
        }
      }
      if (!repeat) {
        try {
          r = handler(
              ServerRequestMessage{s.client(), s.request_id(), s.kind(), s.env_id(), s.episode()});
        } catch (const std::exception& e) {
          r.ok = false;
          r.error = e.what();
        }
        recent.push_back({key, r});
        if (recent.size() > 64) recent.pop_front();
      }
      msg::ServerReply out;
      out.type_version(msg::DECENTRALISED_TYPE_VERSION);
      out.server(server);
      out.client(s.client());
      out.request_id(s.request_id());
      out.ok(r.ok);
      out.error(r.error);
      out.body(r.body);
      if (replies.Write(out) != ReturnCode_t::RETCODE_OK) {
        events->Report(EventKind::kSampleInvalid, kServerReplyTopic, "reply not written");
      }
    }
  }
};

EnvServerQueries::EnvServerQueries(Participant& participant, std::string server, Handler handler)
    : impl_(std::make_unique<Impl>(participant, std::move(server), std::move(handler))) {}
EnvServerQueries::~EnvServerQueries() = default;

struct EnvServerClient::Impl {
  std::string server, client;
  // Random start: a client of the same name (a reused pid, a container's pid 1) does not get
  // the replies the server remembers for an earlier one.
  uint64_t next_id =
      (uint64_t(std::random_device{}()) << 32 | std::random_device{}()) ^ uint64_t(NowNs());
  DdsWriter<msg::ServerRequestPubSubType> requests;
  DdsReader<msg::ServerReplyPubSubType> replies;
  Impl(Participant& p, std::string s, std::string c)
      : server(std::move(s)),
        client(std::move(c)),
        requests(p.impl(), kServerRequestTopic, kMetricsWriterProfile),
        replies(p.impl(), kServerReplyTopic, kMetricsReaderProfile) {}
};

EnvServerClient::EnvServerClient(Participant& participant, std::string server, std::string client)
    : impl_(std::make_unique<Impl>(participant, std::move(server), std::move(client))) {}
EnvServerClient::~EnvServerClient() = default;

std::optional<ServerReplyMessage> EnvServerClient::Ask(ServerRequestMessage request,
                                                       std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  msg::ServerRequest s;
  s.type_version(msg::DECENTRALISED_TYPE_VERSION);
  s.server(impl_->server);
  s.client(impl_->client);
  s.request_id(impl_->next_id++);
  s.kind(request.kind);
  s.env_id(request.env_id);
  s.episode(request.episode);
  // A VOLATILE request written before the server's reader matched is not delivered (and other
  // servers' readers may match first): send it every 500 ms, the same id, until the reply.
  msg::ServerReply r;
  while (std::chrono::steady_clock::now() < deadline) {
    if (impl_->requests.matched().Get() > 0) WriteOrThrow(impl_->requests, s, "server request");
    const auto until =
        std::min(deadline, std::chrono::steady_clock::now() + std::chrono::milliseconds(500));
    while (std::chrono::steady_clock::now() < until) {
      const auto left = until - std::chrono::steady_clock::now();
      if (!impl_->replies.Take(r, std::chrono::duration_cast<std::chrono::nanoseconds>(left)))
        break;
      if (r.server() != impl_->server || r.client() != impl_->client ||
          r.request_id() != s.request_id())
        continue;
      return ServerReplyMessage{r.client(), r.request_id(), r.ok(), r.error(), r.body()};
    }
  }
  return std::nullopt;
}

}  // namespace srmt::transport
