// numpy's SeedSequence, PCG64 and the Generator draws POGEMA uses (numpy/random/bit_generator.pyx,
// src/pcg64/pcg64.h, src/distributions/distributions.c).
#include "common/util/numpy_random.hpp"

#include <stdexcept>

namespace srmt::util {

namespace {

constexpr uint32_t kInitA = 0x43b0d7e5u;
constexpr uint32_t kMultA = 0x931e8875u;
constexpr uint32_t kInitB = 0x8b51f9ddu;
constexpr uint32_t kMultB = 0x58f38dedu;
constexpr uint32_t kMixMultL = 0xca01f9ddu;
constexpr uint32_t kMixMultR = 0x4973f715u;
constexpr int kXShift = 16;

uint32_t HashMix(uint32_t value, uint32_t& hash_const) {
  value ^= hash_const;
  hash_const *= kMultA;
  value *= hash_const;
  value ^= value >> kXShift;
  return value;
}

uint32_t Mix(uint32_t x, uint32_t y) {
  uint32_t result = kMixMultL * x - kMixMultR * y;
  result ^= result >> kXShift;
  return result;
}

constexpr Uint128 U128(uint64_t high, uint64_t low) {
  return (static_cast<Uint128>(high) << 64) | low;
}
constexpr Uint128 kPcgMultiplier = U128(2549297995355413924ull, 4865540595714422341ull);

}  // namespace

SeedSequence::SeedSequence(uint64_t entropy) {
  // _int_to_uint32_array: little-endian 32-bit words, [0] for zero.
  std::vector<uint32_t> words;
  do {
    words.push_back(uint32_t(entropy & 0xffffffffu));
    entropy >>= 32;
  } while (entropy != 0);

  uint32_t hash_const = kInitA;
  for (size_t i = 0; i < pool_.size(); ++i) {
    pool_[i] = HashMix(i < words.size() ? words[i] : 0u, hash_const);
  }
  for (size_t src = 0; src < pool_.size(); ++src) {
    for (size_t dst = 0; dst < pool_.size(); ++dst) {
      if (src != dst) pool_[dst] = Mix(pool_[dst], HashMix(pool_[src], hash_const));
    }
  }
  for (size_t src = pool_.size(); src < words.size(); ++src) {
    for (size_t dst = 0; dst < pool_.size(); ++dst) {
      pool_[dst] = Mix(pool_[dst], HashMix(words[src], hash_const));
    }
  }
}

std::vector<uint32_t> SeedSequence::GenerateState32(size_t n_words) const {
  std::vector<uint32_t> state(n_words);
  uint32_t hash_const = kInitB;
  for (size_t i = 0; i < n_words; ++i) {
    uint32_t v = pool_[i % pool_.size()];
    v ^= hash_const;
    hash_const *= kMultB;
    v *= hash_const;
    v ^= v >> kXShift;
    state[i] = v;
  }
  return state;
}

std::vector<uint64_t> SeedSequence::GenerateState64(size_t n_words) const {
  const std::vector<uint32_t> w = GenerateState32(2 * n_words);
  std::vector<uint64_t> out(n_words);
  for (size_t i = 0; i < n_words; ++i) out[i] = uint64_t(w[2 * i]) | (uint64_t(w[2 * i + 1]) << 32);
  return out;
}

Pcg64::Pcg64(const SeedSequence& seed) {
  // PCG64._legacy_seeding is not used by default_rng; __init__ takes four 64-bit words:
  // initstate = (w0 << 64) | w1, initseq = (w2 << 64) | w3 (pcg_setseq_128_srandom_r).
  const std::vector<uint64_t> w = seed.GenerateState64(4);
  const Uint128 initstate = U128(w[0], w[1]);
  const Uint128 initseq = U128(w[2], w[3]);
  state_ = 0;
  inc_ = (initseq << 1) | 1u;
  state_ = state_ * kPcgMultiplier + inc_;
  state_ += initstate;
  state_ = state_ * kPcgMultiplier + inc_;
}

uint64_t Pcg64::NextUint64() {
  state_ = state_ * kPcgMultiplier + inc_;
  const uint64_t high = uint64_t(state_ >> 64);
  const uint64_t low = uint64_t(state_);
  const unsigned rot = unsigned(high >> 58);
  const uint64_t x = high ^ low;
  return (x >> rot) | (x << ((64u - rot) & 63u));
}

uint32_t Pcg64::NextUint32() {
  if (has_uint32_) {
    has_uint32_ = false;
    return uinteger_;
  }
  const uint64_t next = NextUint64();
  has_uint32_ = true;
  uinteger_ = uint32_t(next >> 32);
  return uint32_t(next & 0xffffffffu);
}

int64_t NumpyGenerator::Integers(int64_t low, int64_t high) {
  if (low >= high) throw std::invalid_argument("NumpyGenerator::Integers needs low < high");
  // Closed range [low, low + rng] as numpy's _rand_int64 forms it.
  const uint64_t rng = uint64_t(high) - uint64_t(low) - 1u;
  const uint64_t off = uint64_t(low);
  if (rng == 0) return low;
  if (rng <= 0xffffffffull) {
    if (rng == 0xffffffffull) return int64_t(off + bits_.NextUint32());
    // buffered_bounded_lemire_uint32.
    const uint32_t rng_excl = uint32_t(rng) + 1u;
    uint64_t m = uint64_t(bits_.NextUint32()) * rng_excl;
    uint32_t leftover = uint32_t(m & 0xffffffffu);
    if (leftover < rng_excl) {
      const uint32_t threshold = (0xffffffffu - uint32_t(rng)) % rng_excl;
      while (leftover < threshold) {
        m = uint64_t(bits_.NextUint32()) * rng_excl;
        leftover = uint32_t(m & 0xffffffffu);
      }
    }
    return int64_t(off + (m >> 32));
  }
  if (rng == ~uint64_t{0}) return int64_t(off + bits_.NextUint64());
  // bounded_lemire_uint64.
  const uint64_t rng_excl = rng + 1u;
  Uint128 m = static_cast<Uint128>(bits_.NextUint64()) * rng_excl;
  uint64_t leftover = uint64_t(m);
  if (leftover < rng_excl) {
    const uint64_t threshold = (~uint64_t{0} - rng) % rng_excl;
    while (leftover < threshold) {
      m = static_cast<Uint128>(bits_.NextUint64()) * rng_excl;
      leftover = uint64_t(m);
    }
  }
  return int64_t(off + uint64_t(m >> 64));
}

uint64_t NumpyGenerator::Interval(uint64_t max) {
  if (max == 0) return 0;
  uint64_t mask = max;
  mask |= mask >> 1;
  mask |= mask >> 2;
  mask |= mask >> 4;
  mask |= mask >> 8;
  mask |= mask >> 16;
  mask |= mask >> 32;
  uint64_t value;
  if (max <= 0xffffffffull) {
    while ((value = (bits_.NextUint32() & mask)) > max) {
    }
  } else {
    while ((value = (bits_.NextUint64() & mask)) > max) {
    }
  }
  return value;
}

}  // namespace srmt::util
