// The six high-level metrics of pogema-benchmark's LMAPF chart.
#include "env_server/benchmark/six_metrics.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <limits>

namespace srmt::env {
namespace {

using Joined = std::vector<std::vector<const InstanceResult*>>;

// The methods with results on every one of `sets`, and their joined instances (concatenated).
Joined JoinOver(const SuiteResults& suite, std::span<const std::string> methods,
                std::span<const std::string> sets, std::vector<std::string>& with) {
  with.clear();
  for (const std::string& m : methods) {
    bool all = true;
    for (const std::string& s : sets) {
      auto it = suite.find(s);
      all = all && it != suite.end() && it->second.count(m) != 0;
    }
    if (all) with.push_back(m);
  }
  Joined rows;
  if (with.empty()) return rows;
  for (const std::string& s : sets) {
    Joined part = JoinInstances(suite.at(s), with);
    rows.insert(rows.end(), part.begin(), part.end());
  }
  return rows;
}

void RelativeThroughput(const Joined& rows, std::span<const std::string> with,
                        std::map<std::string, double>& out) {
  std::vector<double> sum(with.size(), 0.0);
  size_t counted = 0;
  for (const auto& row : rows) {
    double best = 0.0;
    for (const auto* r : row) best = std::max(best, r->Metric("avg_throughput"));
    if (best <= 0.0) continue;
    ++counted;
    for (size_t m = 0; m < with.size(); ++m) sum[m] += row[m]->Metric("avg_throughput") / best;
  }
  if (counted == 0) return;
  for (size_t m = 0; m < with.size(); ++m) out[with[m]] = sum[m] / double(counted);
}

}  // namespace

const std::vector<std::string>& SixMetricNames() {
  static const std::vector<std::string> names = {"Cooperation",  "Coordination", "Out-of-Distribution",
                                                 "Pathfinding",  "Performance",  "Scalability"};
  return names;
}

SixMetrics ComputeSixMetrics(const SuiteResults& suite, std::span<const std::string> methods) {
  SixMetrics out;
  auto run = [&](const std::string& metric, std::vector<std::string> sets, auto&& compute) {
    std::vector<std::string> with;
    const Joined rows = JoinOver(suite, methods, sets, with);
    out.compared[metric] = with;
    out.instances[metric] = rows.size();
    if (!rows.empty()) compute(rows, with, out.value[metric]);
  };
  run("Performance", {"01-random", "02-mazes"}, RelativeThroughput);
  run("Out-of-Distribution", {"04-movingai"}, RelativeThroughput);
  run("Cooperation", {"05-puzzles"}, RelativeThroughput);
  run("Pathfinding", {"06-pathfinding"},
      [](const Joined& rows, std::span<const std::string> with, std::map<std::string, double>& v) {
        std::vector<double> sum(with.size(), 0.0);
        for (const auto& row : rows) {
          double shortest = std::numeric_limits<double>::infinity();
          for (const auto* r : row) {
            if (r->Metric("ep_length") > 0) shortest = std::min(shortest, r->Metric("ep_length"));
          }
          for (size_t m = 0; m < with.size(); ++m) {
            const double len = row[m]->Metric("ep_length");
            sum[m] += len > 0 ? shortest / len : 0.0;
          }
        }
        for (size_t m = 0; m < with.size(); ++m) v[with[m]] = sum[m] / double(rows.size());
      });
  run("Scalability", {"03-warehouse"},
      [](const Joined& rows, std::span<const std::string> with, std::map<std::string, double>& v) {
        for (size_t m = 0; m < with.size(); ++m) {
          std::vector<int64_t> order;
          std::map<int64_t, std::pair<double, int>> runtime;  // n -> (sum, count)
          for (const auto& row : rows) {
            const int64_t n = row[m]->num_agents.value_or(1);
            if (!runtime.count(n)) order.push_back(n);
            auto& [sum, count] = runtime[n];
            sum += row[m]->Metric("runtime");
            ++count;
          }
          std::vector<double> scaled;
          for (int64_t n : order) {
            scaled.push_back(runtime[n].first / runtime[n].second / double(n));
          }
          double ratio_sum = 0.0;
          int pairs = 0;
          for (size_t i = 0; i < scaled.size(); ++i) {
            for (size_t j = i + 1; j < scaled.size(); ++j) {
              ratio_sum += scaled[j] > 0 ? scaled[i] / scaled[j] : 0.0;
              ++pairs;
            }
          }
          if (pairs > 0) v[with[m]] = std::min(1.0, ratio_sum / pairs);
        }
      });
  run("Coordination", {"01-random", "02-mazes"},
      [](const Joined& rows, std::span<const std::string> with, std::map<std::string, double>& v) {
        for (size_t m = 0; m < with.size(); ++m) {
          double sum = 0.0;
          for (const auto& row : rows) {
            const InstanceResult& r = *row[m];
            const double n = double(r.num_agents.value_or(1));
            sum += (r.Metric("a_collisions") + r.Metric("o_collisions")) / (256.0 * n);
          }
          v[with[m]] = 1.0 - sum / double(rows.size());
        }
      });
  return out;
}

void PrintSixMetrics(std::ostream& os, const SixMetrics& metrics,
                     std::span<const std::string> methods) {
  size_t w = 6;
  for (const auto& m : methods) w = std::max(w, m.size());
  fmt::print(os, "{:<{}}", "method", w);
  for (const auto& name : SixMetricNames()) fmt::print(os, "  {:>19}", name);
  fmt::print(os, "\n");
  for (const auto& m : methods) {
    fmt::print(os, "{:<{}}", m, w);
    for (const auto& name : SixMetricNames()) {
      auto it = metrics.value.find(name);
      if (it != metrics.value.end() && it->second.count(m)) {
        fmt::print(os, "  {:>19.1f}", 100.0 * it->second.at(m));
      } else {
        fmt::print(os, "  {:>19}", "-");
      }
    }
    fmt::print(os, "\n");
  }
  for (const auto& name : SixMetricNames()) {
    auto c = metrics.compared.find(name);
    if (c == metrics.compared.end()) continue;
    fmt::print(os, "{}: {} common instances of {}\n", name, metrics.instances.at(name),
               fmt::join(c->second, ", "));
  }
}

}  // namespace srmt::env
