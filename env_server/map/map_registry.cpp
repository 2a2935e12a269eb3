// Loading named map sets.
#include "env_server/map/map_registry.hpp"

#include <fmt/format.h>

#include <stdexcept>

#include "env_server/map/yaml_doc.hpp"

namespace srmt::env {
namespace {

// All or nothing: a bad entry leaves the registry as it was.
void AddFromDocument(std::map<std::string, Grid, std::less<>>& maps, const YamlDocument& doc) {
  if (!doc.root.IsMap()) {
    throw std::invalid_argument(
        fmt::format("{}: a map set must be a YAML dict of name -> grid", doc.Where(doc.root)));
  }
  std::map<std::string, Grid, std::less<>> loaded;
  for (const auto& [name, value] : doc.root.entries) {
    if (!value.IsScalar()) {
      throw std::invalid_argument(
          fmt::format("{}: map '{}' must be a string grid", doc.Where(value), name));
    }
    if (maps.count(name) || loaded.count(name)) {
      throw std::invalid_argument(
          fmt::format("{}: map name '{}' is already registered", doc.Where(value), name));
    }
    try {
      loaded.emplace(name, Grid::FromString(value.scalar));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(
          fmt::format("{}: map '{}': {}", doc.Where(value), name, e.what()));
    }
  }
  maps.merge(loaded);
}

}  // namespace

MapRegistry MapRegistry::FromFile(const std::filesystem::path& path) {
  MapRegistry registry;
  registry.LoadFile(path);
  return registry;
}

void MapRegistry::LoadFile(const std::filesystem::path& path) {
  AddFromDocument(maps_, LoadYamlFile(path));
}

void MapRegistry::LoadString(std::string_view yaml_text, std::string source) {
  AddFromDocument(maps_, ParseYaml(yaml_text, std::move(source)));
}

void MapRegistry::Add(std::string name, Grid grid) {
  if (Contains(name)) {
    throw std::invalid_argument(fmt::format("map name '{}' is already registered", name));
  }
  maps_.emplace(std::move(name), std::move(grid));
}

const Grid& MapRegistry::Get(std::string_view name) const {
  auto it = maps_.find(name);
  if (it == maps_.end()) {
    throw std::invalid_argument(
        fmt::format("unknown map name '{}' ({} maps registered)", name, maps_.size()));
  }
  return it->second;
}

std::vector<std::string> MapRegistry::Names() const {
  std::vector<std::string> names;
  names.reserve(maps_.size());
  for (const auto& [name, grid] : maps_) names.push_back(name);
  return names;
}

}  // namespace srmt::env
