// Private to common/transport: the copy into a loaned shared-memory block.
#pragma once

#include <emmintrin.h>

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace srmt::transport {

// memcpy, with non-temporal (streaming) stores for large copies: the destination is a
// shared-memory block another process reads next, so fetching its old lines into this core's
// cache first (what plain stores do) only costs bandwidth. Measured on the 2-core EPYC for a
// 4.4 MB chunk from memory not in cache: 0.28 ms with memcpy, 0.20 ms streaming
// (docs/transport.md#zero-copy-on-one-host). Below kStreamFrom bytes the reader is likely to
// find the data in a shared cache, so plain memcpy.
inline void CopyToBlock(void* dst, const void* src, size_t n) {
  constexpr size_t kStreamFrom = 256 * 1024;
  auto* d = static_cast<uint8_t*>(dst);
  const auto* s = static_cast<const uint8_t*>(src);
  if (n < kStreamFrom) {
    std::memcpy(d, s, n);
    return;
  }
  // Head up to a 16-byte aligned destination, streaming body, tail.
  const size_t head = (16 - reinterpret_cast<uintptr_t>(d) % 16) % 16;
  std::memcpy(d, s, head);
  size_t i = head;
  for (; i + 64 <= n; i += 64) {
    const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(s + i));
    const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(s + i + 16));
    const __m128i c = _mm_loadu_si128(reinterpret_cast<const __m128i*>(s + i + 32));
    const __m128i e = _mm_loadu_si128(reinterpret_cast<const __m128i*>(s + i + 48));
    _mm_stream_si128(reinterpret_cast<__m128i*>(d + i), a);
    _mm_stream_si128(reinterpret_cast<__m128i*>(d + i + 16), b);
    _mm_stream_si128(reinterpret_cast<__m128i*>(d + i + 32), c);
    _mm_stream_si128(reinterpret_cast<__m128i*>(d + i + 48), e);
  }
  std::memcpy(d + i, s + i, n - i);
  _mm_sfence();  // the streamed stores are visible before the block is published
}

}  // namespace srmt::transport
