// A checkpoint folder's manifest: each file's size and CRC-32C, verified before loading.
#include "common/checkpoint/manifest.hpp"

#include <fmt/format.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <vector>

#include "common/checkpoint/checkpoint_error.hpp"
#include "common/checkpoint/checksummed_file.hpp"
#include "common/checkpoint/crc32c.hpp"
#include "common/util/json_input.hpp"

namespace srmt::checkpoint {

FileDigest DigestFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CheckpointError(fmt::format("{}: cannot open", path.string()));
  FileDigest d;
  d.name = path.filename().string();
  std::vector<char> buffer(1 << 20);
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    const auto got = static_cast<size_t>(in.gcount());
    d.crc32c = Crc32c(buffer.data(), got, d.crc32c);
    d.size += got;
  }
  if (in.bad()) throw CheckpointError(fmt::format("{}: read failed", path.string()));
  return d;
}

void VerifyFile(const std::filesystem::path& path, const FileDigest& expected) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    throw CheckpointError(fmt::format("{}: missing (listed in the manifest)", path.string()));
  }
  const FileDigest actual = DigestFile(path);
  if (actual.size < expected.size) {
    throw CheckpointError(fmt::format("{}: truncated: {} bytes, manifest says {}", path.string(),
                                      actual.size, expected.size));
  }
  if (actual.size > expected.size) {
    throw CheckpointError(fmt::format("{}: {} bytes, manifest says {} (trailing data)",
                                      path.string(), actual.size, expected.size));
  }
  if (actual.crc32c != expected.crc32c) {
    throw CheckpointError(fmt::format("{}: checksum mismatch: manifest crc32c {:08x}, file {:08x}",
                                      path.string(), expected.crc32c, actual.crc32c));
  }
}

void WriteManifest(const std::filesystem::path& path, const std::vector<FileDigest>& files) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& f : files) {
    list.push_back({{"name", f.name}, {"size", f.size}, {"crc32c", f.crc32c}});
  }
  WriteChecksummedFile(path, nlohmann::json{{"files", list}}.dump(1));
}

std::vector<FileDigest> ReadManifest(const std::filesystem::path& path) {
  const std::string text = ReadChecksummedFile(path);
  std::vector<FileDigest> files;
  try {
    const nlohmann::json j = util::ParseJson(text, path.string());
    for (const auto& f : j.at("files")) {
      FileDigest d;
      d.name = f.at("name").get<std::string>();
      d.size = f.at("size").get<uint64_t>();
      d.crc32c = f.at("crc32c").get<uint32_t>();
      if (d.name.empty() || d.name.find('/') != std::string::npos || d.name == "." ||
          d.name == "..") {
        throw CheckpointError(fmt::format("{}: bad file name '{}'", path.string(), d.name));
      }
      files.push_back(std::move(d));
    }
  } catch (const CheckpointError&) {
    throw;
  } catch (const std::exception& e) {
    throw CheckpointError(fmt::format("{}: malformed manifest: {}", path.string(), e.what()));
  }
  return files;
}

std::vector<FileDigest> VerifyManifest(const std::filesystem::path& path) {
  std::vector<FileDigest> files = ReadManifest(path);
  for (const auto& f : files) VerifyFile(path.parent_path() / f.name, f);
  return files;
}

}  // namespace srmt::checkpoint
