// EpisodesMessage / EpisodesOf.
#include "common/rollout/episode_message.hpp"

#include <array>
#include <cmath>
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
                                          const std::vector<EpisodeMetrics>& episodes) {
  transport::MetricsMessage m;
  m.from = from;
  m.step = step;
  m.values.reserve(1 + kFields.size() * episodes.size());
  m.values.emplace_back("episodes", double(episodes.size()));
  for (const EpisodeMetrics& e : episodes) {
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

std::optional<std::vector<EpisodeMetrics>> EpisodesOf(const transport::MetricsMessage& m) {
  if (m.values.empty() || m.values[0].first != "episodes") return std::nullopt;
  const double n = m.values[0].second;
  if (!(n >= 0) || n != std::floor(n) || m.values.size() != 1 + kFields.size() * size_t(n)) {
    return std::nullopt;
  }
  std::vector<EpisodeMetrics> out(static_cast<size_t>(n));
  for (size_t k = 0; k < out.size(); ++k) {
    std::array<double, 8> v{};
    for (size_t i = 0; i < kFields.size(); ++i) {
      const auto& [name, value] = m.values[1 + k * kFields.size() + i];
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
  return out;
}

}  // namespace srmt::rollout
