// The LMAPF suite runner and its reports.
#include "env_server/benchmark/lmapf_suite.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "env_server/eval/eval_sets.hpp"
#include "env_server/eval/stats.hpp"
#include "env_server/render/radar_chart.hpp"

namespace srmt::env {
namespace {

// The methods the benchmark publishes, in build_web_plot.py's order.
const std::vector<std::string> kPublished = {"RHCR",      "Follower", "MATS-LP", "IQL",
                                             "VDN",       "QMIX",     "QPLEX",   "MAMBA",
                                             "ASwitcher", "LSwitcher"};

void WriteFile(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(fmt::format("cannot write '{}'", path.string()));
  out << text;
  if (!out) throw std::runtime_error(fmt::format("write to '{}' failed", path.string()));
}

std::filesystem::path PublishedFolder(const std::filesystem::path& data_dir, const LmapfSet& set) {
  return data_dir / "pogema-benchmark" / "results-lmapf" / set.id;
}

// Published and ours, every set that has any.
SuiteResults LoadSuite(const std::filesystem::path& data_dir, const std::filesystem::path& out_dir,
                       std::vector<std::string>& ours) {
  SuiteResults suite;
  ours.clear();
  for (const LmapfSet& set : LmapfSets()) {
    const auto published = PublishedFolder(data_dir, set);
    if (std::filesystem::is_directory(published)) suite[set.id] = LoadSetResults(published);
    const auto mine = out_dir / set.id;
    if (!std::filesystem::is_directory(mine)) continue;
    for (auto& [method, results] : LoadSetResults(mine)) {
      if (std::find(kPublished.begin(), kPublished.end(), method) != kPublished.end()) continue;
      if (std::find(ours.begin(), ours.end(), method) == ours.end()) ours.push_back(method);
      suite[set.id][method] = std::move(results);
    }
  }
  std::sort(ours.begin(), ours.end());
  return suite;
}

std::string SixMetricsJson(const SixMetrics& m) {
  nlohmann::ordered_json doc;
  for (const auto& name : SixMetricNames()) {
    nlohmann::ordered_json e;
    e["compared"] = m.compared.count(name) ? m.compared.at(name) : std::vector<std::string>{};
    e["instances"] = m.instances.count(name) ? m.instances.at(name) : 0;
    e["value"] = nlohmann::ordered_json::object();
    if (m.value.count(name)) {
      for (const auto& [method, v] : m.value.at(name)) e["value"][method] = v;
    }
    doc[name] = std::move(e);
  }
  return doc.dump(2) + "\n";
}

// Our results by agent count, in order of first appearance.
std::vector<std::pair<int64_t, std::vector<const InstanceResult*>>> ByAgentCount(
    const std::vector<InstanceResult>& results) {
  std::vector<std::pair<int64_t, std::vector<const InstanceResult*>>> groups;
  for (const auto& r : results) {
    const int64_t n = r.num_agents.value_or(1);
    auto it =
        std::find_if(groups.begin(), groups.end(), [&](const auto& g) { return g.first == n; });
    if (it == groups.end()) it = groups.insert(groups.end(), {n, {}});
    it->second.push_back(&r);
  }
  return groups;
}

// Per agent count: our mean with its CI over instances and each published method's mean on the
// same instances; then the same for runtime per episode.
std::string SetTables(const LmapfSet& set, const std::string& method,
                      const std::vector<InstanceResult>& mine, const SetResults& published) {
  // Methods missing some of our instances (MATS-LP on part of Warehouse and MovingAI) are
  // compared on the instances they have: each published method is joined with ours alone.
  SetResults all = published;
  all[method] = mine;
  std::vector<std::string> others;
  std::vector<std::vector<std::vector<const InstanceResult*>>> joined;
  for (const auto& p : kPublished) {
    if (!published.count(p)) continue;
    others.push_back(p);
    const std::vector<std::string> pair = {method, p};
    joined.push_back(JoinInstances(all, pair));
  }
  const auto groups = ByAgentCount(mine);
  const char* metric = set.one_shot ? "ep_length" : "avg_throughput";
  std::string out;
  for (const char* what : {metric, "runtime"}) {
    out += fmt::format(
        "\n{} ({}), {} per episode: {} mean ± 95% CI over instances; others: mean "
        "on the same instances\n{:>6} {:>5} {:>15}",
        set.title, set.config, what, method, "agents", "n", method);
    for (const auto& m : others) out += fmt::format(" {:>15}", m);
    out += "\n";
    for (const auto& [n, rs] : groups) {
      std::vector<double> values;
      for (const InstanceResult* r : rs) values.push_back(r->Metric(what));
      const MeanCi m = MeanWithCi(values);
      out += fmt::format("{:>6} {:>5} {:>15}", n, m.n,
                         m.n >= 2 ? fmt::format("{:.3f} ± {:.3f}", m.mean, m.ci95)
                                  : fmt::format("{:.3f}", m.mean));
      for (const auto& rows : joined) {
        double sum = 0.0;
        int used = 0;
        for (const auto& row : rows) {
          if (row[0]->num_agents.value_or(1) != n) continue;
          sum += row[1]->Metric(what);
          ++used;
        }
        out += used > 0 ? fmt::format(" {:>15.3f}", sum / used) : fmt::format(" {:>15}", "-");
      }
      out += "\n";
    }
  }
  // Ours only: collisions and density as POGEMA's wrappers count them.
  out += fmt::format("{}: {} per episode, mean over instances\n{:>6} {:>12} {:>12} {:>14}\n",
                     set.title, method, "agents", "a_collisions", "o_collisions", "agents_density");
  for (const auto& [n, rs] : groups) {
    double a = 0.0, o = 0.0, d = 0.0;
    for (const InstanceResult* r : rs) {
      a += r->Metric("a_collisions");
      o += r->Metric("o_collisions");
      d += r->Metric("avg_agents_density");
    }
    const double k = double(rs.size());
    out += fmt::format("{:>6} {:>12.1f} {:>12.1f} {:>14.4f}\n", n, a / k, o / k, d / k);
  }
  return out;
}

// tables-<method>.txt: SetTables of every set holding the method's results in the folder, so
// sets run one at a time add up.
void WriteMethodTables(const SuiteResults& suite, const std::string& method,
                       const std::filesystem::path& out_dir) {
  std::string tables;
  for (const LmapfSet& set : LmapfSets()) {
    auto it = suite.find(set.id);
    if (it == suite.end() || !it->second.count(method)) continue;
    SetResults published;
    for (const auto& p : kPublished) {
      if (it->second.count(p)) published[p] = it->second.at(p);
    }
    tables += SetTables(set, method, it->second.at(method), published);
  }
  WriteFile(out_dir / fmt::format("tables-{}.txt", method), tables);
}

const char* MainMetric(const LmapfSet& set) {
  return set.one_shot ? "ep_length" : "avg_throughput";
}

// Per set, each of our methods against each published one on the instances both have: the
// mean paired difference of throughput (ep_length on Pathfinding) with its 95% t-interval.
std::string PairedDifferences(const SuiteResults& suite, const std::vector<std::string>& ours) {
  std::string out =
      "Paired differences, ours - published, over the instances both have: mean ± 95% CI (t); "
      "average throughput (Pathfinding: episode length, lower is better)\n";
  for (const LmapfSet& set : LmapfSets()) {
    auto it = suite.find(set.id);
    if (it == suite.end()) continue;
    for (const std::string& m : ours) {
      if (!it->second.count(m)) continue;
      out += fmt::format("\n{} — {}\n{:<10} {:>5} {:>20}\n", set.title, m, "vs", "n", "difference");
      for (const std::string& p : kPublished) {
        if (!it->second.count(p)) continue;
        const std::vector<std::string> pair = {m, p};
        std::vector<double> a, b;
        for (const auto& row : JoinInstances(it->second, pair)) {
          a.push_back(row[0]->Metric(MainMetric(set)));
          b.push_back(row[1]->Metric(MainMetric(set)));
        }
        if (a.empty()) continue;
        const MeanCi d = PairedDifference(a, b);
        out += fmt::format("{:<10} {:>5} {:>+9.3f} ± {:<8.3f}\n", p, d.n, d.mean, d.ci95);
      }
    }
  }
  return out;
}

// Whether two methods ran the same episodes shows in how their per-instance results go
// together: Pearson's r over the instances of each agent count (so that the count's own effect
// is left out), averaged over the counts. Per set: each method's mean r with the published
// methods (other than itself), and its range.
std::string Correlations(const SuiteResults& suite, const std::vector<std::string>& methods) {
  std::string out =
      "Per-instance correlation of throughput (Pathfinding: episode length) with the published "
      "methods: Pearson r within each agent count, averaged over the counts; per method the "
      "mean over the published methods other than itself [min, max]\n";
  for (const LmapfSet& set : LmapfSets()) {
    auto it = suite.find(set.id);
    if (it == suite.end()) continue;
    out += fmt::format("\n{}\n", set.title);
    for (const std::string& m : methods) {
      if (!it->second.count(m)) continue;
      std::vector<double> rs;
      for (const std::string& p : kPublished) {
        if (p == m || !it->second.count(p)) continue;
        const std::vector<std::string> pair = {m, p};
        std::map<int64_t, std::pair<std::vector<double>, std::vector<double>>> by_count;
        for (const auto& row : JoinInstances(it->second, pair)) {
          auto& [x, y] = by_count[row[0]->num_agents.value_or(1)];
          x.push_back(row[0]->Metric(MainMetric(set)));
          y.push_back(row[1]->Metric(MainMetric(set)));
        }
        double sum = 0.0;
        int used = 0;
        for (const auto& [n, xy] : by_count) {
          const double r = Pearson(xy.first, xy.second);
          if (std::isnan(r)) continue;
          sum += r;
          ++used;
        }
        if (used > 0) rs.push_back(sum / used);
      }
      if (rs.empty()) continue;
      double mean = 0.0;
      for (double r : rs) mean += r;
      mean /= double(rs.size());
      const auto [lo, hi] = std::minmax_element(rs.begin(), rs.end());
      const bool published = std::find(kPublished.begin(), kPublished.end(), m) != kPublished.end();
      out += fmt::format("{:<20} {:>6.3f} [{:.3f}, {:.3f}]{}\n", m, mean, *lo, *hi,
                         published ? "  (published)" : "");
    }
  }
  return out;
}

SixMetrics Summarize(const std::filesystem::path& data_dir, const std::filesystem::path& out_dir,
                     std::ostream& os) {
  std::vector<std::string> ours;
  const SuiteResults suite = LoadSuite(data_dir, out_dir, ours);
  std::vector<std::string> methods = ours;
  methods.insert(methods.end(), kPublished.begin(), kPublished.end());
  const SixMetrics metrics = ComputeSixMetrics(suite, methods);
  std::filesystem::create_directories(out_dir);
  for (const std::string& m : ours) WriteMethodTables(suite, m, out_dir);
  std::ostringstream table;
  // Mean throughput (ep_length on Pathfinding) per set: each method on the instances it shares
  // with all of ours there.
  fmt::print(table,
             "Average throughput per set (Pathfinding: episode length), mean ± 95% CI (t) over "
             "instances, each method on the instances it shares with {}\n{:<20}",
             fmt::join(ours, ", "), "method");
  for (const LmapfSet& set : LmapfSets()) fmt::print(table, " {:>17}", set.title);
  fmt::print(table, "\n");
  for (const std::string& m : methods) {
    fmt::print(table, "{:<20}", m);
    for (const LmapfSet& set : LmapfSets()) {
      auto it = suite.find(set.id);
      std::vector<std::string> join = {m};
      for (const std::string& o : ours) {
        if (o != m && it != suite.end() && it->second.count(o)) join.push_back(o);
      }
      // Nothing of ours on this set (or not this method's): nothing to compare with.
      const bool ours_here =
          join.size() > 1 || std::find(ours.begin(), ours.end(), m) != ours.end();
      const auto rows = it != suite.end() && it->second.count(m) && ours_here
                            ? JoinInstances(it->second, join)
                            : std::vector<std::vector<const InstanceResult*>>{};
      std::vector<double> values;
      for (const auto& row : rows)
        values.push_back(row[0]->Metric(set.one_shot ? "ep_length" : "avg_throughput"));
      const MeanCi c = MeanWithCi(values);
      const int digits = set.one_shot ? 1 : 3;
      fmt::print(table, " {:>17}",
                 values.empty() ? "-"
                 : c.n >= 2     ? fmt::format("{:.{}f} ± {:.{}f}", c.mean, digits, c.ci95, digits)
                                : fmt::format("{:.{}f}", c.mean, digits));
    }
    fmt::print(table, "\n");
  }
  fmt::print(table, "\n");
  fmt::print(table,
             "Six metrics (x100; pogema-benchmark raw_data_LMAPF/build_web_plot.py rules)\n");
  PrintSixMetrics(table, metrics, methods);
  os << table.str();
  WriteFile(out_dir / "six-metrics.txt", table.str());
  WriteFile(out_dir / "paired-differences.txt", PairedDifferences(suite, ours));
  WriteFile(out_dir / "correlations.txt", Correlations(suite, methods));
  os << "Paired differences: " << (out_dir / "paired-differences.txt").string()
     << "; correlations: " << (out_dir / "correlations.txt").string() << "\n";
  WriteFile(out_dir / "six-metrics.json", SixMetricsJson(metrics));
  const std::vector<std::string> dashed = {"RHCR"};
  WriteFile(out_dir / "six-metrics.svg",
            RenderRadarChart(SixMetricNames(), methods, metrics.value,
                             "POGEMA benchmark, LMAPF: six metrics (x100)", dashed));
  return metrics;
}

}  // namespace

const std::vector<LmapfSet>& LmapfSets() {
  static const std::vector<LmapfSet> sets = {
      {"01-random", "01-random-lmapf.yaml", "Random", false},
      {"02-mazes", "02-mazes-lmapf.yaml", "Mazes", false},
      {"03-warehouse", "03-warehouse-lmapf.yaml", "Warehouse", false},
      {"04-movingai", "04-movingai-lmapf.yaml", "MovingAI", false},
      {"05-puzzles", "05-puzzles-lmapf.yaml", "Puzzles", false},
      {"06-pathfinding", "06-pathfinding-mapf.yaml", "Pathfinding", true},
  };
  return sets;
}

const LmapfSet& FindLmapfSet(const std::string& name) {
  std::string lower;
  for (char c : name) lower.push_back(char(std::tolower(static_cast<unsigned char>(c))));
  for (const LmapfSet& s : LmapfSets()) {
    std::string title;
    for (char c : s.title) title.push_back(char(std::tolower(static_cast<unsigned char>(c))));
    if (name == s.id || lower == title || lower == s.id.substr(3)) return s;
  }
  std::vector<std::string> names;
  for (const LmapfSet& s : LmapfSets()) names.push_back(s.id.substr(3));
  throw std::invalid_argument(
      fmt::format("unknown LMAPF set '{}' (expected one of {})", name, fmt::join(names, ", ")));
}

SixMetrics RunLmapfSuite(const LmapfSuiteOptions& options, const EpisodePolicyFactory& factory,
                         const std::function<void(EvalInstance&)>& adjust, std::ostream& os) {
  if (options.method.empty()) throw std::invalid_argument("the suite needs a method name");
  if (std::find(kPublished.begin(), kPublished.end(), options.method) != kPublished.end()) {
    throw std::invalid_argument(fmt::format(
        "method name '{}' is one of the published methods; choose another", options.method));
  }
  std::vector<const LmapfSet*> sets;
  if (options.sets.empty()) {
    for (const LmapfSet& s : LmapfSets()) sets.push_back(&s);
  } else {
    for (const auto& name : options.sets) sets.push_back(&FindLmapfSet(name));
  }
  for (const LmapfSet* set : sets) {
    const auto config = options.data_dir / "pogema-benchmark" / set->config;
    std::vector<EvalInstance> instances = BenchmarkInstances(config, options.limit);
    if (adjust) {
      for (auto& inst : instances) adjust(inst);
    }
    EvalOptions eval;
    eval.num_seeds = 1;
    eval.num_threads = options.num_threads;
    const auto episodes = RunEvaluation(instances, factory, eval);
    const auto mine = ToInstanceResults(instances, episodes, options.method, set->one_shot);
    const auto folder = options.out_dir / set->id;
    std::filesystem::create_directories(folder);
    WriteFile(folder / (options.method + ".json"), ResultsToJson(mine) + "\n");
    SetResults published;
    if (std::filesystem::is_directory(PublishedFolder(options.data_dir, *set))) {
      published = LoadSetResults(PublishedFolder(options.data_dir, *set));
    }
    os << SetTables(*set, options.method, mine, published) << std::flush;
  }
  os << "\n";
  return Summarize(options.data_dir, options.out_dir, os);
}

SixMetrics SummarizeLmapfResults(const std::filesystem::path& data_dir,
                                 const std::filesystem::path& out_dir, std::ostream& os) {
  return Summarize(data_dir, out_dir, os);
}

}  // namespace srmt::env
