// A small YAML document tree with source lines, built from yaml-cpp's event parser.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace srmt::env {

// yaml-cpp's own Node tree takes about 1.9 s for the 3 MB LMAPF configs; building this plain
// tree from its event stream takes about a quarter of that, and every node keeps its line so
// errors can name it.
struct YamlNode {
  enum class Kind { kNull, kScalar, kSequence, kMap };
  Kind kind = Kind::kNull;
  int line = 0;  // 1-based line in the source
  std::string scalar;
  std::vector<YamlNode> items;                            // kSequence
  std::vector<std::pair<std::string, YamlNode>> entries;  // kMap, in document order

  bool IsScalar() const { return kind == Kind::kScalar; }
  bool IsSequence() const { return kind == Kind::kSequence; }
  bool IsMap() const { return kind == Kind::kMap; }
  // The value of `key` in a map, or nullptr if absent (or this is not a map).
  const YamlNode* Find(std::string_view key) const;
};

// A parsed document plus the name used in error messages.
struct YamlDocument {
  std::string source;
  YamlNode root;

  // "source:line: what", for std::invalid_argument messages about a node.
  std::string Where(const YamlNode& node) const;
};

// Parses one YAML document. Throws std::invalid_argument naming source and line on a syntax
// error, on non-scalar map keys and on aliases (which the data sets do not use).
YamlDocument ParseYaml(std::string_view text, std::string source = "<string>");
YamlDocument LoadYamlFile(const std::filesystem::path& path);

}  // namespace srmt::env
