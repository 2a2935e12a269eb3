// pogema-benchmark's six high-level LMAPF metrics (raw_data_LMAPF/build_web_plot.py), computed
// from per-instance results of a set of methods. Every ratio depends on which methods are
// compared: SixMetrics records them per metric.
#pragma once

#include <map>
#include <ostream>
#include <span>
#include <string>
#include <vector>

#include "env_server/benchmark/results.hpp"

namespace srmt::env {

// suite[set id, e.g. "01-random"] = that set's results by method.
using SuiteResults = std::map<std::string, SetResults>;

// In build_web_plot.py's chart order.
const std::vector<std::string>& SixMetricNames();

struct SixMetrics {
  // value[metric][method], in [0, 1]; a method without results on the metric's sets is absent.
  std::map<std::string, std::map<std::string, double>> value;
  std::map<std::string, std::vector<std::string>> compared;  // per metric: the methods joined
  std::map<std::string, size_t> instances;                   // per metric: common instances
};

// Per metric, the methods of `methods` that have results on all of its sets are joined on
// their common instances (an inner join, as the script's pd.merge), then:
// - Performance (01-random + 02-mazes), Out-of-Distribution (04-movingai), Cooperation
//   (05-puzzles): mean over instances of avg_throughput / the best avg_throughput of the
//   compared methods on that instance (instances where the best is 0 are left out);
// - Pathfinding (06-pathfinding): mean of (shortest positive ep_length / ep_length), 0 where
//   ep_length <= 0;
// - Scalability (03-warehouse): s(n) = mean runtime / n per agent count n, in order of first
//   appearance; min(1, mean over pairs n1 before n2 of s(n1) / s(n2));
// - Coordination (01-random + 02-mazes): 1 - mean of (a_collisions + o_collisions) /
//   (256 * num_agents); a method with no collision counts scores 1, as in the script (256 is
//   the script's constant, the Random episode length, also used for Mazes' 128 steps).
SixMetrics ComputeSixMetrics(const SuiteResults& suite, std::span<const std::string> methods);

// A table: one row per method, one column per metric (x100), then which methods each metric
// compared and on how many instances.
void PrintSixMetrics(std::ostream& os, const SixMetrics& metrics,
                     std::span<const std::string> methods);

}  // namespace srmt::env
