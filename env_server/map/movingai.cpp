// MovingAI `.map` parsing.
#include "env_server/map/movingai.hpp"

#include <fmt/format.h>

#include <charconv>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "env_server/map/text_file.hpp"

namespace srmt::env {
namespace {

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) {
    s.remove_suffix(1);
  }
  return s;
}

[[noreturn]] void Fail(std::string_view source, int line, std::string_view what) {
  throw std::invalid_argument(fmt::format("{}:{}: MovingAI map: {}", source, line, what));
}

int ParseDimension(std::string_view source, int line, std::string_view key,
                   std::string_view value) {
  int v = 0;
  auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), v);
  if (ec != std::errc() || end != value.data() + value.size() || v <= 0) {
    Fail(source, line,
         fmt::format("header field '{}' must be a positive integer, got '{}'", key, value));
  }
  return v;
}

}  // namespace

Grid ParseMovingAiMap(std::string_view text, std::string_view source) {
  std::optional<int> height, width;
  bool have_type = false;
  size_t pos = 0;
  int line_no = 0;
  auto next_line = [&](std::string_view& line) {
    if (pos >= text.size()) return false;
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    line = Trim(text.substr(pos, end - pos));
    pos = end + 1;
    ++line_no;
    return true;
  };

  std::string_view line;
  bool have_map = false;
  while (next_line(line)) {
    if (line.empty()) continue;
    const size_t space = line.find_first_of(" \t");
    const std::string_view key = line.substr(0, space);
    const std::string_view value =
        space == std::string_view::npos ? std::string_view() : Trim(line.substr(space + 1));
    if (key == "map") {
      have_map = true;
      break;
    } else if (key == "type") {
      if (value != "octile") {
        Fail(source, line_no, fmt::format("header field 'type' must be 'octile', got '{}'", value));
      }
      have_type = true;
    } else if (key == "height") {
      height = ParseDimension(source, line_no, key, value);
    } else if (key == "width") {
      width = ParseDimension(source, line_no, key, value);
    } else {
      Fail(source, line_no, fmt::format("unknown header field '{}'", key));
    }
  }
  if (!have_type) Fail(source, line_no, "missing header field 'type'");
  if (!height) Fail(source, line_no, "missing header field 'height'");
  if (!width) Fail(source, line_no, "missing header field 'width'");
  if (!have_map) Fail(source, line_no, "missing 'map' line before the grid");

  const int rows = *height, cols = *width;
  std::vector<uint8_t> obstacles(size_t(rows) * size_t(cols), 0);
  int r = 0;
  while (next_line(line)) {
    if (line.empty()) continue;
    if (r >= rows) Fail(source, line_no, fmt::format("more than height = {} rows", rows));
    if (int(line.size()) != cols) {
      Fail(source, line_no, fmt::format("row {} has {} cells, width is {}", r, line.size(), cols));
    }
    for (int c = 0; c < cols; ++c) {
      switch (line[c]) {
        case '.':
        case 'G':
        case 'S':
          break;
        case '@':
        case 'O':
        case 'T':
        case 'W':
          obstacles[size_t(r) * cols + c] = 1;
          break;
        default:
          Fail(source, line_no,
               fmt::format("unknown character '{}' at row {}, col {}", line[c], r, c));
      }
    }
    ++r;
  }
  if (r != rows) Fail(source, line_no, fmt::format("has {} rows, height is {}", r, rows));
  return Grid(rows, cols, std::move(obstacles));
}

Grid LoadMovingAiMap(const std::filesystem::path& path) {
  return ParseMovingAiMap(ReadTextFile(path), path.string());
}

}  // namespace srmt::env
