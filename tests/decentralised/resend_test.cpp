// The best-effort step protocol's recovery, in one process over shared memory: the env server
// sends a step input again while answers are missing, and an agent answers a step input that
// comes again from its cached answer (its memory does not advance twice).
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <thread>

#include "actor/agent/agent_process.hpp"
#include "common/model/checkpoint.hpp"
#include "common/transport/decentralised_channel.hpp"
#include "env_server/dds/serve_eval.hpp"

namespace srmt {
namespace {

using std::chrono::milliseconds;

std::string Profiles() { return std::string(SRMT_DDS_PROFILES_DIR) + "/local.xml"; }
int Domain(int k) { return 10 + int((::getpid() * 3 + k) % 200); }

// Two stand-in agents of environment 0 behind one channel: they say hello until the first step
// input, then answer "stay" with memory (a, a, ...) for every agent a that `drop` does not
// hold back, after `delay` (slow agents).
class StandInAgents {
 public:
  using Drop = std::function<bool(const transport::StepInputMessage&, int agent)>;
  StandInAgents(transport::Participant& p, const std::string& server, Drop drop = nullptr,
                milliseconds delay = milliseconds(0))
      : drop_(std::move(drop)),
        delay_(delay),
        channel_(p, server, 0, [this](auto& in) { OnStep(in); }) {
    {
      std::lock_guard lock(mutex_);
      out_ = &channel_;
    }
    hello_ = std::thread([this] {
      while (!started_ && !stopping_) {
        for (int a = 0; a < 2; ++a) {
          transport::AgentOutputMessage h;
          h.agent_id = a;
          h.episode = -1;
          h.step = -1;
          channel_.PublishAnswer(h);
        }
        std::this_thread::sleep_for(milliseconds(50));
      }
    });
  }
  ~StandInAgents() { Stop(); }
  void Stop() {
    stopping_ = true;
    if (hello_.joinable()) hello_.join();
    std::lock_guard lock(mutex_);
    out_ = nullptr;
  }
  int at_step() const { return at_step_.load(); }  // episode 0's newest step, else -1

 private:
  void OnStep(transport::StepInputMessage& in) {
    started_ = true;
    at_step_ = in.episode == 0 ? in.step : -1;
    std::this_thread::sleep_for(delay_);
    std::lock_guard lock(mutex_);
    if (!out_) return;
    for (int a = 0; a < in.num_agents; ++a) {
      if (drop_ && drop_(in, a)) continue;
      transport::AgentOutputMessage m;
      m.agent_id = a;
      m.env_id = in.env_id;
      m.episode = in.episode;
      m.step = in.step;
      m.action = 0;
      m.memory.assign(size_t(in.hidden_size), float(a));
      out_->PublishAnswer(m);
    }
  }
  Drop drop_;
  milliseconds delay_;
  std::mutex mutex_;
  std::atomic<bool> started_{false}, stopping_{false};
  std::atomic<int> at_step_{-1};
  transport::AgentChannels* out_ = nullptr;
  transport::AgentChannels channel_;
  std::thread hello_;
};

// Two stand-in agents behind one channel. The first copy of every third step's input is
// "lost" for agent 1 (no answer), so the server must resend; every answer is "stay".
TEST(DecentralisedResend, LostStepInputsAreResentAndNoStepIsMissed) {
  const std::string name = fmt::format("resend-{}", ::getpid());
  transport::Participant server_p(transport::DecentralisedParticipant(Profiles(), Domain(0), name));
  transport::Participant agent_p(
      transport::DecentralisedParticipant(Profiles(), Domain(0), "agents"));
  transport::EnvServerChannels server(server_p, name);
  std::set<std::pair<int64_t, int32_t>> seen;  // (episode, step) agent 1 got once already
  int64_t dropped = 0;                         // written on the DDS thread, read after Stop()
  StandInAgents agents(agent_p, name, [&](const transport::StepInputMessage& in, int a) {
    if (a == 1 && in.step % 3 == 1 && seen.insert({in.episode, in.step}).second) {
      ++dropped;
      return true;
    }
    return false;
  });
  env::RemoteAgentsOptions remote;
  remote.hidden_size = 16;
  remote.deadline = milliseconds(5000);
  remote.resend = milliseconds(20);
  const auto served = env::ServeEvaluation(
      server, env::SrmtEvalInstances({.set = "bottleneck", .lengths = {4}, .num_seeds = 1}), remote,
      std::chrono::seconds(30));
  agents.Stop();
  ASSERT_GT(served.stats.steps, 3);
  EXPECT_EQ(served.stats.missed, 0);
  EXPECT_GT(dropped, 0);
  EXPECT_GE(served.stats.resent, dropped);
  // Everyone stayed: nobody reached a goal on a corridor of length 4.
  ASSERT_EQ(served.episodes.size(), 1u);
  EXPECT_EQ(served.episodes[0].metrics.goals_reached, 0);
}

// srmt_env_client's requests against a serving env server: a reset before any episode runs is
// refused, one asked at step 2 restarts the episode once (the served result is the whole
// episode again), metrics list both the dropped and the finished episode, render returns the
// newest as SVG, and bad requests get a reason.
TEST(DecentralisedQueries, ResetMetricsAndRenderOverDds) {
  const std::string name = fmt::format("queries-{}", ::getpid());
  transport::Participant server_p(transport::DecentralisedParticipant(Profiles(), Domain(2), name));
  transport::Participant other_p(
      transport::DecentralisedParticipant(Profiles(), Domain(2), "other"));
  transport::EnvServerChannels server(server_p, name);
  env::ServingLog log;
  transport::EnvServerQueries queries(
      server_p, name,
      [&log](const transport::ServerRequestMessage& q) { return AnswerQuery(log, q); });
  transport::EnvServerClient client(other_p, name, "test-client");
  // Slow agents: a reset asked at step 2 lands mid-episode.
  StandInAgents agents(other_p, name, nullptr, milliseconds(5));
  transport::ServerRequestMessage reset;
  reset.kind = "reset";
  reset.env_id = 0;
  const auto early = client.Ask(reset, milliseconds(20000));
  ASSERT_TRUE(early);
  EXPECT_FALSE(early->ok);
  EXPECT_NE(early->error.find("no episode running"), std::string::npos) << early->error;
  // Reset once the first episode is at step 2 (the agents answer every step at once, so the
  // reply may land a few steps later).
  std::optional<transport::ServerReplyMessage> r0;
  std::thread resetter([&] {
    while (agents.at_step() < 2) std::this_thread::sleep_for(milliseconds(1));
    r0 = client.Ask(reset, milliseconds(20000));
  });
  env::RemoteAgentsOptions remote;
  remote.hidden_size = 16;
  remote.log = &log;
  const auto served = env::ServeEvaluation(
      server, env::SrmtEvalInstances({.set = "bottleneck", .lengths = {4}, .num_seeds = 1}), remote,
      std::chrono::seconds(30));
  resetter.join();
  agents.Stop();
  ASSERT_TRUE(r0 && r0->ok) << (r0 ? r0->error : "no reply");
  EXPECT_EQ(served.stats.restarts, 1);
  ASSERT_EQ(served.episodes.size(), 1u);

  transport::ServerRequestMessage q;
  q.kind = "metrics";
  const auto m = client.Ask(q, milliseconds(20000));
  ASSERT_TRUE(m && m->ok);
  const auto j = nlohmann::json::parse(m->body);
  ASSERT_EQ(j["episodes"].size(), 2u);
  EXPECT_TRUE(j["episodes"][0]["restarted"].get<bool>());
  const int dropped = j["episodes"][0]["steps"].get<int>();
  EXPECT_GE(dropped, 2);
  // The served episode is a whole one: the steps served are it and the dropped part.
  EXPECT_EQ(served.stats.steps, served.episodes[0].metrics.steps + dropped);
  EXPECT_TRUE(j["episodes"][1]["finished"].get<bool>());
  EXPECT_EQ(j["episodes"][1]["soc"].get<int64_t>(), served.episodes[0].metrics.soc);
  EXPECT_EQ(j["episodes"][1]["isr"].get<double>(), served.episodes[0].metrics.isr);

  q.kind = "render";
  q.episode = -1;
  const auto svg = client.Ask(q, milliseconds(20000));
  ASSERT_TRUE(svg && svg->ok);
  EXPECT_NE(svg->body.find("<svg"), std::string::npos);
  q.episode = 5;
  const auto none = client.Ask(q, milliseconds(20000));
  ASSERT_TRUE(none);
  EXPECT_FALSE(none->ok);
  EXPECT_NE(none->error.find("no episode 5"), std::string::npos) << none->error;
  reset.env_id = 3;
  const auto bad = client.Ask(reset, milliseconds(20000));
  ASSERT_TRUE(bad);
  EXPECT_FALSE(bad->ok);
  EXPECT_NE(bad->error.find("no environment 3"), std::string::npos) << bad->error;
  reset.env_id = 0;  // served to the end: nothing to reset
  const auto late = client.Ask(reset, milliseconds(20000));
  ASSERT_TRUE(late);
  EXPECT_FALSE(late->ok);
}

// A real agent loop (RunAgentProcess) answering step inputs of a server driven by hand: the
// same step input twice gives the same answer once inferred (answered again from the cache),
// and the next step's memory follows from one update, as with no repeat.
TEST(DecentralisedResend, RepeatedStepInputIsAnsweredFromTheCache) {
  const auto ckpt = std::filesystem::temp_directory_path() /
                    fmt::format("srmt_resend_{}.safetensors", ::getpid());
  model::SrmtModel<float> model(model::Preset("bottleneck"));
  model.InitWeights(7);
  model::SaveCheckpoint(model, ckpt.string());
  const model::ModelConfig& c = model.config();
  const std::string name = fmt::format("cache-{}", ::getpid());
  transport::Participant server_p(transport::DecentralisedParticipant(Profiles(), Domain(1), name));
  transport::EnvServerChannels server(server_p, name);

  actor::AgentProcessOptions o;
  o.weights = ckpt.string();
  o.env_server = name;
  o.domain = Domain(1);
  o.profiles = Profiles();
  o.agent.agent_id = 0;
  o.agent.greedy = true;
  o.agent.batching = actor::AgentBatching::kSingleRow;
  std::atomic<bool> stop{false};
  actor::AgentProcessStats stats;
  std::thread agent([&] { stats = actor::RunAgentProcess(o, stop); });

  auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  bool hello = false;
  while (!hello && std::chrono::steady_clock::now() < deadline) {
    for (const auto& a : server.TakeAnswers(0, 1, deadline)) hello = hello || a.step == -1;
  }
  ASSERT_TRUE(hello);
  const int A = 2;
  const int64_t O = int64_t(c.obs_channels) * c.obs_size * c.obs_size;
  transport::StepInputMessage in;
  in.episode = 0;
  in.num_agents = A;
  in.obs_channels = c.obs_channels;
  in.obs_size = c.obs_size;
  in.hidden_size = c.hidden_size;
  for (int64_t i = 0; i < A * O; ++i) in.observations.push_back(float(i % 7) * 0.25f);
  in.memory.assign(size_t(A * c.hidden_size), 0.5f);
  in.fresh.assign(size_t(A), 1);
  // Step 0 until answered (the agent's reader may match after the first write), then again.
  auto answer = [&](int32_t step) {
    in.step = step;
    std::optional<transport::AgentOutputMessage> got;
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (!got && std::chrono::steady_clock::now() < until) {
      server.PublishStep(in);
      for (auto& a :
           server.TakeAnswers(0, 1, std::chrono::steady_clock::now() + milliseconds(200))) {
        if (a.step == step && a.episode == 0) got = std::move(a);
      }
    }
    return got;
  };
  const auto first = answer(0);
  const auto again = answer(0);
  const auto next = answer(1);
  stop = true;
  agent.join();
  std::filesystem::remove(ckpt);
  ASSERT_TRUE(first && again && next);
  EXPECT_EQ(first->action, again->action);
  EXPECT_TRUE(first->memory == again->memory) << "a repeated step was inferred again";
  EXPECT_EQ(stats.steps, 2) << "steps 0 and 1 each inferred once";
  EXPECT_GE(stats.repeated, 1);
  EXPECT_FALSE(next->memory == first->memory);
}

}  // namespace
}  // namespace srmt
