// YamlNode trees from yaml-cpp events.
#include "env_server/map/yaml_doc.hpp"

#include <fmt/format.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/exceptions.h>
#include <yaml-cpp/parser.h>

#include <sstream>
#include <stdexcept>

#include "env_server/map/text_file.hpp"

namespace srmt::env {

const YamlNode* YamlNode::Find(std::string_view key) const {
  if (kind != Kind::kMap) return nullptr;
  for (const auto& [k, v] : entries) {
    if (k == key) return &v;
  }
  return nullptr;
}

std::string YamlDocument::Where(const YamlNode& node) const {
  return fmt::format("{}:{}", source, node.line);
}

namespace {

// Builds the tree; `stack_` holds the open containers (pointers stay valid because only the
// innermost container grows while it is open).
class TreeBuilder : public YAML::EventHandler {
 public:
  TreeBuilder(YamlNode& root, const std::string& source) : root_(root), source_(source) {}

  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t) override {
    Place(mark, YamlNode::Kind::kNull, {});
  }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override {
    throw std::invalid_argument(
        fmt::format("{}:{}: YAML aliases are not supported", source_, mark.line + 1));
  }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                const std::string& value) override {
    Place(mark, YamlNode::Kind::kScalar, value);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    stack_.push_back(Place(mark, YamlNode::Kind::kSequence, {}));
  }
  void OnSequenceEnd() override { stack_.pop_back(); }
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {
    stack_.push_back(Place(mark, YamlNode::Kind::kMap, {}));
  }
  void OnMapEnd() override {
    if (key_pending_) {
      throw std::invalid_argument(fmt::format("{}: YAML map ends after a key", source_));
    }
    stack_.pop_back();
  }

 private:
  YamlNode* Place(const YAML::Mark& mark, YamlNode::Kind kind, const std::string& scalar) {
    YamlNode node;
    node.kind = kind;
    node.line = mark.line + 1;
    node.scalar = scalar;
    if (stack_.empty()) {
      if (root_done_) {
        throw std::invalid_argument(
            fmt::format("{}:{}: more than one YAML root", source_, node.line));
      }
      root_done_ = true;
      root_ = std::move(node);
      return &root_;
    }
    YamlNode& parent = *stack_.back();
    if (parent.kind == YamlNode::Kind::kSequence) {
      parent.items.push_back(std::move(node));
      return &parent.items.back();
    }
    // A map alternates key and value; keys must be scalars.
    if (!key_pending_) {
      if (kind != YamlNode::Kind::kScalar) {
        throw std::invalid_argument(
            fmt::format("{}:{}: YAML map keys must be scalars", source_, node.line));
      }
      for (const auto& [key, value] : parent.entries) {
        if (key == scalar) {
          throw std::invalid_argument(
              fmt::format("{}:{}: duplicate YAML key '{}' (line {} has it already)", source_,
                          node.line, scalar, value.line));
        }
      }
      parent.entries.emplace_back(scalar, YamlNode());
      key_pending_ = true;
      return nullptr;
    }
    key_pending_ = false;
    parent.entries.back().second = std::move(node);
    return &parent.entries.back().second;
  }

  YamlNode& root_;
  const std::string& source_;
  std::vector<YamlNode*> stack_;
  bool key_pending_ = false;
  bool root_done_ = false;
};

}  // namespace

YamlDocument ParseYaml(std::string_view text, std::string source) {
  YamlDocument doc;
  doc.source = std::move(source);
  std::istringstream in{std::string(text)};
  TreeBuilder builder(doc.root, doc.source);
  try {
    YAML::Parser parser(in);
    parser.HandleNextDocument(builder);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(
        fmt::format("{}:{}: YAML syntax error: {}", doc.source, e.mark.line + 1, e.msg));
  }
  return doc;
}

YamlDocument LoadYamlFile(const std::filesystem::path& path) {
  return ParseYaml(ReadTextFile(path), path.string());
}

}  // namespace srmt::env
