// Loading pogema-benchmark evaluation configs and enumerating their instances.
#include "env_server/map/benchmark_set.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <limits>
#include <span>
#include <stdexcept>

#include "common/util/check.hpp"
#include "env_server/map/yaml_doc.hpp"

namespace srmt::env {
namespace {

// Keys whose values must be integers (checked at load time so a bad value names its key).
bool IsIntegerKey(std::string_view key) {
  return key == "num_agents" || key == "seed" || key == "max_episode_steps" || key == "obs_radius";
}

// The environment keys, as POGEMA's GridConfig and pogema-toolbox's Environment know them.
// Applied: what an instance here takes from the config. No effect: keys POGEMA reads that change
// nothing for an instance on a named map (its size and density come from the map; the rest are
// integration and rendering switches). Not supported: keys that would change the instances in a
// way this loader does not reproduce; refused rather than ignored. Any other key POGEMA's
// pydantic models ignore, and so do we, with a note (`BenchmarkSet::notes()`).
constexpr std::string_view kAppliedKeys[] = {"collision_system",  "on_target",  "observation_type",
                                             "map_name",          "num_agents", "seed",
                                             "max_episode_steps", "obs_radius"};
constexpr std::string_view kNoEffectKeys[] = {
    "name",    "with_animation", "use_maps", "integration", "auto_reset", "size",
    "density", "FREE",           "OBSTACLE", "persistent"};  // false only: true is refused
constexpr std::string_view kUnsupportedKeys[] = {
    "agents_xy", "targets_xy", "possible_agents_xy", "possible_targets_xy", "map", "MOVES"};

bool OneOf(std::string_view key, std::span<const std::string_view> keys) {
  return std::find(keys.begin(), keys.end(), key) != keys.end();
}

// POGEMA's GridConfig validators: (key, lowest, highest).
struct IntRange {
  std::string_view key;
  int64_t lo, hi;
};
constexpr IntRange kIntRanges[] = {{"num_agents", 1, 10000000},
                                   {"obs_radius", 1, 128},
                                   {"seed", 0, std::numeric_limits<int64_t>::max() - 1},
                                   {"max_episode_steps", 1, std::numeric_limits<int32_t>::max()}};

bool ParseInt(std::string_view s, int64_t& out) {
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && end == s.data() + s.size();
}

class ConfigReader {
 public:
  explicit ConfigReader(const YamlDocument& doc) : doc_(doc) {}

  [[noreturn]] void Fail(const YamlNode& node, std::string_view what) const {
    throw std::invalid_argument(fmt::format("{}: {}", doc_.Where(node), what));
  }

  const YamlNode& Require(const YamlNode& map, std::string_view key,
                          std::string_view context) const {
    const YamlNode* v = map.Find(key);
    if (v == nullptr) Fail(map, fmt::format("missing key '{}' in {}", key, context));
    return *v;
  }

  int64_t Int(const YamlNode& node, std::string_view key) const {
    int64_t v = 0;
    if (!node.IsScalar() || !ParseInt(node.scalar, v)) {
      Fail(node, fmt::format("key '{}' must be an integer, got '{}'", key, node.scalar));
    }
    return v;
  }

  Pos Position(const YamlNode& node, std::string_view key) const {
    if (!node.IsSequence() || node.items.size() != 2 || !node.items[0].IsScalar() ||
        !node.items[1].IsScalar()) {
      Fail(node, fmt::format("key '{}' must hold [row, col] pairs", key));
    }
    return {int(Int(node.items[0], key)), int(Int(node.items[1], key))};
  }

  std::vector<EnvironmentParam> Environment(const YamlNode& env,
                                            std::vector<std::string>& notes) const {
    if (!env.IsMap()) Fail(env, "key 'environment' must be a dict");
    std::vector<EnvironmentParam> params;
    for (const auto& [key, value] : env.entries) {
      if (OneOf(key, kUnsupportedKeys)) {
        Fail(value, fmt::format("key 'environment.{}' is a POGEMA key this loader does not "
                                "support (fixed positions and maps go in 'scenarios:' and the "
                                "maps file)",
                                key));
      }
      if (key == "persistent" && value.IsScalar() && value.scalar != "false" &&
          value.scalar != "False") {
        Fail(value, "key 'environment.persistent': only false is supported here");
      }
      if (!OneOf(key, kAppliedKeys)) {
        if (!OneOf(key, kNoEffectKeys)) {
          notes.push_back(
              fmt::format("{}: key 'environment.{}' is not a POGEMA environment "
                          "key; ignored, as POGEMA ignores it",
                          doc_.Where(value), key));
        }
        // A scalar or a grid_search is kept (a grid_search still multiplies the instances, as
        // in the toolbox); other values of a key that changes nothing here are passed over.
        if (!value.IsScalar() && !(value.IsMap() && value.Find("grid_search") != nullptr)) continue;
      }
      EnvironmentParam p;
      p.key = key;
      p.line = value.line;
      if (value.IsMap()) {
        const YamlNode* list = value.Find("grid_search");
        if (list == nullptr || value.entries.size() != 1 || !list->IsSequence() ||
            list->items.empty()) {
          Fail(value, fmt::format("key 'environment.{}' must be a scalar or a dict with one "
                                  "non-empty 'grid_search' list",
                                  key));
        }
        p.grid_search = true;
        for (const YamlNode& item : list->items) {
          if (!item.IsScalar()) {
            Fail(item, fmt::format("key 'environment.{}.grid_search' must list scalars", key));
          }
          p.values.push_back(item.scalar);
        }
      } else if (value.IsScalar()) {
        p.values.push_back(value.scalar);
      } else if (value.kind == YamlNode::Kind::kNull) {
        continue;  // an explicit null leaves POGEMA's default in place
      } else {
        Fail(value, fmt::format("key 'environment.{}' must be a scalar or a grid_search", key));
      }
      if (IsIntegerKey(key)) {
        for (const std::string& s : p.values) {
          int64_t v;
          if (!ParseInt(s, v)) {
            Fail(value, fmt::format("key 'environment.{}' must be an integer, got '{}'", key, s));
          }
          for (const IntRange& r : kIntRanges) {
            if (r.key == key && (v < r.lo || v > r.hi)) {
              Fail(value, fmt::format("key 'environment.{}' must be in [{}, {}] (as in POGEMA's "
                                      "GridConfig), got {}",
                                      key, r.lo, r.hi, v));
            }
          }
        }
      }
      params.push_back(std::move(p));
    }
    return params;
  }

  BenchmarkScenario Scenario(const std::string& name, const YamlNode& node,
                             const MapRegistry& maps) const {
    if (!node.IsMap()) Fail(node, fmt::format("scenario '{}' must be a dict", name));
    const std::string context = fmt::format("scenario '{}'", name);
    BenchmarkScenario s;
    s.name = name;
    const YamlNode& map_name = Require(node, "map_name", context);
    if (!map_name.IsScalar()) Fail(map_name, "key 'map_name' must be a string");
    s.map_name = map_name.scalar;
    if (!maps.Contains(s.map_name)) {
      Fail(map_name, fmt::format("{}: unknown map name '{}'", context, s.map_name));
    }
    const Grid& grid = maps.Get(s.map_name);
    if (const YamlNode* seed = node.Find("seed")) s.seed = Int(*seed, "seed");

    auto check_cell = [&](const YamlNode& at, Pos p, std::string_view key) {
      if (!grid.IsFree(p)) {
        Fail(at, fmt::format("{}: {} ({}, {}) is {} of map '{}' ({}x{})", context, key, p.r, p.c,
                             grid.InBounds(p) ? "an obstacle" : "outside", s.map_name, grid.rows(),
                             grid.cols()));
      }
    };
    const YamlNode& agents = Require(node, "agents_xy", context);
    if (!agents.IsSequence()) Fail(agents, "key 'agents_xy' must be a list");
    s.agents_xy.reserve(agents.items.size());
    for (const YamlNode& a : agents.items) {
      s.agents_xy.push_back(Position(a, "agents_xy"));
      check_cell(a, s.agents_xy.back(), "agents_xy");
    }
    const YamlNode& targets = Require(node, "targets_xy", context);
    if (!targets.IsSequence()) Fail(targets, "key 'targets_xy' must be a list");
    if (targets.items.size() != agents.items.size()) {
      Fail(targets, fmt::format("{}: {} targets_xy for {} agents_xy", context, targets.items.size(),
                                agents.items.size()));
    }
    s.targets_xy.reserve(targets.items.size());
    for (const YamlNode& t : targets.items) {
      std::vector<Pos> goals;
      // MAPF: [r, c]; LMAPF: [[r, c], [r, c], ...], the goals in the order they are given.
      if (t.IsSequence() && !t.items.empty() && t.items[0].IsSequence()) {
        goals.reserve(t.items.size());
        for (const YamlNode& g : t.items) {
          goals.push_back(Position(g, "targets_xy"));
          check_cell(g, goals.back(), "targets_xy");
        }
      } else {
        goals.push_back(Position(t, "targets_xy"));
        check_cell(t, goals.back(), "targets_xy");
      }
      s.targets_xy.push_back(std::move(goals));
    }
    return s;
  }

 private:
  const YamlDocument& doc_;
};

}  // namespace

BenchmarkSet BenchmarkSet::Load(const std::filesystem::path& config, const MapRegistry& maps,
                                BenchmarkEpisodes episodes) {
  return FromDocument(LoadYamlFile(config), maps, episodes);
}

BenchmarkSet BenchmarkSet::Parse(std::string_view yaml_text, std::string source,
                                 const MapRegistry& maps, BenchmarkEpisodes episodes) {
  return FromDocument(ParseYaml(yaml_text, std::move(source)), maps, episodes);
}

BenchmarkSet BenchmarkSet::FromDocument(const YamlDocument& doc, const MapRegistry& maps,
                                        BenchmarkEpisodes episodes) {
  ConfigReader reader(doc);
  if (!doc.root.IsMap()) reader.Fail(doc.root, "a benchmark config must be a YAML dict");
  BenchmarkSet set;
  set.source_ = doc.source;
  set.environment_ =
      reader.Environment(reader.Require(doc.root, "environment", "the config"), set.notes_);

  const YamlNode* scenarios = doc.root.Find("scenarios");
  if (scenarios != nullptr && scenarios->kind != YamlNode::Kind::kNull) {
    if (!scenarios->IsMap()) reader.Fail(*scenarios, "key 'scenarios' must be a dict");
    set.scenarios_.reserve(scenarios->entries.size());
    for (const auto& [name, node] : scenarios->entries) {
      set.scenarios_.push_back(reader.Scenario(name, node, maps));
    }
  }
  set.with_scenarios_ = episodes == BenchmarkEpisodes::kScenarios && !set.scenarios_.empty();
  const bool with_scenarios = set.with_scenarios_;

  // Which grid searches are expanded (see the class comment), then their product.
  std::vector<size_t> expanded;
  for (size_t i = 0; i < set.environment_.size(); ++i) {
    const EnvironmentParam& p = set.environment_[i];
    if (!p.grid_search) continue;
    if (with_scenarios && (p.key == "seed" || p.key == "map_name")) continue;
    expanded.push_back(i);
  }
  std::vector<size_t> choice(expanded.size(), 0);
  for (bool done = false; !done;) {
    Assignment a;
    for (size_t k = 0; k < expanded.size(); ++k) a.emplace_back(expanded[k], choice[k]);
    set.variants_.push_back(std::move(a));
    done = true;
    for (size_t k = expanded.size(); k-- > 0;) {
      if (++choice[k] < set.environment_[expanded[k]].values.size()) {
        done = false;
        break;
      }
      choice[k] = 0;
    }
  }

  // Copy the maps the instances use; without scenarios they come from environment.map_name.
  for (const BenchmarkScenario& s : set.scenarios_) {
    if (with_scenarios && !set.grids_.count(s.map_name)) {
      set.grids_.emplace(s.map_name, maps.Get(s.map_name));
    }
  }
  if (!with_scenarios) {
    const EnvironmentParam* map_name = set.FindParam("map_name");
    if (map_name == nullptr) {
      reader.Fail(*doc.root.Find("environment"),
                  "missing key 'environment.map_name' (and no scenarios)");
    }
    for (const std::string& name : map_name->values) {
      if (!maps.Contains(name)) {
        throw std::invalid_argument(
            fmt::format("{}:{}: key 'environment.map_name': unknown map "
                        "name '{}'",
                        doc.source, map_name->line, name));
      }
      if (!set.grids_.count(name)) set.grids_.emplace(name, maps.Get(name));
    }
  }
  return set;
}

const EnvironmentParam* BenchmarkSet::FindParam(std::string_view key) const {
  for (const EnvironmentParam& p : environment_) {
    if (p.key == key) return &p;
  }
  return nullptr;
}

size_t BenchmarkSet::size() const {
  return variants_.size() * (with_scenarios_ ? scenarios_.size() : 1);
}

BenchmarkInstance BenchmarkSet::Instance(size_t index) const {
  SRMT_CHECK_LT(index, size());
  const size_t per_variant = with_scenarios_ ? scenarios_.size() : 1;
  const Assignment& variant = variants_[index / per_variant];

  // Plain values first, then this variant's grid_search choices.
  BenchmarkInstance inst;
  auto apply = [&inst](const std::string& key, const std::string& value) {
    int64_t v = 0;
    if (IsIntegerKey(key)) ParseInt(value, v);  // validated at load
    if (key == "collision_system")
      inst.collision_system = value;
    else if (key == "on_target")
      inst.on_target = value;
    else if (key == "observation_type")
      inst.observation_type = value;
    else if (key == "map_name")
      inst.map_name = value;
    else if (key == "num_agents")
      inst.num_agents = int(v);
    else if (key == "seed")
      inst.seed = v;
    else if (key == "max_episode_steps")
      inst.max_episode_steps = int(v);
    else if (key == "obs_radius")
      inst.obs_radius = int(v);
  };
  for (const EnvironmentParam& p : environment_) {
    if (!p.grid_search) apply(p.key, p.values[0]);
  }
  for (const auto& [param, value] : variant) {
    apply(environment_[param].key, environment_[param].values[value]);
  }

  if (with_scenarios_) {
    const BenchmarkScenario& s = scenarios_[index % per_variant];
    inst.scenario = s.name;
    inst.map_name = s.map_name;
    if (s.seed) inst.seed = s.seed;
    const size_t kept = std::min(s.agents_xy.size(), size_t(std::max(inst.num_agents, 0)));
    inst.agents_xy.assign(s.agents_xy.begin(), s.agents_xy.begin() + long(kept));
    inst.targets_xy.assign(s.targets_xy.begin(), s.targets_xy.begin() + long(kept));
    inst.num_agents = int(kept);
  }
  inst.grid = grids_.find(inst.map_name)->second;
  return inst;
}

}  // namespace srmt::env
