// Reading and writing the published per-instance result files.
#include "env_server/benchmark/results.hpp"

#include <fmt/format.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include "common/util/json_input.hpp"

namespace srmt::env {

std::string InstanceResult::Key() const {
  std::string k;
  if (map_name) k += "map_name=" + *map_name;
  if (num_agents) k += fmt::format("{}num_agents={}", k.empty() ? "" : "|", *num_agents);
  if (seed) k += fmt::format("{}seed={}", k.empty() ? "" : "|", *seed);
  return k;
}

double InstanceResult::Metric(const std::string& metric) const {
  auto it = metrics.find(metric);
  return it == metrics.end() ? 0.0 : it->second;
}

std::vector<InstanceResult> ParseResults(const std::string& text, const std::string& source) {
  nlohmann::json doc;
  doc = util::ParseJson(text, source);
  if (!doc.is_array())
    throw std::invalid_argument(fmt::format("{}: expected a JSON array", source));
  std::vector<InstanceResult> out;
  out.reserve(doc.size());
  for (size_t i = 0; i < doc.size(); ++i) {
    const auto& e = doc[i];
    auto fail = [&](const std::string& what) {
      return std::invalid_argument(fmt::format("{}: entry {}: {}", source, i, what));
    };
    if (!e.is_object() || !e.contains("metrics") || !e["metrics"].is_object()) {
      throw fail("expected an object with a 'metrics' object");
    }
    InstanceResult r;
    if (e.contains("algorithm") && e["algorithm"].is_string()) r.algorithm = e["algorithm"];
    for (const auto& [k, v] : e["metrics"].items()) {
      if (!v.is_number()) throw fail(fmt::format("metric '{}' is not a number", k));
      r.metrics[k] = v.get<double>();
    }
    if (e.contains("env_grid_search")) {
      const auto& g = e["env_grid_search"];
      if (!g.is_object()) throw fail("'env_grid_search' is not an object");
      if (g.contains("map_name")) {
        if (!g["map_name"].is_string()) throw fail("env_grid_search.map_name is not a string");
        r.map_name = g["map_name"].get<std::string>();
      }
      if (g.contains("num_agents")) {
        if (!g["num_agents"].is_number_integer()) throw fail("env_grid_search.num_agents");
        r.num_agents = g["num_agents"].get<int64_t>();
      }
      if (g.contains("seed")) {
        if (!g["seed"].is_number_integer()) throw fail("env_grid_search.seed is not an integer");
        r.seed = g["seed"].get<int64_t>();
      }
    }
    out.push_back(std::move(r));
  }
  return out;
}

std::vector<InstanceResult> LoadResults(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::invalid_argument(fmt::format("cannot read results file '{}'", file.string()));
  std::stringstream ss;
  ss << in.rdbuf();
  return ParseResults(ss.str(), file.string());
}

std::string ResultsToJson(std::span<const InstanceResult> results) {
  nlohmann::ordered_json doc = nlohmann::ordered_json::array();
  for (const auto& r : results) {
    nlohmann::ordered_json e;
    e["metrics"] = nlohmann::ordered_json::object();
    for (const auto& [k, v] : r.metrics) e["metrics"][k] = v;
    nlohmann::ordered_json g = nlohmann::ordered_json::object();
    if (r.seed) g["seed"] = *r.seed;
    if (r.num_agents) g["num_agents"] = *r.num_agents;
    if (r.map_name) g["map_name"] = *r.map_name;
    e["env_grid_search"] = std::move(g);
    e["algorithm"] = r.algorithm;
    doc.push_back(std::move(e));
  }
  return doc.dump();
}

double PublishedEpLength(double ep_length, OnTarget on_target) {
  return on_target == OnTarget::kNothing ? ep_length - 1.0 : ep_length;
}

std::vector<InstanceResult> ToInstanceResults(std::span<const EvalInstance> instances,
                                              std::span<const EpisodeResult> episodes,
                                              const std::string& algorithm, bool one_shot) {
  std::vector<InstanceResult> out;
  out.reserve(episodes.size());
  for (const EpisodeResult& e : episodes) {
    const EvalInstance& inst = instances[e.instance];
    InstanceResult r;
    r.algorithm = algorithm;
    r.metrics["avg_throughput"] = e.metrics.avg_throughput;
    r.metrics["avg_agents_density"] = e.wrapper.avg_agents_density;
    r.metrics["a_collisions"] = double(e.wrapper.a_collisions);
    r.metrics["o_collisions"] = double(e.wrapper.o_collisions);
    r.metrics["runtime"] = e.wrapper.runtime;
    if (one_shot) {
      r.metrics["ISR"] = e.metrics.isr;
      r.metrics["CSR"] = e.metrics.csr;
      r.metrics["ep_length"] = PublishedEpLength(e.metrics.ep_length, inst.config.on_target);
      r.metrics["SoC"] = double(e.metrics.soc);
      r.metrics["makespan"] = double(e.metrics.makespan);
    }
    for (const std::string& key : inst.grid_search) {
      if (key == "map_name") r.map_name = inst.map_name;
      if (key == "num_agents") r.num_agents = inst.config.num_agents;
      if (key == "seed") r.seed = int64_t(e.seed);
    }
    out.push_back(std::move(r));
  }
  return out;
}

SetResults LoadSetResults(const std::filesystem::path& folder) {
  if (!std::filesystem::is_directory(folder)) {
    throw std::invalid_argument(fmt::format("no results folder '{}'", folder.string()));
  }
  SetResults out;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    if (entry.path().extension() != ".json") continue;
    out[entry.path().stem().string()] = LoadResults(entry.path());
  }
  return out;
}

std::vector<std::vector<const InstanceResult*>> JoinInstances(
    const SetResults& results, std::span<const std::string> methods) {
  std::vector<std::vector<const InstanceResult*>> joined;
  if (methods.empty()) return joined;
  std::vector<std::unordered_map<std::string, const InstanceResult*>> index(methods.size());
  for (size_t m = 0; m < methods.size(); ++m) {
    auto it = results.find(methods[m]);
    if (it == results.end()) return {};
    for (const auto& r : it->second) index[m].emplace(r.Key(), &r);  // the first entry wins
  }
  for (const auto& r : results.at(methods[0])) {
    std::vector<const InstanceResult*> row(methods.size(), nullptr);
    bool all = true;
    for (size_t m = 0; m < methods.size() && all; ++m) {
      auto it = index[m].find(r.Key());
      all = it != index[m].end();
      if (all) row[m] = it->second;
    }
    if (all && row[0] == &r) joined.push_back(std::move(row));
  }
  return joined;
}

}  // namespace srmt::env
