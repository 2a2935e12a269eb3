// CRC-32C (Castagnoli, as iSCSI/ext4/RocksDB): the checksum of checkpoint files.
#pragma once

#include <cstddef>
#include <cstdint>

namespace srmt::checkpoint {

// Extends `crc` (the CRC of the bytes before, 0 for none) by n bytes:
// Crc32c(b, n2, Crc32c(a, n1)) == Crc32c(a ++ b). Uses the SSE4.2 instruction when the
// build enables it, the table otherwise.
uint32_t Crc32c(const void* data, size_t n, uint32_t crc = 0);
// The table-driven form, always available (the test oracle of the fast path).
uint32_t Crc32cPortable(const void* data, size_t n, uint32_t crc = 0);

}  // namespace srmt::checkpoint
