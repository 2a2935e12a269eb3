// srmt_actor's run: one rollout worker over the DDS seam (actor/dds), a heartbeat on the status
// topic, finished episodes and timings on the metrics topic, and the learner watched on the
// status topic: a new learner process (restart) gets a fresh worker on its weights; none for
// `learner_timeout_s` ends the run.
#pragma once

#include <atomic>
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "common/config/config.hpp"
#include "common/fleet/fleet_member.hpp"

namespace srmt::actor {

struct ActorProcessOptions : fleet::FleetMemberOptions {
  config::Config config;
  int worker_id = 0;
  int num_envs = 0;  // <= 0: sampling.num_envs_per_worker
  // Actors of the fleet, for synchronous sampling's share of a batch per version
  // (<= 0: sampling.num_workers).
  int num_actors = 0;
  int64_t max_env_steps = 0;               // this actor's agent-steps; <= 0: no bound
  double max_seconds = 0.0;                // <= 0: no bound
  double learner_timeout_s = 60.0;         // no learner status for this long ends the run
  double sync_patience_s = 5.0;            // DdsWeightsSourceOptions::patience
  bool exit_when_learner_finishes = true;  // a learner announcing "finished" ends the run
  double push_bound_s = 30.0;              // DdsChunkSinkOptions::push_bound
  // Before joining: listen this long for another live actor of the experiment with this
  // worker id (their seeds and chunk sequence numbers would collide): if one is heard, refuse
  // to start. 0: do not look.
  double rival_probe_s = 2.0;
  // Weights through this host's relay (docs/scale.md): "forward" = this actor is the relay,
  // "follow" = takes them from it, "none" = from the learner. The relay's participant is on
  // `relay_domain` (transport::kHostParticipantProfile).
  std::string weights_relay = "none";
  int relay_domain = -1;
  // A follower whose relay's writer is not matched for this long reads the learner directly
  // (for the rest of the session; 3x as long for a relay never seen): a dead relay does not
  // starve its host.
  double relay_fallback_s = 20.0;
  std::ostream* progress = nullptr;
  double progress_every_s = 10.0;
  const std::atomic<bool>* stop = nullptr;  // signal handler's flag
};

struct ActorProcessResult {
  int64_t agent_steps = 0;
  int64_t chunks_sent = 0;
  int64_t chunks_dropped = 0;
  int64_t chunks_dropped_at_stop = 0;  // of those, still waiting for room at the stop (unsent)
  int64_t episodes = 0;
  int sessions = 0;  // learners served (1 + restarts seen)
  int64_t last_version = -1;
  double seconds = 0.0;
  std::string reason;              // why it ended: stopped, budget, learner finished, learner gone
  int64_t refused_weights = 0;     // weights versions refused (another model, not finite, ...)
  std::string last_refusal;        // why the last one was
  int64_t started_at_ms = 0;       // system_clock at the start
  int64_t relay_fallbacks = 0;     // sessions that turned from the relay to the learner
  int64_t versions_forwarded = 0;  // as the host's relay
  // Each weights version's way here, system_clock in ms: when the learner published it and
  // when this actor's reader had it whole (the first kMaxWeightsArrivals versions).
  struct WeightsArrival {
    int64_t version = 0;
    double published_ms = 0.0, arrived_ms = 0.0;
  };
  static constexpr size_t kMaxWeightsArrivals = 100000;
  std::vector<WeightsArrival> weights_arrivals;
};

ActorProcessResult RunActorProcess(const ActorProcessOptions& options);

}  // namespace srmt::actor
