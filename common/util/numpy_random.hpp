// numpy's default generator, bit for bit: `np.random.default_rng(seed)` is a Generator over
// PCG64 seeded through SeedSequence. POGEMA draws every random choice of a benchmark episode
// (placement, per-agent lifelong goals) from it, so reproducing the benchmark's episodes needs
// the same streams, not merely the same algorithms. Only the Generator methods POGEMA calls are
// here: integers (numpy's Lemire bounded integers), shuffle (numpy's masked random_interval) and
// choice over a population with replacement. Checked against Debian's python3-numpy in
// tests/util/numpy_random_test.cpp (numpy 1.17 to 2.x keep these streams).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

namespace srmt::util {

// PCG64's 128-bit state (a GCC/Clang extension, as numpy's own build uses where it has it).
__extension__ using Uint128 = unsigned __int128;

// numpy.random.SeedSequence(entropy) for a non-negative integer entropy (no spawn key):
// the entropy's 32-bit words hashed into a pool of four words.
class SeedSequence {
 public:
  explicit SeedSequence(uint64_t entropy);
  // generate_state(n_words, np.uint32).
  std::vector<uint32_t> GenerateState32(size_t n_words) const;
  // generate_state(n_words, np.uint64): pairs of 32-bit words, little end first.
  std::vector<uint64_t> GenerateState64(size_t n_words) const;
  const std::array<uint32_t, 4>& pool() const { return pool_; }

 private:
  std::array<uint32_t, 4> pool_{};
};

// numpy.random.PCG64: a 128-bit LCG with the XSL-RR output, plus the one-word buffer through
// which numpy hands out 32-bit values (the low half of a draw first, then the high half).
class Pcg64 {
 public:
  explicit Pcg64(const SeedSequence& seed);
  uint64_t NextUint64();
  uint32_t NextUint32();

 private:
  Uint128 state_ = 0;
  Uint128 inc_ = 0;
  bool has_uint32_ = false;
  uint32_t uinteger_ = 0;
};

// numpy.random.Generator(PCG64(seed)), i.e. np.random.default_rng(seed).
class NumpyGenerator {
 public:
  explicit NumpyGenerator(uint64_t seed = 0) : bits_(SeedSequence(seed)) {}

  // rng.integers(low, high) with numpy's default dtype int64: uniform in [low, high).
  // Requires low < high. `rng.integers(high, size=n)` is n calls of Integers(0, high).
  int64_t Integers(int64_t low, int64_t high);
  // numpy's random_interval(max): uniform in [0, max] by masked rejection (shuffle's draw).
  uint64_t Interval(uint64_t max);
  // rng.shuffle(x) for a list or a 1-d array: Fisher-Yates from the back.
  template <class T>
  void Shuffle(std::span<T> x) {
    for (size_t i = x.size(); i > 1; --i) {
      const size_t j = size_t(Interval(uint64_t(i - 1)));
      std::swap(x[i - 1], x[j]);
    }
  }
  template <class T>
  void Shuffle(std::vector<T>& x) {
    Shuffle(std::span<T>(x));
  }
  // The index rng.choice(a, size) draws for each sample, with replacement and no weights:
  // integers(0, len(a)). Requires population > 0.
  size_t ChoiceIndex(size_t population) { return size_t(Integers(0, int64_t(population))); }

  Pcg64& bits() { return bits_; }

 private:
  Pcg64 bits_;
};

}  // namespace srmt::util
