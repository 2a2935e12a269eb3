// EpisodesMessage / EpisodesOf.
#include "common/rollout/episode_message.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <string_view>

namespace srmt::rollout {
namespace {

constexpr std::array<std::string_view, 8> kFields = {"ep.isr",
                                                     "ep.csr",
                                                     "ep.soc",
                                                     "ep.makespan",
                                                     "ep.ep_length",
                                                     "ep.goals_reached",
                                                     "ep.avg_throughput",
                                                     "ep.steps"};

}  // namespace

transport::MetricsMessage EpisodesMessage(const transport::ProcessIdentity& from, int64_t step,
                                          const WorkerEpisodes& episodes) {
  transport::MetricsMessage m;
  m.from = from;
  m.step = step;
  m.values.reserve(2 + kFields.size() * episodes.episodes.size());
  m.values.emplace_back("episodes", double(episodes.episodes.size()));
  m.values.emplace_back("worker_id", double(episodes.worker_id));
  for (const EpisodeMetrics& e : episodes.episodes) {
    const std::array<double, 8> v = {e.isr,
                                     e.csr,
                                     double(e.soc),
                                     double(e.makespan),
                                     e.ep_length,
                                     double(e.goals_reached),
                                     e.avg_throughput,
                                     double(e.steps)};
    for (size_t i = 0; i < kFields.size(); ++i) m.values.emplace_back(kFields[i], v[i]);
  }
  return m;
}

std::optional<WorkerEpisodes> EpisodesOf(const transport::MetricsMessage& m) {
  if (m.values.size() < 2 || m.values[0].first != "episodes") return std::nullopt;
  const double n = m.values[0].second;
  if (!(n >= 0) || n != std::floor(n) || n > double(m.values.size()) ||
      m.values.size() != 2 + kFields.size() * size_t(n)) {
    return std::nullopt;
  }
  const auto& [id_name, id] = m.values[1];
  if (id_name != "worker_id" || !(id >= 0) || id != std::floor(id) ||
      id > double(std::numeric_limits<int32_t>::max())) {
    return std::nullopt;
  }
  WorkerEpisodes result;
  result.worker_id = int32_t(id);
  std::vector<EpisodeMetrics>& out = result.episodes;
  out.resize(static_cast<size_t>(n));
  for (size_t k = 0; k < out.size(); ++k) {
    std::array<double, 8> v{};
    for (size_t i = 0; i < kFields.size(); ++i) {
      const auto& [name, value] = m.values[2 + k * kFields.size() + i];
      if (name != kFields[i] || !std::isfinite(value)) return std::nullopt;
      v[i] = value;
    }
    EpisodeMetrics& e = out[k];
    e.isr = v[0];
    e.csr = v[1];
    e.soc = int64_t(v[2]);
    e.makespan = int(v[3]);
    e.ep_length = v[4];
    e.goals_reached = int64_t(v[5]);
    e.avg_throughput = v[6];
    e.steps = int(v[7]);
    e.final = true;
  }
  return result;
}

}  // namespace srmt::rollout
