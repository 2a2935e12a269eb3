// A checkpoint folder's manifest: each file's size and CRC-32C, verified before loading.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace srmt::checkpoint {

// Files keep their own format (safetensors stays loadable by PyTorch); the manifest beside
// them records what they must be.
struct FileDigest {
  std::string name;  // file name inside the checkpoint folder
  uint64_t size = 0;
  uint32_t crc32c = 0;

  friend bool operator==(const FileDigest&, const FileDigest&) = default;
};

// Streams the file; name is its file name. Throws CheckpointError if unreadable.
FileDigest DigestFile(const std::filesystem::path& path);

// Throws CheckpointError naming the file: missing, truncated/extended (size), or checksum
// mismatch.
void VerifyFile(const std::filesystem::path& path, const FileDigest& expected);

// The manifest is JSON {"files":[{"name","size","crc32c"}]} in a checksummed file, written
// atomically; write it after the files it lists, so that a manifest implies complete files.
void WriteManifest(const std::filesystem::path& path, const std::vector<FileDigest>& files);
std::vector<FileDigest> ReadManifest(const std::filesystem::path& path);

// Reads the manifest and verifies every file it lists in the manifest's folder.
std::vector<FileDigest> VerifyManifest(const std::filesystem::path& path);

}  // namespace srmt::checkpoint
