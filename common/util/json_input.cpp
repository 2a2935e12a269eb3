// ParseJson: a byte scan for the depth (before nlohmann builds anything), then the parse with
// a callback that remembers each open object's keys.
#include "common/util/json_input.hpp"

#include <fmt/format.h>

#include <set>
#include <stdexcept>
#include <vector>

namespace srmt::util {

namespace {

std::string Excerpt(std::string_view s) {
  constexpr size_t kMax = 40;
  std::string out;
  for (char c : s.substr(0, kMax)) out += (c >= 0x20 && c < 0x7f) ? c : '?';
  return s.size() > kMax ? out + "..." : out;
}

// The deepest nesting of [ and { outside strings, and the byte where max_depth was passed.
void CheckDepth(std::string_view text, std::string_view what, int max_depth) {
  int depth = 0;
  bool in_string = false, escaped = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (escaped) {
        escaped = false;
      } else if (c == '\\') {
        escaped = true;
      } else if (c == '"') {
        in_string = false;
      }
      continue;
    }
    if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > max_depth) {
        throw std::invalid_argument(
            fmt::format("{}: JSON nested deeper than {} levels (at byte {})", what, max_depth, i));
      }
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
}

}  // namespace

nlohmann::json ParseJson(std::string_view text, std::string_view what, int max_depth) {
  CheckDepth(text, what, max_depth);
  // One set of keys per open container (arrays get an unused one, so depths line up).
  std::vector<std::set<std::string>> keys;
  std::string duplicate;
  const nlohmann::json::parser_callback_t cb = [&](int /*depth*/, nlohmann::json::parse_event_t e,
                                                   nlohmann::json& parsed) {
    using E = nlohmann::json::parse_event_t;
    switch (e) {
      case E::object_start:
      case E::array_start:
        keys.emplace_back();
        break;
      case E::object_end:
      case E::array_end:
        if (!keys.empty()) keys.pop_back();
        break;
      case E::key:
        if (!keys.empty() && !keys.back().insert(parsed.get<std::string>()).second &&
            duplicate.empty()) {
          duplicate = parsed.get<std::string>();
        }
        break;
      case E::value:
        break;
    }
    return true;
  };
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text.begin(), text.end(), cb);
  } catch (const nlohmann::json::parse_error& e) {
    throw std::invalid_argument(fmt::format("{}: not valid JSON: {}", what, e.what()));
  }
  if (!duplicate.empty()) {
    throw std::invalid_argument(fmt::format("{}: duplicate JSON key '{}' (only one value per key)",
                                            what, Excerpt(duplicate)));
  }
  return j;
}

std::string JsonExcerpt(const nlohmann::json& value) {
  constexpr size_t kMax = 60;
  std::string s = value.dump();
  if (s.size() > kMax) s = s.substr(0, kMax) + fmt::format("... ({} characters)", s.size());
  return s;
}

}  // namespace srmt::util
