// A file whose header carries its payload's length and CRC-32C; the reader refuses damage.
#include "common/checkpoint/checksummed_file.hpp"

#include <fmt/format.h>

#include <cstring>

#include "common/checkpoint/atomic_file.hpp"
#include "common/checkpoint/checkpoint_error.hpp"
#include "common/checkpoint/crc32c.hpp"

namespace srmt::checkpoint {
namespace {

constexpr char kMagic[8] = {'S', 'R', 'M', 'T', 'C', 'R', 'C', '1'};

void PutU64(char* p, uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<char>((v >> (8 * i)) & 0xFFu);
}
void PutU32(char* p, uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<char>((v >> (8 * i)) & 0xFFu);
}
uint64_t GetU64(const char* p) {
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<uint64_t>(static_cast<uint8_t>(p[i])) << (8 * i);
  return v;
}
uint32_t GetU32(const char* p) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<uint32_t>(static_cast<uint8_t>(p[i])) << (8 * i);
  return v;
}

}  // namespace

void WriteChecksummedFile(const std::filesystem::path& path, std::string_view payload) {
  char header[kChecksummedHeaderSize];
  std::memcpy(header, kMagic, 8);
  PutU64(header + 8, payload.size());
  PutU32(header + 16, Crc32c(payload.data(), payload.size()));
  PutU32(header + 20, Crc32c(header, 20));
  WriteFileAtomic(path, [&](AtomicFileWriter& w) {
    w.Write(header, sizeof(header));
    w.Write(payload);
  });
}

std::string ReadChecksummedFile(const std::filesystem::path& path) {
  const std::string bytes = ReadFile(path);
  const std::string name = path.string();
  if (bytes.size() < kChecksummedHeaderSize) {
    throw CheckpointError(fmt::format("{}: truncated: {} bytes, shorter than the {}-byte header",
                                      name, bytes.size(), kChecksummedHeaderSize));
  }
  if (std::memcmp(bytes.data(), kMagic, 8) != 0) {
    throw CheckpointError(fmt::format("{}: not a checksummed file (bad magic)", name));
  }
  const uint32_t header_crc = GetU32(bytes.data() + 20);
  if (Crc32c(bytes.data(), 20) != header_crc) {
    throw CheckpointError(fmt::format("{}: header checksum mismatch (damaged header)", name));
  }
  const uint64_t size = GetU64(bytes.data() + 8);
  const uint64_t have = bytes.size() - kChecksummedHeaderSize;
  if (have < size) {
    throw CheckpointError(
        fmt::format("{}: truncated: header says {} payload bytes, file has {}", name, size, have));
  }
  if (have > size) {
    throw CheckpointError(
        fmt::format("{}: {} payload bytes but header says {} (trailing data)", name, have, size));
  }
  const uint32_t stored = GetU32(bytes.data() + 16);
  const uint32_t computed = Crc32c(bytes.data() + kChecksummedHeaderSize, size);
  if (stored != computed) {
    throw CheckpointError(fmt::format(
        "{}: checksum mismatch: stored crc32c {:08x}, computed {:08x}", name, stored, computed));
  }
  return bytes.substr(kChecksummedHeaderSize);
}

}  // namespace srmt::checkpoint
