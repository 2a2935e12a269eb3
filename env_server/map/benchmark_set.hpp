// The pogema-benchmark evaluation configs (`*-mapf.yaml`, `*-lmapf.yaml`) as a list of instances.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "env_server/map/grid.hpp"
#include "env_server/map/map_registry.hpp"

namespace srmt::env {

struct YamlDocument;

// One key of the config's `environment` section: a plain value, or a `grid_search` list.
struct EnvironmentParam {
  std::string key;
  std::vector<std::string> values;  // one value unless grid_search
  bool grid_search = false;
  int line = 0;
};

// A fixed task from the config's `scenarios` section.
struct BenchmarkScenario {
  std::string name;  // e.g. "Scenario-640"
  std::string map_name;
  std::optional<int64_t> seed;
  std::vector<Pos> agents_xy;
  // targets_xy[agent]: one goal (MAPF) or the agent's goal sequence (LMAPF, on_target restart).
  std::vector<std::vector<Pos>> targets_xy;
};

// One episode to evaluate. Settings stay strings and ints; the environment converts them.
struct BenchmarkInstance {
  std::string scenario;  // empty when the config has no scenarios
  std::string map_name;
  Grid grid;
  int num_agents = 1;
  std::optional<int64_t> seed;
  // Empty when the config has no scenarios: the environment draws starts and goals from seed.
  std::vector<Pos> agents_xy;
  std::vector<std::vector<Pos>> targets_xy;
  // Defaults are POGEMA's GridConfig defaults, used where the config does not set a key.
  std::string collision_system = "priority";
  std::string on_target = "finish";
  std::string observation_type = "default";
  int max_episode_steps = 64;
  int obs_radius = 5;
};

// Which episodes a config's instances are.
enum class BenchmarkEpisodes {
  // The benchmark's published results: every grid_search key is expanded (map_name, num_agents,
  // seed, ...) and POGEMA generates starts and goals from (map, num_agents, seed); the
  // config's `scenarios` are not used. (A scenario holds the episode POGEMA generates for its
  // own agent count only: cut to fewer agents, its goals are not that count's episode.)
  kGenerated,
  // The 2025 toolbox's scenario mode: `seed` and `map_name` grid searches are dropped, and for
  // each variant of the other keys every scenario runs in file order with its own map and
  // seed, its agents cut to the variant's num_agents (num_agents then is the number kept).
  kScenarios,
};

// Enumerates instances as pogema-toolbox's `evaluation` does: grid_search keys are expanded as
// a product in key order, last key fastest; see BenchmarkEpisodes for the scenarios. A config
// without scenarios enumerates the same instances in either mode. map_name is an exact name here
// (the toolbox also takes a regex; the benchmark sets never do).
class BenchmarkSet {
 public:
  // Throws std::invalid_argument naming file, line and key on a missing file, a missing or
  // malformed key, a non-integer where one is needed, an unknown map name, or a scenario
  // position outside the map or on an obstacle.
  static BenchmarkSet Load(const std::filesystem::path& config, const MapRegistry& maps,
                           BenchmarkEpisodes episodes = BenchmarkEpisodes::kGenerated);
  static BenchmarkSet Parse(std::string_view yaml_text, std::string source, const MapRegistry& maps,
                            BenchmarkEpisodes episodes = BenchmarkEpisodes::kGenerated);

  const std::string& source() const { return source_; }
  const std::vector<EnvironmentParam>& environment() const { return environment_; }
  const EnvironmentParam* FindParam(std::string_view key) const;
  const std::vector<BenchmarkScenario>& scenarios() const { return scenarios_; }
  // What the loader ignored and why (unknown environment keys, as POGEMA ignores them).
  const std::vector<std::string>& notes() const { return notes_; }

  size_t size() const;
  // Builds instance `index` (0 <= index < size()); instances are built on demand because the
  // LMAPF sets would hold tens of MB of repeated goal sequences.
  BenchmarkInstance Instance(size_t index) const;

 private:
  static BenchmarkSet FromDocument(const YamlDocument& doc, const MapRegistry& maps,
                                   BenchmarkEpisodes episodes);

  // (index into environment_, index into its values) for each expanded grid_search key.
  using Assignment = std::vector<std::pair<size_t, size_t>>;

  std::string source_;
  std::vector<EnvironmentParam> environment_;
  std::vector<BenchmarkScenario> scenarios_;
  bool with_scenarios_ = false;  // instances run the scenarios (kScenarios and some given)
  std::vector<std::string> notes_;
  std::vector<Assignment> variants_;
  std::map<std::string, Grid, std::less<>> grids_;  // the maps the set uses, copied
};

}  // namespace srmt::env
