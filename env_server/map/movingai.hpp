// MovingAI benchmark `.map` files (Sturtevant's grid format) as Grids.
#pragma once

#include <filesystem>
#include <string_view>

#include "env_server/map/grid.hpp"

namespace srmt::env {

// Parses the text of a MovingAI map:
//   type octile / height H / width W (any order) / map / H rows of W cells.
// '.', 'G' and 'S' are free; '@', 'O', 'T' and 'W' are obstacles (water counts as an
// obstacle, as POGEMA's MovingAI ingestion does). `source` names the text in error messages.
// Throws std::invalid_argument naming source, line and the problem (missing or bad header
// field, wrong row count or width, unknown character).
Grid ParseMovingAiMap(std::string_view text, std::string_view source = "<string>");

// Reads and parses a `.map` file; throws std::invalid_argument if it cannot be read.
Grid LoadMovingAiMap(const std::filesystem::path& path);

}  // namespace srmt::env
