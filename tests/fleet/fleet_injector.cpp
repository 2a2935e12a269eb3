// A hostile trajectory publisher for the fleet tests: sends malformed chunks of every kind the
// learner must refuse (each kind `--count` times) on the trajectory topic, then `--episodes`
// perfect episodes (CSR 1) under the same worker id on the metrics topic, then exits.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <thread>
#include <vector>

#include "common/rollout/episode_message.hpp"
#include "common/transport/metrics_channel.hpp"
#include "common/transport/participant.hpp"
#include "common/transport/trajectory_channel.hpp"

namespace tr = srmt::transport;

int main(int argc, char** argv) {
  CLI::App app{"fleet_injector: malformed trajectory chunks"};
  std::string profiles, experiment;
  int domain = 0, count = 3, episodes = 0;
  app.add_option("--profile", profiles)->required();
  app.add_option("--domain", domain)->required();
  app.add_option("--experiment", experiment)->required();
  app.add_option("--count", count, "chunks of each kind");
  app.add_option("--episodes", episodes, "perfect episodes reported after the chunks");
  CLI11_PARSE(app, argc, argv);

  tr::ParticipantConfig pc;
  pc.profiles_file = profiles;
  pc.domain_id = domain;
  pc.name = "fleet-injector";
  tr::Participant participant(pc);
  tr::TrajectoryWriter writer(participant, {.push_bound = std::chrono::seconds(10)});
  if (!writer.WaitForReaders(1, std::chrono::seconds(20))) {
    fmt::print("no learner matched\n");
    return 1;
  }
  // A chunk of the Bottleneck learner's shape (T 8, A 2, 3x5x5, H 16, L 8, N 5), then broken.
  const int T = 8, A = 2, H = 16, L = 8, N = 5;
  auto sound = [&] {
    tr::TrajectoryMessage m;
    m.experiment = experiment;
    m.worker_id = 900;
    m.rollout = T;
    m.num_agents = A;
    m.obs_shape = {3, 5, 5};
    m.hidden_size = H;
    m.history_len = L;
    m.shared_memory_size = A;
    m.num_actions = N;
    const size_t in = size_t(T + 1) * A, out = size_t(T) * A;
    m.observations.assign(in * 75, 0.0f);
    m.history.assign(in * L * H, 0.0f);
    m.shared_memory.assign(in * H, 0.0f);
    m.first_step.assign(in, 0);
    m.actions.assign(out, 0);
    m.log_probs.assign(out, -1.6f);
    m.logits.assign(out * N, 0.0f);
    m.values.assign(out, 0.0f);
    m.rewards.assign(out, 0.0f);
    m.dones.assign(out, 0);
    m.time_outs.assign(out, 0);
    m.valids.assign(out, 1);
    return m;
  };
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<std::pair<const char*, std::function<void(tr::TrajectoryMessage&)>>> kinds = {
      {"experiment", [](auto& m) { m.experiment = "someone-else"; }},
      {"header", [](auto& m) { m.weights_version = -3; }},
      {"shape", [](auto& m) { m.hidden_size = 512; }},
      {"size", [](auto& m) { m.observations.resize(7); }},
      {"non_finite", [nan](auto& m) { m.observations[11] = nan; }},
      {"action", [](auto& m) { m.actions[3] = 1000; }},
      {"flag", [](auto& m) { m.dones[0] = 9; }},
      {"log_prob", [](auto& m) { m.log_probs[0] = 3.0f; }},
      {"future_version", [](auto& m) { m.weights_version = 1'000'000; }},
      // Finite but extreme (once they overflowed an update into NaN weights): "range".
      {"range", [](auto& m) { m.rewards.assign(m.rewards.size(), 3e38f); }},
      {"range", [](auto& m) { m.values.assign(m.values.size(), -3e38f); }},
      {"range", [](auto& m) { m.log_probs.assign(m.log_probs.size(), -3e38f); }},
      {"range", [](auto& m) { m.observations.assign(m.observations.size(), 3e38f); }},
  };
  int sent = 0;
  for (int i = 0; i < count; ++i) {
    for (size_t k = 0; k < kinds.size(); ++k) {
      tr::TrajectoryMessage m = sound();
      m.env_id = int32_t(k);
      m.sequence_number = i;
      kinds[k].second(m);
      sent += writer.Push(std::move(m));
    }
  }
  writer.WaitForAcknowledgments(std::chrono::seconds(10));
  int reported = 0;
  if (episodes > 0) {
    tr::MetricsWriter metrics(participant);
    if (!metrics.WaitForReaders(1, std::chrono::seconds(20))) {
      fmt::print("no metrics reader matched\n");
      return 1;
    }
    srmt::rollout::EpisodeMetrics perfect;
    perfect.isr = perfect.csr = 1.0;
    perfect.steps = perfect.makespan = 5;
    perfect.final = true;
    for (; reported < episodes; reported += 10) {
      metrics.Publish(srmt::rollout::EpisodesMessage(tr::ThisProcess(experiment, "actor"), 0,
                                                     {900, std::vector(10, perfect)}));
      std::this_thread::sleep_for(std::chrono::milliseconds(20));  // within the history depth
    }
    std::this_thread::sleep_for(std::chrono::seconds(1));  // best effort: let them arrive
  }
  fmt::print("injected={} kinds={} episodes={}\n", sent, kinds.size(), reported);
  return sent == count * int(kinds.size()) ? 0 : 1;
}
