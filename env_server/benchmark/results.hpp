// Per-instance benchmark results in pogema-benchmark's published layout
// (raw_data_LMAPF/<set>/<Method>.json): a JSON array of
// {"metrics": {...}, "env_grid_search": {"map_name": ..., "num_agents": ..., "seed": ...},
//  "algorithm": "<Method>"}.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "env_server/eval/evaluation.hpp"

namespace srmt::env {

struct InstanceResult {
  std::string algorithm;
  std::map<std::string, double> metrics;
  // env_grid_search: whichever of these the set searches over.
  std::optional<std::string> map_name;
  std::optional<int64_t> num_agents;
  std::optional<int64_t> seed;

  // The join key: the grid-search values present, e.g. "map_name=a|num_agents=8".
  std::string Key() const;
  bool Has(const std::string& metric) const { return metrics.count(metric) != 0; }
  double Metric(const std::string& metric) const;  // 0 when absent
};

// Throws std::invalid_argument naming the file and entry on a malformed file.
std::vector<InstanceResult> LoadResults(const std::filesystem::path& file);
std::vector<InstanceResult> ParseResults(const std::string& text, const std::string& source);
std::string ResultsToJson(std::span<const InstanceResult> results);

// ep_length as the published results count it. Under on_target "nothing" POGEMA 2.0 (and our
// EpisodeMetrics) report the number of steps, as NonDisappearEpLengthMetric does since POGEMA
// 1.4 (`step + 1`); the benchmark's results were made with POGEMA 1.3, whose metric reported
// the last step's index (`step`), one less: every published 06-pathfinding entry, of all ten
// methods, has ep_length = makespan - 1. Other on_target modes count alike in both versions.
double PublishedEpLength(double ep_length, OnTarget on_target);

// Our episodes as results: avg_throughput, avg_agents_density, a_collisions, o_collisions and
// runtime, plus ISR, CSR, ep_length (PublishedEpLength), SoC and makespan for one-shot sets
// (`one_shot`).
std::vector<InstanceResult> ToInstanceResults(std::span<const EvalInstance> instances,
                                              std::span<const EpisodeResult> episodes,
                                              const std::string& algorithm, bool one_shot);

// results[method] for one set.
using SetResults = std::map<std::string, std::vector<InstanceResult>>;

// Every <Method>.json of a set's folder.
SetResults LoadSetResults(const std::filesystem::path& folder);

// The instances every method in `methods` has, by key, in the first method's order:
// joined[k][m] is method m's result on the k-th common instance (pandas' inner merge, as
// build_web_plot.py joins them).
std::vector<std::vector<const InstanceResult*>> JoinInstances(const SetResults& results,
                                                              std::span<const std::string> methods);

}  // namespace srmt::env
