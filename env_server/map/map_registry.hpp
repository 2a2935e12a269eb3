// Named maps loaded from the benchmark's YAML map sets (name -> POGEMA string grid).
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "env_server/map/grid.hpp"

namespace srmt::env {

// Holds the maps of one or more `*-maps.yaml` files (pogema-benchmark, learn-to-follow), as
// POGEMA's ToolboxRegistry.register_maps does. Read-only after loading, so it may be shared by
// threads.
class MapRegistry {
 public:
  MapRegistry() = default;
  static MapRegistry FromFile(const std::filesystem::path& path);

  // Adds every entry of a YAML dict name -> string grid. Throws std::invalid_argument naming the
  // file, line and map on a missing file, a non-dict document, a bad grid, or a name that is
  // already registered.
  void LoadFile(const std::filesystem::path& path);
  void LoadString(std::string_view yaml_text, std::string source = "<string>");
  // Throws std::invalid_argument if `name` is already registered.
  void Add(std::string name, Grid grid);

  bool Contains(std::string_view name) const { return maps_.find(name) != maps_.end(); }
  // Throws std::invalid_argument naming the unknown map.
  const Grid& Get(std::string_view name) const;
  std::vector<std::string> Names() const;  // sorted, as ToolboxRegistry iterates them
  size_t size() const { return maps_.size(); }

 private:
  std::map<std::string, Grid, std::less<>> maps_;
};

}  // namespace srmt::env
