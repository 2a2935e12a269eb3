// Loads the experiment config from YAML with `base` includes and `key.sub=value` overrides.
#include "common/config/loader.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "common/config/fields.hpp"
#include "common/util/regular_file.hpp"

namespace srmt::config {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void Fail(const std::string& key, const std::string& what) {
  throw ConfigError(key + ": " + what);
}

// A config, its aliases expanded, has at most this many nodes (the largest shipped one has a
// few hundred): a "billion laughs" document of a few hundred bytes whose aliases nest ten
// levels deep would otherwise be walked (and merged, cloned) for minutes.
constexpr int64_t kMaxConfigNodes = 100000;

// yaml-cpp keeps both entries of a repeated key; a config must say each key once. Counts the
// nodes visited, aliases expanded, into `budget`.
void RefuseDuplicateKeys(const YAML::Node& node, const std::string& origin, const std::string& path,
                         int64_t& budget) {
  if (--budget < 0) {
    throw ConfigError(fmt::format(
        "{}: more than {} YAML nodes once aliases are expanded (at '{}', line {}): a config "
        "this large is refused (nested aliases?)",
        origin, kMaxConfigNodes, path, node.Mark().line + 1));
  }
  if (node.IsMap()) {
    std::set<std::string> seen;
    for (const auto& item : node) {
      const std::string key = item.first.IsScalar() ? item.first.Scalar() : "?";
      const std::string where = path.empty() ? key : path + "." + key;
      if (!seen.insert(key).second) {
        throw ConfigError(fmt::format("{}: duplicate key '{}' (line {}): say each key once", origin,
                                      where, item.first.Mark().line + 1));
      }
      RefuseDuplicateKeys(item.second, origin, where, budget);
    }
  } else if (node.IsSequence()) {
    for (const auto& item : node) RefuseDuplicateKeys(item, origin, path, budget);
  }
}

YAML::Node ParseYaml(std::string_view text, const std::string& origin) {
  try {
    YAML::Node doc = YAML::Load(std::string(text));
    int64_t budget = kMaxConfigNodes;
    RefuseDuplicateKeys(doc, origin, "", budget);
    return doc;
  } catch (const YAML::Exception& e) {
    throw ConfigError(fmt::format("{}: YAML error at line {}, column {}: {}", origin,
                                  e.mark.line + 1, e.mark.column + 1, e.msg));
  }
}

// Deep merge: maps merge key by key, anything else replaces.
void MergeInto(YAML::Node dst, const YAML::Node& src) {
  for (const auto& item : src) {
    const std::string key = item.first.as<std::string>();
    const YAML::Node& cdst = dst;
    if (item.second.IsMap() && cdst[key] && cdst[key].IsMap()) {
      MergeInto(dst[key], item.second);
    } else {
      dst[key] = YAML::Clone(item.second);
    }
  }
}

YAML::Node Resolve(const YAML::Node& doc, const std::string& origin, const fs::path& base_dir,
                   std::vector<fs::path>& chain);

YAML::Node ResolveFile(const fs::path& path, std::vector<fs::path>& chain) {
  const fs::path canonical = fs::weakly_canonical(path);
  for (const auto& p : chain) {
    if (p == canonical) {
      std::string cycle;
      for (const auto& q : chain) cycle += q.string() + " -> ";
      Fail("base", "include cycle " + cycle + canonical.string());
    }
  }
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    throw ConfigError(fmt::format("{}: is a folder, not a config file", path.string()));
  }
  // A FIFO would block here, a device be read without end: regular files of up to 16 MiB.
  if (fs::exists(path, ec)) {
    if (const std::string why = util::NotAReadableFile(path, "config file", uint64_t(16) << 20);
        !why.empty()) {
      throw ConfigError(why);
    }
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(fmt::format("{}: cannot open config file", path.string()));
  std::stringstream text;
  text << in.rdbuf();
  chain.push_back(canonical);
  YAML::Node merged =
      Resolve(ParseYaml(text.str(), path.string()), path.string(), path.parent_path(), chain);
  chain.pop_back();
  return merged;
}

YAML::Node Resolve(const YAML::Node& doc, const std::string& origin, const fs::path& base_dir,
                   std::vector<fs::path>& chain) {
  if (doc.IsNull()) return YAML::Node(YAML::NodeType::Map);
  if (!doc.IsMap()) throw ConfigError(origin + ": the top level must be a map of sections");
  YAML::Node merged(YAML::NodeType::Map);
  if (const YAML::Node base = doc["base"]) {
    if (!base.IsScalar() || base.Scalar().empty()) Fail("base", "expected a file name");
    merged = ResolveFile(base_dir / base.Scalar(), chain);
  }
  for (const auto& item : doc) {
    const std::string key = item.first.as<std::string>();
    if (key == "base") continue;
    YAML::Node one(YAML::NodeType::Map);
    one[key] = item.second;
    MergeInto(merged, one);
  }
  return merged;
}

void ApplyOverride(YAML::Node& merged, const std::string& override_text) {
  const size_t eq = override_text.find('=');
  if (eq == std::string::npos) {
    throw ConfigError(fmt::format("override '{}': expected section.key=value", override_text));
  }
  const std::string key = override_text.substr(0, eq);
  const std::string value = override_text.substr(eq + 1);
  const size_t dot = key.find('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == key.size() ||
      key.find('.', dot + 1) != std::string::npos) {
    Fail(key, "an override names section.key");
  }
  const std::string section = key.substr(0, dot);
  const std::string name = key.substr(dot + 1);
  YAML::Node value_node =
      value.empty() ? YAML::Node(std::string()) : ParseYaml(value, "override " + key);
  const YAML::Node& cmerged = merged;
  if (cmerged[section] && !cmerged[section].IsMap()) Fail(section, "must be a map of keys");
  merged[section][name] = value_node;
}

std::string Describe(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "null";
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  if (node.IsSequence()) return "a list";
  return "a map";
}

void Read(const YAML::Node& node, const std::string& key, bool& out) {
  try {
    if (node.IsScalar()) {
      out = node.as<bool>();
      return;
    }
  } catch (const YAML::Exception&) {
  }
  Fail(key, "expected true or false, got " + Describe(node));
}

void Read(const YAML::Node& node, const std::string& key, int64_t& out) {
  if (node.IsScalar()) {
    try {
      out = node.as<int64_t>();
      return;
    } catch (const YAML::Exception&) {
    }
    try {  // 2e7 and 2.0e+7 are integers too
      const double d = node.as<double>();
      if (std::isfinite(d) && std::floor(d) == d && std::abs(d) < 9.2e18) {
        out = static_cast<int64_t>(d);
        return;
      }
    } catch (const YAML::Exception&) {
    }
  }
  Fail(key, "expected an integer, got " + Describe(node));
}

void Read(const YAML::Node& node, const std::string& key, double& out) {
  if (node.IsScalar()) {
    double d = 0.0;
    bool parsed = false;
    try {
      d = node.as<double>();
      parsed = true;
    } catch (const YAML::Exception&) {
    }
    if (parsed) {
      if (!std::isfinite(d)) Fail(key, "must be finite, got " + Describe(node));
      out = d;
      return;
    }
  }
  Fail(key, "expected a number, got " + Describe(node));
}

void Read(const YAML::Node& node, const std::string& key, std::string& out) {
  if (node.IsNull()) {
    out.clear();
    return;
  }
  if (!node.IsScalar()) Fail(key, "expected a string, got " + Describe(node));
  out = node.Scalar();
}

// section -> its keys, from the field list.
std::map<std::string, std::set<std::string>> KnownKeys() {
  std::map<std::string, std::set<std::string>> known;
  Config dummy;
  detail::VisitSections(dummy, [&](const char* section, auto& s) {
    auto& keys = known[section];
    detail::VisitFields(s, [&](const char* key, auto&, const auto&) { keys.insert(key); });
  });
  return known;
}

Config FromMerged(YAML::Node merged, const std::vector<std::string>& overrides) {
  for (const auto& o : overrides) ApplyOverride(merged, o);

  const auto known = KnownKeys();
  std::string sections;
  for (const auto& [name, keys] : known) sections += (sections.empty() ? "" : ", ") + name;
  for (const auto& item : merged) {
    const std::string section = item.first.as<std::string>();
    const auto it = known.find(section);
    if (it == known.end()) Fail(section, "unknown section (expected one of " + sections + ")");
    if (item.second.IsNull()) continue;
    if (!item.second.IsMap()) Fail(section, "must be a map of keys, got " + Describe(item.second));
    for (const auto& kv : item.second) {
      const std::string key = kv.first.as<std::string>();
      if (!it->second.count(key)) Fail(section + "." + key, "unknown key");
    }
  }

  Config config;
  const YAML::Node& cmerged = merged;
  // The preset first, so that explicitly given sizes override it.
  if (cmerged["model"] && cmerged["model"]["preset"]) {
    std::string preset;
    Read(cmerged["model"]["preset"], "model.preset", preset);
    ApplyModelPreset(config.model, preset);
  }
  detail::VisitSections(config, [&](const char* section, auto& s) {
    const YAML::Node node = cmerged[section];
    if (!node || node.IsNull()) return;
    detail::VisitFields(s, [&](const char* key, auto& field, const auto&) {
      if (const YAML::Node value = node[key]) Read(value, std::string(section) + "." + key, field);
    });
  });
  Validate(config);
  return config;
}

std::string Format(bool x) { return x ? "true" : "false"; }
std::string Format(int64_t x) { return fmt::format("{}", x); }
// Shortest round-trip form, always with a '.' so that YAML 1.1 readers (PyYAML) see a float:
// 1 -> 1.0, 1e-06 -> 1.0e-06.
std::string Format(double x) {
  std::string s = fmt::format("{}", x);
  if (s.find('.') != std::string::npos) return s;
  const size_t e = s.find('e');
  if (e == std::string::npos) return s + ".0";
  return s.substr(0, e) + ".0" + s.substr(e);
}
const std::string& Format(const std::string& x) { return x; }

}  // namespace

Config LoadConfigFile(const std::filesystem::path& path,
                      const std::vector<std::string>& overrides) {
  std::vector<fs::path> chain;
  return FromMerged(ResolveFile(path, chain), overrides);
}

Config LoadConfigString(std::string_view yaml, const std::vector<std::string>& overrides,
                        const std::filesystem::path& base_dir) {
  std::vector<fs::path> chain;
  return FromMerged(Resolve(ParseYaml(yaml, "config"), "config", base_dir, chain), overrides);
}

std::string ToYaml(const Config& config) {
  Config c = config;
  YAML::Emitter out;
  out << YAML::BeginMap;
  detail::VisitSections(c, [&](const char* section, auto& s) {
    out << YAML::Key << section << YAML::Value << YAML::BeginMap;
    detail::VisitFields(s, [&](const char* key, auto& field, const auto&) {
      out << YAML::Key << key << YAML::Value << Format(field);
    });
    out << YAML::EndMap;
  });
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace srmt::config
