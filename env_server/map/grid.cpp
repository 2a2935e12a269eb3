// Grid parsing and hashing.
#include "env_server/map/grid.hpp"

#include <fmt/format.h>

#include <array>
#include <optional>
#include <stdexcept>

namespace srmt::env {

Grid::Grid(int rows, int cols) : Grid(rows, cols, std::vector<uint8_t>(size_t(rows) * cols, 0)) {}

Grid::Grid(int rows, int cols, std::vector<uint8_t> obstacles)
    : rows_(rows), cols_(cols), obstacles_(std::move(obstacles)) {
  if (rows <= 0 || cols <= 0) {
    throw std::invalid_argument(fmt::format("grid must be non-empty, got {}x{}", rows, cols));
  }
  if (obstacles_.size() != size_t(rows) * size_t(cols)) {
    throw std::invalid_argument(fmt::format("grid {}x{} needs {} cells, got {}", rows, cols,
                                            size_t(rows) * cols, obstacles_.size()));
  }
}

Grid Grid::FromString(std::string_view text) {
  std::vector<std::string_view> lines;
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    while (!line.empty() && (line.front() == ' ' || line.front() == '\t')) line.remove_prefix(1);
    while (!line.empty() && (line.back() == ' ' || line.back() == '\t' || line.back() == '\r')) {
      line.remove_suffix(1);
    }
    if (!line.empty()) lines.push_back(line);
    start = end + 1;
  }
  if (lines.empty()) throw std::invalid_argument("map is empty");
  const int rows = int(lines.size());
  const int cols = int(lines[0].size());
  std::vector<uint8_t> obstacles(size_t(rows) * cols, 0);
  std::vector<Pos> possible_agents, possible_targets;
  std::array<std::optional<Pos>, 26> agent_letter, target_letter;
  bool possible_markers = false;
  for (int r = 0; r < rows; ++r) {
    if (int(lines[r].size()) != cols) {
      throw std::invalid_argument(
          fmt::format("map row {} has {} cells, row 0 has {}", r, lines[r].size(), cols));
    }
    for (int c = 0; c < cols; ++c) {
      const char ch = lines[r][c];
      const Pos p{r, c};
      if (ch == '#') {
        obstacles[size_t(r) * cols + c] = 1;
      } else if (ch == '.') {
        possible_agents.push_back(p);
        possible_targets.push_back(p);
      } else if (ch == '@' || ch == '$' || ch == '!') {
        possible_markers = true;
        if (ch == '@') possible_agents.push_back(p);
        if (ch == '$') possible_targets.push_back(p);
      } else if ((ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z')) {
        // A later cell of the same letter replaces an earlier one (POGEMA's dict).
        const bool goal = ch <= 'Z';
        (goal ? target_letter : agent_letter)[size_t(goal ? ch - 'A' : ch - 'a')] = p;
        possible_agents.push_back(p);
        possible_targets.push_back(p);
      } else {
        throw std::invalid_argument(
            fmt::format("map has unknown character '{}' at row {}, col {}", ch, r, c));
      }
    }
  }
  Grid g(rows, cols, std::move(obstacles));
  for (size_t k = 0; k < agent_letter.size(); ++k) {
    if (agent_letter[k]) g.marked_agents_xy_.push_back(*agent_letter[k]);
    if (target_letter[k]) g.marked_targets_xy_.push_back(*target_letter[k]);
  }
  if (g.marked_agents_xy_.size() != g.marked_targets_xy_.size()) {
    throw std::invalid_argument(fmt::format(
        "map marks {} agents ('a'..'z') but {} goals ('A'..'Z'); every agent letter needs its goal",
        g.marked_agents_xy_.size(), g.marked_targets_xy_.size()));
  }
  if (possible_markers) {
    if (!g.marked_agents_xy_.empty()) {
      throw std::invalid_argument(
          "map mixes agent letters with '@', '$' or '!': mark either possible locations or "
          "precise ones");
    }
    g.possible_agents_xy_ = std::move(possible_agents);
    g.possible_targets_xy_ = std::move(possible_targets);
  }
  return g;
}

std::string Grid::ToString() const {
  std::string s;
  s.reserve(size_t(rows_) * (cols_ + 1));
  for (int r = 0; r < rows_; ++r) {
    if (r > 0) s.push_back('\n');
    for (int c = 0; c < cols_; ++c) s.push_back(obstacles_[size_t(r) * cols_ + c] ? '#' : '.');
  }
  return s;
}

uint64_t Grid::Hash() const {
  // FNV-1a over the dimensions and the obstacle bytes.
  uint64_t h = 1469598103934665603ull;
  auto mix = [&h](uint64_t v) {
    h ^= v;
    h *= 1099511628211ull;
  };
  mix(uint64_t(rows_));
  mix(uint64_t(cols_));
  for (uint8_t v : obstacles_) mix(v);
  return h;
}

}  // namespace srmt::env
