// safetensors round trip, metadata, and refusal of truncated or inconsistent files.
#include "common/safetensors/safetensors.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "common/util/check.hpp"

namespace srmt::safetensors {
namespace {

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / (name + std::to_string(::getpid()))).string();
}

std::vector<std::byte> MakeFile() {
  static const float f[6] = {1, 2, 3, 4, 5, 6};
  static const uint8_t u[3] = {7, 8, 9};
  static const int64_t l[2] = {-1, 1LL << 40};
  return Serialize(
      {{"a", Dtype::kF32, {2, 3}, f}, {"b", Dtype::kU8, {3}, u}, {"c", Dtype::kI64, {2}, l}},
      {{"config", "{\"x\":1}"}});
}

std::vector<std::byte> WithHeader(const std::string& header, size_t data_bytes) {
  std::vector<std::byte> out(8 + header.size() + data_bytes, std::byte{0});
  const uint64_t n = header.size();
  std::memcpy(out.data(), &n, 8);
  std::memcpy(out.data() + 8, header.data(), header.size());
  return out;
}

TEST(Safetensors, RoundTripThroughFileIsBitExact) {
  const std::string path = TempPath("st_roundtrip");
  const std::vector<std::byte> bytes = MakeFile();
  const double d[2] = {0.1, -1e300};
  Write(path, {{"d", Dtype::kF64, {1, 2}, d}}, {{"k", "v"}});
  File f = File::Read(path);
  EXPECT_EQ(f.metadata().at("k"), "v");
  const Tensor& t = f.Get("d");
  EXPECT_EQ(t.shape, (std::vector<int64_t>{1, 2}));
  EXPECT_EQ(t.ToVector<double>(), (std::vector<double>{0.1, -1e300}));
  EXPECT_THROW(t.ToVector<float>(), util::CheckError);
  std::filesystem::remove(path);

  File g = File::Parse(bytes, "mem");
  EXPECT_EQ(g.Get("a").ToVector<float>(), (std::vector<float>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(g.Get("b").ToVector<uint8_t>(), (std::vector<uint8_t>{7, 8, 9}));
  EXPECT_EQ(g.Get("c").ToVector<int64_t>()[1], 1LL << 40);
  EXPECT_EQ(g.metadata().at("config"), "{\"x\":1}");
  EXPECT_THROW(g.Get("nope"), util::CheckError);
  // Data starts 8-byte aligned.
  uint64_t hl;
  std::memcpy(&hl, bytes.data(), 8);
  EXPECT_EQ((8 + hl) % 8, 0u);
}

TEST(Safetensors, TruncatedFilesAreRefused) {
  const std::vector<std::byte> bytes = MakeFile();
  for (size_t cut : {size_t(0), size_t(5), size_t(20), bytes.size() - 1}) {
    std::vector<std::byte> b(bytes.begin(), bytes.begin() + cut);
    try {
      File::Parse(b, "cut");
      ADD_FAILURE() << "accepted a file cut at " << cut;
    } catch (const util::CheckError& e) {
      EXPECT_NE(std::string(e.what()).find("cut"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(File::Read("/nonexistent/file.safetensors"), util::CheckError);
}

// A file of another kind (here a YAML config, whose first 8 bytes read as a huge header
// length) is named as not a safetensors file, not as a truncated one.
TEST(Safetensors, OtherFilesAreNamedForWhatTheyAreNot) {
  const std::string text = "experiment:\n  name: bottleneck\nenv:\n  num_agents: 2\n";
  std::vector<std::byte> b(text.size());
  std::memcpy(b.data(), text.data(), text.size());
  try {
    File::Parse(b, "config.yaml");
    ADD_FAILURE() << "accepted a YAML file";
  } catch (const util::CheckError& e) {
    EXPECT_NE(std::string(e.what()).find("'config.yaml' is not a safetensors file"),
              std::string::npos)
        << e.what();
  }
}

TEST(Safetensors, InconsistentHeadersAreRefused) {
  auto refuse = [](const std::string& header, size_t data, const std::string& needle) {
    try {
      File::Parse(WithHeader(header, data), "bad");
      ADD_FAILURE() << "accepted " << header;
    } catch (const util::CheckError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  refuse(R"({"a":{"dtype":"BF16","shape":[1],"data_offsets":[0,2]}})", 2,
         "dtype BF16 is not supported here");
  refuse(R"({"a":{"dtype":"F16","shape":[1],"data_offsets":[0,2]}})", 2,
         "dtype F16 is not supported here");
  refuse(R"({"a":{"dtype":"Q4","shape":[1],"data_offsets":[0,2]}})", 2,
         "unknown safetensors dtype 'Q4'");
  // 2^40 x 2^40 x 2^40 x 4 bytes wraps to 0 in 64 bits: refused, never "need 0 bytes".
  refuse(R"({"a":{"dtype":"F32","shape":[1099511627776,1099511627776,1099511627776],)"
         R"("data_offsets":[0,0]}})",
         0, "does not fit in 64 bits");
  refuse(R"({"a":{"dtype":"F32","shape":[4611686018427387904],"data_offsets":[0,0]}})", 0,
         "does not fit in 64 bits");
  refuse(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]},)"
         R"("a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]}})",
         4, "duplicate JSON key 'a'");
  refuse("{\"a\":" + std::string(100000, '[') + std::string(100000, ']') + "}", 0,
         "nested deeper than 64");
  refuse("[1, 2]", 0, "is not a safetensors file");
  refuse(R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,4]}})", 4, "need 8");
  refuse(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]},)"
         R"("b":{"dtype":"F32","shape":[1],"data_offsets":[2,6]}})",
         8, "overlaps");
  refuse(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[4,8]}})", 8, "gap");
  refuse(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]}})", 8, "trailing");
  refuse(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[4,0]}})", 8, "out of order");
  refuse(R"({"a":)", 0, "invalid JSON");
  refuse(R"({"a":{"dtype":"F32","shape":[1]}})", 0, "lacks");
}

// A zero-length tensor is valid anywhere, also between others at the offset where the next
// one starts.
TEST(Safetensors, ZeroLengthTensorBetweenOthersIsAccepted) {
  const std::string header = R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]},)"
                             R"("z":{"dtype":"F32","shape":[0,3],"data_offsets":[4,4]},)"
                             R"("b":{"dtype":"F32","shape":[1],"data_offsets":[4,8]}})";
  const File f = File::Parse(WithHeader(header, 8), "zero");
  EXPECT_EQ(f.Get("z").numel(), 0);
  EXPECT_TRUE(f.Get("z").ToVector<float>().empty());
  EXPECT_EQ(f.Get("b").ToVector<float>().size(), 1u);
}

}  // namespace
}  // namespace srmt::safetensors
