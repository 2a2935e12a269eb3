// An enum's names as one table, read both ways: the name of a value and the value of a name,
// and the list of names for an error message. Every "XName"/"ParseX" pair of the tree reads one.
//
// Two forms: the names of an enum whose values are 0, 1, 2, ... in its order (this project's
// own enums: `const char* const kNames[]`, indexed by the value), and value-name pairs for an
// enum of another library whose values have gaps (`EnumName<E> kNames[]`).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace srmt::util {

// The name of `value` in the names of a 0, 1, 2, ... enum; `unknown` past the table.
template <typename E, std::size_t N>
constexpr const char* NameIn(const char* const (&names)[N], E value, const char* unknown = "?") {
  const auto i = static_cast<std::size_t>(value);
  return i < N ? names[i] : unknown;
}

// The value named `name` among the names of a 0, 1, 2, ... enum; nullopt when none is.
template <typename E, std::size_t N>
constexpr std::optional<E> ValueIn(const char* const (&names)[N], std::string_view name) {
  for (std::size_t i = 0; i < N; ++i) {
    if (name == names[i]) return static_cast<E>(i);
  }
  return std::nullopt;
}

template <typename E>
struct EnumName {
  E value;
  const char* name;
};

// The name of `value` among value-name pairs; `unknown` when it has none.
template <typename E, std::size_t N>
constexpr const char* NameIn(const EnumName<E> (&table)[N], E value, const char* unknown = "?") {
  for (const EnumName<E>& e : table) {
    if (e.value == value) return e.name;
  }
  return unknown;
}

// "a, b, c": the names in the table's order.
template <std::size_t N>
std::string NamesIn(const char* const (&names)[N], std::string_view separator = ", ") {
  std::string out;
  for (const char* name : names) {
    if (!out.empty()) out += separator;
    out += name;
  }
  return out;
}

}  // namespace srmt::util
