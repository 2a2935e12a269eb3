// Reading JSON from files and messages the project does not control: one parser with a depth
// limit, duplicate keys refused (nlohmann keeps the last silently) and nothing after the value.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace srmt::util {

// Deeper than any file the project writes or reads (scenarios, results, headers: 4 levels).
inline constexpr int kMaxJsonDepth = 64;

// Parses `text` as one JSON value. Throws std::invalid_argument naming `what` and the problem
// (not JSON, nested deeper than max_depth, a duplicate key, trailing bytes); the message never
// quotes more than a short excerpt of the input.
nlohmann::json ParseJson(std::string_view text, std::string_view what,
                         int max_depth = kMaxJsonDepth);

// A value as error messages quote it: its JSON text, cut to about 60 characters.
std::string JsonExcerpt(const nlohmann::json& value);

}  // namespace srmt::util
