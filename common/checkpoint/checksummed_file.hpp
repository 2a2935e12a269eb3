// A file whose header carries its payload's length and CRC-32C; the reader refuses damage.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace srmt::checkpoint {

// Layout, little-endian: "SRMTCRC1" | u64 payload size | u32 CRC-32C of the payload |
// u32 CRC-32C of the 20 header bytes before it | payload.
inline constexpr size_t kChecksummedHeaderSize = 24;

// Written atomically (AtomicFileWriter).
void WriteChecksummedFile(const std::filesystem::path& path, std::string_view payload);

// The payload; throws CheckpointError naming the file when it is missing, truncated, too
// long, not in this format, or when a checksum does not match.
std::string ReadChecksummedFile(const std::filesystem::path& path);

}  // namespace srmt::checkpoint
