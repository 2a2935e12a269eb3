// Checkpoint manifests: verified folders load, damaged or missing files are named.
#include "common/checkpoint/manifest.hpp"

#include <gtest/gtest.h>

#include <string>

#include "common/checkpoint/atomic_file.hpp"
#include "common/checkpoint/checkpoint_error.hpp"
#include "common/checkpoint/crc32c.hpp"
#include "temp_dir.hpp"

namespace srmt::checkpoint {
namespace {

namespace fs = std::filesystem;

std::string ErrorVerifying(const fs::path& manifest) {
  try {
    VerifyManifest(manifest);
  } catch (const CheckpointError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no CheckpointError";
  return "";
}

class ManifestTest : public ::testing::Test {
 protected:
  void SetUp() override {
    WriteFileAtomic(dir_ / "model.safetensors", std::string(3000, 'w'));
    WriteFileAtomic(dir_ / "state.json", R"({"lr":0.00013})");
    WriteManifest(manifest_,
                  {DigestFile(dir_ / "model.safetensors"), DigestFile(dir_ / "state.json")});
  }
  TempDir dir_;
  fs::path manifest_ = dir_ / "MANIFEST";
};

TEST_F(ManifestTest, DigestsAndVerifies) {
  const FileDigest d = DigestFile(dir_ / "state.json");
  EXPECT_EQ(d.name, "state.json");
  EXPECT_EQ(d.size, 14u);
  EXPECT_EQ(d.crc32c, Crc32c(R"({"lr":0.00013})", 14));
  const auto files = VerifyManifest(manifest_);
  ASSERT_EQ(files.size(), 2u);
  EXPECT_EQ(files[0].name, "model.safetensors");
  EXPECT_EQ(files[0].size, 3000u);
  EXPECT_EQ(files[1], d);
}

TEST_F(ManifestTest, RefusesTruncatedFile) {
  WritePlain(dir_ / "model.safetensors", std::string(2999, 'w'));
  const std::string e = ErrorVerifying(manifest_);
  EXPECT_NE(e.find("model.safetensors: truncated: 2999 bytes, manifest says 3000"),
            std::string::npos)
      << e;
}

TEST_F(ManifestTest, RefusesCorruptedFile) {
  std::string bytes(3000, 'w');
  bytes[1234] = 'v';
  WritePlain(dir_ / "model.safetensors", bytes);
  const std::string e = ErrorVerifying(manifest_);
  EXPECT_NE(e.find("model.safetensors: checksum mismatch"), std::string::npos) << e;
}

TEST_F(ManifestTest, RefusesMissingFileAndDamagedManifest) {
  fs::remove(dir_ / "state.json");
  EXPECT_NE(ErrorVerifying(manifest_).find("state.json: missing"), std::string::npos);
  std::string m = ReadFile(manifest_);
  m[m.size() - 3] ^= 0x01;
  WritePlain(manifest_, m);
  EXPECT_NE(ErrorVerifying(manifest_).find("checksum mismatch"), std::string::npos);
}

}  // namespace
}  // namespace srmt::checkpoint
