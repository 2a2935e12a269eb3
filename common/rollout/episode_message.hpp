// Finished episodes on the metrics topic: an actor publishes the episodes of each rollout as
// one metrics sample, the learner turns such samples back into EpisodeMetrics.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "common/rollout/episode_metrics.hpp"
#include "common/transport/messages.hpp"

namespace srmt::rollout {

// The episodes one rollout worker finished, and which worker ran them: the learner counts them
// only while it accepts that worker's chunks.
struct WorkerEpisodes {
  int32_t worker_id = 0;
  std::vector<EpisodeMetrics> episodes;
};

// values: ("episodes", n), ("worker_id", id), then per episode, in this order, "ep.isr",
// "ep.csr", "ep.soc", "ep.makespan", "ep.ep_length", "ep.goals_reached", "ep.avg_throughput",
// "ep.steps".
transport::MetricsMessage EpisodesMessage(const transport::ProcessIdentity& from, int64_t step,
                                          const WorkerEpisodes& episodes);

// The episodes of a sample EpisodesMessage made; nullopt for any other sample (other
// metrics, or a malformed one: wrong names, count, worker id or non-finite values).
std::optional<WorkerEpisodes> EpisodesOf(const transport::MetricsMessage& m);

}  // namespace srmt::rollout
