// ParseJson refuses what nlohmann would take silently or die on (duplicate keys, trailing bytes,
// deep nesting), with messages that name the input and stay short; checked arithmetic refuses
// products that wrap.
#include "common/util/json_input.hpp"

#include <gtest/gtest.h>

#include "common/util/checked.hpp"

namespace srmt::util {
namespace {

std::string Refusal(const std::string& text) {
  try {
    ParseJson(text, "in.json");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(ParseJson, AcceptsOrdinaryDocuments) {
  const auto j = ParseJson(R"({"a": [1, {"b": "x{[\"y"}], "c": {"a": 2}})", "ok");
  EXPECT_EQ(j.at("a").at(1).at("b"), "x{[\"y");  // brackets inside strings are not nesting
  EXPECT_EQ(j.at("c").at("a"), 2);               // the same key in another object is fine
  EXPECT_EQ(
      ParseJson(std::string(kMaxJsonDepth, '[') + std::string(kMaxJsonDepth, ']'), "d").size(), 1u);
}

TEST(ParseJson, RefusesDuplicateKeysTrailingBytesAndDeepNesting) {
  EXPECT_NE(Refusal(R"({"a": 1, "b": 2, "a": 3})").find("in.json: duplicate JSON key 'a'"),
            std::string::npos);
  EXPECT_NE(Refusal(R"([{"k": 1, "k": 1}])").find("duplicate JSON key 'k'"), std::string::npos);
  EXPECT_NE(Refusal(R"({"a": 1} trailing)").find("in.json: not valid JSON"), std::string::npos);
  EXPECT_NE(Refusal(R"({"a": 1}{})").find("not valid JSON"), std::string::npos);
  for (size_t depth : {size_t(kMaxJsonDepth + 1), size_t(70000), size_t(1000000)}) {
    const std::string deep = std::string(depth, '[') + std::string(depth, ']');
    const std::string m = Refusal(deep);
    EXPECT_NE(m.find("nested deeper than 64 levels"), std::string::npos) << m;
    EXPECT_LT(m.size(), 200u);  // never the whole value
    const std::string objects = [&] {
      std::string s;
      for (size_t i = 0; i < depth; ++i) s += "{\"a\":";
      return s + "1" + std::string(depth, '}');
    }();
    EXPECT_NE(Refusal(objects).find("nested deeper"), std::string::npos);
  }
}

TEST(ParseJson, ExcerptsAreShort) {
  const nlohmann::json big = std::string(100000, 'x');
  const std::string e = JsonExcerpt(big);
  EXPECT_LT(e.size(), 100u);
  EXPECT_NE(e.find("100002 characters"), std::string::npos) << e;
  EXPECT_EQ(JsonExcerpt(nlohmann::json(5)), "5");
}

TEST(Checked, ProductsThatWrapAreRefused) {
  const int64_t big = int64_t(1) << 40;
  EXPECT_EQ(CheckedProduct(std::vector<int64_t>{2, 3, 4}, 4, "s"), 96u);
  EXPECT_EQ(CheckedProduct(std::vector<int64_t>{}, 4, "s"), 4u);
  EXPECT_EQ(CheckedProduct(std::vector<int64_t>{big, 0, big}, 4, "s"), 0u);
  EXPECT_THROW(CheckedProduct(std::vector<int64_t>{big, big, big}, 4, "s"), std::invalid_argument);
  EXPECT_THROW(CheckedProduct(std::vector<int64_t>{-1}, 4, "s"), std::invalid_argument);
  EXPECT_THROW(CheckedMul(uint64_t(1) << 63, 2, "m"), std::invalid_argument);
}

}  // namespace
}  // namespace srmt::util
